//! Fixtures and checks shared by the workspace's tests and benches. A
//! dev-dependency only, never published.
//!
//! - [`alloc`]: a global allocator that counts allocations, for the tests
//!   that the control-loop calls allocate nothing;
//! - [`scout`]: postures, a trajectory, the controllers of a control step
//!   and the SDC problem of the Scout;
//! - [`coupled`]: a coupled problem of the Scout's shape at any size (the
//!   dense solver benches);
//! - [`files`]: scratch directories;
//! - [`robots`]: two Pandas side by side and TIAGo dual (shared torso), for
//!   the controllers of any layout;
//! - `mcap` (feature `mcap`): an MCAP file read back with every message
//!   checked against its channel's JSON Schema.

pub mod alloc;
pub mod coupled;
pub mod files;
#[cfg(feature = "mcap")]
pub mod mcap;
pub mod robots;
pub mod scout;

pub use alloc::{allocations_in, CountingAlloc};
pub use files::{names, scratch};
