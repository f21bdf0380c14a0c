//! The Riccati gain of each control step from the selected source.
//!
//! The two arms are dynamically independent: `M(q)` and `C(q, q_dot)` are
//! block-diagonal by arm, so `A(x)` and `S(x) = B R^-1 B^T` are too once the
//! states are grouped by arm (`[q_r; q_dot_r; q_l; q_dot_l]`), provided `R`
//! and `Q` have no cross-arm entries (Table IV's are diagonal). The 12-state
//! Riccati problem (eqs 5-12, 32-38) then splits *exactly* into two 6-state
//! problems, one per arm, at about an eighth of the cost. [`Gains`] uses the
//! split when the weights allow it and the full 12-state problem otherwise,
//! for both gain designs ([`Design`]).

use nalgebra::{DefaultAllocator, SMatrix, U12, U3, U6};
use sdre::psa::{PsaGeneral, PsaSeries, PsaSettings};
use sdre::{
    CareSolver, FiniteHorizon, Mat, RiccatiProblem, Settings as CareSettings, StateAlloc, StateDim,
};

use crate::controller::{DOF, STATES};
use crate::discrete_gain::DiscreteGain;
use crate::error::ControlError;
use crate::nominal::{InputMatrix, StateMatrix};
use crate::settings::{Design, GainSource, Horizon, PsaForm};

/// The paper's precomputed PSA with its scheduling variable.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
struct SeriesPsa<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    series: PsaSeries<D>,
    A0: Mat<D>,
    S0: Mat<D>,
    dA0: Mat<D>,
    dS0: Mat<D>,
    /// `1 / |dA0|^2`, `1 / |dS0|^2` (0 for a zero direction).
    wA: f64,
    wS: f64,
}

impl<D: StateDim> SeriesPsa<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// `g(x)`: least-squares coordinate along `(dA0, dS0)`, blocks normalised.
    #[allow(non_snake_case)]
    fn g(&self, A: &Mat<D>, S: &Mat<D>) -> f64 {
        let mut ga = 0.0;
        let mut gs = 0.0;
        for i in 0..A.len() {
            ga += (A[i] - self.A0[i]) * self.dA0[i];
            gs += (S[i] - self.S0[i]) * self.dS0[i];
        }
        let parts = (self.wA > 0.0) as u8 + (self.wS > 0.0) as u8;
        if parts == 0 {
            0.0
        } else {
            (ga * self.wA + gs * self.wS) / parts as f64
        }
    }
}

/// Relative tolerance on `t >= t_f` (see [`GainScheduler::update`]): sample
/// times and path durations are sums of rounded periods.
const HORIZON_END_RTOL: f64 = 1e-9;

/// Computes `K` and `K_dot` of one Riccati problem (the whole robot or one arm).
///
/// | source | horizon | `K` | `K_dot` |
/// |---|---|---|---|
/// | exact | steady | CARE (eq 6), warm-started | 0 |
/// | exact | finite, `t < t_f` | eqs (8)-(12) at `tau = t_f - t` | eq (5) |
/// | exact | finite, `t >= t_f` | CARE (eq 6): the horizon has ended | 0 |
/// | PSA series | any | eq (38), terms of eqs (35)-(37) offline | 0 |
/// | PSA general | any | eqs (35)-(37) online about the first step's pair | 0 |
/// | frozen | any | the first step's CARE solution | 0 |
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct GainScheduler<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    source: GainSource,
    horizon: Horizon,
    Q: Mat<D>,
    F: Mat<D>,
    care: CareSolver<D>,
    finite: FiniteHorizon<D>,
    psa: Option<PsaGeneral<D>>,
    series: Option<SeriesPsa<D>>,
    frozen: Option<Mat<D>>,
    /// The Riccati data of the latest exact step, updated in place by
    /// `RiccatiProblem::set_pair` (no per-step re-validation of Q).
    problem: Option<RiccatiProblem<D>>,
    /// The last two exact CARE solutions, for the warm-start predictor.
    history: Predictor<D>,
    /// The gain of the latest step.
    pub K: Mat<D>,
    /// Its time derivative as the law uses it.
    pub K_dot: Mat<D>,
    computed: bool,
}

impl<D: StateDim> GainScheduler<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// A scheduler for `source`; `horizon` selects steady or finite-horizon
    /// gains (the SDRE baseline always uses [`Horizon::Steady`]). `Q` is the
    /// cost weight of eq. (4) and must be symmetric positive semidefinite
    /// (checked here, once: the CARE solver itself accepts any symmetric Q).
    #[allow(non_snake_case)]
    pub fn new(source: GainSource, horizon: Horizon, Q: &Mat<D>) -> Result<Self, ControlError> {
        sdre::check_psd("Q", Q)?;
        let n = Q.nrows();
        let settings = CareSettings::default();
        let mut F = Q.clone() * 0.0;
        if let Horizon::Finite { final_weight, .. } = horizon {
            for i in 0..n {
                F[(i, i)] = final_weight;
            }
        }
        Ok(GainScheduler {
            source,
            horizon,
            Q: Q.clone(),
            K: F.clone() * 0.0,
            K_dot: F.clone() * 0.0,
            F,
            care: CareSolver::new(n, settings)?,
            finite: FiniteHorizon::new(n, settings)?,
            psa: None,
            series: None,
            frozen: None,
            problem: None,
            history: Predictor::new(),
            computed: false,
        })
    }

    /// Prepares the paper's PSA series (eqs 35-37 offline) from the SDC pairs
    /// at the two postures of [`PsaForm::Series`]: `(A0, S0)` at `from`,
    /// `(A1, S1)` at `to`.
    #[allow(non_snake_case)]
    pub fn prepare_series(
        &mut self,
        A0: &Mat<D>,
        S0: &Mat<D>,
        A1: &Mat<D>,
        S1: &Mat<D>,
    ) -> Result<(), ControlError> {
        let GainSource::Psa { max_order, .. } = self.source else {
            return Ok(());
        };
        let p0 = RiccatiProblem::from_s(A0, S0, &self.Q)?;
        let dA0 = A1 - A0;
        let dS0 = S1 - S0;
        let settings = PsaSettings {
            max_order,
            ..PsaSettings::default()
        };
        let series = PsaSeries::new(&p0, &dA0, Some(&dS0), settings)?;
        let inv = |m: &Mat<D>| {
            let n2 = m.norm_squared();
            if n2 > 0.0 {
                1.0 / n2
            } else {
                0.0
            }
        };
        self.series = Some(SeriesPsa {
            series,
            A0: A0.clone(),
            S0: S0.clone(),
            wA: inv(&dA0),
            wS: inv(&dS0),
            dA0,
            dS0,
        });
        Ok(())
    }

    /// True once a gain has been computed (since construction or reset).
    pub fn has_gain(&self) -> bool {
        self.computed
    }

    /// Forgets warm starts, the PSA expansion point and the frozen gain
    /// (the prepared PSA series stays: it depends on the settings only).
    pub fn reset(&mut self) {
        self.computed = false;
        self.care.reset();
        self.finite.care_solver().reset();
        self.psa = None;
        self.frozen = None;
        self.history.clear();
    }

    /// Computes `K`, `K_dot` at time `t` for the pair `(A, S = B R^-1 B^T)`.
    #[allow(non_snake_case)]
    pub fn update(&mut self, t: f64, A: &Mat<D>, S: &Mat<D>) -> Result<(), ControlError> {
        match self.source {
            GainSource::Psa {
                form: PsaForm::Series { .. },
                ..
            } => {
                // Eq (38) only: no Riccati problem is formed online.
                let series = self
                    .series
                    .as_ref()
                    .ok_or_else(|| ControlError::InvalidSetting {
                        name: "gain",
                        reason: "the PSA series was not prepared (GainScheduler::prepare_series)"
                            .into(),
                    })?;
                let g = series.g(A, S);
                series.series.eval_into(g, &mut self.K)?;
                self.K_dot.as_mut_slice().fill(0.0);
            }
            GainSource::Psa {
                max_order,
                form: PsaForm::General,
            } => {
                let problem = RiccatiProblem::from_s(A, S, &self.Q)?;
                if self.psa.is_none() {
                    let settings = PsaSettings {
                        max_order,
                        ..PsaSettings::default()
                    };
                    self.psa = Some(PsaGeneral::new(&problem, settings)?);
                }
                if let Some(psa) = self.psa.as_mut() {
                    self.K = psa.eval(A, Some(S))?.K;
                }
                self.K_dot.as_mut_slice().fill(0.0);
            }
            GainSource::Exact => {
                let problem = match self.problem.as_mut() {
                    Some(p) => {
                        p.set_pair(A, S)?;
                        p
                    }
                    None => self.problem.insert(RiccatiProblem::from_s(A, S, &self.Q)?),
                };
                let guess = self.history.predict(t);
                match self.horizon {
                    // The finite horizon is the half-open interval [0, t_f):
                    // at and after t_f the law holds the steady-state gain of
                    // eq (6), the limit of eq (12) as t_f -> infinity. At
                    // tau = 0 eq (12) gives K = F with the K_dot of eq (5)
                    // of order F S F, which the equivalent control (eq 17)
                    // turns into torques of kN m; the boundary layer in which
                    // K moves from K_ss to F is 1 / (2 |Re lambda(A_cl)|)
                    // wide (microseconds with Table IV's weights), far below
                    // any control period. Sample times are sums of periods,
                    // so `t` within a relative 1e-9 of t_f counts as t_f.
                    Horizon::Finite { final_time, .. }
                        if t >= final_time * (1.0 - HORIZON_END_RTOL) =>
                    {
                        let care = self.finite.care_solver();
                        let sol = match &guess {
                            Some(g) => care.solve_predicted(problem, g)?,
                            None => care.solve(problem)?,
                        };
                        self.K = sol.K;
                        self.K_dot.as_mut_slice().fill(0.0);
                        self.history.push(t, &self.K);
                    }
                    Horizon::Steady => {
                        let sol = match &guess {
                            Some(g) => self.care.solve_predicted(problem, g)?,
                            None => self.care.solve(problem)?,
                        };
                        self.K = sol.K;
                        self.K_dot.as_mut_slice().fill(0.0);
                        self.history.push(t, &self.K);
                    }
                    Horizon::Finite { final_time, .. } => {
                        let tau = final_time - t;
                        let g =
                            self.finite
                                .gain_predicted(problem, &self.F, tau, guess.as_ref())?;
                        self.K = g.K;
                        self.K_dot = g.K_dot;
                        self.history.push(t, &g.K_ss);
                    }
                }
            }
            GainSource::Frozen => {
                if self.frozen.is_none() {
                    let problem = RiccatiProblem::from_s(A, S, &self.Q)?;
                    self.frozen = Some(self.care.solve(&problem)?.K);
                }
                if let Some(k) = &self.frozen {
                    self.K.copy_from(k);
                }
                self.K_dot.as_mut_slice().fill(0.0);
            }
        }
        self.computed = true;
        Ok(())
    }
}

/// Warm-start predictor of the exact CARE solution: the linear
/// extrapolation in time of the last two solutions,
/// `K_pred = K_1 + (K_1 - K_2) (t - t_1) / (t_1 - t_2)`. Along a smooth
/// trajectory its error is second order in the step, so one Newton-Kleinman
/// step reaches the tolerance where the previous solution alone needs two
/// (measured on the Scout at 1 ms steps: residuals below 3e-14 after one
/// step). Only a starting point: the solver verifies the result and falls
/// back to the previous solution, then to the cold solver.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
struct Predictor<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// `(t_1, K_1)` (latest) and `(t_2, K_2)`.
    last: Option<(f64, Mat<D>)>,
    before: Option<(f64, Mat<D>)>,
}

impl<D: StateDim> Predictor<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    fn new() -> Self {
        Predictor {
            last: None,
            before: None,
        }
    }

    fn clear(&mut self) {
        self.last = None;
        self.before = None;
    }

    /// Records the solution at `t` (allocation-free once both slots exist).
    #[allow(non_snake_case)]
    fn push(&mut self, t: f64, K: &Mat<D>) {
        std::mem::swap(&mut self.last, &mut self.before);
        match &mut self.last {
            Some((t1, k1)) => {
                *t1 = t;
                k1.copy_from(K);
            }
            None => self.last = Some((t, K.clone())),
        }
    }

    /// The extrapolated guess at `t`, if two earlier solutions exist, time
    /// moves forward, and `t` is at most four steps past the last one.
    fn predict(&self, t: f64) -> Option<Mat<D>> {
        let ((t1, k1), (t2, k2)) = (self.last.as_ref()?, self.before.as_ref()?);
        let h = t1 - t2;
        let ratio = (t - t1) / h;
        if !(h > 0.0 && ratio > 0.0 && ratio <= 4.0) {
            return None;
        }
        let mut guess = k1.clone();
        for (g, (a, b)) in guess
            .as_mut_slice()
            .iter_mut()
            .zip(k1.as_slice().iter().zip(k2.as_slice()))
        {
            *g += (a - b) * ratio;
        }
        Some(guess)
    }
}

/// State indices of arm `a` in `x = [q; q_dot]`: its three angles, then its
/// three speeds.
fn arm_indices(a: usize) -> [usize; 6] {
    let b = 3 * a;
    [b, b + 1, b + 2, 6 + b, 6 + b + 1, 6 + b + 2]
}

fn gather(m: &StateMatrix, idx: &[usize; 6]) -> SMatrix<f64, 6, 6> {
    SMatrix::<f64, 6, 6>::from_fn(|i, j| m[(idx[i], idx[j])])
}

/// Arm `a`'s block of the input matrix: its six state rows, its three joints.
fn gather_input(b: &InputMatrix, a: usize) -> SMatrix<f64, 6, 3> {
    let idx = arm_indices(a);
    SMatrix::<f64, 6, 3>::from_fn(|i, j| b[(idx[i], 3 * a + j)])
}

/// True if `m` has no entry coupling the two arms (on the index sets).
fn arm_block_diagonal(m: &StateMatrix) -> bool {
    let (r, l) = (arm_indices(0), arm_indices(1));
    r.iter()
        .all(|&i| l.iter().all(|&j| m[(i, j)] == 0.0 && m[(j, i)] == 0.0))
}

#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Layout {
    /// One 6-state problem per arm.
    Split(Box<[GainScheduler<U6>; 2]>),
    /// The 12-state problem.
    Full(Box<GainScheduler<U12>>),
    /// The discrete-time design, one 6-state, 3-input problem per arm.
    DiscreteSplit(Box<[DiscreteGain<U6, U3>; 2]>),
    /// The discrete-time design of the 12-state problem.
    DiscreteFull(Box<DiscreteGain<U12, U6>>),
}

/// The controllers' gain: per arm when the weights allow, else 12-state.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct Gains {
    layout: Layout,
    /// `K` of the latest step (12 x 12, zero cross-arm blocks when split).
    pub K: StateMatrix,
    /// `K_dot` of the latest step.
    pub K_dot: StateMatrix,
    /// The discrete design's state feedback `K_d` of the latest step
    /// (`u = -K_d x_tilde`; zero cross-arm blocks when split); zero for the
    /// continuous design, whose feedback the laws form from `K`.
    pub feedback: SMatrix<f64, DOF, STATES>,
}

impl Gains {
    /// Gains for `source`, `horizon` and `design` with state weight `Q`;
    /// the arms are split when `Q` and `R` (6 x 6, arm blocks `0..3`,
    /// `3..6`) have no cross-arm entries. The discrete design takes the
    /// exact or the frozen source and the steady horizon only.
    #[allow(non_snake_case)]
    pub fn new(
        source: GainSource,
        horizon: Horizon,
        design: Design,
        Q: &StateMatrix,
        R: &SMatrix<f64, 6, 6>,
    ) -> Result<Gains, ControlError> {
        let r_split = (0..3).all(|i| (3..6).all(|j| R[(i, j)] == 0.0 && R[(j, i)] == 0.0));
        let split = r_split && arm_block_diagonal(Q);
        if let Design::Discrete { period } = design {
            let frozen = match source {
                GainSource::Exact => false,
                GainSource::Frozen => true,
                GainSource::Psa { .. } => {
                    return Err(ControlError::InvalidSetting {
                        name: "design",
                        reason: "the discrete design solves the DARE: use the exact or the \
                                 frozen gain (the PSA approximates the continuous-time CARE)"
                            .into(),
                    })
                }
            };
            if horizon != Horizon::Steady {
                return Err(ControlError::InvalidSetting {
                    name: "horizon",
                    reason: "the discrete design's gain is the steady-state DARE solution: \
                             use the steady horizon"
                        .into(),
                });
            }
            let layout = if split {
                let arm = |a: usize| {
                    let r = SMatrix::<f64, 3, 3>::from_fn(|i, j| R[(3 * a + i, 3 * a + j)]);
                    DiscreteGain::new(&gather(Q, &arm_indices(a)), &r, period, frozen)
                };
                Layout::DiscreteSplit(Box::new([arm(0)?, arm(1)?]))
            } else {
                Layout::DiscreteFull(Box::new(DiscreteGain::new(Q, R, period, frozen)?))
            };
            return Ok(Gains {
                layout,
                K: StateMatrix::zeros(),
                K_dot: StateMatrix::zeros(),
                feedback: SMatrix::zeros(),
            });
        }
        let layout = if split {
            let q_r = gather(Q, &arm_indices(0));
            let q_l = gather(Q, &arm_indices(1));
            Layout::Split(Box::new([
                GainScheduler::new(source, horizon, &q_r)?,
                GainScheduler::new(source, horizon, &q_l)?,
            ]))
        } else {
            Layout::Full(Box::new(GainScheduler::new(source, horizon, Q)?))
        };
        Ok(Gains {
            layout,
            K: StateMatrix::zeros(),
            K_dot: StateMatrix::zeros(),
            feedback: SMatrix::zeros(),
        })
    }

    /// True when the problem is solved per arm.
    pub fn is_split(&self) -> bool {
        matches!(self.layout, Layout::Split(_) | Layout::DiscreteSplit(_))
    }

    /// True for the discrete-time design ([`Gains::feedback`] holds its gain).
    pub fn is_discrete(&self) -> bool {
        matches!(
            self.layout,
            Layout::DiscreteSplit(_) | Layout::DiscreteFull(_)
        )
    }

    /// See [`GainScheduler::prepare_series`].
    #[allow(non_snake_case)]
    pub fn prepare_series(
        &mut self,
        A0: &StateMatrix,
        S0: &StateMatrix,
        A1: &StateMatrix,
        S1: &StateMatrix,
    ) -> Result<(), ControlError> {
        match &mut self.layout {
            Layout::Full(g) => g.prepare_series(A0, S0, A1, S1),
            Layout::Split(arms) => {
                for (a, g) in arms.iter_mut().enumerate() {
                    let idx = arm_indices(a);
                    g.prepare_series(
                        &gather(A0, &idx),
                        &gather(S0, &idx),
                        &gather(A1, &idx),
                        &gather(S1, &idx),
                    )?;
                }
                Ok(())
            }
            Layout::DiscreteSplit(_) | Layout::DiscreteFull(_) => Ok(()),
        }
    }

    /// True once a gain has been computed.
    pub fn has_gain(&self) -> bool {
        match &self.layout {
            Layout::Full(g) => g.has_gain(),
            Layout::Split(arms) => arms.iter().all(|g| g.has_gain()),
            Layout::DiscreteFull(g) => g.has_gain(),
            Layout::DiscreteSplit(arms) => arms.iter().all(|g| g.has_gain()),
        }
    }

    /// See [`GainScheduler::reset`].
    pub fn reset(&mut self) {
        match &mut self.layout {
            Layout::Full(g) => g.reset(),
            Layout::Split(arms) => arms.iter_mut().for_each(|g| g.reset()),
            Layout::DiscreteFull(g) => g.reset(),
            Layout::DiscreteSplit(arms) => arms.iter_mut().for_each(|g| g.reset()),
        }
    }

    /// Computes `K`, `K_dot` (and the discrete design's `feedback`) at time
    /// `t` for the SDC pair `(A, B)` with `S = B R^-1 B^T`.
    #[allow(non_snake_case)]
    pub fn update(
        &mut self,
        t: f64,
        A: &StateMatrix,
        B: &InputMatrix,
        S: &StateMatrix,
    ) -> Result<(), ControlError> {
        match &mut self.layout {
            Layout::Full(g) => {
                g.update(t, A, S)?;
                self.K = g.K;
                self.K_dot = g.K_dot;
            }
            Layout::Split(arms) => {
                // Only the arm blocks are written: the cross-arm blocks of K
                // and K_dot are zero from construction on.
                for (a, g) in arms.iter_mut().enumerate() {
                    let idx = arm_indices(a);
                    g.update(t, &gather(A, &idx), &gather(S, &idx))?;
                    for (j, &cj) in idx.iter().enumerate() {
                        for (i, &ri) in idx.iter().enumerate() {
                            self.K[(ri, cj)] = g.K[(i, j)];
                            self.K_dot[(ri, cj)] = g.K_dot[(i, j)];
                        }
                    }
                }
            }
            Layout::DiscreteFull(g) => {
                g.update(A, B)?;
                self.K = g.P;
                self.feedback = g.K;
            }
            Layout::DiscreteSplit(arms) => {
                // The arm blocks only, as for the continuous split; K_dot
                // stays zero (the steady DARE).
                for (a, g) in arms.iter_mut().enumerate() {
                    let idx = arm_indices(a);
                    g.update(&gather(A, &idx), &gather_input(B, a))?;
                    for (j, &cj) in idx.iter().enumerate() {
                        for (i, &ri) in idx.iter().enumerate() {
                            self.K[(ri, cj)] = g.P[(i, j)];
                        }
                        for i in 0..3 {
                            self.feedback[(3 * a + i, cj)] = g.K[(i, j)];
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// For [`PsaForm::Series`]: evaluates the nominal SDC pair at the two
/// postures (at rest) and prepares the series.
pub fn prepare_psa(
    settings: &crate::settings::Settings,
    nominal: &mut crate::nominal::NominalModel,
    gains: &mut Gains,
) -> Result<(), ControlError> {
    if let GainSource::Psa {
        form: PsaForm::Series { from, to },
        ..
    } = settings.gain
    {
        if !from.iter().chain(to.iter()).all(|x| x.is_finite()) {
            return Err(ControlError::InvalidSetting {
                name: "gain.from/to",
                reason: "PSA postures must be finite".into(),
            });
        }
        let pair = |nominal: &mut crate::nominal::NominalModel, q: crate::controller::Joints| {
            let state = crate::controller::State {
                q,
                qd: crate::controller::Joints::zeros(),
            };
            let reference = crate::controller::Reference {
                q,
                ..Default::default()
            };
            nominal
                .evaluate(&state, &reference)
                .map(|_| (nominal.step.A, nominal.step.S))
        };
        let (a0, s0) = pair(nominal, from)?;
        let (a1, s1) = pair(nominal, to)?;
        gains.prepare_series(&a0, &s0, &a1, &s1)?;
    }
    Ok(())
}
