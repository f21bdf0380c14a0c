//! Controller settings, with the paper's defaults (Table IV) and validation.

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Dyn, Matrix3, OMatrix, OVector};
use scout_dyn::Layout;

use crate::controller::{Joints, ScoutJoints, ScoutStates, ARMS};
use crate::dims::{check_dim, LawAlloc};
use crate::error::ControlError;
use sdre::StateDim;

/// Where the Riccati gain of each step comes from. Whatever the source, the
/// control law is the same.
#[derive(Debug, Clone, PartialEq)]
pub enum GainSourceOf<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// Solve the SDRE at the current state every step (warm-started CARE; for
    /// OSMC with [`Horizon::Finite`] the finite-horizon gain of eqs 8-12).
    Exact,
    /// The power series approximation of eqs (32)-(38), up to `max_order`
    /// terms, in one of two forms ([`PsaForm`]). The PSA approximates the
    /// steady gain K_ss (eq 6); with it OSMC uses `K = K_ss`, `K_dot = 0` (the
    /// paper: "for the cases that the finite time implementation is required,
    /// the use of the PSA is no longer possible").
    Psa {
        /// Highest order of the series.
        max_order: usize,
        /// Paper's precomputed series, or the general online recursion.
        form: PsaFormOf<J>,
    },
    /// The gain of the first step, held for the whole run (`K_dot = 0`).
    Frozen,
}

/// The SDRE baseline's control law (the paper does not print it; it calls
/// it "the usual method SDRE").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SdreBaseline {
    /// Tracking with the full model feed-forward:
    /// `u = M q_ddot_des + (C + B_v) q_dot_des - R^-1 B^T K x_tilde + u_add`.
    #[default]
    Full,
    /// The SDRE regulator on the tracking error with the compensation of
    /// eq (51) only: `u = u_add - R^-1 B^T K x_tilde` (no `M q_ddot_des`,
    /// no `C q_dot_des` feed-forward).
    Regulator,
}

/// The Scout's gain source.
pub type GainSource = GainSourceOf<ScoutJoints>;
impl Copy for GainSource {}

/// The two forms of the PSA.
#[derive(Debug, Clone, PartialEq)]
pub enum PsaFormOf<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The paper's form `A(x) = A_0 + g(x) dA_0` (eq 32 with the substitution
    /// before eq 35), all terms computed offline, `K = sum g^n K_n` online
    /// (eq 38). For the Scout the SDC pair is not exactly of that form; the
    /// expansion point is the posture `from` (at rest), the direction is the
    /// change of the pair from `from` to `to` (`dA_0 = A(to) - A(from)`,
    /// `dS_0 = S(to) - S(from)`, so `B` varies too), and `g(x)` is the
    /// least-squares coordinate of `(A(x) - A_0, S(x) - S_0)` along that
    /// direction (each block normalised by its own size, then averaged).
    /// What lies off the direction is the approximation's error.
    Series {
        /// Expansion posture (typically the task's start).
        from: OVector<f64, J>,
        /// Posture that sets the direction (typically the task's far end).
        to: OVector<f64, J>,
    },
    /// The general form: `dA(x) = A(x) - A_0`, `dS(x) = S(x) - S_0` about the
    /// first step's pair, each term one Lyapunov solve online with the stored
    /// Schur form (exact in the limit of many terms, but 10x slower).
    General,
}

/// The Scout's PSA form.
pub type PsaForm = PsaFormOf<ScoutJoints>;
impl Copy for PsaForm {}

/// Which Riccati gain the OSMC sliding surface (eq 3) uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Horizon {
    /// The steady-state gain `K_ss` of eq (6), `K_dot = 0`.
    Steady,
    /// The finite-horizon SDDRE gain `K(x, t)` of eqs (8)-(12) with final time
    /// `final_time` (s) and final weight `F = final_weight * I` (eq 4);
    /// `K_dot` from eq (5) as eq (17) substitutes it, for `t < t_f`. At and
    /// after `t_f` the horizon has ended and the gain is the steady-state
    /// `K_ss` of eq (6) with `K_dot = 0`: eq (12) reaches `K(t_f) = F` only
    /// in a boundary layer of width `1 / (2 |Re lambda(A_cl)|)` (microseconds
    /// with Table IV's weights) where eq (17) commands kN m.
    Finite {
        /// `t_f` (s), the end of the task.
        final_time: f64,
        /// `F = final_weight * I_12`.
        final_weight: f64,
    },
}

/// How the Riccati gain is designed: for the continuous-time loop of the
/// paper, or for the sampled loop that holds each torque over a period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Design {
    /// The paper's design: the CARE (eq 6) or the finite-horizon SDDRE
    /// (eqs 8-12) of the SDC pair `(A(x), B(x))`.
    #[default]
    Continuous,
    /// Discrete-time design for a zero-order hold of `period` seconds: at
    /// each control step the SDC pair is discretised exactly over the period
    /// (`A_d = e^{A T}`, `B_d = int_0^T e^{A s} ds B`, `sdre::Zoh`), and the
    /// gain comes from the DARE
    /// `P = A_d' P A_d - A_d' P B_d (R_d + B_d' P B_d)^-1 B_d' P A_d + Q_d`
    /// with the weights of the cost over one period, `Q_d = Q T`,
    /// `R_d = R T` (the rectangle rule of eq 4's integral; the gain
    /// `K_d = (R_d + B_d' P B_d)^-1 B_d' P A_d` does not depend on the
    /// common factor T, and with it `P -> K_ss` of eq 6 as `T -> 0`, so the
    /// OSMC surface `s = B' P x_tilde` keeps eq (3)'s scale). The SDRE law
    /// feeds back `u = u_ff - K_d x_tilde + u_add`, stable for the nominal
    /// sampled loop by construction (`A_d - B_d K_d` is Schur); OSMC takes
    /// `P` for `K` in eqs (3), (14)-(17) with `K_dot = 0` (the steady DARE:
    /// [`Horizon::Steady`] only). Needs [`GainSource::Exact`] or
    /// [`GainSource::Frozen`] (the PSA approximates the CARE).
    Discrete {
        /// The control period T (s), > 0: `1 / control rate`.
        period: f64,
    },
}

/// The switching function of the correction control (eq 15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Switching {
    /// `sgn(s)` as printed: ideal sliding, chattering under sampling.
    Sign,
    /// `sat(s / phi)` with a boundary layer of half-width `phi` (per joint, in
    /// the units of `s`): continuous, no chattering; inside the layer the
    /// reaching condition (eq 25) is traded for a first-order approach.
    Saturation {
        /// Boundary-layer half-width, > 0.
        phi: f64,
    },
    /// `sat(s / phi)` with the boundary layer set by a bandwidth (Slotine's
    /// balance condition): `phi_i = K_corr,i / lambda`, so inside the layer
    /// the correction is the linear `s_dot = -lambda s` whatever `K_corr` the
    /// bounds ask for, and outside it the full `K_corr` acts. A sampled loop
    /// stays well damped when `lambda T` is well below 1 (`T` the control
    /// period); a fixed `phi` cannot promise that, because `K_corr` grows
    /// with the payload and the bounds.
    BoundaryLayer {
        /// Bandwidth lambda of the sliding variable inside the layer (rad/s), > 0.
        lambda: f64,
    },
}

/// How far the real plant may be from the controller's nominal model: the
/// source of the bounds F and D of eqs (18)-(21).
#[derive(Debug, Clone, PartialEq)]
pub struct UncertaintyBoundsOf<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// Relative deviation of every link's mass and inertia, |eps| <= this (e.g. 0.1).
    pub inertia: f64,
    /// Relative deviation of every friction coefficient (eq 41).
    pub friction: f64,
    /// Relative deviation of the payload mass.
    pub payload: f64,
    /// Bound on an unmodelled matched torque disturbance per joint (N m).
    pub disturbance: OVector<f64, J>,
}

/// The Scout's uncertainty bounds.
pub type UncertaintyBounds = UncertaintyBoundsOf<ScoutJoints>;
impl Copy for UncertaintyBounds {}

impl<J: Dim> UncertaintyBoundsOf<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// 10 % on inertial parameters, 20 % on friction, 10 % on the payload,
    /// 0.01 N m of unmodelled torque per joint (about 1 % of the Scout's
    /// stall torque), for `n` joints.
    pub fn defaults(n: usize) -> Self {
        Self {
            inertia: 0.1,
            friction: 0.2,
            payload: 0.1,
            disturbance: OVector::from_element_generic(J::from_usize(n), nalgebra::U1, 0.01),
        }
    }
}

impl Default for UncertaintyBounds {
    /// [`UncertaintyBoundsOf::defaults`] for the Scout's joints.
    fn default() -> Self {
        Self::defaults(crate::controller::DOF)
    }
}

/// The load-distribution weights `Qbar_i` of eqs (43)-(46), one symmetric
/// positive definite matrix per arm: `[Matrix3; 2]` for the Scout,
/// `Vec<DMatrix>` for any layout.
pub trait LoadWeights: Clone + std::fmt::Debug + PartialEq + Send {
    /// The weights as dynamic matrices, arm by arm.
    fn matrices(&self) -> Vec<DMatrix<f64>>;
}

impl LoadWeights for [Matrix3<f64>; ARMS] {
    fn matrices(&self) -> Vec<DMatrix<f64>> {
        self.iter()
            .map(|w| DMatrix::from_column_slice(3, 3, w.as_slice()))
            .collect()
    }
}

impl LoadWeights for Vec<DMatrix<f64>> {
    fn matrices(&self) -> Vec<DMatrix<f64>> {
        self.clone()
    }
}

/// Table IV's input weight `R = 0.01 I`.
const R_WEIGHT: f64 = 0.01;
/// Table IV's state weight `Q = 100 I`.
const Q_WEIGHT: f64 = 100.0;
/// The reaching rate of eq (23) on every joint.
const ETA: f64 = 0.1;

/// Everything the two controllers are configured with, for joint dimension
/// `J`, state dimension `X` and load weights `W` ([`Settings`] for the
/// Scout, [`DynSettings`] for any layout).
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsOf<J: Dim, X: Dim, W>
where
    DefaultAllocator: Allocator<J, J> + Allocator<X, X> + Allocator<J>,
{
    /// Input weight R (Table IV: 0.01 I), symmetric positive definite.
    pub R: OMatrix<f64, J, J>,
    /// State weight Q (Table IV: 100 I), symmetric positive semi-definite.
    pub Q: OMatrix<f64, X, X>,
    /// Load-distribution weights Qbar_i, one per arm (Table IV: identity;
    /// the table's `I_6x6` covers the Scout's six joints, one 3 x 3 block
    /// per arm).
    pub load_weights: W,
    /// Where the gain comes from.
    pub gain: GainSourceOf<J>,
    /// OSMC: steady or finite-horizon gain.
    pub horizon: Horizon,
    /// Continuous-time (the paper's) or discrete-time gain design.
    pub design: Design,
    /// OSMC: switching function of the correction. Default: boundary layer of
    /// bandwidth 500 rad/s, `lambda T = 0.5` at a 1 kHz control rate (the
    /// sampled sliding variable then loses half its error per period, without
    /// overshoot, with room for the model's 10 % mass error), the same in the
    /// continuous loop.
    pub switching: Switching,
    /// OSMC: reaching rates eta of eq (23), > 0.
    pub eta: OVector<f64, J>,
    /// OSMC: uncertainty the correction gain must cover.
    pub uncertainty: UncertaintyBoundsOf<J>,
    /// The payload mass the controller assumes (kg), for the load
    /// feed-forward of eq (51).
    pub payload_mass: f64,
    /// How the load feed-forward splits the payload between the arms. The
    /// default, the equal split, commands no force without a payload (arms
    /// that hold nothing, or hold it by ropes); the optimal split of eqs
    /// (43)-(46) needs a rigid grasp, which transmits its internal force even
    /// at zero mass (the configuration's default, `[payload] distribution`).
    pub load_split: scout_dyn::LoadSplit,
    /// SDRE: which baseline law.
    pub sdre_baseline: SdreBaseline,
}

/// The Scout's settings.
pub type Settings = SettingsOf<ScoutJoints, ScoutStates, [Matrix3<f64>; ARMS]>;
/// The settings of any layout.
pub type DynSettings = SettingsOf<Dyn, Dyn, Vec<DMatrix<f64>>>;

impl<J: Dim, X: Dim, W> SettingsOf<J, X, W>
where
    DefaultAllocator: Allocator<J, J> + Allocator<X, X> + Allocator<J>,
{
    /// The paper's weights (Table IV), the finite-horizon gain over the 6 s
    /// task with `F = Q` (the final state weighted like the running state),
    /// and the defaults given in each field's doc, for `n` joints and the
    /// given load weights.
    fn table_iv(n: usize, load_weights: W) -> Self {
        let (j, x) = (J::from_usize(n), X::from_usize(2 * n));
        Self {
            R: OMatrix::identity_generic(j, j) * R_WEIGHT,
            Q: OMatrix::identity_generic(x, x) * Q_WEIGHT,
            load_weights,
            gain: GainSourceOf::Exact,
            horizon: Horizon::Finite {
                final_time: 6.0,
                final_weight: Q_WEIGHT,
            },
            design: Design::Continuous,
            switching: Switching::BoundaryLayer { lambda: 500.0 },
            eta: OVector::from_element_generic(j, nalgebra::U1, ETA),
            uncertainty: UncertaintyBoundsOf::defaults(n),
            payload_mass: 0.0,
            load_split: scout_dyn::LoadSplit::Equal,
            sdre_baseline: SdreBaseline::Full,
        }
    }
}

impl Default for Settings {
    /// Table IV for the Scout (see [`DynSettings::for_layout`]).
    fn default() -> Self {
        Self::table_iv(crate::controller::DOF, [Matrix3::identity(); ARMS])
    }
}

impl DynSettings {
    /// Table IV for `layout`: `R = 0.01 I_n`, `Q = 100 I_2n`, identity load
    /// weights per arm, and the other defaults of [`Settings::default`].
    pub fn for_layout(layout: &Layout) -> Self {
        let weights = layout
            .arms
            .iter()
            .map(|a| DMatrix::identity(a.dof(), a.dof()))
            .collect();
        Self::table_iv(layout.inputs(), weights)
    }
}

impl From<&Settings> for DynSettings {
    /// The Scout's settings as dynamic-size settings.
    fn from(s: &Settings) -> Self {
        let v = |x: &Joints| DVector::from_column_slice(x.as_slice());
        let gain = match s.gain {
            GainSource::Exact => GainSourceOf::Exact,
            GainSource::Frozen => GainSourceOf::Frozen,
            GainSource::Psa { max_order, form } => GainSourceOf::Psa {
                max_order,
                form: match form {
                    PsaForm::General => PsaFormOf::General,
                    PsaForm::Series { from, to } => PsaFormOf::Series {
                        from: v(&from),
                        to: v(&to),
                    },
                },
            },
        };
        DynSettings {
            R: DMatrix::from_column_slice(s.R.nrows(), s.R.ncols(), s.R.as_slice()),
            Q: DMatrix::from_column_slice(s.Q.nrows(), s.Q.ncols(), s.Q.as_slice()),
            load_weights: s.load_weights.matrices(),
            gain,
            horizon: s.horizon,
            design: s.design,
            switching: s.switching,
            eta: v(&s.eta),
            uncertainty: UncertaintyBoundsOf {
                inertia: s.uncertainty.inertia,
                friction: s.uncertainty.friction,
                payload: s.uncertainty.payload,
                disturbance: v(&s.uncertainty.disturbance),
            },
            payload_mass: s.payload_mass,
            load_split: s.load_split,
            sdre_baseline: s.sdre_baseline,
        }
    }
}

impl TryFrom<&DynSettings> for Settings {
    type Error = ControlError;

    /// Dynamic-size settings of the Scout's layout at the fixed sizes; an
    /// error names the first setting of another size.
    fn try_from(s: &DynSettings) -> Result<Settings, ControlError> {
        crate::any_layout::scout_settings(s)
    }
}

fn finite(name: &'static str, v: &[f64]) -> Result<(), ControlError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::InvalidSetting {
            name,
            reason: "contains NaN or infinity".into(),
        })
    }
}

fn symmetric<D: Dim>(name: &'static str, m: &OMatrix<f64, D, D>) -> Result<(), ControlError>
where
    DefaultAllocator: Allocator<D, D>,
{
    let asym = (m - m.transpose()).abs().max();
    if asym > 1e-12 * m.abs().max().max(1e-300) {
        return Err(ControlError::InvalidSetting {
            name,
            reason: format!("must be symmetric (largest asymmetry {asym:e})"),
        });
    }
    Ok(())
}

impl<J: Dim, X: StateDim, W: LoadWeights> SettingsOf<J, X, W>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// Checks every setting, and its sizes against `layout`; the error
    /// names the first bad one.
    pub fn validate_for(&self, layout: &Layout) -> Result<(), ControlError> {
        let n = layout.inputs();
        let size = |name: &'static str, expected: usize, found: usize| {
            if expected == found {
                Ok(())
            } else {
                Err(ControlError::Dimension {
                    name,
                    expected,
                    found,
                })
            }
        };
        if check_dim::<J>("joints", n).is_err() || check_dim::<X>("states", 2 * n).is_err() {
            return Err(ControlError::UnsupportedModel(format!(
                "the fixed-size controllers are for {} joints, the robot has {n} \
                 (arms of {:?} joints): use the dynamic-size controllers for this layout",
                J::try_to_usize().unwrap_or(n),
                layout.arm_dofs(),
            )));
        }
        size("R rows", n, self.R.nrows())?;
        size("Q rows", 2 * n, self.Q.nrows())?;
        size("eta", n, self.eta.len())?;
        size(
            "uncertainty.disturbance",
            n,
            self.uncertainty.disturbance.len(),
        )?;
        let weights = self.load_weights.matrices();
        size("load_weights", layout.arm_count(), weights.len())?;
        for (w, arm) in weights.iter().zip(&layout.arms) {
            size("load_weights rows", arm.dof(), w.nrows())?;
            size("load_weights columns", arm.dof(), w.ncols())?;
        }
        if let GainSourceOf::Psa {
            form: PsaFormOf::Series { from, to },
            ..
        } = &self.gain
        {
            size("gain.from", n, from.len())?;
            size("gain.to", n, to.len())?;
        }
        self.validate()
    }

    /// Checks every setting; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ControlError> {
        finite("R", self.R.as_slice())?;
        finite("Q", self.Q.as_slice())?;
        symmetric("R", &self.R)?;
        symmetric("Q", &self.Q)?;
        if self.R.clone().cholesky().is_none() {
            return Err(ControlError::InvalidSetting {
                name: "R",
                reason: "must be positive definite".into(),
            });
        }
        let q_min = self.Q.clone().symmetric_eigenvalues().min();
        if q_min < -1e-12 * self.Q.abs().max() {
            return Err(ControlError::InvalidSetting {
                name: "Q",
                reason: format!("must be positive semi-definite (smallest eigenvalue {q_min:e})"),
            });
        }
        for w in &self.load_weights.matrices() {
            finite("load_weights", w.as_slice())?;
            symmetric("load_weights", w)?;
            if w.clone().cholesky().is_none() {
                return Err(ControlError::InvalidSetting {
                    name: "load_weights",
                    reason: "each Qbar must be positive definite".into(),
                });
            }
        }
        match self.gain {
            GainSourceOf::Psa { max_order, .. } if max_order == 0 || max_order > 32 => {
                return Err(ControlError::InvalidSetting {
                    name: "gain.max_order",
                    reason: format!("must be in 1..=32 (got {max_order})"),
                })
            }
            _ => {}
        }
        if let Horizon::Finite {
            final_time,
            final_weight,
        } = self.horizon
        {
            if !(final_time.is_finite() && final_time > 0.0) {
                return Err(ControlError::InvalidSetting {
                    name: "horizon.final_time",
                    reason: format!("must be finite and > 0 (got {final_time})"),
                });
            }
            if !(final_weight.is_finite() && final_weight >= 0.0) {
                return Err(ControlError::InvalidSetting {
                    name: "horizon.final_weight",
                    reason: format!("must be finite and >= 0 (got {final_weight})"),
                });
            }
        }
        if let Design::Discrete { period } = self.design {
            if !(period.is_finite() && period > 0.0) {
                return Err(ControlError::InvalidSetting {
                    name: "design.period",
                    reason: format!("the control period must be finite and > 0 (got {period})"),
                });
            }
            if matches!(self.gain, GainSourceOf::Psa { .. }) {
                return Err(ControlError::InvalidSetting {
                    name: "design",
                    reason: "the discrete design solves the DARE: use the exact or the frozen \
                             gain (the PSA approximates the continuous-time CARE)"
                        .into(),
                });
            }
        }
        if let Switching::Saturation { phi } = self.switching {
            if !(phi.is_finite() && phi > 0.0) {
                return Err(ControlError::InvalidSetting {
                    name: "switching.phi",
                    reason: format!("the boundary layer must be finite and > 0 (got {phi})"),
                });
            }
        }
        if let Switching::BoundaryLayer { lambda } = self.switching {
            if !(lambda.is_finite() && lambda > 0.0) {
                return Err(ControlError::InvalidSetting {
                    name: "switching.lambda",
                    reason: format!(
                        "the boundary-layer bandwidth must be finite and > 0 (got {lambda})"
                    ),
                });
            }
        }
        finite("eta", self.eta.as_slice())?;
        if self.eta.iter().any(|e| *e <= 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "eta",
                reason: "reaching rates must be > 0 (eq 23: eta strictly positive)".into(),
            });
        }
        let u = &self.uncertainty;
        for (name, v) in [
            ("uncertainty.inertia", u.inertia),
            ("uncertainty.friction", u.friction),
            ("uncertainty.payload", u.payload),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(ControlError::InvalidSetting {
                    name,
                    reason: format!("a relative deviation must be in [0, 1) (got {v})"),
                });
            }
        }
        finite("uncertainty.disturbance", u.disturbance.as_slice())?;
        if u.disturbance.iter().any(|d| *d < 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "uncertainty.disturbance",
                reason: "bounds must be >= 0".into(),
            });
        }
        if !(self.payload_mass.is_finite() && self.payload_mass >= 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "payload_mass",
                reason: format!("must be finite and >= 0 (got {})", self.payload_mass),
            });
        }
        Ok(())
    }
}
