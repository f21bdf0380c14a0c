//! Dimension plumbing: the controllers are generic over the joint dimension
//! `J` (`n`, the input size) and the state dimension `X` (`2 n`, eq 54):
//! `Const<6>`, `Const<12>` for the Scout's fixed-size path, `Dyn` for any
//! other layout. One trait bundles the nalgebra allocator bounds.

use nalgebra::allocator::Allocator;
use nalgebra::{Dim, U3, U6};
use sdre::{InputAlloc, StateAlloc, StateDim};

/// Allocator bounds of the controllers for joint dimension `J` and state
/// dimension `X`.
pub trait LawAlloc<J: Dim, X: StateDim>:
    StateAlloc<X>
    + InputAlloc<X, J>
    + Allocator<J, J>
    + Allocator<J>
    + Allocator<U3, J>
    + Allocator<U6, J>
    + Allocator<J, X>
    + Allocator<X, J>
{
}

impl<J: Dim, X: StateDim, A> LawAlloc<J, X> for A where
    A: StateAlloc<X>
        + InputAlloc<X, J>
        + Allocator<J, J>
        + Allocator<J>
        + Allocator<U3, J>
        + Allocator<U6, J>
        + Allocator<J, X>
        + Allocator<X, J>
{
}

/// The dimension `D` with `n` entries (`n` must equal `D`'s for a fixed
/// dimension: checked by [`check_dim`]).
pub(crate) fn dim<D: Dim>(n: usize) -> D {
    D::from_usize(n)
}

/// Checks that a fixed dimension `D` has `n` entries.
pub(crate) fn check_dim<D: Dim>(name: &'static str, n: usize) -> Result<(), crate::ControlError> {
    match D::try_to_usize() {
        Some(v) if v != n => Err(crate::ControlError::Dimension {
            name,
            expected: v,
            found: n,
        }),
        _ => Ok(()),
    }
}
