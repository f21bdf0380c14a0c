//! Typed protocol messages and their fixed little-endian byte layouts.
//!
//! A *message* is `header (8 bytes) | payload | CRC-32C (4 bytes, LE)`; the
//! CRC covers header and payload. A *frame* is the COBS encoding of a
//! message followed by one 0x00. `docs/protocol.md` is the specification;
//! this file implements it.
//!
//! Every field is kept losslessly (flag words, fault codes and result codes
//! are newtypes over their raw integers), so for every valid message
//! `Message::decode(m.encode()) == m` *and* `decode(b).encode() == b`.

use crate::cobs;
use crate::crc32c::crc32c;
use crate::{JOINTS, PROTOCOL_VERSION};
use thiserror::Error;

/// Bytes in the header: version, type, sequence (u16), timestamp (u32).
pub const HEADER_LEN: usize = 8;
/// Bytes in the CRC trailer.
pub const CRC_LEN: usize = 4;
/// The shortest possible message (header and CRC, empty payload).
pub const MIN_MESSAGE_LEN: usize = HEADER_LEN + CRC_LEN;
/// The longest message of any type (Telemetry) rounded up; the framer
/// rejects anything longer before decoding it.
pub const MAX_MESSAGE_LEN: usize = 64;

/// Protocol version, one byte on the wire: major in the high nibble, minor
/// in the low nibble (1.0 is 0x10). Majors must match; minors may differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Version {
    /// Incompatible changes (layouts). 0..=15.
    pub major: u8,
    /// Compatible additions (new codes, new flag bits). 0..=15.
    pub minor: u8,
}

impl Version {
    /// Builds a version; both parts are masked to 4 bits.
    pub const fn new(major: u8, minor: u8) -> Self {
        Self {
            major: major & 0x0F,
            minor: minor & 0x0F,
        }
    }
    /// The wire byte.
    pub const fn to_byte(self) -> u8 {
        (self.major << 4) | self.minor
    }
    /// From the wire byte.
    pub const fn from_byte(b: u8) -> Self {
        Self {
            major: b >> 4,
            minor: b & 0x0F,
        }
    }
    /// Whether a peer speaking `other` can talk to us (same major).
    pub const fn compatible(self, other: Version) -> bool {
        self.major == other.major
    }
}

impl std::fmt::Display for Version {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.major, self.minor)
    }
}

/// Message type codes (header byte 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum MsgType {
    /// Host -> device: start a connection (handshake).
    Hello = 0x01,
    /// Device -> host: answer to Hello with versions and capabilities.
    HelloAck = 0x02,
    /// Host -> device: enable the motor outputs.
    Arm = 0x03,
    /// Host -> device: zero and disable the motor outputs.
    Disarm = 0x04,
    /// Host -> device: six PWM duties; also the heartbeat.
    Command = 0x05,
    /// Device -> host: readings, applied outputs, status, counters.
    Telemetry = 0x06,
    /// Device -> host: a fault was latched.
    Fault = 0x07,
    /// Host -> device: liveness probe.
    Ping = 0x08,
    /// Device -> host: answer to Ping.
    Pong = 0x09,
}

impl MsgType {
    /// All types, in code order.
    pub const ALL: [MsgType; 9] = [
        MsgType::Hello,
        MsgType::HelloAck,
        MsgType::Arm,
        MsgType::Disarm,
        MsgType::Command,
        MsgType::Telemetry,
        MsgType::Fault,
        MsgType::Ping,
        MsgType::Pong,
    ];

    /// From the wire code.
    pub const fn from_u8(code: u8) -> Option<Self> {
        Some(match code {
            0x01 => MsgType::Hello,
            0x02 => MsgType::HelloAck,
            0x03 => MsgType::Arm,
            0x04 => MsgType::Disarm,
            0x05 => MsgType::Command,
            0x06 => MsgType::Telemetry,
            0x07 => MsgType::Fault,
            0x08 => MsgType::Ping,
            0x09 => MsgType::Pong,
            _ => return None,
        })
    }

    /// The wire code.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// Payload bytes of this type (the only valid size).
    pub const fn payload_len(self) -> usize {
        match self {
            MsgType::Hello => 4,
            MsgType::HelloAck => 15,
            MsgType::Arm | MsgType::Disarm => 0,
            MsgType::Command => 2 * JOINTS,
            MsgType::Telemetry => 2 + 2 + 1 + 2 * JOINTS + 2 * JOINTS + 4 * 5,
            MsgType::Fault => 5,
            MsgType::Ping | MsgType::Pong => 4,
        }
    }

    /// Total message bytes (header + payload + CRC) of this type.
    pub const fn message_len(self) -> usize {
        HEADER_LEN + self.payload_len() + CRC_LEN
    }

    /// Hello and HelloAck keep their layout in every protocol version, so
    /// they decode whatever the major version; all others need our major.
    pub const fn layout_frozen(self) -> bool {
        matches!(self, MsgType::Hello | MsgType::HelloAck)
    }
}

/// Hello payload (host -> device).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Hello {
    /// Identifies the host connection; echoed in HelloAck.
    pub host_id: u32,
}

/// Result code of a handshake, carried in HelloAck.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HelloResult(pub u8);

impl HelloResult {
    /// Handshake accepted: the device is Handshaken.
    pub const ACCEPTED: HelloResult = HelloResult(0);
    /// Refused: the host's major protocol version differs from the device's.
    pub const REFUSED_VERSION: HelloResult = HelloResult(1);
}

/// HelloAck payload (device -> host). The protocol version is the header's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HelloAck {
    /// Whether the handshake was accepted.
    pub result: HelloResult,
    /// Firmware version, major.
    pub fw_major: u8,
    /// Firmware version, minor.
    pub fw_minor: u8,
    /// Firmware version, patch.
    pub fw_patch: u8,
    /// Number of joints (motor channels and ADC channels), 6 on the Scout.
    pub joint_count: u8,
    /// ADC resolution in bits (12 on the Due).
    pub adc_bits: u8,
    /// PWM resolution in bits (12 on the Due).
    pub pwm_bits: u8,
    /// Link watchdog period, milliseconds (default 50).
    pub watchdog_ms: u16,
    /// Highest command rate the device sustains, hertz.
    pub max_command_rate_hz: u16,
    /// The `host_id` of the Hello this answers.
    pub host_id: u32,
}

/// Command payload (host -> device): one signed duty per joint in units of
/// 1/32767 of full scale; -32768 is treated as -32767. Every valid Command
/// received while Armed also feeds the link watchdog.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Command {
    /// Duties, joint 0 first.
    pub duty: [i16; JOINTS],
}

/// Telemetry status bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Status(pub u16);

impl Status {
    /// Motor outputs enabled.
    pub const ARMED: u16 = 1 << 0;
    /// A handshake is in force (set in Handshaken and Armed).
    pub const HANDSHAKEN: u16 = 1 << 1;
    /// A fault is latched (its code is in `fault_code`).
    pub const FAULT_LATCHED: u16 = 1 << 2;
    /// The latched fault is a link-watchdog trip.
    pub const WATCHDOG_TRIPPED: u16 = 1 << 3;
    /// The message this telemetry answers was not acted on (Arm without a
    /// handshake, Command while not armed).
    pub const REJECTED: u16 = 1 << 4;

    /// Whether all bits of `mask` are set.
    pub const fn has(self, mask: u16) -> bool {
        self.0 & mask == mask
    }
}

/// Fault codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct FaultCode(pub u8);

impl FaultCode {
    /// No fault.
    pub const NONE: FaultCode = FaultCode(0);
    /// No valid Command within the watchdog period while armed.
    pub const LINK_WATCHDOG: FaultCode = FaultCode(1);
    /// The chip's hardware watchdog reset the device (latched at boot).
    pub const HW_WATCHDOG_RESET: FaultCode = FaultCode(2);
    /// A potentiometer reading is at a rail (broken wire), raised by the
    /// sketch; detail = joint index.
    pub const ADC_RANGE: FaultCode = FaultCode(3);
    /// A motor driver reported a fault, raised by the sketch; detail =
    /// joint index.
    pub const DRIVER: FaultCode = FaultCode(4);
}

/// Device error counters, as carried in Telemetry (wrapping u32).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Counters {
    /// Frames whose CRC did not match.
    pub crc_errors: u32,
    /// COBS errors and oversize frames.
    pub framing_errors: u32,
    /// Messages too short, or of the wrong length for their type.
    pub length_errors: u32,
    /// Missing host sequence numbers, plus stale or duplicate messages.
    pub seq_gaps: u32,
    /// Unknown types, wrong major version, messages of the wrong direction.
    pub other_errors: u32,
}

/// Telemetry payload (device -> host), sent after every Arm, Disarm and
/// Command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Telemetry {
    /// Sequence number of the host message this answers.
    pub ack_seq: u16,
    /// Status bits, see [`Status`].
    pub status: Status,
    /// The latched fault, [`FaultCode::NONE`] if none.
    pub fault_code: FaultCode,
    /// Potentiometer readings, 12-bit ADC counts (0..=4095), joint 0 first.
    pub adc: [u16; JOINTS],
    /// The duties actually applied (zero when not armed).
    pub applied: [i16; JOINTS],
    /// Error counters since boot.
    pub counters: Counters,
}

/// Fault payload (device -> host), sent when a fault latches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Fault {
    /// What went wrong.
    pub code: FaultCode,
    /// Code-specific detail (watchdog: microseconds since the last command;
    /// ADC/driver: joint index).
    pub detail: u32,
}

/// A message body, one variant per type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// See [`Hello`].
    Hello(Hello),
    /// See [`HelloAck`].
    HelloAck(HelloAck),
    /// Enable outputs (empty payload).
    Arm,
    /// Disable outputs (empty payload).
    Disarm,
    /// See [`Command`].
    Command(Command),
    /// See [`Telemetry`].
    Telemetry(Telemetry),
    /// See [`Fault`].
    Fault(Fault),
    /// Liveness probe carrying a nonce.
    Ping {
        /// Echoed in Pong.
        nonce: u32,
    },
    /// Answer to Ping.
    Pong {
        /// The Ping's nonce.
        nonce: u32,
    },
}

impl Body {
    /// The type of this body.
    pub const fn msg_type(&self) -> MsgType {
        match self {
            Body::Hello(_) => MsgType::Hello,
            Body::HelloAck(_) => MsgType::HelloAck,
            Body::Arm => MsgType::Arm,
            Body::Disarm => MsgType::Disarm,
            Body::Command(_) => MsgType::Command,
            Body::Telemetry(_) => MsgType::Telemetry,
            Body::Fault(_) => MsgType::Fault,
            Body::Ping { .. } => MsgType::Ping,
            Body::Pong { .. } => MsgType::Pong,
        }
    }
}

/// One protocol message: header fields and body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Message {
    /// Protocol version of the sender.
    pub version: Version,
    /// Sender's sequence number, +1 (wrapping) per message sent.
    pub seq: u16,
    /// Sender's clock in microseconds, wrapping every 2^32 us (71.6 min).
    pub timestamp_us: u32,
    /// Type and payload.
    pub body: Body,
}

/// Why bytes could not be decoded into a [`Message`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum DecodeError {
    /// Fewer bytes than header and CRC.
    #[error("message too short: {found} bytes, at least {MIN_MESSAGE_LEN} needed")]
    TooShort {
        /// Bytes received.
        found: usize,
    },
    /// The CRC-32C trailer does not match the bytes before it.
    #[error("CRC mismatch: computed {computed:#010x}, received {received:#010x}")]
    BadCrc {
        /// CRC computed over header and payload.
        computed: u32,
        /// CRC found in the trailer.
        received: u32,
    },
    /// The sender's major version differs from ours.
    #[error("protocol version {found} is incompatible with {expected} (major differs); flash matching firmware")]
    VersionMismatch {
        /// Our version.
        expected: Version,
        /// The sender's.
        found: Version,
    },
    /// The type code is not one we know.
    #[error("unknown message type {0:#04x}")]
    UnknownType(u8),
    /// The length does not match the type's only valid length.
    #[error("message type {msg_type:#04x} must be {expected} bytes, got {found}")]
    BadLength {
        /// Type code.
        msg_type: u8,
        /// The type's length (header + payload + CRC).
        expected: usize,
        /// Bytes received.
        found: usize,
    },
    /// The frame was not valid COBS.
    #[error("bad COBS frame")]
    Cobs(#[from] cobs::CobsError),
    /// The frame is longer than any valid message.
    #[error("frame of {found} bytes exceeds the {max}-byte limit")]
    Oversize {
        /// Bytes received (so far).
        found: usize,
        /// The limit.
        max: usize,
    },
}

/// Little-endian reader over an exactly-sized payload. Reads past the end
/// yield zero instead of panicking; the caller has checked the length, so
/// this never happens for valid input.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn u8(&mut self) -> u8 {
        let b = self.buf.get(self.pos).copied().unwrap_or(0);
        self.pos = self.pos.saturating_add(1);
        b
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    fn i16(&mut self) -> i16 {
        i16::from_le_bytes([self.u8(), self.u8()])
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn u16s(&mut self) -> [u16; JOINTS] {
        let mut a = [0u16; JOINTS];
        for v in &mut a {
            *v = self.u16();
        }
        a
    }
    fn i16s(&mut self) -> [i16; JOINTS] {
        let mut a = [0i16; JOINTS];
        for v in &mut a {
            *v = self.i16();
        }
        a
    }
}

impl Message {
    /// A message with our protocol version.
    pub const fn new(seq: u16, timestamp_us: u32, body: Body) -> Self {
        Self {
            version: PROTOCOL_VERSION,
            seq,
            timestamp_us,
            body,
        }
    }

    /// The type of this message.
    pub const fn msg_type(&self) -> MsgType {
        self.body.msg_type()
    }

    /// Encodes header, payload and CRC (not yet COBS-framed).
    pub fn encode(&self) -> Vec<u8> {
        let t = self.msg_type();
        let mut out = Vec::with_capacity(t.message_len());
        out.push(self.version.to_byte());
        out.push(t.code());
        out.extend_from_slice(&self.seq.to_le_bytes());
        out.extend_from_slice(&self.timestamp_us.to_le_bytes());
        match &self.body {
            Body::Hello(h) => out.extend_from_slice(&h.host_id.to_le_bytes()),
            Body::HelloAck(a) => {
                out.extend_from_slice(&[
                    a.result.0,
                    a.fw_major,
                    a.fw_minor,
                    a.fw_patch,
                    a.joint_count,
                    a.adc_bits,
                    a.pwm_bits,
                ]);
                out.extend_from_slice(&a.watchdog_ms.to_le_bytes());
                out.extend_from_slice(&a.max_command_rate_hz.to_le_bytes());
                out.extend_from_slice(&a.host_id.to_le_bytes());
            }
            Body::Arm | Body::Disarm => {}
            Body::Command(c) => {
                for d in c.duty {
                    out.extend_from_slice(&d.to_le_bytes());
                }
            }
            Body::Telemetry(t) => {
                out.extend_from_slice(&t.ack_seq.to_le_bytes());
                out.extend_from_slice(&t.status.0.to_le_bytes());
                out.push(t.fault_code.0);
                for a in t.adc {
                    out.extend_from_slice(&a.to_le_bytes());
                }
                for d in t.applied {
                    out.extend_from_slice(&d.to_le_bytes());
                }
                let c = &t.counters;
                for v in [
                    c.crc_errors,
                    c.framing_errors,
                    c.length_errors,
                    c.seq_gaps,
                    c.other_errors,
                ] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
            Body::Fault(f) => {
                out.push(f.code.0);
                out.extend_from_slice(&f.detail.to_le_bytes());
            }
            Body::Ping { nonce } | Body::Pong { nonce } => {
                out.extend_from_slice(&nonce.to_le_bytes())
            }
        }
        let crc = crc32c(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Encodes the complete wire frame: COBS of [`Message::encode`] and a
    /// trailing 0x00.
    pub fn encode_frame(&self) -> Vec<u8> {
        let mut f = cobs::encode_vec(&self.encode());
        f.push(0);
        f
    }

    /// Decodes one message (header, payload, CRC; no COBS).
    ///
    /// Checks, in order: length >= 12 ([`DecodeError::TooShort`]), CRC
    /// ([`DecodeError::BadCrc`]), major version unless the type is Hello
    /// or HelloAck ([`DecodeError::VersionMismatch`]), type
    /// ([`DecodeError::UnknownType`]), exact length
    /// ([`DecodeError::BadLength`]).
    pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
        if bytes.len() < MIN_MESSAGE_LEN {
            return Err(DecodeError::TooShort { found: bytes.len() });
        }
        let split = bytes.len() - CRC_LEN;
        let (body, trailer) = bytes.split_at(split);
        let mut tr = Reader {
            buf: trailer,
            pos: 0,
        };
        let received = tr.u32();
        let computed = crc32c(body);
        if computed != received {
            return Err(DecodeError::BadCrc { computed, received });
        }
        let mut r = Reader { buf: body, pos: 0 };
        let version = Version::from_byte(r.u8());
        let code = r.u8();
        let seq = r.u16();
        let timestamp_us = r.u32();
        let t = MsgType::from_u8(code);
        let frozen = t.is_some_and(MsgType::layout_frozen);
        if !frozen && !PROTOCOL_VERSION.compatible(version) {
            return Err(DecodeError::VersionMismatch {
                expected: PROTOCOL_VERSION,
                found: version,
            });
        }
        let t = t.ok_or(DecodeError::UnknownType(code))?;
        if bytes.len() != t.message_len() {
            return Err(DecodeError::BadLength {
                msg_type: code,
                expected: t.message_len(),
                found: bytes.len(),
            });
        }
        let body = match t {
            MsgType::Hello => Body::Hello(Hello { host_id: r.u32() }),
            MsgType::HelloAck => Body::HelloAck(HelloAck {
                result: HelloResult(r.u8()),
                fw_major: r.u8(),
                fw_minor: r.u8(),
                fw_patch: r.u8(),
                joint_count: r.u8(),
                adc_bits: r.u8(),
                pwm_bits: r.u8(),
                watchdog_ms: r.u16(),
                max_command_rate_hz: r.u16(),
                host_id: r.u32(),
            }),
            MsgType::Arm => Body::Arm,
            MsgType::Disarm => Body::Disarm,
            MsgType::Command => Body::Command(Command { duty: r.i16s() }),
            MsgType::Telemetry => Body::Telemetry(Telemetry {
                ack_seq: r.u16(),
                status: Status(r.u16()),
                fault_code: FaultCode(r.u8()),
                adc: r.u16s(),
                applied: r.i16s(),
                counters: Counters {
                    crc_errors: r.u32(),
                    framing_errors: r.u32(),
                    length_errors: r.u32(),
                    seq_gaps: r.u32(),
                    other_errors: r.u32(),
                },
            }),
            MsgType::Fault => Body::Fault(Fault {
                code: FaultCode(r.u8()),
                detail: r.u32(),
            }),
            MsgType::Ping => Body::Ping { nonce: r.u32() },
            MsgType::Pong => Body::Pong { nonce: r.u32() },
        };
        Ok(Message {
            version,
            seq,
            timestamp_us,
            body,
        })
    }

    /// Decodes one COBS frame, with or without its trailing 0x00.
    pub fn decode_frame(frame: &[u8]) -> Result<Message, DecodeError> {
        let frame = match frame.split_last() {
            Some((0, rest)) => rest,
            _ => frame,
        };
        let max = cobs::max_encoded_len(MAX_MESSAGE_LEN);
        if frame.len() > max {
            return Err(DecodeError::Oversize {
                found: frame.len(),
                max,
            });
        }
        let mut buf = [0u8; MAX_MESSAGE_LEN];
        let n = cobs::decode(frame, &mut buf)?;
        Message::decode(buf.get(..n).unwrap_or(&[]))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn lengths_match_the_spec_table() {
        let expected = [16, 27, 12, 12, 24, 61, 17, 16, 16];
        for (t, e) in MsgType::ALL.iter().zip(expected) {
            assert_eq!(t.message_len(), e, "{t:?}");
            assert!(t.message_len() <= MAX_MESSAGE_LEN);
        }
    }

    #[test]
    fn version_nibbles() {
        assert_eq!(Version::new(1, 0).to_byte(), 0x10);
        assert_eq!(Version::from_byte(0x23), Version::new(2, 3));
        assert!(Version::new(1, 0).compatible(Version::new(1, 7)));
        assert!(!Version::new(1, 0).compatible(Version::new(2, 0)));
    }

    /// A hand-laid Ping, byte by byte from the spec, not from `encode`.
    #[test]
    fn ping_bytes_by_hand() {
        let m = Message::new(0x0102, 0x0A0B_0C0D, Body::Ping { nonce: 0xDEAD_BEEF });
        let mut want = vec![
            0x10, 0x08, 0x02, 0x01, 0x0D, 0x0C, 0x0B, 0x0A, 0xEF, 0xBE, 0xAD, 0xDE,
        ];
        let crc = crc32c(&want);
        want.extend_from_slice(&crc.to_le_bytes());
        assert_eq!(m.encode(), want);
        assert_eq!(Message::decode(&want), Ok(m));
    }
}
