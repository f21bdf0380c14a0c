//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong in this crate. Every public function that
/// takes user input returns `Result<_, SdreError>`; no function panics on
/// bad input. Each message says what was wrong and what would fix it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SdreError {
    /// A matrix has the wrong shape (`(rows, cols)`).
    #[error("{name} has shape {found:?} but {expected:?} was expected: pass A (n x n), B (n x m), Q (n x n), R (m x m) of matching sizes")]
    DimensionMismatch {
        /// Paper name of the matrix.
        name: &'static str,
        /// Shape that was required.
        expected: (usize, usize),
        /// Shape that was passed.
        found: (usize, usize),
    },
    /// A matrix has a NaN or infinite entry.
    #[error("{name} has a NaN or infinite entry: check the model evaluation that produced it")]
    NonFinite {
        /// Paper name of the matrix.
        name: &'static str,
    },
    /// A matrix that must be symmetric is not (beyond rounding).
    #[error("{name} is not symmetric (relative asymmetry {asymmetry:.3e}): weights must be symmetric; if the asymmetry is rounding, pass (M + M')/2")]
    NotSymmetric {
        /// Paper name of the matrix.
        name: &'static str,
        /// max |M - M'| / max |M|.
        asymmetry: f64,
    },
    /// R is not symmetric positive definite (its Cholesky factorisation failed).
    #[error("R is not positive definite (Cholesky factorisation failed): the input weight R of eq. (4) must be symmetric positive definite")]
    RNotPositiveDefinite,
    /// A weight that must be positive semidefinite is not (an eigenvalue
    /// below `-1e-12 n max|M|`): the final weight F of the finite-horizon
    /// gain ([`crate::checks::check_psd`]).
    #[error("{name} is not positive semidefinite: it must be a symmetric positive semidefinite weight (for example C' C)")]
    NotPositiveSemidefinite {
        /// Paper name of the matrix.
        name: &'static str,
    },
    /// A directly given S = B R^-1 B' is not positive semidefinite.
    #[error(
        "S = B R^-1 B' is not positive semidefinite: build S from B and a positive definite R"
    )]
    SNotPositiveSemidefinite,
    /// (A, B) has an uncontrollable eigenvalue in the closed right half
    /// plane (CARE), or on or outside the unit circle (DARE).
    #[error("(A, B) is not stabilisable: the eigenvalue {re:.6e} + {im:.6e}i of A is (numerically) uncontrollable (PBH relative singular value {sigma:.2e}); no stabilising gain exists, add or rescale inputs acting on this mode")]
    NotStabilisable {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
        /// Smallest singular value of [A - lambda I, S] relative to the matrix norms.
        sigma: f64,
    },
    /// (A, Q) has an unobservable eigenvalue on the stability boundary:
    /// the imaginary axis (CARE) or the unit circle (DARE).
    #[error("(Q, A) is not detectable: the eigenvalue {re:.6e} + {im:.6e}i of A on the stability boundary (the imaginary axis for the CARE, the unit circle for the DARE) is unobserved by Q (PBH relative singular value {sigma:.2e}); no stabilising solution exists, weight this mode in Q")]
    NotDetectable {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
        /// Smallest singular value of [A - lambda I; Q] relative to the matrix norms.
        sigma: f64,
    },
    /// An iteration did not converge.
    #[error("{method} did not converge in {iterations} iterations (last relative residual or change {residual:.3e}): the problem is ill-conditioned or near the stabilisability/detectability boundary; raise the iteration limit only if the residual was still falling")]
    NoConvergence {
        /// Which iteration failed.
        method: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Last relative residual (or relative change).
        residual: f64,
    },
    /// A matrix that must be inverted is numerically singular.
    #[error("{what} is numerically singular (reciprocal condition estimate {rcond:.3e}): the problem is too ill-conditioned for double precision")]
    IllConditioned {
        /// Which matrix.
        what: &'static str,
        /// Reciprocal 1-norm condition estimate.
        rcond: f64,
    },
    /// The answer was computed but fails the residual test.
    #[error("the computed solution has relative residual {residual:.3e} above the tolerance {tol:.3e}: the equation is too ill-conditioned for this tolerance (raise the field residual_tol of sdre::Settings above {residual:.1e} only if that accuracy is acceptable)")]
    ResidualTooLarge {
        /// Relative residual (see `checks::care_residual`).
        residual: f64,
        /// Tolerance in force.
        tol: f64,
    },
    /// The computed gain does not stabilise A - S K.
    #[error("the closed-loop matrix A - S K is not Hurwitz (largest eigenvalue real part {max_real_part:.3e}): no stabilising solution was found; check stabilisability of (A, B) and detectability of (Q, A)")]
    ClosedLoopNotHurwitz {
        /// Largest real part of the eigenvalues of A - S K.
        max_real_part: f64,
    },
    /// The Hamiltonian `[[A, -S], [-Q, -A']]` has an eigenvalue within
    /// `margin` of the imaginary axis (or not n eigenvalues on each side of
    /// it): the stabilising solution does not exist or cannot be separated
    /// in double precision. `margin = Settings::axis_margin * rho(H)`.
    #[error("the Hamiltonian has the eigenvalue {re:.3e} + {im:.3e}i within {margin:.3e} of the imaginary axis: no stabilising solution can be separated in double precision (check stabilisability of (A, B) and detectability of (Q, A) at that frequency; lowering the field axis_margin of sdre::Settings accepts closer eigenvalues with fewer correct digits)")]
    NearImaginaryAxis {
        /// Real part of the eigenvalue nearest the axis.
        re: f64,
        /// Its imaginary part.
        im: f64,
        /// The margin in force, `axis_margin * rho(H)`.
        margin: f64,
    },
    /// A Sylvester or Lyapunov equation has (numerically) no unique solution.
    #[error("the Sylvester/Lyapunov equation is singular: two eigenvalues sum to (nearly) zero (pivot {pivot:.3e}); for a Lyapunov equation the matrix must have no eigenvalue pair lambda_i + lambda_j = 0 (e.g. be Hurwitz)")]
    SingularSylvester {
        /// Smallest pivot met in the small block solve.
        pivot: f64,
    },
    /// The real Schur decomposition did not converge.
    #[error("the real Schur decomposition of {what} did not converge: the matrix is badly scaled or has clustered eigenvalues")]
    SchurFailed {
        /// Which matrix.
        what: &'static str,
    },
    /// The finite-horizon solution has a finite escape time before t_f.
    #[error("the finite-horizon Riccati solution escapes before t_f (inner matrix I + (F - K_ss) W(tau) has reciprocal condition {rcond:.3e}): use a positive semidefinite final weight F")]
    FiniteEscape {
        /// Reciprocal condition estimate of the inner matrix.
        rcond: f64,
    },
    /// The time to go t_f - t is negative or not finite.
    #[error("time to go t_f - t = {tau} is invalid: it must be finite and >= 0")]
    InvalidTimeToGo {
        /// The value passed.
        tau: f64,
    },
    /// The power series of eqs. (33)-(38) diverges for this perturbation.
    #[error("the power series (eq. 38) diverges at order {order}: the newest term is {ratio:.3e} times the previous one; the perturbation of A is too large for the PSA, solve the CARE directly")]
    PsaDiverged {
        /// Order at which divergence was detected.
        order: usize,
        /// Norm ratio of the newest term to the previous one.
        ratio: f64,
    },
    /// A setting is out of range.
    #[error("setting {name} is invalid: {reason}")]
    InvalidSetting {
        /// Field name in `Settings`.
        name: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The symplectic pencil of a DARE has an eigenvalue within `margin`
    /// of the unit circle (or not n eigenvalues inside it): the stabilising
    /// solution does not exist or cannot be separated in double precision.
    /// `margin = Settings::axis_margin` on the modulus.
    #[error("the symplectic pencil has the eigenvalue {re:.3e} + {im:.3e}i (modulus {modulus:.12}) within {margin:.3e} of the unit circle: no stabilising solution can be separated in double precision (check stabilisability of (A, B) and detectability of (Q, A) at that frequency; lowering the field axis_margin of sdre::Settings accepts closer eigenvalues with fewer correct digits)")]
    NearUnitCircle {
        /// Real part of the eigenvalue nearest the circle.
        re: f64,
        /// Its imaginary part.
        im: f64,
        /// Its modulus.
        modulus: f64,
        /// The margin in force on the modulus.
        margin: f64,
    },
    /// The computed DARE gain does not make `A - B K` Schur stable.
    #[error("the closed-loop matrix A - B K has spectral radius {spectral_radius:.6e} >= 1: no stabilising solution was found; check stabilisability of (A, B) and detectability of (Q, A)")]
    ClosedLoopNotSchurStable {
        /// Largest eigenvalue modulus of `A - B K` (of `E^-1 (A - B K)` with a descriptor `E`).
        spectral_radius: f64,
    },
    /// A discrete Lyapunov (Stein) equation has (numerically) no unique solution.
    #[error("the discrete Lyapunov/Stein equation is singular: two eigenvalues have a product of (nearly) one (pivot {pivot:.3e}); for A X A' - X + Q = 0 the matrix A must have no eigenvalue pair with lambda_i lambda_j = 1 (e.g. be Schur stable, every |lambda| < 1)")]
    SingularStein {
        /// Smallest pivot met in the small block solve (relative).
        pivot: f64,
    },
    /// The descriptor matrix E is singular or too ill-conditioned for the
    /// reduction by `E^-1` (`descriptor.rs`).
    #[error("E is singular or ill-conditioned (reciprocal 1-norm condition {rcond:.3e}, below {min_rcond:.1e}): descriptor equations are solved by reduction with E^-1, which needs a well-conditioned E; a singular E (infinite generalised eigenvalues) is not supported")]
    SingularDescriptor {
        /// Reciprocal 1-norm condition number of E.
        rcond: f64,
        /// The smallest accepted.
        min_rcond: f64,
    },
    /// `R + B' X B` of the DARE (the matrix its gain inverts) is singular
    /// at the computed solution.
    #[error("R + B' X B is numerically singular at the solution (reciprocal condition {rcond:.3e}): the DARE gain (R + B' X B)^-1 (B' X A + S') does not exist; R must make R + B' X B positive definite (e.g. R > 0)")]
    SingularGainMatrix {
        /// Reciprocal condition estimate of `R + B' X B`.
        rcond: f64,
    },
    /// A sampling period is negative, zero or not finite.
    #[error("sampling period dt = {dt} is invalid: it must be finite and > 0 (seconds)")]
    InvalidSamplePeriod {
        /// The value passed.
        dt: f64,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, SdreError>;
