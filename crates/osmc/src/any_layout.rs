//! One controller for any layout, its sizes chosen by the robot: the
//! Scout's fixed-size [`Osmc`] / [`Sdre`] when [`Layout::is_scout`], the
//! dynamic-size [`DynOsmc`] / [`DynSdre`] otherwise, behind one
//! dynamic-size step ([`Controller<Dyn, DynStepOutput>`]). The Scout's path
//! copies the state and reference into fixed-size buffers and the result
//! back: a step allocates nothing on either path.

use nalgebra::{DMatrix, DVector, Dyn, Matrix3, SMatrix};
use scout_dyn::{Layout, Robot};

use crate::controller::{
    check_len, Controller, DynReference, DynState, DynStepOutput, Joints, Reference, State,
    StepOutput, ARMS, DOF, STATES,
};
use crate::error::ControlError;
use crate::osmc_law::{DynOsmc, Osmc};
use crate::sdre_law::{DynSdre, Sdre};
use crate::settings::{
    DynSettings, GainSource, GainSourceOf, PsaForm, PsaFormOf, Settings, UncertaintyBounds,
};

/// Which control law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// Optimal sliding mode control (eqs 3, 13-31).
    Osmc,
    /// The SDRE baseline.
    Sdre,
}

/// Which implementation runs the law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sizes {
    /// Fixed sizes for the Scout's layout, dynamic sizes for any other.
    #[default]
    FromLayout,
    /// Dynamic sizes whatever the layout (the general path, e.g. to test it
    /// against the fixed-size one on the Scout).
    Dynamic,
}

/// The Scout's controller with its fixed-size buffers.
struct Fixed {
    controller: Box<dyn Controller>,
    state: State,
    reference: Reference,
    out: StepOutput,
}

enum Inner {
    Fixed(Box<Fixed>),
    Dynamic(Box<dyn Controller<Dyn, DynStepOutput>>),
}

/// A controller of any layout: OSMC or SDRE, at fixed sizes on the Scout and
/// dynamic sizes on any other robot, stepped with dynamic-size state,
/// reference and output.
pub struct AnyLayout {
    inner: Inner,
    layout: Layout,
}

impl std::fmt::Debug for AnyLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnyLayout")
            .field("name", &self.name())
            .field("fixed_size", &self.is_fixed_size())
            .field("layout", &self.layout)
            .finish()
    }
}

impl AnyLayout {
    /// The `law` for the nominal `robot` with `settings` sized for its
    /// layout; fixed sizes when the layout is the Scout's.
    pub fn new(law: Law, robot: Robot, settings: &DynSettings) -> Result<AnyLayout, ControlError> {
        Self::with_sizes(law, robot, settings, Sizes::FromLayout)
    }

    /// [`AnyLayout::new`] with the implementation chosen by `sizes`.
    pub fn with_sizes(
        law: Law,
        robot: Robot,
        settings: &DynSettings,
        sizes: Sizes,
    ) -> Result<AnyLayout, ControlError> {
        let layout = robot.layout();
        settings.validate_for(&layout)?;
        let inner = if layout.is_scout() && sizes == Sizes::FromLayout {
            let s = scout_settings(settings)?;
            let controller: Box<dyn Controller> = match law {
                Law::Osmc => Box::new(Osmc::new(robot, &s)?),
                Law::Sdre => Box::new(Sdre::new(robot, &s)?),
            };
            Inner::Fixed(Box::new(Fixed {
                controller,
                state: State::default(),
                reference: Reference::default(),
                out: StepOutput::default(),
            }))
        } else {
            Inner::Dynamic(match law {
                Law::Osmc => Box::new(DynOsmc::new(robot, settings)?),
                Law::Sdre => Box::new(DynSdre::new(robot, settings)?),
            })
        };
        Ok(AnyLayout { inner, layout })
    }

    /// True when the Scout's fixed-size controller runs.
    pub fn is_fixed_size(&self) -> bool {
        matches!(self.inner, Inner::Fixed(_))
    }

    /// The robot's layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// An output sized for this controller's layout.
    pub fn output(&self) -> DynStepOutput {
        DynStepOutput::new(&self.layout)
    }

    fn run(
        &mut self,
        t: f64,
        state: &DynState,
        reference: &DynReference,
        out: &mut DynStepOutput,
        hold: bool,
    ) -> Result<(), ControlError> {
        match &mut self.inner {
            Inner::Dynamic(c) => {
                if hold {
                    c.step_holding_gain(t, state, reference, out)
                } else {
                    c.step(t, state, reference, out)
                }
            }
            Inner::Fixed(f) => {
                copy("state.q", &mut f.state.q, &state.q)?;
                copy("state.qd", &mut f.state.qd, &state.qd)?;
                let r = &mut f.reference;
                copy("reference.q", &mut r.q, &reference.q)?;
                copy("reference.qd", &mut r.qd, &reference.qd)?;
                copy("reference.qdd", &mut r.qdd, &reference.qdd)?;
                r.object_acceleration = reference.object_acceleration;
                r.object_position = reference.object_position;
                r.grip_forces = reference.grip_forces;
                check_len("output torque", DOF, out.torque.len())?;
                check_len("output torque", DOF, out.torque_unclipped.len())?;
                check_len("output s", DOF, out.s.len())?;
                check_len("output arms", ARMS, out.load_share.len())?;
                check_len("output arms", ARMS, out.load_force.len())?;
                if hold {
                    f.controller
                        .step_holding_gain(t, &f.state, &f.reference, &mut f.out)?;
                } else {
                    f.controller.step(t, &f.state, &f.reference, &mut f.out)?;
                }
                let o = &f.out;
                out.torque.copy_from(&o.torque);
                out.torque_unclipped.copy_from(&o.torque_unclipped);
                out.s.copy_from(&o.s);
                out.clipped = u64::from(o.clipped);
                out.load_share.copy_from_slice(&o.load_share);
                out.load_force.copy_from_slice(&o.load_force);
                Ok(())
            }
        }
    }
}

impl Controller<Dyn, DynStepOutput> for AnyLayout {
    fn name(&self) -> &'static str {
        match &self.inner {
            Inner::Fixed(f) => f.controller.name(),
            Inner::Dynamic(c) => c.name(),
        }
    }

    fn step(
        &mut self,
        t: f64,
        state: &DynState,
        reference: &DynReference,
        out: &mut DynStepOutput,
    ) -> Result<(), ControlError> {
        self.run(t, state, reference, out, false)
    }

    fn step_holding_gain(
        &mut self,
        t: f64,
        state: &DynState,
        reference: &DynReference,
        out: &mut DynStepOutput,
    ) -> Result<(), ControlError> {
        self.run(t, state, reference, out, true)
    }

    fn reset(&mut self) {
        match &mut self.inner {
            Inner::Fixed(f) => {
                f.controller.reset();
                f.out = StepOutput::default();
            }
            Inner::Dynamic(c) => c.reset(),
        }
    }
}

fn copy(name: &'static str, to: &mut Joints, from: &DVector<f64>) -> Result<(), ControlError> {
    check_len(name, DOF, from.len())?;
    to.copy_from(from);
    Ok(())
}

fn fixed<const R: usize, const C: usize>(
    name: &'static str,
    m: &DMatrix<f64>,
) -> Result<SMatrix<f64, R, C>, ControlError> {
    check_len(name, R, m.nrows())?;
    check_len(name, C, m.ncols())?;
    Ok(SMatrix::from_column_slice(m.as_slice()))
}

fn joints(name: &'static str, v: &DVector<f64>) -> Result<Joints, ControlError> {
    check_len(name, DOF, v.len())?;
    Ok(Joints::from_column_slice(v.as_slice()))
}

/// Dynamic-size settings of the Scout's layout as the fixed-size
/// controllers' settings (the inverse of `DynSettings::from(&Settings)`).
pub(crate) fn scout_settings(s: &DynSettings) -> Result<Settings, ControlError> {
    check_len("load weights", ARMS, s.load_weights.len())?;
    let load_weights: [Matrix3<f64>; ARMS] = [
        fixed("load weight", &s.load_weights[0])?,
        fixed("load weight", &s.load_weights[1])?,
    ];
    let gain = match &s.gain {
        GainSourceOf::Exact => GainSource::Exact,
        GainSourceOf::Frozen => GainSource::Frozen,
        GainSourceOf::Psa { max_order, form } => GainSource::Psa {
            max_order: *max_order,
            form: match form {
                PsaFormOf::General => PsaForm::General,
                PsaFormOf::Series { from, to } => PsaForm::Series {
                    from: joints("PSA series from", from)?,
                    to: joints("PSA series to", to)?,
                },
            },
        },
    };
    Ok(Settings {
        R: fixed::<DOF, DOF>("R", &s.R)?,
        Q: fixed::<STATES, STATES>("Q", &s.Q)?,
        load_weights,
        gain,
        horizon: s.horizon,
        design: s.design,
        switching: s.switching,
        eta: joints("eta", &s.eta)?,
        uncertainty: UncertaintyBounds {
            inertia: s.uncertainty.inertia,
            friction: s.uncertainty.friction,
            payload: s.uncertainty.payload,
            disturbance: joints("uncertainty disturbance", &s.uncertainty.disturbance)?,
        },
        payload_mass: s.payload_mass,
        load_split: s.load_split,
        sdre_baseline: s.sdre_baseline,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scout_settings_round_trip() {
        let s = Settings {
            payload_mass: 0.3,
            eta: Joints::from_fn(|j, _| 0.1 + j as f64),
            ..Settings::default()
        };
        assert_eq!(scout_settings(&DynSettings::from(&s)), Ok(s));
    }

    #[test]
    fn the_layout_chooses_the_sizes() {
        let scout = Robot::scout();
        let settings = DynSettings::for_layout(&scout.layout());
        let c = AnyLayout::new(Law::Osmc, scout.clone(), &settings).expect("osmc");
        assert!(c.is_fixed_size());
        assert_eq!(c.name(), "osmc");
        let c = AnyLayout::with_sizes(Law::Sdre, scout, &settings, Sizes::Dynamic).expect("sdre");
        assert!(!c.is_fixed_size());
        assert_eq!(c.name(), "sdre");
    }
}
