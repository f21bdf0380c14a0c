//! Riccati, Lyapunov/Sylvester and matrix-exponential solvers for the
//! OSMC-SDRE controller of cooparm, with the finite-horizon SDDRE gain and
//! the power series approximation of the paper (section 2).
//!
//! # Equations (paper numbering)
//!
//! ```text
//! CARE, steady state (6):   A'K + K A - K S K + Q = 0,          S = B R^-1 B'
//! SDDRE (5):                -dK/dt = A'K + K A - K S K + Q,     K(t_f) = F
//! closed loop (8):          A_cl = A - S K_ss,   P = (K - K_ss)^-1
//! Lyapunov (11):            A_cl E + E A_cl' = S
//! solution (10), (12):      P = E + e^{A_cl (t - t_f)} (P_f - E) e^{A_cl' (t - t_f)},  K = K_ss + P^-1
//! PSA (32)-(38):            A = A_0 + eps dA,  K_ss = sum_n eps^n K_n,
//!                           A_cl0' K_n + K_n A_cl0 = -(K_{n-1} dA + dA' K_{n-1} - sum_{m=1}^{n-1} K_m S_0 K_{n-m})
//! ```
//!
//! and, for SciPy and python-control users and the discrete-time design:
//!
//! ```text
//! general CARE:   A'X E + E'X A - (E'X B + S) R^-1 (B'X E + S') + Q = 0
//! DARE:           A'X A - E'X E - (A'X B + S)(R + B'X B)^-1 (B'X A + S') + Q = 0
//! dlyap / stein:  A X A' - X + Q = 0,   A X B' - X + C = 0
//! zero-order hold: exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]]
//! ```
//!
//! # What is here, and why this method
//!
//! | module | job | method |
//! |---|---|---|
//! | `care` | [`CareSolver`]: cold and warm CARE, fallback, independent subsystems; the one-shot [`care`](fn@care) | SDA cold, Newton-Kleinman warm |
//! | `settings` | [`Settings`]: tolerances, iteration limits, the certificate's margin | defaults with their reasons |
//! | `verify` | acceptance of every CARE answer ([`CareReport`]) | residual, symmetry, Hurwitz certificate of [`checks`] |
//! | `sda` | cold CARE (eq. 6) without an initial guess | structure-preserving doubling (Chu, Fan, Lin 2005) |
//! | `newton_kleinman` | warm CARE from the last control step's K | Kleinman 1968 + exact line search (Benner, Byers 1998) |
//! | [`mod@lyapunov`] | Lyapunov (eq. 11, Newton steps, PSA terms) and Sylvester | Bartels-Stewart on the real Schur form, with a reusable factorisation |
//! | [`care_descriptor`] | CARE with E and S ([`care_general`]) | exact reduction to eq. 6 (`E^-1`, `A - B R^-1 S'`), verified on the general equation |
//! | [`dare`](mod@dare) | DARE with E and S ([`DareSolver`]) | SDA on the standard symplectic form (shifted for a singular R), independent subsystems apart |
//! | `symplectic_schur` | reference DARE when the SDA does not apply | extended symplectic pencil, compressed, Cayley-transformed, ordered real Schur form |
//! | `hewer` | DARE residual, gain and Newton refinement | Hewer 1971 in defect-correction form, each step a Stein solve |
//! | [`stein`](mod@stein) | discrete Lyapunov / Stein equations ([`dlyap`], [`stein()`]) | Bartels-Stewart on the real Schur form, reusable factorisation |
//! | [`descriptor`] | the E conditioning rule, Lyapunov equations with E | reduction by `E^-1` (rcond >= [`DESCRIPTOR_RCOND_MIN`]) |
//! | [`lqr`](mod@lqr) | [`lqr()`], [`dlqr`]: python-control's `(K, S, E)` | the general CARE / DARE, eigenvalues of `A - B K` |
//! | [`discretise`] | exact zero-order hold of an SDC pair ([`Zoh`]) | the block-matrix exponential (Van Loan 1978) |
//! | `hamiltonian_schur` | reference CARE when the SDA gives no verified answer | ordered real Schur form of the Hamiltonian (Laub 1979), symplectic balancing |
//! | `schur` | real Schur form | Householder Hessenberg + Francis double-shift QR |
//! | `schur_reorder` | stable eigenvalues first in a real Schur form | swaps of adjacent 1x1 / 2x2 blocks (Bai, Demmel 1993) |
//! | [`mod@expm`] | `e^{A_cl tau}` (eq. 10) | Al-Mohy-Higham 2009 scaling and squaring, Padé 3..13, exact diagonal of triangular input |
//! | [`finite_horizon`] | `K(x, t)` and `K_dot` (eqs. 5, 8-12) | overflow-free rearrangement of eq. 10 |
//! | [`psa`] | eqs. 32-38, precomputed and online forms | one Schur factorisation of `A_cl0` for all terms |
//! | [`checks`] | residual, symmetry, Hurwitz certificate with a margin, PBH diagnosis | shifted Lyapunov certificate, eigenvalues as fallback |
//! | [`problem`] | validated `(A, S, Q)` | shapes, finiteness, symmetry, R > 0, S >= 0 (Q any symmetric) |
//! | `decoupling` | independent subsystems (the Scout's arms) | connected components of the coupling graph; every solver runs per block |
//! | `gemm`, `lu`, `cholesky`, `blas1` | matrix products, LU, Cholesky, dot products and norms on column-major storage | column-axpy loops; faer's blocked product and triangular solves for the larger dynamic sizes |
//! | `fixed_size` | the choice of a kernel's fixed-size copy for the control loop's sizes (12 and 6 states) | one dispatch for every kernel |
//!
//! * **Cold CARE: SDA.** It needs no stabilising initial guess, works on
//!   n x n blocks only (an LU and five products per step), converges
//!   quadratically, and needs no ordered Schur form (which neither nalgebra
//!   nor faer provides). Its shift `gamma` is the geometric mean of the
//!   Hamiltonian's eigenvalue moduli, `|det H|^(1/2n)`.
//! * **Reference CARE: the ordered Schur method.** When the SDA's answer
//!   fails the checks (an indefinite Q, a maximal but non-stabilising
//!   solution when Q leaves an unstable mode unobserved, no convergence),
//!   the stabilising solution comes from the stable invariant subspace of
//!   the Hamiltonian (its real Schur form reordered, `schur_reorder.rs`),
//!   Newton-refined and verified like the SDA's. A last resort regularises Q
//!   and finishes with Newton-Kleinman on the true equation.
//! * **Warm CARE: Newton-Kleinman** from the previous step's K, each step a
//!   Lyapunov solve; the Hurwitz test of `A - S K_j` comes free from the Schur
//!   form; on failure the solver falls back to the cold method.
//! * **Independent subsystems** are solved apart: when `A`, `S`, `Q` (and
//!   `F`) are block diagonal after a permutation of the states, each block
//!   gets its own solver and the answer is assembled, exact and at a
//!   quarter of the cost for two equal halves (`decoupling.rs`).
//! * **Every answer is checked**: relative residual (scaled by the size of the
//!   terms, see [`checks`]), symmetry, and a Hurwitz certificate of `A - S K`
//!   with a margin relative to the spectral radius (Cholesky of `K` and of
//!   the shifted `Q + K S K - E - 2 alpha K`, else eigenvalues; see
//!   [`StabilityCertificate`]). A closed loop within the margin of the
//!   imaginary axis is returned flagged
//!   [`StabilityCertificate::NearImaginaryAxis`]. A failure is an
//!   [`SdreError`] that names the reason (a PBH test separates "not
//!   stabilisable" and "not detectable" from "ill-conditioned"); a gain that
//!   fails the checks is never returned.
//! * **Own kernels**: the real Schur form, LU and the matrix products are
//!   written here (`schur.rs`, `lu.rs`, `gemm.rs`). nalgebra's `Schur` has no
//!   exceptional shifts and did not converge on the Scout's closed loop (two
//!   identical arms give a derogatory matrix), and its statically sized
//!   product is about 3x slower than a column-axpy loop at n = 12. The
//!   control loop's sizes (12 and 6 states) run fixed-size copies of these
//!   kernels (`fixed_size.rs`); the other dynamic sizes use faer
//!   (single-threaded) where it is faster: its product from 8 states, a
//!   panel LU whose trailing updates and triangular solves are faer's from
//!   32 (`gemm.rs`, `lu.rs`).
//!
//! # Sizes and allocation
//!
//! Every solver is generic over the state dimension `D` (`Const<N>` or
//! `Dyn`). With `Const<12>` all matrices live on the stack and a solve does
//! not touch the heap; the only heap buffers (the SDA's 2n x 2n
//! Hamiltonian for the shift estimate, the PSA term list, the partition's
//! index vectors) are allocated when the workspace is built, and the
//! solvers of independent blocks the first time a block size is met. With
//! `Dyn` the same code serves any n; the entry points allocate the
//! matrices they return. The PBH diagnosis after a failure allocates.
//!
//! # Example
//!
//! ```
//! use nalgebra::{Matrix1, Matrix2, Vector2};
//! use sdre::{CareSolver, RiccatiProblem, Settings};
//!
//! // Double integrator, Q = I, R = 1: K = [[sqrt 3, 1], [1, sqrt 3]].
//! let A = Matrix2::new(0.0, 1.0, 0.0, 0.0);
//! let B = Vector2::new(0.0, 1.0);
//! let p = RiccatiProblem::new(&A, &B, &Matrix2::identity(), &Matrix1::new(1.0))?;
//! let mut solver = CareSolver::new(2, Settings::default())?;
//! let sol = solver.solve(&p)?;
//! assert!((sol.K[(0, 0)] - 3f64.sqrt()).abs() < 1e-12);
//! assert!(sol.report.residual < 1e-14);
//! # Ok::<(), sdre::SdreError>(())
//! ```
#![allow(non_snake_case)]

mod balance;
mod blas1;
mod care;
pub mod care_descriptor;
pub mod checks;
mod cholesky;
pub mod dare;
mod decoupling;
pub mod descriptor;
pub mod dims;
pub mod discretise;
pub mod error;
pub mod expm;
mod expm_triangular;
pub mod finite_horizon;
mod fixed_size;
mod gemm;
mod hamiltonian_schur;
mod hewer;
pub mod lqr;
mod lu;
pub mod lyapunov;
mod newton_kleinman;
pub mod problem;
pub mod psa;
mod schur;
mod schur_reorder;
mod sda;
mod settings;
pub mod smith;
pub mod stein;
mod symplectic_schur;
mod verify;

pub use care::{care, CareMethod, CareReport, CareSolution, CareSolver};
pub use care_descriptor::{
    care_general, care_general_residual, DescriptorCareReport, DescriptorCareSolution,
};
pub use checks::{care_residual, check_psd, max_real_eigenvalue, StabilityCertificate};
pub use dare::{
    dare, dare_general, dare_residual, DareMethod, DareProblem, DareReport, DareSolution,
    DareSolver, DiscreteStability,
};
pub use descriptor::{dlyap_descriptor, lyap_descriptor, DESCRIPTOR_RCOND_MIN};
pub use dims::{InputAlloc, Mat, StateAlloc, StateDim};
pub use discretise::{discretise_zoh, Zoh};
pub use error::{Result, SdreError};
pub use expm::{expm, Expm};
pub use finite_horizon::{FiniteHorizon, FiniteHorizonGain};
pub use lqr::{dlqr, lqr, Lqr};
pub use lyapunov::{lyapunov, sylvester, LyapunovSolver};
pub use problem::RiccatiProblem;
pub use psa::{PsaGeneral, PsaReport, PsaResult, PsaSeries, PsaSettings, PsaStatus};
pub use settings::Settings;
pub use stein::{dlyap, stein, SteinSolver};
