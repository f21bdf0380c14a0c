//! The discrete-time SDRE gain of one Riccati problem (the whole robot or
//! one arm), [`Design::Discrete`](crate::settings::Design::Discrete):
//!
//! ```text
//! [A_d B_d; 0 I] = exp([A B; 0 0] T)                  (zero-order hold of the SDC pair)
//! P = A_d' P A_d - A_d' P B_d (R_d + B_d' P B_d)^-1 B_d' P A_d + Q_d,   Q_d = Q T, R_d = R T
//! K_d = (R_d + B_d' P B_d)^-1 B_d' P A_d              (u = -K_d x_tilde over the period)
//! ```
//!
//! One DARE per control step, warm-started from the previous step's `P`
//! (Newton steps, `sdre::DareSolver::solve_warm_into`); the workspaces are
//! allocated in [`DiscreteGain::new`] and on the first step, so the steps
//! after it allocate nothing.

use nalgebra::{DefaultAllocator, Dim, OMatrix};
use sdre::{DareProblem, DareSolver, InputAlloc, Mat, Settings as DareSettings, StateAlloc};
use sdre::{StateDim, Zoh};

use crate::error::ControlError;

/// `P` and `K_d` of the latest step of one discrete-time problem with `D`
/// states and `M` inputs.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct DiscreteGain<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    period: f64,
    /// Hold the first step's gain (`GainSource::Frozen`).
    frozen: bool,
    Qd: Mat<D>,
    Rd: OMatrix<f64, M, M>,
    zoh: Zoh,
    Ad: Mat<D>,
    Bd: OMatrix<f64, D, M>,
    problem: Option<DareProblem<D, M>>,
    solver: DareSolver<D, M>,
    /// True when `P` is the solution of the previous step (a warm start).
    warm: bool,
    /// The DARE solution of the latest step.
    pub P: Mat<D>,
    /// The state feedback `K_d` of the latest step.
    pub K: OMatrix<f64, M, D>,
}

impl<D: StateDim, M: Dim> DiscreteGain<D, M>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// The gain for weights `Q` (symmetric PSD, checked) and `R` (symmetric
    /// PD, checked by the DARE), the control period `period` (s) and, when
    /// `frozen`, the first step's gain held.
    #[allow(non_snake_case)]
    pub fn new(
        Q: &Mat<D>,
        R: &OMatrix<f64, M, M>,
        period: f64,
        frozen: bool,
    ) -> Result<Self, ControlError> {
        sdre::check_psd("Q", Q)?;
        if !(period.is_finite() && period > 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "design.period",
                reason: format!("the control period must be finite and > 0 (got {period})"),
            });
        }
        let (n, m) = (Q.nrows(), R.nrows());
        let Bd = OMatrix::<f64, D, M>::zeros_generic(D::from_usize(n), M::from_usize(m));
        Ok(DiscreteGain {
            period,
            frozen,
            Qd: Q * period,
            Rd: R * period,
            zoh: Zoh::new(n, m),
            Ad: Q.clone() * 0.0,
            K: Bd.transpose(),
            Bd,
            problem: None,
            solver: DareSolver::new(n, m, DareSettings::default())?,
            warm: false,
            P: Q.clone() * 0.0,
        })
    }

    /// True once a gain has been computed (since construction or reset).
    pub fn has_gain(&self) -> bool {
        self.warm
    }

    /// Forgets the warm start and the frozen gain.
    pub fn reset(&mut self) {
        self.warm = false;
    }

    /// `P`, `K_d` for the continuous-time SDC pair `(A, B)` of this step.
    #[allow(non_snake_case)]
    pub fn update(&mut self, A: &Mat<D>, B: &OMatrix<f64, D, M>) -> Result<(), ControlError> {
        if self.frozen && self.warm {
            return Ok(());
        }
        self.zoh
            .discretise(A, B, self.period, &mut self.Ad, &mut self.Bd)?;
        let problem = match self.problem.as_mut() {
            Some(p) => {
                p.set_pair(&self.Ad, &self.Bd)?;
                p
            }
            None => self
                .problem
                .insert(DareProblem::new(&self.Ad, &self.Bd, &self.Qd, &self.Rd)?),
        };
        if self.warm {
            self.solver
                .solve_warm_into(problem, &mut self.P, &mut self.K)?;
        } else {
            self.solver.solve_into(problem, &mut self.P, &mut self.K)?;
        }
        self.warm = true;
        Ok(())
    }

    /// `A_d`, `B_d` of the latest step.
    #[allow(non_snake_case)]
    pub fn discrete_pair(&self) -> (&Mat<D>, &OMatrix<f64, D, M>) {
        (&self.Ad, &self.Bd)
    }
}
