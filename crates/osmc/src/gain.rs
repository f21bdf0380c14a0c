//! The Riccati gain of each control step from the selected source.
//!
//! The whole Riccati problem of the robot (eqs 5-12, 32-38) goes to sdre,
//! whose solvers split it into independent subsystems where the arms are
//! independent (`A(x)`, `S(x) = B R^-1 B^T` and `Q` block diagonal after a
//! permutation of the states: two fixed-base arms, Table IV's diagonal
//! weights) and solve it coupled where they share a torso.

use nalgebra::{DefaultAllocator, Dim, OMatrix, SMatrix, U3, U6};
use sdre::psa::{PsaGeneral, PsaSeries, PsaSettings};
use sdre::{
    CareSolver, FiniteHorizon, Mat, RiccatiProblem, Settings as CareSettings, StateAlloc, StateDim,
};

use crate::controller::{ReferenceOf, StateOf};
use crate::dims::LawAlloc;
use crate::discrete_gain::DiscreteGain;
use crate::error::ControlError;
use crate::nominal::NominalModelOf;
use crate::settings::{Design, GainSourceOf, Horizon, LoadWeights, PsaFormOf, SettingsOf};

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
        // Over the column-major slices: a matrix's linear index divides by
        // its row count (the entries and their order are the same).
        let dot = |m: &Mat<D>, m0: &Mat<D>, dm: &Mat<D>| {
            let mut acc = 0.0;
            for ((x, x0), d) in m.as_slice().iter().zip(m0.as_slice()).zip(dm.as_slice()) {
                acc += (x - x0) * d;
            }
            acc
        };
        let ga = dot(A, &self.A0, &self.dA0);
        let gs = dot(S, &self.S0, &self.dS0);
        let parts = (self.wA > 0.0) as u8 + (self.wS > 0.0) as u8;
        if parts == 0 {
            0.0
        } else {
            (ga * self.wA + gs * self.wS) / parts as f64
        }
    }
}

/// The gain source as the scheduler needs it (the PSA postures are used by
/// [`prepare_psa`] only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// See [`GainSourceOf::Exact`].
    Exact,
    /// See [`GainSourceOf::Psa`]; `series` for [`PsaFormOf::Series`].
    Psa {
        /// Highest order of the series.
        max_order: usize,
        /// The precomputed series (else the online recursion).
        series: bool,
    },
    /// See [`GainSourceOf::Frozen`].
    Frozen,
}

impl<J: Dim> From<&GainSourceOf<J>> for Source
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    fn from(g: &GainSourceOf<J>) -> Source {
        match g {
            GainSourceOf::Exact => Source::Exact,
            GainSourceOf::Frozen => Source::Frozen,
            GainSourceOf::Psa { max_order, form } => Source::Psa {
                max_order: *max_order,
                series: matches!(form, PsaFormOf::Series { .. }),
            },
        }
    }
}

impl<J: Dim> From<GainSourceOf<J>> for Source
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    fn from(g: GainSourceOf<J>) -> Source {
        Source::from(&g)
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
    source: Source,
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
    /// The predictor's guess of the latest step.
    guess: Mat<D>,
    /// Independent subsystems of the latest exact solve (1: coupled).
    subsystems: usize,
    /// True once the finite-horizon workspace's own CARE solver, which
    /// answers at and after `t_f`, has solved once (its workspaces for
    /// independent subsystems are made then, on the first step, so that
    /// the step at the horizon's end allocates nothing).
    steady_ready: bool,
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
    pub fn new(
        source: impl Into<Source>,
        horizon: Horizon,
        Q: &Mat<D>,
    ) -> Result<Self, ControlError> {
        let source = source.into();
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
            history: Predictor::new(Q),
            guess: Q.clone() * 0.0,
            subsystems: 1,
            steady_ready: false,
            computed: false,
        })
    }

    /// Prepares the paper's PSA series (eqs 35-37 offline) from the SDC pairs
    /// at the two postures of [`PsaFormOf::Series`]: `(A0, S0)` at `from`,
    /// `(A1, S1)` at `to`.
    #[allow(non_snake_case)]
    pub fn prepare_series(
        &mut self,
        A0: &Mat<D>,
        S0: &Mat<D>,
        A1: &Mat<D>,
        S1: &Mat<D>,
    ) -> Result<(), ControlError> {
        let Source::Psa { max_order, .. } = self.source else {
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

    /// The independent subsystems sdre split the latest exact Riccati
    /// problem into (1: solved coupled).
    pub fn subsystems(&self) -> usize {
        self.subsystems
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
            Source::Psa { series: true, .. } => {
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
            Source::Psa {
                max_order,
                series: false,
            } => {
                // The expansion point is the first step's pair; later
                // steps evaluate the series about it in place.
                let psa = match self.psa.as_mut() {
                    Some(psa) => psa,
                    None => {
                        let problem = RiccatiProblem::from_s(A, S, &self.Q)?;
                        let settings = PsaSettings {
                            max_order,
                            ..PsaSettings::default()
                        };
                        self.psa.insert(PsaGeneral::new(&problem, settings)?)
                    }
                };
                psa.eval_into(A, Some(S), &mut self.K)?;
                self.K_dot.as_mut_slice().fill(0.0);
            }
            Source::Exact => {
                let problem = match self.problem.as_mut() {
                    Some(p) => {
                        p.set_pair(A, S)?;
                        p
                    }
                    None => self.problem.insert(RiccatiProblem::from_s(A, S, &self.Q)?),
                };
                let guess = self
                    .history
                    .predict_into(t, &mut self.guess)
                    .then_some(&self.guess);
                let report = match self.horizon {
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
                        let r = care.solve_predicted_into(problem, guess, &mut self.K)?;
                        self.K_dot.as_mut_slice().fill(0.0);
                        self.history.push(t, &self.K);
                        r
                    }
                    Horizon::Steady => {
                        let r = self
                            .care
                            .solve_predicted_into(problem, guess, &mut self.K)?;
                        self.K_dot.as_mut_slice().fill(0.0);
                        self.history.push(t, &self.K);
                        r
                    }
                    Horizon::Finite { final_time, .. } => {
                        let tau = final_time - t;
                        let r = self.finite.gain_into(
                            problem,
                            &self.F,
                            tau,
                            guess,
                            &mut self.K,
                            &mut self.K_dot,
                        )?;
                        let care = self.finite.care_solver();
                        if !self.steady_ready {
                            care.solve_predicted_into(problem, None, &mut self.guess)?;
                            self.steady_ready = true;
                        }
                        if let Some(k_ss) = care.last_solution() {
                            self.history.push(t, k_ss);
                        }
                        r
                    }
                };
                self.subsystems = report.subsystems;
            }
            Source::Frozen => {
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
    /// `(t_1, K_1)` (latest) and `(t_2, K_2)`; `stored` of them are set.
    last: (f64, Mat<D>),
    before: (f64, Mat<D>),
    stored: usize,
}

impl<D: StateDim> Predictor<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// A predictor for the size of `like`, its slots allocated here.
    fn new(like: &Mat<D>) -> Self {
        Predictor {
            last: (0.0, like.clone()),
            before: (0.0, like.clone()),
            stored: 0,
        }
    }

    fn clear(&mut self) {
        self.stored = 0;
    }

    /// Records the solution at `t` (allocation-free).
    #[allow(non_snake_case)]
    fn push(&mut self, t: f64, K: &Mat<D>) {
        std::mem::swap(&mut self.last, &mut self.before);
        self.last.0 = t;
        self.last.1.copy_from(K);
        self.stored = (self.stored + 1).min(2);
    }

    /// The extrapolated guess at `t` into `guess`, if two earlier solutions
    /// exist, time moves forward, and `t` is at most four steps past the
    /// last one; `false` (and `guess` untouched) otherwise.
    fn predict_into(&self, t: f64, guess: &mut Mat<D>) -> bool {
        if self.stored < 2 {
            return false;
        }
        let ((t1, k1), (t2, k2)) = (&self.last, &self.before);
        let h = t1 - t2;
        let ratio = (t - t1) / h;
        if !(h > 0.0 && ratio > 0.0 && ratio <= 4.0) {
            return false;
        }
        for (g, (a, b)) in guess
            .as_mut_slice()
            .iter_mut()
            .zip(k1.as_slice().iter().zip(k2.as_slice()))
        {
            *g = a + (a - b) * ratio;
        }
        true
    }
}

/// The gain design of one controller.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Kind<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// The continuous-time design (the CARE, the finite-horizon SDDRE, PSA).
    Continuous(Box<GainScheduler<X>>),
    /// The discrete-time design (the DARE of the discretised pair).
    Discrete(Box<DiscreteGain<X, J>>),
    /// The discrete-time design of the Scout, one 6-state, 3-input DARE per
    /// arm (see [`ScoutArms`]).
    DiscreteScout(Box<ScoutArms>),
    /// The continuous-time design of the Scout, one 6-state problem per arm
    /// at fixed size (see [`ScoutArms`]).
    ContinuousScout(Box<[GainScheduler<U6>; SCOUT_ARMS]>),
}

/// The Scout's gains solved per arm at fixed size. The continuous design:
/// sdre splits the Scout's 12-state problem into its arms itself, but
/// solves the blocks at dynamic size, which costs 20 % more instructions
/// per step than two 6-state problems at fixed size (OSMC exact
/// finite-horizon step 291 483 against 242 668, SDRE exact 141 106 against
/// 114 872). The discrete design: sdre's DARE splits
/// independent subsystems in its cold doubling but not in its warm Newton
/// (Hewer) steps, which a control loop runs: the whole 12-state warm DARE
/// costs more than the two arms' problems and its Stein solver meets new
/// block patterns of the closed loop as it runs (allocating their solvers).
/// So for the Scout's layout with weights that do not couple the arms, the
/// state `[q_r; q_l; q_dot_r; q_dot_l]` is regrouped by arm and each arm's
/// problem solved at fixed size.
#[derive(Debug, Clone)]
pub struct ScoutArms {
    arms: [DiscreteGain<U6, U3>; SCOUT_ARMS],
}

/// Arms of the Scout and joints per arm (eq 53).
const SCOUT_ARMS: usize = 2;
const SCOUT_ARM_DOF: usize = 3;

/// State indices of the Scout's arm `a` in `x = [q; q_dot]`: its three
/// angles, then its three speeds.
fn scout_arm_states(a: usize) -> [usize; 2 * SCOUT_ARM_DOF] {
    let b = SCOUT_ARM_DOF * a;
    let v = SCOUT_ARMS * SCOUT_ARM_DOF;
    [b, b + 1, b + 2, v + b, v + b + 1, v + b + 2]
}

/// True if `m` (any dimensions) has no entry between the index sets.
fn uncoupled<R: Dim, C: Dim, St: nalgebra::Storage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, St>,
    rows: [&[usize]; 2],
    cols: [&[usize]; 2],
) -> bool {
    (0..2).all(|a| {
        rows[a]
            .iter()
            .all(|&i| cols[1 - a].iter().all(|&j| m[(i, j)] == 0.0))
    })
}

impl ScoutArms {
    /// The per-arm gains when the layout is the Scout's and `Q`, `R` do not
    /// couple the arms; `None` otherwise.
    #[allow(non_snake_case)]
    fn new<J: Dim, X: StateDim>(
        layout: &scout_dyn::Layout,
        Q: &Mat<X>,
        R: &OMatrix<f64, J, J>,
        period: f64,
        frozen: bool,
    ) -> Result<Option<ScoutArms>, ControlError>
    where
        DefaultAllocator: LawAlloc<J, X>,
    {
        if !Self::applies(layout, Q, R) {
            return Ok(None);
        }
        let arm = |a: usize| {
            let idx = scout_arm_states(a);
            let q = SMatrix::<f64, 6, 6>::from_fn(|i, j| Q[(idx[i], idx[j])]);
            let r = SMatrix::<f64, 3, 3>::from_fn(|i, j| R[(3 * a + i, 3 * a + j)]);
            DiscreteGain::<U6, U3>::new(&q, &r, period, frozen)
        };
        Ok(Some(ScoutArms {
            arms: [arm(0)?, arm(1)?],
        }))
    }

    /// True for the fixed-size controllers of the Scout's layout with `Q`,
    /// `R` not coupling the arms (the dynamic-size controllers hand the
    /// whole problem to sdre on every layout).
    #[allow(non_snake_case)]
    fn applies<J: Dim, X: StateDim>(
        layout: &scout_dyn::Layout,
        Q: &Mat<X>,
        R: &OMatrix<f64, J, J>,
    ) -> bool
    where
        DefaultAllocator: LawAlloc<J, X>,
    {
        let (s0, s1) = (scout_arm_states(0), scout_arm_states(1));
        let (j0, j1) = ([0, 1, 2], [3, 4, 5]);
        X::try_to_usize().is_some()
            && layout.is_scout()
            && uncoupled(Q, [&s0, &s1], [&s0, &s1])
            && uncoupled(R, [&j0, &j1], [&j0, &j1])
    }

    fn has_gain(&self) -> bool {
        self.arms.iter().all(|g| g.has_gain())
    }

    fn reset(&mut self) {
        self.arms.iter_mut().for_each(|g| g.reset());
    }

    /// Each arm's DARE; its `P` and `K_d` written into the arm's blocks of
    /// `P` and `feedback` (the cross-arm blocks stay zero).
    #[allow(non_snake_case)]
    fn update<J: Dim, X: StateDim>(
        &mut self,
        A: &Mat<X>,
        B: &OMatrix<f64, X, J>,
        P: &mut Mat<X>,
        feedback: &mut OMatrix<f64, J, X>,
    ) -> Result<(), ControlError>
    where
        DefaultAllocator: LawAlloc<J, X>,
    {
        for (a, g) in self.arms.iter_mut().enumerate() {
            let idx = scout_arm_states(a);
            let a_arm = SMatrix::<f64, 6, 6>::from_fn(|i, j| A[(idx[i], idx[j])]);
            let b_arm = SMatrix::<f64, 6, 3>::from_fn(|i, j| B[(idx[i], 3 * a + j)]);
            g.update(&a_arm, &b_arm)?;
            for (j, &cj) in idx.iter().enumerate() {
                for (i, &ri) in idx.iter().enumerate() {
                    P[(ri, cj)] = g.P[(i, j)];
                }
                for i in 0..SCOUT_ARM_DOF {
                    feedback[(3 * a + i, cj)] = g.K[(i, j)];
                }
            }
        }
        Ok(())
    }
}

/// The controllers' gain for the robot's whole Riccati problem, joint
/// dimension `J`, state dimension `X`.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct Gains<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    kind: Kind<J, X>,
    /// `K` of the latest step (the DARE solution `P` for the discrete design).
    pub K: Mat<X>,
    /// `K_dot` of the latest step.
    pub K_dot: Mat<X>,
    /// The discrete design's state feedback `K_d` of the latest step
    /// (`u = -K_d x_tilde`); zero for the continuous design, whose feedback
    /// the laws form from `K`.
    pub feedback: OMatrix<f64, J, X>,
}

impl<J: Dim, X: StateDim> Gains<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// Gains for `source`, `horizon` and `design` with state weight `Q` and
    /// input weight `R`. The discrete design takes the exact or the frozen
    /// source and the steady horizon only.
    #[allow(non_snake_case)]
    pub fn new(
        layout: &scout_dyn::Layout,
        source: Source,
        horizon: Horizon,
        design: Design,
        Q: &Mat<X>,
        R: &OMatrix<f64, J, J>,
    ) -> Result<Self, ControlError> {
        let (n, x) = (R.nrows(), Q.nrows());
        let zero = || Q.clone() * 0.0;
        let feedback = OMatrix::<f64, J, X>::zeros_generic(J::from_usize(n), X::from_usize(x));
        let kind = if let Design::Discrete { period } = design {
            let frozen = match source {
                Source::Exact => false,
                Source::Frozen => true,
                Source::Psa { .. } => {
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
            match ScoutArms::new(layout, Q, R, period, frozen)? {
                Some(arms) => Kind::DiscreteScout(Box::new(arms)),
                None => Kind::Discrete(Box::new(DiscreteGain::new(Q, R, period, frozen)?)),
            }
        } else if !matches!(source, Source::Psa { .. }) && ScoutArms::applies(layout, Q, R) {
            // (The PSA series stays whole: its scheduling variable g(x) of
            // the whole pair is not that of each arm.)
            let arm = |a: usize| {
                let idx = scout_arm_states(a);
                let q = SMatrix::<f64, 6, 6>::from_fn(|i, j| Q[(idx[i], idx[j])]);
                GainScheduler::<U6>::new(source, horizon, &q)
            };
            Kind::ContinuousScout(Box::new([arm(0)?, arm(1)?]))
        } else {
            Kind::Continuous(Box::new(GainScheduler::new(source, horizon, Q)?))
        };
        Ok(Gains {
            kind,
            K: zero(),
            K_dot: zero(),
            feedback,
        })
    }

    /// True for the discrete-time design ([`Gains::feedback`] holds its gain).
    pub fn is_discrete(&self) -> bool {
        matches!(self.kind, Kind::Discrete(_) | Kind::DiscreteScout(_))
    }

    /// The independent subsystems sdre split the latest exact continuous
    /// Riccati problem into (1: coupled; 1 for the other sources).
    pub fn subsystems(&self) -> usize {
        match &self.kind {
            Kind::Continuous(g) => g.subsystems(),
            Kind::Discrete(_) => 1,
            Kind::DiscreteScout(_) | Kind::ContinuousScout(_) => SCOUT_ARMS,
        }
    }

    /// See [`GainScheduler::prepare_series`].
    #[allow(non_snake_case)]
    pub fn prepare_series(
        &mut self,
        A0: &Mat<X>,
        S0: &Mat<X>,
        A1: &Mat<X>,
        S1: &Mat<X>,
    ) -> Result<(), ControlError> {
        match &mut self.kind {
            Kind::Continuous(g) => g.prepare_series(A0, S0, A1, S1),
            Kind::Discrete(_) | Kind::DiscreteScout(_) => Ok(()),
            Kind::ContinuousScout(arms) => {
                for (a, g) in arms.iter_mut().enumerate() {
                    let idx = scout_arm_states(a);
                    let arm =
                        |m: &Mat<X>| SMatrix::<f64, 6, 6>::from_fn(|i, j| m[(idx[i], idx[j])]);
                    g.prepare_series(&arm(A0), &arm(S0), &arm(A1), &arm(S1))?;
                }
                Ok(())
            }
        }
    }

    /// True once a gain has been computed.
    pub fn has_gain(&self) -> bool {
        match &self.kind {
            Kind::Continuous(g) => g.has_gain(),
            Kind::Discrete(g) => g.has_gain(),
            Kind::DiscreteScout(g) => g.has_gain(),
            Kind::ContinuousScout(arms) => arms.iter().all(|g| g.has_gain()),
        }
    }

    /// See [`GainScheduler::reset`].
    pub fn reset(&mut self) {
        match &mut self.kind {
            Kind::Continuous(g) => g.reset(),
            Kind::Discrete(g) => g.reset(),
            Kind::DiscreteScout(g) => g.reset(),
            Kind::ContinuousScout(arms) => arms.iter_mut().for_each(|g| g.reset()),
        }
    }

    /// Computes `K`, `K_dot` (and the discrete design's `feedback`) at time
    /// `t` for the SDC pair `(A, B)` with `S = B R^-1 B^T`.
    #[allow(non_snake_case)]
    pub fn update(
        &mut self,
        t: f64,
        A: &Mat<X>,
        B: &OMatrix<f64, X, J>,
        S: &Mat<X>,
    ) -> Result<(), ControlError> {
        match &mut self.kind {
            Kind::Continuous(g) => {
                g.update(t, A, S)?;
                self.K.copy_from(&g.K);
                self.K_dot.copy_from(&g.K_dot);
            }
            Kind::Discrete(g) => {
                g.update(A, B)?;
                self.K.copy_from(&g.P);
                self.feedback.copy_from(&g.K);
            }
            Kind::DiscreteScout(g) => g.update(A, B, &mut self.K, &mut self.feedback)?,
            Kind::ContinuousScout(arms) => {
                // Only the arm blocks are written: the cross-arm blocks of K
                // and K_dot stay zero from construction on.
                for (a, g) in arms.iter_mut().enumerate() {
                    let idx = scout_arm_states(a);
                    let arm =
                        |m: &Mat<X>| SMatrix::<f64, 6, 6>::from_fn(|i, j| m[(idx[i], idx[j])]);
                    g.update(t, &arm(A), &arm(S))?;
                    for (j, &cj) in idx.iter().enumerate() {
                        for (i, &ri) in idx.iter().enumerate() {
                            self.K[(ri, cj)] = g.K[(i, j)];
                            self.K_dot[(ri, cj)] = g.K_dot[(i, j)];
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// The layout, nominal model and gains a control law is built from.
pub type LawParts<J, X> = (scout_dyn::Layout, NominalModelOf<J, X>, Gains<J, X>);

/// What both control laws build from the nominal `robot` and `settings`:
/// the layout (the settings checked against it), the nominal model with its
/// load split, and the gains with the surface's `horizon`, the PSA prepared.
pub fn law_parts<J: Dim, X: StateDim, W: LoadWeights>(
    robot: scout_dyn::Robot,
    settings: &SettingsOf<J, X, W>,
    horizon: Horizon,
) -> Result<LawParts<J, X>, ControlError>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    let layout = robot.layout();
    settings.validate_for(&layout)?;
    let mut nominal = NominalModelOf::for_robot(
        robot,
        &settings.R,
        settings.load_weights.matrices(),
        settings.payload_mass,
    )?;
    nominal.set_load_split(settings.load_split);
    let mut gains = Gains::new(
        &layout,
        Source::from(&settings.gain),
        horizon,
        settings.design,
        &settings.Q,
        &settings.R,
    )?;
    prepare_psa(settings, &mut nominal, &mut gains)?;
    Ok((layout, nominal, gains))
}

/// For [`PsaFormOf::Series`]: evaluates the nominal SDC pair at the two
/// postures (at rest) and prepares the series.
pub fn prepare_psa<J: Dim, X: StateDim, W: LoadWeights>(
    settings: &SettingsOf<J, X, W>,
    nominal: &mut NominalModelOf<J, X>,
    gains: &mut Gains<J, X>,
) -> Result<(), ControlError>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    if let GainSourceOf::Psa {
        form: PsaFormOf::Series { from, to },
        ..
    } = &settings.gain
    {
        if !from.iter().chain(to.iter()).all(|x| x.is_finite()) {
            return Err(ControlError::InvalidSetting {
                name: "gain.from/to",
                reason: "PSA postures must be finite".into(),
            });
        }
        let mut pair = |q: &nalgebra::OVector<f64, J>| {
            let state = StateOf {
                q: q.clone(),
                qd: q.clone() * 0.0,
            };
            let reference = ReferenceOf {
                q: q.clone(),
                qd: q.clone() * 0.0,
                qdd: q.clone() * 0.0,
                object_acceleration: nalgebra::Vector3::zeros(),
                object_position: nalgebra::Vector3::zeros(),
                grip_forces: None,
            };
            nominal
                .evaluate(&state, &reference)
                .map(|_| (nominal.step.A.clone(), nominal.step.S.clone()))
        };
        let (a0, s0) = pair(from)?;
        let (a1, s1) = pair(to)?;
        gains.prepare_series(&a0, &s0, &a1, &s1)?;
    }
    Ok(())
}
