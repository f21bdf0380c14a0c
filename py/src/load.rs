//! The payload of eq (40) and its optimal split between the arms, eqs
//! (43)-(46) (crate `scout-dyn`): `cooparm.Payload`, `cooparm.LoadDistribution`.

use std::sync::Mutex;

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use scout_dyn::{Balance, Data, LoadDistribution as RsLoad, Payload as RsPayload, Share};

use crate::convert::{dmat, fixed, square, vec1, vector, ArrayIn};
use crate::errors::{err, model_err, Kind};
use crate::model::Robot;

type Py1<'py> = Bound<'py, PyArray1<f64>>;

fn vec3(name: &str, a: Option<ArrayIn<'_>>) -> PyResult<Vector3<f64>> {
    Ok(match a {
        Some(a) => Vector3::from(fixed::<3>(name, &a)?),
        None => Vector3::zeros(),
    })
}

/// A rigid payload held by the end effectors (eq 40): mass (kg) and
/// rotational inertia about its centre, world axes (kg m^2; zero for the
/// paper's point load).
#[pyclass(module = "cooparm._core", name = "Payload", frozen)]
pub(crate) struct Payload {
    payload: RsPayload,
}

#[pymethods]
impl Payload {
    #[new]
    #[pyo3(signature = (mass, inertia = None))]
    fn new(mass: f64, inertia: Option<ArrayIn<'_>>) -> PyResult<Self> {
        let i = match inertia {
            Some(a) => {
                let m = square("inertia", &a, Some(3))?;
                Matrix3::from_fn(|r, c| m[(r, c)])
            }
            None => Matrix3::zeros(),
        };
        let payload = RsPayload::new(mass, i).map_err(model_err)?;
        Ok(Self { payload })
    }

    /// Mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.payload.mass
    }

    /// Rotational inertia about the centre, world axes (kg m^2), (3, 3).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let i = &self.payload.inertia;
        dmat(py, &DMatrix::from_fn(3, 3, |r, c| i[(r, c)]))
    }

    /// Eq (40): the wrench `[force; moment about the centre]` (6,) the
    /// object exerts on the arms for its acceleration `a` (3,), angular
    /// velocity `w` and angular acceleration `w_dot` (default zero), under
    /// `gravity` (3,; default `(0, 0, -cooparm.GRAVITY)`).
    #[pyo3(signature = (a, w = None, w_dot = None, gravity = None))]
    fn wrench_on_arms<'py>(
        &self,
        py: Python<'py>,
        a: ArrayIn<'py>,
        w: Option<ArrayIn<'py>>,
        w_dot: Option<ArrayIn<'py>>,
        gravity: Option<ArrayIn<'py>>,
    ) -> PyResult<Py1<'py>> {
        let a = Vector3::from(fixed::<3>("a", &a)?);
        let g = match gravity {
            Some(g) => Vector3::from(fixed::<3>("gravity", &g)?),
            None => Vector3::new(0.0, 0.0, -scout_dyn::GRAVITY),
        };
        let f = self
            .payload
            .wrench_on_arms(&g, &a, &vec3("w", w)?, &vec3("w_dot", w_dot)?);
        Ok(vec1(py, f.as_slice()))
    }

    fn __repr__(&self) -> String {
        format!("Payload(mass={})", self.payload.mass)
    }
}

/// The optimal split of a payload's wrench between the grippers of `robot`,
/// eqs (39)-(46) (chains sharing a joint solved as one problem), with one
/// weight `Qbar_i` (d_i x d_i, symmetric positive definite) per chain;
/// `None`: identity (Table IV).
#[pyclass(module = "cooparm._core", name = "LoadDistribution", frozen)]
pub(crate) struct LoadDistribution {
    robot: scout_dyn::Robot,
    work: Mutex<(RsLoad, Data)>,
}

#[pymethods]
impl LoadDistribution {
    #[new]
    #[pyo3(signature = (robot, weights = None))]
    fn new(robot: &Robot, weights: Option<Vec<ArrayIn<'_>>>) -> PyResult<Self> {
        let robot = robot.model().clone();
        let load = match weights {
            None => RsLoad::identity(&robot),
            Some(w) => {
                let mut mats = Vec::with_capacity(w.len());
                for (i, a) in w.iter().enumerate() {
                    mats.push(square(&format!("weights[{i}]"), a, None)?);
                }
                RsLoad::new(&robot, mats).map_err(model_err)?
            }
        };
        let data = robot.data();
        Ok(Self {
            robot,
            work: Mutex::new((load, data)),
        })
    }

    /// Splits `wrench` (6,; from `Payload.wrench_on_arms`) held at
    /// `object_position` (3,) between the arms at the state `(q, qd)` with
    /// joint accelerations `qdd`. `balance`: "force" (a point load: the
    /// total force only) or "force_and_moment". Returns a dict: `force`
    /// (arms, 3) N the object exerts on each end effector, `percent`
    /// (arms,) each arm's share, `u` (dof,) the optimal actuator torques
    /// `tau - J^T f`.
    #[pyo3(signature = (q, qd, qdd, wrench, object_position, balance = "force"))]
    #[allow(clippy::too_many_arguments)]
    fn distribute<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        qdd: ArrayIn<'py>,
        wrench: ArrayIn<'py>,
        object_position: ArrayIn<'py>,
        balance: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.robot.dof();
        let (q, qd, qdd) = (
            vector("q", &q, n)?,
            vector("qd", &qd, n)?,
            vector("qdd", &qdd, n)?,
        );
        let wrench = Vector6::from(fixed::<6>("wrench", &wrench)?);
        let object = Vector3::from(fixed::<3>("object_position", &object_position)?);
        let balance = match balance {
            "force" => Balance::Force,
            "force_and_moment" => Balance::ForceAndMoment,
            other => {
                return Err(err(
                    Kind::InvalidInput,
                    format!("unknown balance '{other}': pass 'force' or 'force_and_moment'"),
                ))
            }
        };
        let arms = self.robot.chains.len();
        let mut shares = vec![
            Share {
                force: Vector3::zeros(),
                percent: 0.0,
            };
            arms
        ];
        let mut u = vec![0.0; n];
        {
            let mut guard = self
                .work
                .lock()
                .map_err(|_| err(Kind::Model, "the load distribution's workspace is poisoned"))?;
            let (load, data) = &mut *guard;
            self.robot.update(data, &q, &qd).map_err(model_err)?;
            load.distribute(
                &self.robot,
                data,
                &qdd,
                &wrench,
                &object,
                balance,
                &mut shares,
                &mut u,
            )
            .map_err(model_err)?;
        }
        let d = PyDict::new(py);
        d.set_item(
            "force",
            Array2::from_shape_fn((arms, 3), |(a, k)| shares[a].force[k]).into_pyarray(py),
        )?;
        let pct: Vec<f64> = shares.iter().map(|s| s.percent).collect();
        d.set_item("percent", vec1(py, &pct))?;
        d.set_item("u", vec1(py, &u))?;
        Ok(d)
    }
}
