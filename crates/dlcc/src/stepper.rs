//! A controller stepped by an outside plant: the controller of a
//! [`Scenario`] with its joint reference, called with the measured state at
//! the control instants (the Python controller objects and the MuJoCo plant
//! run it this way). The reference after the path's end holds the last point
//! at rest, as in [`crate::simulate`].
//!
//! The reference on the control grid (`k / simulation.control_rate` up to the
//! path's end) and the hold after it are computed when the stepper is made,
//! so a step at a grid time or after the end allocates nothing (the path's
//! inverse kinematics does); a step at any other time evaluates the path
//! there.

use nalgebra::Vector3;
use osmc::{Controller, Joints, Reference, State, StepOutput, ARMS};
use scout_dyn::Data;

use crate::error::{ControlFailure, DlccError, Result};
use crate::path::{JointReference, ReferenceTable};
use crate::scenario::{ControllerKind, Scenario};

/// The reference at `t`: the path's, and after its end its last point with
/// zero speed and acceleration (the hold of `simulation.extra_time`).
pub fn reference_at(reference: &JointReference, t: f64, data: &mut Data) -> Result<Reference> {
    let end = reference.path().duration();
    reference.at_with(t.min(end), data).map(|mut r| {
        if t > end {
            r.qd = Joints::zeros();
            r.qdd = Joints::zeros();
            r.object_acceleration = Vector3::zeros();
        }
        r
    })
}

/// One controller, its reference and its workspace; [`Stepper::step`]
/// allocates nothing.
pub struct Stepper {
    controller: Box<dyn Controller>,
    reference: JointReference,
    table: ReferenceTable,
    /// The reference after the path's end.
    hold: Reference,
    end: f64,
    data: Data,
    out: StepOutput,
    now: Reference,
}

impl Stepper {
    /// The controller `kind` of `scenario`, assuming a payload of `mass` kg.
    pub fn new(scenario: &Scenario, kind: ControllerKind, mass: f64) -> Result<Stepper> {
        let controller = scenario.controller(kind, mass)?;
        let reference = scenario
            .scout_reference("the stepper (the Scout's fixed-size controller)")?
            .clone();
        let mut data = reference.robot().data();
        let now = reference_at(&reference, 0.0, &mut data)?;
        let end = reference.path().duration();
        let table = reference.tabulate(1.0 / scenario.config.simulation.control_rate, end)?;
        let hold = reference_at(&reference, f64::INFINITY, &mut data)?;
        Ok(Stepper {
            controller,
            reference,
            table,
            hold,
            end,
            data,
            out: StepOutput::default(),
            now,
        })
    }

    /// The torques at time `t` (s) for the measured `state`, the Riccati
    /// gain recomputed (a control instant of the sampled loop).
    pub fn step(&mut self, t: f64, state: &State) -> Result<&StepOutput> {
        self.step_measured(t, state, None)
    }

    /// [`Stepper::step`] with the forces the payload exerts on the grippers
    /// as measured (N, world, right arm then left arm): the load
    /// feed-forward compensates them instead of the modelled split of eqs
    /// (40)-(46) (`osmc::Reference::grip_forces`); `None` is the model's.
    pub fn step_measured(
        &mut self,
        t: f64,
        state: &State,
        grip_forces: Option<[Vector3<f64>; ARMS]>,
    ) -> Result<&StepOutput> {
        if !t.is_finite() {
            return Err(crate::error::invalid("t", "a finite time", t));
        }
        self.now = self.reference_of(t)?;
        self.now.grip_forces = grip_forces;
        self.controller
            .step(t, state, &self.now, &mut self.out)
            .map_err(|error| {
                DlccError::Control(Box::new(ControlFailure {
                    controller: self.controller.name(),
                    t,
                    error,
                }))
            })?;
        Ok(&self.out)
    }

    /// The reference at `t`: from the table at a grid time inside it, else
    /// evaluated.
    fn reference_of(&mut self, t: f64) -> Result<Reference> {
        if t > self.end {
            return Ok(self.hold);
        }
        let k = t / self.table.step();
        let on_grid = k >= 0.0 && (k - k.round()).abs() <= 1e-9 * k.max(1.0);
        if on_grid && (k.round() as usize) < self.table.len() {
            Ok(*self.table.get_clamped(k.round() as usize))
        } else {
            reference_at(&self.reference, t, &mut self.data)
        }
    }

    /// The output of the latest step.
    pub fn output(&self) -> &StepOutput {
        &self.out
    }

    /// The reference of the latest step.
    pub fn reference_now(&self) -> &Reference {
        &self.now
    }

    /// The joint reference.
    pub fn reference(&self) -> &JointReference {
        &self.reference
    }

    /// The controller's name ("osmc", "sdre").
    pub fn name(&self) -> &'static str {
        self.controller.name()
    }

    /// Forgets the warm starts and the gain history.
    pub fn reset(&mut self) {
        self.controller.reset();
        self.out = StepOutput::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn holds_the_last_point_at_rest_after_the_end() {
        let s = Scenario::new(&Config::default()).expect("scenario");
        let mut data = s.scout_reference("test").expect("Scout").robot().data();
        let end = s.scout_reference("test").expect("Scout").path().duration();
        let last = s
            .scout_reference("test")
            .expect("Scout")
            .at(end)
            .expect("end");
        let after = reference_at(
            s.scout_reference("test").expect("Scout"),
            end + 1.0,
            &mut data,
        )
        .expect("after");
        assert_eq!(after.q, last.q);
        assert_eq!(after.qd, Joints::zeros());
        assert_eq!(after.qdd, Joints::zeros());
    }

    #[test]
    fn the_table_gives_the_evaluated_reference_on_the_grid() {
        let s = Scenario::new(&Config::default()).expect("scenario");
        let mut st = Stepper::new(&s, ControllerKind::Sdre, 0.1).expect("stepper");
        let mut data = s.scout_reference("test").expect("Scout").robot().data();
        // Grid times as a loop makes them (k periods), then times off it.
        let period = 1.0 / s.config.simulation.control_rate;
        let grid = [0u32, 1, 1234, 5999, 6000].map(|k| f64::from(k) * period);
        for t in grid.into_iter().chain([0.0005, 6.5, 1e9]) {
            let r = reference_at(s.scout_reference("test").expect("Scout"), t, &mut data)
                .expect("reference");
            let x = State { q: r.q, qd: r.qd };
            st.step(t, &x).expect("step");
            assert_eq!(*st.reference_now(), r, "t = {t}");
        }
    }

    #[test]
    fn measured_grip_forces_reach_the_controller() {
        // The SDRE's torque changes by -J^T (f_measured - f_model) (eq 51);
        // checked here only as: the model's own forces give the model's
        // torques, other forces other torques, and the reference after the
        // step keeps the forces it was given.
        let s = Scenario::new(&Config::default()).expect("scenario");
        let mut st = Stepper::new(&s, ControllerKind::Sdre, 0.5).expect("stepper");
        let r = st.reference().at(1.0).expect("reference");
        let x = State { q: r.q, qd: r.qd };
        let model = *st.step(1.0, &x).expect("model");
        let forces = model.load_force;
        let same = *st.step_measured(1.0, &x, Some(forces)).expect("same");
        assert_eq!(st.reference_now().grip_forces, Some(forces));
        for j in 0..osmc::DOF {
            assert!((same.torque_unclipped[j] - model.torque_unclipped[j]).abs() < 1e-9);
        }
        let other = [forces[0] * 2.0, forces[1] * 2.0];
        let moved = *st.step_measured(1.0, &x, Some(other)).expect("other");
        assert!((moved.torque_unclipped - model.torque_unclipped).norm() > 1e-3);
        st.step(1.0, &x).expect("model again");
        assert_eq!(st.reference_now().grip_forces, None);
    }

    #[test]
    fn a_non_finite_time_is_an_error_naming_it() {
        let s = Scenario::new(&Config::default()).expect("scenario");
        let mut st = Stepper::new(&s, ControllerKind::Osmc, 0.1).expect("stepper");
        let x = State::default();
        let msg = st.step(f64::NAN, &x).expect_err("nan").to_string();
        assert!(msg.contains('t'), "{msg}");
    }
}
