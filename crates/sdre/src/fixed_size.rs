//! The one place that picks a kernel by problem size.
//!
//! The control loop solves the Scout's 12-state problem and, once it splits
//! (`decoupling.rs`), one arm's 6-state problem; a robot of independent
//! 7-joint arms splits into 14-state problems. A small dense kernel
//! compiled with its order a compile-time constant has constant trip counts:
//! bounds checks and index arithmetic fold away and short loops unroll
//! (about twice as fast for the real Schur form at n = 12, three times for
//! the quasi-triangular product at n = 6). [`run`] gives a kernel's
//! fixed-size form for those two orders and its general form for any other,
//! so the algorithm files call one function and hold no size branches.

/// States of the Scout's whole problem (two arms of 3 joints: `[q; q_dot]`).
pub(crate) const SCOUT_STATES: usize = 12;
/// States of one arm's problem, which the whole problem splits into.
pub(crate) const ARM_STATES: usize = 6;
/// States of one 7-joint arm's problem (Panda, iiwa, each arm of Baxter
/// or of two Pandas side by side), which a problem of independent 7-joint
/// arms splits into.
pub(crate) const SEVEN_JOINT_ARM_STATES: usize = 14;
/// Entries of the largest fixed-size matrix (`SEVEN_JOINT_ARM_STATES^2`),
/// for stack buffers that serve every fixed size.
pub(crate) const LARGEST_FIXED_LEN: usize = SEVEN_JOINT_ARM_STATES * SEVEN_JOINT_ARM_STATES;

/// A kernel on square `n x n` column-major operands, with a form for a
/// compile-time order and one for any order.
pub(crate) trait SizedKernel: Sized {
    /// What the kernel returns.
    type Output;
    /// The order `n` of the operands; `None` when they are not all square of
    /// one order (only the general form applies).
    fn order(&self) -> Option<usize>;
    /// The kernel at order `N` (`NN = N * N`), both compile-time constants.
    fn fixed<const N: usize, const NN: usize>(self) -> Self::Output;
    /// The kernel at the order of its operands.
    fn general(self) -> Self::Output;
}

/// Runs `kernel` in its fixed-size form when its order is one of the
/// control loop's ([`SCOUT_STATES`], [`ARM_STATES`],
/// [`SEVEN_JOINT_ARM_STATES`]), else in its general form.
#[inline(always)]
pub(crate) fn run<K: SizedKernel>(kernel: K) -> K::Output {
    match kernel.order() {
        Some(SCOUT_STATES) => kernel.fixed::<SCOUT_STATES, { SCOUT_STATES * SCOUT_STATES }>(),
        Some(ARM_STATES) => kernel.fixed::<ARM_STATES, { ARM_STATES * ARM_STATES }>(),
        Some(SEVEN_JOINT_ARM_STATES) => kernel
            .fixed::<SEVEN_JOINT_ARM_STATES, { SEVEN_JOINT_ARM_STATES * SEVEN_JOINT_ARM_STATES }>(),
        _ => kernel.general(),
    }
}
