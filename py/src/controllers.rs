//! The controllers as Python objects: `cooparm.Osmc` and `cooparm.Sdre`,
//! built from a configuration (the same keys and checks as the CLI's) and
//! stepped by an outside plant with `step(t, q, qd)`. The Rust step
//! ([`dlcc::stepper::Stepper::step`]) allocates nothing and runs with the
//! GIL released.

use ::dlcc::scenario::{ControllerKind, Scenario};
use ::dlcc::stepper::Stepper;
use ::dlcc::trial::TrialSample;
use nalgebra::Vector3;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use osmc::{Horizon, Joints, State, StepOutput, ARMS, DOF};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard};

use crate::convert::{fixed, fixed2, scalar, vec1, ArrayIn};
use crate::errors::{dlcc_err, err, Kind};
use crate::sim::config;

type Py1<'py> = Bound<'py, PyArray1<f64>>;

/// What a controller needs besides its stepper: the robot's envelope and
/// the labels of the gain.
struct Core {
    /// Behind a lock only to make the class `Sync`; the `&mut` methods take
    /// it without locking (`get_mut`).
    stepper: Mutex<Stepper>,
    scenario: Scenario,
    mass: f64,
    /// "osmc" or "sdre".
    name: &'static str,
    /// Measured speeds and time of the latest step (for the envelope).
    qd: Joints,
    t: f64,
    stepped: bool,
}

fn poisoned() -> PyErr {
    err(
        Kind::Simulation,
        "the controller's workspace is poisoned by an earlier failure; make a new controller",
    )
}

impl Core {
    /// The Scout's closed-form reference the stepper follows (the
    /// controllers of this module are the Scout's fixed-size ones).
    fn scout_reference(&self) -> PyResult<&::dlcc::JointReference> {
        self.scenario
            .scout_reference("cooparm.Osmc and cooparm.Sdre (the Scout's fixed-size controllers)")
            .map_err(dlcc_err)
    }

    fn stepper_mut(&mut self) -> PyResult<&mut Stepper> {
        self.stepper.get_mut().map_err(|_| poisoned())
    }

    fn stepper(&self) -> PyResult<MutexGuard<'_, Stepper>> {
        self.stepper.lock().map_err(|_| poisoned())
    }

    fn new(
        kind: ControllerKind,
        toml: Option<&str>,
        json: Option<&str>,
        path: Option<&str>,
        payload: Option<f64>,
    ) -> PyResult<Core> {
        let config = config(toml, json, path)?;
        let mass = scalar("payload", payload.unwrap_or(config.payload.mass))?;
        if mass < 0.0 {
            return Err(err(
                Kind::InvalidInput,
                format!("payload must be a mass in kg >= 0 (got {mass})"),
            ));
        }
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        let stepper = Stepper::new(&scenario, kind, mass).map_err(dlcc_err)?;
        Ok(Core {
            name: stepper.name(),
            stepper: Mutex::new(stepper),
            scenario,
            mass,
            qd: Joints::zeros(),
            t: 0.0,
            stepped: false,
        })
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        out: Option<Py1<'py>>,
        grip_forces: Option<ArrayIn<'py>>,
    ) -> PyResult<Py1<'py>> {
        let t = scalar("t", t)?;
        let q: [f64; DOF] = fixed("q", &q)?;
        let qd: [f64; DOF] = fixed("qd", &qd)?;
        let grip_forces = match &grip_forces {
            Some(f) => {
                let f: [[f64; 3]; ARMS] = fixed2("grip_forces", f)?;
                Some(f.map(Vector3::from))
            }
            None => None,
        };
        if let Some(a) = &out {
            let ok = a
                .try_readwrite()
                .map(|w| w.as_slice().map(|s| s.len() == DOF).unwrap_or(false))
                .unwrap_or(false);
            if !ok {
                return Err(err(
                    Kind::Shape,
                    format!(
                        "out must be a C-contiguous, writeable float64 array of length {DOF}, \
                         got shape {:?}",
                        a.shape()
                    ),
                ));
            }
        }
        let state = State {
            q: Joints::from(q),
            qd: Joints::from(qd),
        };
        let stepper = self.stepper_mut()?;
        let torque = py
            .detach(|| {
                stepper
                    .step_measured(t, &state, grip_forces)
                    .map(|o| o.torque)
            })
            .map_err(dlcc_err)?;
        self.qd = state.qd;
        self.t = t;
        self.stepped = true;
        match out {
            None => Ok(vec1(py, torque.as_slice())),
            Some(a) => {
                {
                    // Checked above: writeable, contiguous, of length DOF.
                    if let Ok(mut w) = a.try_readwrite() {
                        if let Ok(s) = w.as_slice_mut() {
                            s.copy_from_slice(torque.as_slice());
                        }
                    }
                }
                Ok(a)
            }
        }
    }

    /// Steps at every row of `t` (N,), `q`, `qd` (N, 6) in one call, in
    /// order, without the GIL: the torques (N, 6). The closed loop is not
    /// closed here (the states are given), so this times the Rust step
    /// without the per-call cost of Python.
    fn step_many<'py>(
        &mut self,
        py: Python<'py>,
        t: Vec<f64>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = t.len();
        let q = crate::convert::matrix("q", &q)?;
        let qd = crate::convert::matrix("qd", &qd)?;
        for (name, m) in [("q", &q), ("qd", &qd)] {
            if m.nrows() != n || m.ncols() != DOF {
                return Err(err(
                    Kind::Shape,
                    format!(
                        "{name} must have shape ({n}, {DOF}) (one row per time), got ({}, {})",
                        m.nrows(),
                        m.ncols()
                    ),
                ));
            }
        }
        crate::convert::check_finite("t", t.iter().copied())?;
        let mut out = Array2::<f64>::zeros((n, DOF));
        let stepper = self.stepper_mut()?;
        let last = py
            .detach(|| -> Result<Option<(f64, Joints)>, ::dlcc::DlccError> {
                let mut last = None;
                for (i, ti) in t.iter().enumerate() {
                    let state = State {
                        q: Joints::from_fn(|k, _| q[(i, k)]),
                        qd: Joints::from_fn(|k, _| qd[(i, k)]),
                    };
                    let o = stepper.step(*ti, &state)?;
                    for k in 0..DOF {
                        out[(i, k)] = o.torque[k];
                    }
                    last = Some((*ti, state.qd));
                }
                Ok(last)
            })
            .map_err(dlcc_err)?;
        if let Some((ti, qdi)) = last {
            self.t = ti;
            self.qd = qdi;
            self.stepped = true;
        }
        Ok(out.into_pyarray(py))
    }

    /// "finite" while OSMC's finite horizon runs, "steady" after it and for
    /// the SDRE baseline.
    fn horizon(&self) -> &'static str {
        match (self.name, self.scenario.settings.horizon) {
            ("osmc", Horizon::Finite { final_time, .. }) if self.t < final_time => "finite",
            _ => "steady",
        }
    }

    fn last(&self) -> PyResult<Option<StepResult>> {
        if !self.stepped {
            return Ok(None);
        }
        let (o, r) = {
            let s = self.stepper()?;
            (*s.output(), *s.reference_now())
        };
        let mut lo = [0.0; DOF];
        let mut hi = [0.0; DOF];
        for (j, a) in self.scenario.robot.actuators.iter().enumerate().take(DOF) {
            (lo[j], hi[j]) = a.limits(self.qd[j]);
        }
        let reference = self.scout_reference()?;
        let targets = reference.end_effector_targets(self.t.min(reference.path().duration()));
        Ok(Some(StepResult {
            t: self.t,
            out: o,
            q_des: r.q,
            qd_des: r.qd,
            torque_min: Joints::from(lo),
            torque_max: Joints::from(hi),
            ee_desired: [targets[0].p.into(), targets[1].p.into()],
            gain_source: self.scenario.config.controller.gain.name(),
            horizon: self.horizon(),
        }))
    }

    fn reference<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        let t = scalar("t", t)?;
        let reference = self.scout_reference()?;
        let mut data = reference.robot().data();
        let r = ::dlcc::stepper::reference_at(reference, t, &mut data).map_err(dlcc_err)?;
        let targets = reference.end_effector_targets(t.min(reference.path().duration()));
        let d = PyDict::new(py);
        d.set_item("q", vec1(py, r.q.as_slice()))?;
        d.set_item("qd", vec1(py, r.qd.as_slice()))?;
        d.set_item("qdd", vec1(py, r.qdd.as_slice()))?;
        d.set_item("object_position", vec1(py, r.object_position.as_slice()))?;
        d.set_item(
            "object_acceleration",
            vec1(py, r.object_acceleration.as_slice()),
        )?;
        d.set_item(
            "ee_desired",
            Array2::from_shape_fn((ARMS, 3), |(a, k)| targets[a].p[k]).into_pyarray(py),
        )?;
        Ok(d)
    }
}

/// One step's output: torques (applied and commanded), the eq-52 envelope at
/// the measured speeds, the clipping mask, the sliding variable, the load
/// split, the reference and the gain that was used.
#[pyclass(module = "cooparm._core", name = "StepResult", frozen)]
pub(crate) struct StepResult {
    t: f64,
    out: StepOutput,
    q_des: Joints,
    qd_des: Joints,
    torque_min: Joints,
    torque_max: Joints,
    ee_desired: [[f64; 3]; ARMS],
    gain_source: &'static str,
    horizon: &'static str,
}

impl StepResult {
    /// What the trial predicate sees of this step, its command held for
    /// `dt` (s), with the arms' errors `error_norm` (m).
    pub(crate) fn trial_sample<'a>(&'a self, dt: f64, error_norm: &'a [f64]) -> TrialSample<'a> {
        TrialSample {
            t: self.t,
            dt,
            error_norm,
            clipped: u64::from(self.out.clipped),
            torque_unclipped: self.out.torque_unclipped.as_slice(),
            torque_min: self.torque_min.as_slice(),
            torque_max: self.torque_max.as_slice(),
        }
    }
}

#[pymethods]
impl StepResult {
    /// Time of the step (s).
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }
    /// Applied torques, clipped to eq (52) (N m).
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.out.torque.as_slice())
    }
    /// Commanded torques before clipping (N m).
    #[getter]
    fn torque_unclipped<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.out.torque_unclipped.as_slice())
    }
    /// Lower bound of eq (52) at the measured speeds (N m).
    #[getter]
    fn torque_min<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.torque_min.as_slice())
    }
    /// Upper bound of eq (52) at the measured speeds (N m).
    #[getter]
    fn torque_max<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.torque_max.as_slice())
    }
    /// Which joints were clipped (bool, per joint).
    #[getter]
    fn clipped<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        Array1::from_shape_fn(DOF, |j| self.out.clipped & (1 << j) != 0).into_pyarray(py)
    }
    /// The clipping mask as bits (bit j: joint j clipped).
    #[getter]
    fn clipped_mask(&self) -> u8 {
        self.out.clipped
    }
    /// The sliding variable `s = B^T K x_tilde` (eq 3).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.out.s.as_slice())
    }
    /// Each arm's share of the payload (percent, eqs 43-46).
    #[getter]
    fn load_share<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, &self.out.load_share)
    }
    /// Force the payload exerts on each end effector as the controller
    /// models it (N), (2, 3).
    #[getter]
    fn load_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_fn((ARMS, 3), |(a, k)| self.out.load_force[a][k]).into_pyarray(py)
    }
    /// Desired joint angles of the step (rad).
    #[getter]
    fn q_des<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.q_des.as_slice())
    }
    /// Desired joint speeds of the step (rad/s).
    #[getter]
    fn qd_des<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.qd_des.as_slice())
    }
    /// Desired end-effector positions (m), (2, 3).
    #[getter]
    fn ee_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_fn((ARMS, 3), |(a, k)| self.ee_desired[a][k]).into_pyarray(py)
    }
    /// Where the Riccati gain came from: "exact", "psa" or "frozen"
    /// (`controller.gain`).
    #[getter]
    fn gain_source(&self) -> &'static str {
        self.gain_source
    }
    /// "finite" while OSMC's finite horizon runs (eqs 8-12), "steady" after
    /// it and for the SDRE baseline (eq 6).
    #[getter]
    fn horizon(&self) -> &'static str {
        self.horizon
    }
    fn __repr__(&self) -> String {
        format!(
            "StepResult(t={}, torque={:?}, clipped_mask={:#08b}, gain_source='{}', horizon='{}')",
            self.t,
            self.out.torque.as_slice(),
            self.out.clipped,
            self.gain_source,
            self.horizon
        )
    }
}

/// The two controller classes share everything but their kind.
macro_rules! controller_class {
    ($rust:ident, $py:literal, $kind:expr, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "cooparm._core", name = $py, subclass)]
        pub(crate) struct $rust {
            core: Core,
        }

        #[pymethods]
        impl $rust {
            #[new]
            #[pyo3(signature = (toml = None, json = None, path = None, payload = None))]
            fn new(
                toml: Option<&str>,
                json: Option<&str>,
                path: Option<&str>,
                payload: Option<f64>,
            ) -> PyResult<Self> {
                Ok(Self {
                    core: Core::new($kind, toml, json, path, payload)?,
                })
            }

            /// Torques (6,) at time `t` for the measured `q`, `qd` (6,);
            /// written into `out` (float64, length 6) when given.
            /// `grip_forces` (2, 3): the forces the payload exerts on the
            /// grippers as measured (N, world, right then left), compensated
            /// by the load feed-forward instead of the modelled split.
            #[pyo3(signature = (t, q, qd, out = None, grip_forces = None))]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                q: ArrayIn<'py>,
                qd: ArrayIn<'py>,
                out: Option<Py1<'py>>,
                grip_forces: Option<ArrayIn<'py>>,
            ) -> PyResult<Py1<'py>> {
                self.core.step(py, t, q, qd, out, grip_forces)
            }

            /// Torques (N, 6) for the rows of `t` (N,), `q`, `qd` (N, 6),
            /// stepped in order in one call without the GIL.
            fn step_many<'py>(
                &mut self,
                py: Python<'py>,
                t: Vec<f64>,
                q: ArrayIn<'py>,
                qd: ArrayIn<'py>,
            ) -> PyResult<Bound<'py, PyArray2<f64>>> {
                self.core.step_many(py, t, q, qd)
            }

            /// The latest step's result, `None` before the first step.
            #[getter]
            fn last(&self) -> PyResult<Option<StepResult>> {
                self.core.last()
            }

            /// Forgets the warm starts and the gain history.
            fn reset(&mut self) -> PyResult<()> {
                self.core.stepper_mut()?.reset();
                self.core.stepped = false;
                Ok(())
            }

            /// The reference at `t`: `q`, `qd`, `qdd`, `object_position`,
            /// `object_acceleration`, `ee_desired` (2, 3).
            fn reference<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
                self.core.reference(py, t)
            }

            /// The payload mass the controller assumes (kg).
            #[getter]
            fn payload(&self) -> f64 {
                self.core.mass
            }

            /// "osmc" or "sdre".
            #[getter]
            fn name(&self) -> &'static str {
                self.core.name
            }

            /// The nominal robot model the controller uses.
            #[getter]
            fn robot(&self) -> crate::model::Robot {
                crate::model::Robot::wrap(self.core.scenario.robot.clone())
            }

            /// The URDF text of the robot (`robot.urdf`, or the embedded Scout).
            #[getter]
            fn urdf(&self) -> String {
                self.core.scenario.urdf.clone()
            }

            /// The validated configuration as JSON text (every key filled in).
            #[getter]
            fn config_json(&self) -> PyResult<String> {
                serde_json::to_string(&self.core.scenario.config).map_err(|e| {
                    err(
                        Kind::Config,
                        format!("cannot serialise the configuration: {e}"),
                    )
                })
            }

            /// The path's duration (s).
            #[getter]
            fn duration(&self) -> f64 {
                self.core.scenario.motion.path().duration()
            }

            /// Joint names in the order of `q`.
            #[getter]
            fn joint_names(&self) -> Vec<String> {
                self.core
                    .scenario
                    .robot
                    .joint_names()
                    .iter()
                    .map(|s| s.to_string())
                    .collect()
            }

            fn __repr__(&self) -> String {
                format!(
                    "{}(payload={}, gain='{}')",
                    $py,
                    self.core.mass,
                    self.core.scenario.config.controller.gain.name()
                )
            }
        }
    };
}

controller_class!(
    Osmc,
    "Osmc",
    ControllerKind::Osmc,
    "Optimal sliding mode control (eqs 3, 13-31) of the configured scenario."
);
controller_class!(
    Sdre,
    "Sdre",
    ControllerKind::Sdre,
    "The SDRE baseline controller of the configured scenario."
);
