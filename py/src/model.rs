//! The robot model (crate `scout-dyn`): the embedded Scout or a user URDF.

use std::sync::Mutex;

use nalgebra::{DMatrix, DVector, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use scout_dyn::{Data, Elbow, Robot as RsRobot};

use crate::convert::{dmat, to_py2, vec1, vector, ArrayIn};
use crate::errors::{err, model_err, Kind};

type Py1<'py> = Bound<'py, PyArray1<f64>>;
type Py2<'py> = Bound<'py, PyArray2<f64>>;

/// End effector by index or link name.
#[derive(FromPyObject)]
pub(crate) enum EndEffector {
    /// Index in the model's end-effector order (a negative one is refused
    /// with a `ModelError`, not a `TypeError`).
    Index(i64),
    /// Link name.
    Name(String),
}

/// A robot: a kinematic tree of moving joints on one fixed base, one chain
/// per end effector, the other joints locked.
#[pyclass(module = "cooparm._core", name = "Robot", frozen)]
pub(crate) struct Robot {
    robot: RsRobot,
    /// Workspace reused by the one-call evaluations ([`Robot::terms`]).
    data: Mutex<Data>,
}

impl Robot {
    /// The Rust model.
    pub(crate) fn model(&self) -> &RsRobot {
        &self.robot
    }

    pub(crate) fn wrap(robot: RsRobot) -> Self {
        let data = Mutex::new(robot.data());
        Self { robot, data }
    }

    fn build(
        text: &str,
        end_effectors: &[String],
        locked: &std::collections::BTreeMap<String, Option<f64>>,
    ) -> PyResult<Self> {
        let ee: Vec<&str> = end_effectors.iter().map(String::as_str).collect();
        let locks: Vec<scout_dyn::JointLock> = locked
            .iter()
            .map(|(joint, value)| scout_dyn::JointLock {
                joint,
                value: *value,
            })
            .collect();
        let options = scout_dyn::UrdfOptions {
            end_effectors: &ee,
            locked: &locks,
        };
        Ok(Self::wrap(
            RsRobot::from_urdf_with(text, &options).map_err(model_err)?,
        ))
    }

    fn ee(&self, ee: &EndEffector) -> PyResult<usize> {
        let chains = &self.robot.chains;
        match ee {
            EndEffector::Index(i) => usize::try_from(*i)
                .ok()
                .filter(|i| *i < chains.len())
                .ok_or_else(|| {
                    err(
                        Kind::Model,
                        format!(
                            "end effector {i} requested: pass an index 0..{} or a link name",
                            chains.len()
                        ),
                    )
                }),
            EndEffector::Name(n) => {
                chains
                    .iter()
                    .position(|c| &c.end_effector == n)
                    .ok_or_else(|| {
                        let names: Vec<&str> =
                            chains.iter().map(|c| c.end_effector.as_str()).collect();
                        err(
                            Kind::Model,
                            format!("no end effector '{n}'; the model has {names:?}"),
                        )
                    })
            }
        }
    }

    fn q(&self, name: &str, a: &ArrayIn<'_>) -> PyResult<Vec<f64>> {
        vector(name, a, self.robot.dof())
    }

    /// Runs `f` with the workspace updated at `(q, qd)`.
    fn with_data<T>(
        &self,
        q: &[f64],
        qd: &[f64],
        f: impl FnOnce(&RsRobot, &mut Data) -> Result<T, scout_dyn::ModelError>,
    ) -> PyResult<T> {
        let mut fresh;
        let mut guard = self.data.try_lock();
        let data: &mut Data = match guard.as_deref_mut() {
            Ok(d) => d,
            Err(_) => {
                fresh = self.robot.data();
                &mut fresh
            }
        };
        self.robot.update(data, q, qd).map_err(model_err)?;
        f(&self.robot, data).map_err(model_err)
    }
}

fn vec_out<'py>(py: Python<'py>, v: &DVector<f64>) -> Py1<'py> {
    vec1(py, v.as_slice())
}

#[pymethods]
impl Robot {
    /// The embedded Scout (two 3-DOF arms, Tables I-III).
    #[staticmethod]
    fn scout() -> Self {
        Self::wrap(RsRobot::scout())
    }

    /// From URDF text (a string starting with `<`) or a file path; `None`
    /// or empty `end_effectors` means every leaf link. `locked` maps joint
    /// names to the position to hold them at (`None`: 0 clamped into the
    /// limits); joints on no chain are locked anyway.
    #[staticmethod]
    #[pyo3(signature = (text_or_path, end_effectors = None, locked = None))]
    fn from_urdf(
        text_or_path: &Bound<'_, PyAny>,
        end_effectors: Option<Vec<String>>,
        locked: Option<std::collections::BTreeMap<String, Option<f64>>>,
    ) -> PyResult<Self> {
        let ee = end_effectors.unwrap_or_default();
        let locked = locked.unwrap_or_default();
        if let Ok(text) = text_or_path.extract::<String>() {
            if text.trim_start().starts_with('<') {
                return Self::build(&text, &ee, &locked);
            }
        }
        let path: std::path::PathBuf = text_or_path.extract()?;
        let text = scout_dyn::read_urdf_file(&path).map_err(model_err)?;
        Self::build(&text, &ee, &locked)
    }

    /// From URDF text; an empty `end_effectors` means every leaf link.
    #[staticmethod]
    #[pyo3(signature = (text, end_effectors = Vec::new(), locked = None))]
    fn from_urdf_str(
        text: &str,
        end_effectors: Vec<String>,
        locked: Option<std::collections::BTreeMap<String, Option<f64>>>,
    ) -> PyResult<Self> {
        Self::build(text, &end_effectors, &locked.unwrap_or_default())
    }

    /// From a URDF file; an empty `end_effectors` means every leaf link.
    #[staticmethod]
    #[pyo3(signature = (path, end_effectors = Vec::new(), locked = None))]
    fn from_urdf_file(
        path: std::path::PathBuf,
        end_effectors: Vec<String>,
        locked: Option<std::collections::BTreeMap<String, Option<f64>>>,
    ) -> PyResult<Self> {
        let text = scout_dyn::read_urdf_file(&path).map_err(model_err)?;
        Self::build(&text, &end_effectors, &locked.unwrap_or_default())
    }

    /// The joints held fixed: `(name, URDF type, value, reason)` with reason
    /// `"off_chains"`, `"named"` or `"mimic"`, in URDF order.
    #[getter]
    fn locked_joints(&self) -> Vec<(String, String, f64, &'static str)> {
        self.robot
            .locked
            .iter()
            .map(|l| {
                let reason = match l.reason {
                    scout_dyn::LockReason::OffChains => "off_chains",
                    scout_dyn::LockReason::Named => "named",
                    scout_dyn::LockReason::Mimic => "mimic",
                };
                (l.joint.clone(), l.kind.clone(), l.value, reason)
            })
            .collect()
    }

    /// For each end effector, the indices in `q` of the joints it depends
    /// on, base to tip (a joint shared by two arms is in both).
    #[getter]
    fn chain_joints(&self) -> Vec<Vec<usize>> {
        self.robot.chains.iter().map(|c| c.joints.clone()).collect()
    }

    /// Links whose inertia was accepted within the rounding tolerance:
    /// `(link, principal moments ascending)`.
    #[getter]
    fn inertia_notes(&self) -> Vec<(String, [f64; 3])> {
        self.robot
            .inertia_notes
            .iter()
            .map(|n| (n.link.clone(), n.moments))
            .collect()
    }

    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    #[getter]
    fn name(&self) -> String {
        self.robot.name.clone()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot
            .joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    #[getter]
    fn end_effectors(&self) -> Vec<String> {
        self.robot
            .chains
            .iter()
            .map(|c| c.end_effector.clone())
            .collect()
    }

    #[getter]
    fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }

    #[getter]
    fn gravity_vector<'py>(&self, py: Python<'py>) -> Py1<'py> {
        vec1(py, self.robot.gravity.as_slice())
    }

    /// Joint limits `(lower, upper)` (rad or m).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> (Py1<'py>, Py1<'py>) {
        let lo: Vec<f64> = self.robot.bodies.iter().map(|b| b.lower).collect();
        let hi: Vec<f64> = self.robot.bodies.iter().map(|b| b.upper).collect();
        (vec1(py, &lo), vec1(py, &hi))
    }

    /// Friction of eq (41) per joint: `(viscous, dynamic, static,
    /// stribeck_velocity)`, each (n,).
    #[getter]
    fn friction_parameters<'py>(
        &self,
        py: Python<'py>,
    ) -> (Py1<'py>, Py1<'py>, Py1<'py>, Py1<'py>) {
        let f = &self.robot.friction;
        let col = |g: &dyn Fn(&scout_dyn::Friction) -> f64| {
            vec1(py, &f.iter().map(g).collect::<Vec<f64>>())
        };
        (
            col(&|f| f.viscous),
            col(&|f| f.dynamic),
            col(&|f| f.static_),
            col(&|f| f.stribeck_velocity),
        )
    }

    /// The motors of eq (52): `(stall_torque, no_load_speed)`, each (n,).
    #[getter]
    fn motor_envelope<'py>(&self, py: Python<'py>) -> (Py1<'py>, Py1<'py>) {
        let a = &self.robot.actuators;
        let stall: Vec<f64> = a.iter().map(|a| a.stall_torque).collect();
        let speed: Vec<f64> = a.iter().map(|a| a.no_load_speed).collect();
        (vec1(py, &stall), vec1(py, &speed))
    }

    fn mass_matrix<'py>(&self, py: Python<'py>, q: ArrayIn<'py>) -> PyResult<Py2<'py>> {
        let q = self.q("q", &q)?;
        Ok(dmat(py, &self.robot.mass_matrix(&q).map_err(model_err)?))
    }

    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
    ) -> PyResult<Py2<'py>> {
        let (q, qd) = (self.q("q", &q)?, self.q("qd", &qd)?);
        Ok(dmat(
            py,
            &self.robot.coriolis_matrix(&q, &qd).map_err(model_err)?,
        ))
    }

    fn gravity<'py>(&self, py: Python<'py>, q: ArrayIn<'py>) -> PyResult<Py1<'py>> {
        let q = self.q("q", &q)?;
        Ok(vec_out(
            py,
            &self.robot.gravity_torque(&q).map_err(model_err)?,
        ))
    }

    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        qdd: ArrayIn<'py>,
    ) -> PyResult<Py1<'py>> {
        let (q, qd, qdd) = (self.q("q", &q)?, self.q("qd", &qd)?, self.q("qdd", &qdd)?);
        Ok(vec_out(
            py,
            &self.robot.rnea(&q, &qd, &qdd).map_err(model_err)?,
        ))
    }

    /// `(M, C, G)` from one kinematics pass.
    fn terms<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
    ) -> PyResult<(Py2<'py>, Py2<'py>, Py1<'py>)> {
        let (q, qd) = (self.q("q", &q)?, self.q("qd", &qd)?);
        let n = self.robot.dof();
        let (m, c, g) = self.with_data(&q, &qd, |r, d| {
            let mut m = DMatrix::zeros(n, n);
            let mut c = DMatrix::zeros(n, n);
            let mut g = DVector::zeros(n);
            r.mass_matrix_into(d, &mut m)?;
            r.coriolis_matrix_into(d, &mut c)?;
            r.gravity_into(d, &mut g)?;
            Ok((m, c, g))
        })?;
        Ok((dmat(py, &m), dmat(py, &c), vec_out(py, &g)))
    }

    /// World pose `(p, R)` of an end effector.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        ee: EndEffector,
    ) -> PyResult<(Py1<'py>, Py2<'py>)> {
        let q = self.q("q", &q)?;
        let ee = self.ee(&ee)?;
        let t = self.robot.forward_kinematics(&q, ee).map_err(model_err)?;
        Ok((
            vec1(py, t.translation.as_slice()),
            to_py2(py, 3, 3, |i, j| t.rotation[(i, j)]),
        ))
    }

    /// Geometric Jacobian, 6 x n, linear rows first.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        ee: EndEffector,
    ) -> PyResult<Py2<'py>> {
        let q = self.q("q", &q)?;
        let ee = self.ee(&ee)?;
        Ok(dmat(py, &self.robot.jacobian(&q, ee).map_err(model_err)?))
    }

    /// Position Jacobian, 3 x n.
    fn position_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        ee: EndEffector,
    ) -> PyResult<Py2<'py>> {
        let q = self.q("q", &q)?;
        let ee = self.ee(&ee)?;
        let j = self.robot.position_jacobian(&q, ee).map_err(model_err)?;
        Ok(to_py2(py, 3, j.ncols(), |r, c| j[(r, c)]))
    }

    /// `J_dot q_dot` (6, linear first).
    fn jacobian_dot_qd<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        ee: EndEffector,
    ) -> PyResult<Py1<'py>> {
        let (q, qd) = (self.q("q", &q)?, self.q("qd", &qd)?);
        let ee = self.ee(&ee)?;
        let v = self.robot.jacobian_dot_qd(&q, &qd, ee).map_err(model_err)?;
        Ok(vec1(py, v.as_slice()))
    }

    /// Friction torque `b(q_dot)` of eq (41).
    fn friction<'py>(&self, py: Python<'py>, qd: ArrayIn<'py>) -> PyResult<Py1<'py>> {
        let qd = self.q("qd", &qd)?;
        Ok(vec_out(
            py,
            &self.robot.friction_torque(&qd).map_err(model_err)?,
        ))
    }

    /// SDC matrices `(A, B)` of eqs (48)-(50).
    fn sdc<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
    ) -> PyResult<(Py2<'py>, Py2<'py>)> {
        let (q, qd) = (self.q("q", &q)?, self.q("qd", &qd)?);
        let (a, b) = self.robot.sdc(&q, &qd).map_err(model_err)?;
        Ok((dmat(py, &a), dmat(py, &b)))
    }

    /// Torques clipped to the actuator envelope of eq (52): `(tau, mask)`.
    fn clip_torques<'py>(
        &self,
        py: Python<'py>,
        tau: ArrayIn<'py>,
        qd: ArrayIn<'py>,
    ) -> PyResult<(Py1<'py>, u64)> {
        let (mut tau, qd) = (self.q("tau", &tau)?, self.q("qd", &qd)?);
        let mask = self.robot.clip_torques(&mut tau, &qd).map_err(model_err)?;
        Ok((vec1(py, &tau), mask))
    }

    /// Joint angles of one arm reaching `target` (3,), world frame.
    #[pyo3(signature = (ee, target, elbow = "down", seed = None))]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        ee: EndEffector,
        target: ArrayIn<'py>,
        elbow: &str,
        seed: Option<ArrayIn<'py>>,
    ) -> PyResult<Py1<'py>> {
        let ee = self.ee(&ee)?;
        let t = vector("target", &target, 3)?;
        let elbow = match elbow {
            "up" => Elbow::Up,
            "down" => Elbow::Down,
            other => {
                return Err(err(
                    Kind::InvalidInput,
                    format!("elbow must be 'up' or 'down' (got '{other}')"),
                ))
            }
        };
        let dof = self.robot.chains[ee].dof();
        let seed = seed.map(|s| vector("seed", &s, dof)).transpose()?;
        let sol = self
            .robot
            .inverse_kinematics(ee, &Vector3::new(t[0], t[1], t[2]), elbow, seed.as_deref())
            .map_err(model_err)?;
        Ok(vec1(py, &sol.q))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, end_effectors={:?})",
            self.robot.name,
            self.robot.dof(),
            self.end_effectors()
        )
    }
}
