//! A whole scenario from a [`Config`]: the robot, the path and its joint
//! reference, the controllers' settings, the plant, the timing models; one
//! simulation or the full DLCC comparison.

use nalgebra::{DMatrix, DVector};
use osmc::{
    AnyLayout, Controller, Design, DynReference, DynSettings, GainSourceOf, Horizon, Law, Osmc,
    PsaFormOf, Sdre, Settings, Switching, UncertaintyBoundsOf,
};
use rayon::prelude::*;
use scout_dyn::{LoadDistribution, LoadSplit, Robot};

use crate::config::{
    Attachment, Config, ControlTiming, ControllerChoice, DesignChoice, Distribution, GainChoice,
    HorizonChoice, SdreBaselineChoice, SwitchingChoice, TorqueCriterion,
};
use crate::error::{DlccError, Result};
use crate::motion::{describe_layout, Motion};
use crate::path::JointReference;
use crate::perturbed_plant::{Deviations, PerturbedPlant};
use crate::physical_limit::{physical_limit, LimitModel, PhysicalLimit};
use crate::record::TrialRecord;
use crate::reference_source::ReferenceSource;
use crate::rope::Ropes;
use crate::search::{search, SearchGrid, SearchResult};
use crate::simulate::{
    simulate, LoopController, Outcome, SimSettings, StopRule, Timing, TimingKind, TorqueRule,
};

crate::named_enum! {
    /// The two controllers: `--controller` of the CLI, `controller=` of the
    /// Python binding.
    pub enum ControllerKind: "controller" {
        /// Optimal sliding mode control.
        Osmc = "osmc",
        /// The SDRE baseline.
        Sdre = "sdre",
    }
}

/// Everything a run needs, built once from a [`Config`].
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The configuration it was built from.
    pub config: Config,
    /// The nominal robot.
    pub robot: Robot,
    /// Its URDF text.
    pub urdf: String,
    /// The desired motion: the Scout's closed-form reference on its layout,
    /// the resolved-rate one on any other.
    pub motion: Motion,
    /// Controller settings at the robot's sizes, without the payload (set
    /// per trial).
    pub settings: DynSettings,
    /// Plant deviations.
    pub deviations: Deviations,
}

/// The control loop's gain period in the continuous timing model (s): the
/// 1 kHz of the sampled loop, so both models update the Riccati gain alike.
pub const GAIN_PERIOD: f64 = 1e-3;
/// Jacobian period of the continuous loop's Rosenbrock integrator (s).
pub const JACOBIAN_PERIOD: f64 = 5e-3;

/// The joint positions of `motion` at `t`.
fn posture(motion: &Motion, t: f64) -> Result<DVector<f64>> {
    let robot = motion.robot();
    let mut data = robot.data();
    let mut r = DynReference::zeros(robot.dof());
    motion.reference_into(t, &mut data, &mut r)?;
    Ok(r.q)
}

impl Scenario {
    /// Builds the scenario (the path is surveyed: unreachable paths fail
    /// here). The Scout's layout gets its closed-form reference, any other
    /// robot the resolved-rate one; the controller's per-joint lists are
    /// sized for the robot ([`crate::config::ControllerConfig::weights`]).
    pub fn new(config: &Config) -> Result<Scenario> {
        config.validate()?;
        let (robot, urdf) = config.robot.load()?;
        let motion = if robot.layout().is_scout() {
            let (path, grips) = config.path.build(&robot)?;
            Motion::Scout(JointReference::from_path(
                &robot,
                &path,
                grips,
                config.path.elbow.into(),
            )?)
        } else {
            Motion::Any(config.path.reference(&robot)?)
        };
        let c = &config.controller;
        let w = c.weights(&robot)?;
        let duration = motion.duration();
        let gain = match c.gain {
            GainChoice::Exact => GainSourceOf::Exact,
            GainChoice::Frozen => GainSourceOf::Frozen,
            GainChoice::Psa => {
                // The paper's series about the start posture, its direction
                // from the start to the posture half-way along the path.
                GainSourceOf::Psa {
                    max_order: c.psa_order,
                    form: PsaFormOf::Series {
                        from: posture(&motion, 0.0)?,
                        to: posture(&motion, 0.5 * duration)?,
                    },
                }
            }
        };
        let settings = DynSettings {
            R: DMatrix::from_diagonal(&w.r),
            Q: DMatrix::from_diagonal(&w.q),
            load_weights: w.load_weights,
            gain,
            // The discrete design's surface is the steady DARE solution
            // whatever `horizon` says (osmc::Design::Discrete).
            horizon: match (c.design, c.horizon) {
                (DesignChoice::Discrete, _) => Horizon::Steady,
                (DesignChoice::Continuous, HorizonChoice::Finite) => Horizon::Finite {
                    final_time: c.final_time.unwrap_or(duration),
                    final_weight: c.final_weight,
                },
                (DesignChoice::Continuous, HorizonChoice::Steady) => Horizon::Steady,
            },
            design: match c.design {
                DesignChoice::Continuous => Design::Continuous,
                DesignChoice::Discrete => Design::Discrete {
                    period: 1.0 / config.simulation.control_rate,
                },
            },
            switching: match c.switching {
                SwitchingChoice::Saturation => Switching::Saturation { phi: c.phi },
                SwitchingChoice::Sign => Switching::Sign,
                SwitchingChoice::BoundaryLayer => Switching::BoundaryLayer { lambda: c.lambda },
            },
            eta: w.eta,
            uncertainty: UncertaintyBoundsOf {
                inertia: c.bounds.inertia,
                friction: c.bounds.friction,
                payload: c.bounds.payload,
                disturbance: w.disturbance,
            },
            payload_mass: 0.0,
            load_split: match config.payload.distribution {
                Distribution::Optimal => LoadSplit::Optimal,
                Distribution::Halved => LoadSplit::Equal,
            },
            sdre_baseline: match c.sdre {
                SdreBaselineChoice::Full => osmc::SdreBaseline::Full,
                SdreBaselineChoice::Regulator => osmc::SdreBaseline::Regulator,
            },
        };
        settings
            .validate_for(&robot.layout())
            .map_err(|e| crate::error::invalid("controller", "valid controller settings", e))?;
        let u = &config.uncertainty;
        Ok(Scenario {
            config: config.clone(),
            robot,
            urdf,
            motion,
            settings,
            deviations: Deviations {
                mass: u.mass,
                inertia: u.inertia,
                friction: u.friction,
                payload: u.payload,
            },
        })
    }

    /// The Scout's closed-form reference, for what runs only on the Scout's
    /// layout (`what`, e.g. "`cooparm drive` (the Due's firmware)"); for
    /// another robot a [`DlccError::ScoutOnly`] naming `what` and its layout.
    pub fn scout_reference(&self, what: &str) -> Result<&JointReference> {
        self.motion.scout(what)
    }

    /// The controller settings at the Scout's fixed sizes, for what runs
    /// only on the Scout's layout (`what`, as [`Scenario::scout_reference`]).
    pub fn scout_settings(&self, what: &str) -> Result<Settings> {
        if !self.robot.layout().is_scout() {
            return Err(DlccError::ScoutOnly {
                what: what.to_string(),
                layout: describe_layout(&self.robot.layout()),
            });
        }
        Settings::try_from(&self.settings)
            .map_err(|e| crate::error::invalid("controller", "valid controller settings", e))
    }

    /// The Scout's fixed-size controller `kind` assuming a payload of `mass`
    /// kg (the stepper and the drive loop; the closed loop takes
    /// [`Scenario::loop_controller`], any layout).
    pub fn controller(&self, kind: ControllerKind, mass: f64) -> Result<Box<dyn Controller>> {
        let settings = Settings {
            payload_mass: mass,
            ..self.scout_settings("the fixed-size controller")?
        };
        let map = |e| crate::error::invalid("controller", "valid controller settings", e);
        Ok(match kind {
            ControllerKind::Osmc => {
                Box::new(Osmc::new(self.robot.clone(), &settings).map_err(map)?)
            }
            ControllerKind::Sdre => {
                Box::new(Sdre::new(self.robot.clone(), &settings).map_err(map)?)
            }
        })
    }

    /// The closed loop's controller `kind` assuming a payload of `mass` kg:
    /// the Scout's fixed-size controller or the dynamic-size one, as the
    /// robot's layout chooses ([`osmc::AnyLayout`]).
    pub fn loop_controller(&self, kind: ControllerKind, mass: f64) -> Result<Box<LoopController>> {
        let settings = DynSettings {
            payload_mass: mass,
            ..self.settings.clone()
        };
        let law = match kind {
            ControllerKind::Osmc => Law::Osmc,
            ControllerKind::Sdre => Law::Sdre,
        };
        let c = AnyLayout::new(law, self.robot.clone(), &settings)
            .map_err(|e| crate::error::invalid("controller", "valid controller settings", e))?;
        Ok(Box::new(c))
    }

    /// The plant carrying `mass` kg (as weighed; the plant applies its
    /// payload deviation).
    pub fn plant(&self, mass: f64) -> Result<PerturbedPlant> {
        let plant = PerturbedPlant::new(
            &self.robot,
            &self.deviations,
            mass,
            &self.settings.load_weights,
            self.plant_split(),
        )?;
        if self.config.payload.attachment == Attachment::ClosedChain {
            return plant.with_closed_chain(self.motion.grips());
        }
        match self.ropes()? {
            Some(ropes) => plant.with_ropes(ropes),
            None => Ok(plant),
        }
    }

    /// How the plant splits a held payload between the grippers: a rigid
    /// grasp transmits what the distribution commands, `halved` always halves
    /// (unused with ropes: the rope forces follow from the payload's motion).
    pub fn plant_split(&self) -> LoadSplit {
        match self.config.payload.attachment {
            Attachment::Rigid => self.settings.load_split,
            Attachment::Halved | Attachment::Ropes | Attachment::ClosedChain => LoadSplit::Equal,
        }
    }

    /// The ropes with `attachment = "ropes"`: `payload.rope_length`, tied to
    /// the payload at its grip offsets moved by `payload.rope_attachments`.
    pub fn ropes(&self) -> Result<Option<Ropes>> {
        let p = &self.config.payload;
        if p.attachment != Attachment::Ropes {
            return Ok(None);
        }
        let grips = self.motion.grips();
        if grips.len() != p.rope_attachments.len() {
            return Err(DlccError::RobotShape {
                expected: format!(
                    "{} end effectors to hang the payload on ropes",
                    p.rope_attachments.len()
                ),
                found: format!("{}", grips.len()),
            });
        }
        let anchors =
            std::array::from_fn(|i| grips[i] + nalgebra::Vector3::from(p.rope_attachments[i]));
        Ropes::new(p.rope_length, anchors).map(Some)
    }

    /// The controllers the configuration asks for.
    pub fn controllers(&self) -> Vec<ControllerKind> {
        match self.config.controller.which {
            ControllerChoice::Osmc => vec![ControllerKind::Osmc],
            ControllerChoice::Sdre => vec![ControllerKind::Sdre],
            ControllerChoice::Both => vec![ControllerKind::Osmc, ControllerKind::Sdre],
        }
    }

    /// The timing models the configuration asks for.
    pub fn timings(&self) -> Vec<Timing> {
        let kinds: &[TimingKind] = match self.config.simulation.control {
            ControlTiming::Continuous => &[TimingKind::Continuous],
            ControlTiming::Sampled => &[TimingKind::Sampled],
            ControlTiming::Both => &[TimingKind::Continuous, TimingKind::Sampled],
        };
        kinds.iter().map(|k| self.timing(Some(*k))).collect()
    }

    /// The timing model `kind` with this scenario's periods and rate; `None`:
    /// the first the configuration asks for.
    pub fn timing(&self, kind: Option<TimingKind>) -> Timing {
        let first = match self.config.simulation.control {
            ControlTiming::Sampled => TimingKind::Sampled,
            ControlTiming::Continuous | ControlTiming::Both => TimingKind::Continuous,
        };
        match kind.unwrap_or(first) {
            TimingKind::Continuous => Timing::Continuous {
                gain_period: GAIN_PERIOD,
                jacobian_period: JACOBIAN_PERIOD,
            },
            TimingKind::Sampled => Timing::Sampled {
                rate: self.config.simulation.control_rate,
            },
        }
    }

    /// Simulation settings for `timing`, with or without the DLCC stop rule.
    pub fn sim_settings(&self, timing: Timing, stop: bool, record: bool) -> SimSettings {
        self.sim_settings_cancellable(timing, stop, record, None)
    }

    /// The pass/fail rules of a DLCC trial (`[dlcc] error_tolerance`,
    /// `torque_criterion`, `max_saturation_time`), as [`crate::trial`]
    /// applies them.
    pub fn stop_rule(&self) -> StopRule {
        let d = &self.config.dlcc;
        StopRule {
            error_tolerance: d.error_tolerance,
            torque: match d.torque_criterion {
                TorqueCriterion::Clip => TorqueRule::Clip,
                TorqueCriterion::Envelope => TorqueRule::Envelope,
                TorqueCriterion::SaturationTime => {
                    TorqueRule::SaturationTime(d.max_saturation_time)
                }
            },
        }
    }

    /// [`Scenario::sim_settings`] with a cancel flag.
    pub fn sim_settings_cancellable(
        &self,
        timing: Timing,
        stop: bool,
        record: bool,
        cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ) -> SimSettings {
        SimSettings {
            plant_step: match timing {
                Timing::Continuous { .. } => self.config.simulation.continuous_step,
                Timing::Sampled { .. } => self.config.simulation.plant_step,
            },
            timing,
            extra_time: self.config.simulation.extra_time,
            record_rate: record.then_some(self.config.output.record_rate),
            stop: stop.then(|| self.stop_rule()),
            cancel,
        }
    }

    /// One simulation of `kind` with `mass` kg under `timing`.
    pub fn simulate(
        &self,
        kind: ControllerKind,
        timing: Timing,
        mass: f64,
        record: bool,
        cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ) -> Result<Outcome> {
        let mut c = self.loop_controller(kind, mass)?;
        let mut p = self.plant(mass)?;
        simulate(
            c.as_mut(),
            &mut p,
            &self.motion,
            &self.sim_settings_cancellable(timing, false, record, cancel),
        )
    }

    /// One DLCC trial: `kind` carrying `mass` kg under `timing`, stopped at
    /// the first failure of the configured rules (`failure` is `None` when it
    /// passes).
    pub fn trial(&self, kind: ControllerKind, timing: Timing, mass: f64) -> Result<Outcome> {
        let mut c = self.loop_controller(kind, mass)?;
        let mut p = self.plant(mass)?;
        simulate(
            c.as_mut(),
            &mut p,
            &self.motion,
            &self.sim_settings(timing, true, false),
        )
    }

    /// The physical limit of the plant on this path (its attachment and
    /// distribution).
    pub fn physical_limit(&self) -> Result<PhysicalLimit> {
        if let Some(ropes) = self.ropes()? {
            return self.physical_limit_of(LimitModel::Ropes(ropes));
        }
        // Held by a closed chain, the internal force is whatever the
        // torques make it: the bound of every split.
        if self.config.payload.attachment == Attachment::ClosedChain {
            return self.physical_limit_of(LimitModel::BestInternalForce);
        }
        self.physical_limit_of(match self.plant_split() {
            LoadSplit::Optimal => LimitModel::Optimal,
            LoadSplit::Equal => LimitModel::Equal,
        })
    }

    /// The physical limit on this path of the plant with its payload split
    /// by `model`.
    pub fn physical_limit_of(&self, model: LimitModel) -> Result<PhysicalLimit> {
        let plant = self.plant(0.0)?;
        let load = LoadDistribution::new(plant.robot(), self.settings.load_weights.clone())?;
        physical_limit(
            plant.robot(),
            self.deviations.payload,
            &load,
            model,
            &self.motion,
            1e-3,
        )
    }

    /// The payload grid of the DLCC search (`[dlcc] start_payload`, `step`,
    /// `refinement`, `max_payload`).
    pub fn search_grid(&self) -> SearchGrid {
        let d = &self.config.dlcc;
        SearchGrid {
            start: d.start_payload,
            step: d.step,
            refinement: d.refinement,
            max: d.max_payload,
        }
    }

    /// The DLCC search for every requested controller and timing model, in
    /// parallel; `on_trial` is called from the worker threads.
    pub fn dlcc(
        &self,
        record: bool,
        cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
        on_trial: &(dyn Fn(&TrialRecord) + Sync),
    ) -> Result<Vec<SearchResult>> {
        let grid = self.search_grid();
        let jobs: Vec<(ControllerKind, Timing)> = self
            .timings()
            .into_iter()
            .flat_map(|t| self.controllers().into_iter().map(move |c| (c, t)))
            .collect();
        jobs.par_iter()
            .map(|(kind, timing)| {
                let make = |m: f64| self.loop_controller(*kind, m);
                let plant = |m: f64| self.plant(m);
                let settings = self.sim_settings_cancellable(*timing, true, record, cancel.clone());
                search(&make, &plant, &self.motion, &grid, &settings, on_trial)
            })
            .collect()
    }
}
