//! Streaming frame decoder: push received bytes, get COBS-decoded messages
//! out.
//!
//! Bytes are collected until a 0x00 delimiter, then COBS-decoded. The
//! buffer is fixed ([`MAX_FRAME_LEN`] encoded bytes); a longer frame is
//! discarded up to the next 0x00 and reported once as
//! [`FrameError::Oversize`]. Empty frames (two 0x00 in a row) are skipped
//! silently, so a sender may emit a lone 0x00 to flush a peer's partial
//! frame. After garbage the decoder loses at most the one frame the garbage
//! runs into: the next 0x00 ends the bad frame and the frame after it
//! decodes normally.
//!
//! The framer does not check the CRC; pass its output to
//! [`crate::message::Message::decode`].

use crate::cobs::{self, CobsError};
use crate::message::MAX_MESSAGE_LEN;
use thiserror::Error;

/// Largest encoded frame accepted (without the 0x00 delimiter).
pub const MAX_FRAME_LEN: usize = cobs::max_encoded_len(MAX_MESSAGE_LEN);

/// Why a delimited frame produced no message bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum FrameError {
    /// More than [`MAX_FRAME_LEN`] bytes before the delimiter.
    #[error("frame exceeds {max} encoded bytes; discarded up to the next 0x00")]
    Oversize {
        /// The limit.
        max: usize,
    },
    /// The frame is not valid COBS.
    #[error("bad COBS frame")]
    Cobs(#[from] CobsError),
}

/// Counts kept by the framer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FramerStats {
    /// Bytes pushed.
    pub bytes: u64,
    /// Frames that COBS-decoded (CRC not yet checked).
    pub frames: u64,
    /// Frames discarded as oversize.
    pub oversize: u64,
    /// Frames that were not valid COBS.
    pub cobs_errors: u64,
}

/// The streaming decoder.
#[derive(Debug, Clone)]
pub struct Framer {
    raw: [u8; MAX_FRAME_LEN],
    raw_len: usize,
    overflow: bool,
    out: [u8; MAX_MESSAGE_LEN],
    stats: FramerStats,
}

impl Default for Framer {
    fn default() -> Self {
        Self::new()
    }
}

impl Framer {
    /// An empty framer.
    pub const fn new() -> Self {
        Self {
            raw: [0; MAX_FRAME_LEN],
            raw_len: 0,
            overflow: false,
            out: [0; MAX_MESSAGE_LEN],
            stats: FramerStats {
                bytes: 0,
                frames: 0,
                oversize: 0,
                cobs_errors: 0,
            },
        }
    }

    /// Counts so far.
    pub const fn stats(&self) -> FramerStats {
        self.stats
    }

    /// Bytes of an unfinished frame currently held.
    pub const fn pending(&self) -> usize {
        self.raw_len
    }

    /// Drops any partial frame (for example after the port reopened).
    pub fn reset(&mut self) {
        self.raw_len = 0;
        self.overflow = false;
    }

    /// Pushes one byte. Returns `None` until a delimiter ends a non-empty
    /// frame; then the decoded message bytes or the reason there are none.
    pub fn push(&mut self, byte: u8) -> Option<Result<&[u8], FrameError>> {
        self.stats.bytes = self.stats.bytes.wrapping_add(1);
        if byte != 0 {
            if self.overflow {
                return None;
            }
            match self.raw.get_mut(self.raw_len) {
                Some(slot) => {
                    *slot = byte;
                    self.raw_len += 1;
                }
                None => self.overflow = true,
            }
            return None;
        }
        let len = self.raw_len;
        let overflow = self.overflow;
        self.reset();
        if overflow {
            self.stats.oversize = self.stats.oversize.wrapping_add(1);
            return Some(Err(FrameError::Oversize { max: MAX_FRAME_LEN }));
        }
        if len == 0 {
            return None;
        }
        let raw = self.raw.get(..len).unwrap_or(&[]);
        match cobs::decode(raw, &mut self.out) {
            Ok(n) => {
                self.stats.frames = self.stats.frames.wrapping_add(1);
                Some(Ok(self.out.get(..n).unwrap_or(&[])))
            }
            Err(e) => {
                self.stats.cobs_errors = self.stats.cobs_errors.wrapping_add(1);
                Some(Err(FrameError::Cobs(e)))
            }
        }
    }

    /// Pushes many bytes, calling `sink` for every completed frame.
    pub fn push_slice(&mut self, data: &[u8], mut sink: impl FnMut(Result<&[u8], FrameError>)) {
        for &b in data {
            if let Some(r) = self.push(b) {
                sink(r);
            }
        }
    }

    /// Pushes many bytes and collects the completed frames (owned).
    pub fn push_collect(&mut self, data: &[u8]) -> Vec<Result<Vec<u8>, FrameError>> {
        let mut v = Vec::new();
        self.push_slice(data, |r| v.push(r.map(<[u8]>::to_vec)));
        v
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn splits_on_zero_and_skips_empty() {
        let mut f = Framer::new();
        let got = f.push_collect(&[0, 0, 0x03, 0x11, 0x22, 0x02, 0x33, 0x00, 0x00, 0x01, 0x00]);
        assert_eq!(got, vec![Ok(vec![0x11, 0x22, 0x00, 0x33]), Ok(vec![])]);
        assert_eq!(f.stats().frames, 2);
    }

    #[test]
    fn oversize_is_reported_once_then_resyncs() {
        let mut f = Framer::new();
        let mut data = vec![0x55u8; MAX_FRAME_LEN + 100];
        data.push(0);
        data.extend_from_slice(&[0x02, 0x7F, 0x00]);
        let got = f.push_collect(&data);
        assert_eq!(
            got,
            vec![
                Err(FrameError::Oversize { max: MAX_FRAME_LEN }),
                Ok(vec![0x7F])
            ]
        );
        assert_eq!(f.stats().oversize, 1);
    }

    #[test]
    fn frame_of_exactly_max_len_is_accepted() {
        let mut f = Framer::new();
        let msg = vec![0x42u8; MAX_MESSAGE_LEN];
        let mut enc = cobs::encode_vec(&msg);
        assert!(enc.len() <= MAX_FRAME_LEN);
        enc.push(0);
        assert_eq!(f.push_collect(&enc), vec![Ok(msg)]);
    }

    #[test]
    fn cobs_errors_counted() {
        let mut f = Framer::new();
        let got = f.push_collect(&[0x05, 0x11, 0x00]);
        assert_eq!(
            got,
            vec![Err(FrameError::Cobs(CobsError::Truncated { offset: 0 }))]
        );
        assert_eq!(f.stats().cobs_errors, 1);
    }
}
