//! Serial protocol between cooparm and the Scout's Arduino Due.
//!
//! This crate is the host half of the link described in `docs/protocol.md`
//! (the single source of truth; the firmware in `firmware/` is the other
//! half, written separately in C and tested against the same vectors):
//!
//! * [`cobs`]: COBS byte stuffing, frames end in 0x00;
//! * [`crc32c`]: CRC-32C (Castagnoli) over each message;
//! * [`message`]: typed messages with fixed little-endian layouts, encode
//!   and decode with typed errors;
//! * [`framer`]: streaming decoder that resynchronises after garbage;
//! * [`device`]: the device state machine (handshake, arming, watchdog,
//!   latched faults) as pure logic for the emulator and tests.
//!
//! and on top of them, with I/O:
//!
//! * [`calibration`]: ADC counts to joint angles (offset, gain, polynomial)
//!   and back, from a TOML configuration;
//! * [`motor`]: torque to PWM duty through the DC motor line of eq (52);
//! * [`link`]: the host end over the `serialport` crate (open by path or by
//!   the Due's USB VID:PID, handshake, arm, commands, link-loss rules);
//! * [`emulator_plant`], [`faults`], [`emulator`]: a device emulator on a
//!   pseudo-terminal with the simulated Scout behind it and fault injection;
//! * [`drive_loop`]: the fixed-rate drive loop and its
//!   [`drive_loop::TorqueController`] trait; [`rt`]: real-time (SCHED_FIFO)
//!   scheduling for it, best effort.
//!
//! The codec modules are pure: no I/O, no allocation on the framer's path,
//! and no panics on any input. COBS and CRC-32C are written by hand (see
//! their modules for why); the serial port is the `serialport` crate.
//!
//! ```
//! use due_link::message::{Body, Command, Message};
//! use due_link::framer::Framer;
//!
//! let sent = Message::new(7, 1_000, Body::Command(Command { duty: [0, -1, 2, 32767, -32767, 0] }));
//! let wire = sent.encode_frame();
//! let mut framer = Framer::new();
//! let mut got = Vec::new();
//! framer.push_slice(&wire, |f| got.push(Message::decode(f.unwrap())));
//! assert_eq!(got, vec![Ok(sent)]);
//! ```
#![forbid(unsafe_code)]
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]

pub mod calibration;
pub mod cobs;
pub mod crc32c;
pub mod device;
pub mod drive_loop;
#[cfg(unix)]
pub mod emulator;
pub mod emulator_plant;
pub mod faults;
pub mod framer;
pub mod link;
pub mod message;
pub mod motor;
pub mod rt;

pub use message::Version;

/// Joints driven by one Due: two 3-DOF arms.
pub const JOINTS: usize = 6;

/// The protocol version this crate speaks: 1.0 (wire byte 0x10).
pub const PROTOCOL_VERSION: Version = Version::new(1, 0);
