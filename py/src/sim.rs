//! The scenario of the paper (crate `dlcc`): configuration, one simulation,
//! the DLCC search, the physical limit. Long calls release the GIL.

use ::dlcc::names::Named;
use ::dlcc::scenario::{ControllerKind, Scenario};
use ::dlcc::simulate::{Outcome, TimingKind};
use ::dlcc::{Config, StepRecord};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{dlcc_err, err, Kind};

/// The configuration from TOML text, a JSON object (a Python dict, same keys
/// as the TOML), or a file; the default when all are `None`. Every route goes
/// through [`Config::from_toml_str`] or [`Config::load`], so keys are checked
/// the same way as by the CLI.
pub(crate) fn config(
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
) -> PyResult<Config> {
    match (toml, json, path) {
        (Some(t), None, None) => Config::from_toml_str(t).map_err(dlcc_err),
        (None, Some(j), None) => {
            let value: toml::Value = serde_json::from_str(j).map_err(|e| {
                err(Kind::Config, format!("invalid configuration: {e} (values must be tables, arrays, numbers, strings or booleans; None is not allowed)"))
            })?;
            if !value.is_table() {
                return Err(err(
                    Kind::Config,
                    "invalid configuration: it must be a dict (a TOML table)",
                ));
            }
            let text = toml::to_string(&value)
                .map_err(|e| err(Kind::Config, format!("invalid configuration: {e}")))?;
            Config::from_toml_str(&text).map_err(dlcc_err)
        }
        (None, None, Some(p)) => Config::load(p).map_err(dlcc_err),
        (None, None, None) => Ok(Config::default()),
        _ => Err(err(Kind::Config, "give at most one of toml, json, path")),
    }
}

/// The default configuration (the paper's scenario) as JSON text.
#[pyfunction]
pub(crate) fn default_config_json() -> PyResult<String> {
    serde_json::to_string(&Config::default()).map_err(|e| {
        err(
            Kind::Config,
            format!("cannot serialise the default configuration: {e}"),
        )
    })
}

/// The validated configuration written as commented TOML (`cooparm config --print`).
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, path = None))]
pub(crate) fn config_toml(
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
) -> PyResult<String> {
    Ok(config(toml, json, path)?.to_toml_string())
}

/// The validated configuration as JSON text (every key filled in).
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, path = None))]
pub(crate) fn config_json(
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
) -> PyResult<String> {
    serde_json::to_string(&config(toml, json, path)?).map_err(|e| {
        err(
            Kind::Config,
            format!("cannot serialise the configuration: {e}"),
        )
    })
}

/// A name of a `dlcc` enumeration (`controller="osmc"`), parsed as the CLI
/// and the configuration file parse it.
fn named<T: Named>(name: &str) -> PyResult<T> {
    T::from_name(name).map_err(|e| err(Kind::InvalidInput, e.to_string()))
}

/// Per-step records as arrays (`t` (N,), joints (N, 6), arms (N, 2, ...)).
fn records<'py>(
    py: Python<'py>,
    r: &[StepRecord],
    (dof, arms): (usize, usize),
    d: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let n = r.len();
    let joints = |f: &dyn Fn(&StepRecord) -> &nalgebra::DVector<f64>| {
        Array2::from_shape_fn((n, dof), |(i, j)| f(&r[i])[j]).into_pyarray(py)
    };
    d.set_item(
        "t",
        Array1::from_iter(r.iter().map(|s| s.t)).into_pyarray(py),
    )?;
    d.set_item("q", joints(&|s| &s.q))?;
    d.set_item("qd", joints(&|s| &s.qd))?;
    d.set_item("q_des", joints(&|s| &s.q_des))?;
    d.set_item("qd_des", joints(&|s| &s.qd_des))?;
    d.set_item("torque", joints(&|s| &s.torque))?;
    d.set_item("torque_unclipped", joints(&|s| &s.torque_unclipped))?;
    d.set_item("torque_min", joints(&|s| &s.torque_min))?;
    d.set_item("torque_max", joints(&|s| &s.torque_max))?;
    d.set_item("s", joints(&|s| &s.s))?;
    d.set_item(
        "clipped",
        Array2::from_shape_fn((n, dof), |(i, j)| r[i].clipped & (1u64 << j) != 0).into_pyarray(py),
    )?;
    let v3 = |f: &dyn Fn(&::dlcc::ArmRecord) -> nalgebra::Vector3<f64>| {
        Array3::from_shape_fn((n, arms, 3), |(i, a, k)| f(&r[i].arms[a])[k]).into_pyarray(py)
    };
    d.set_item("ee_position", v3(&|a| a.position))?;
    d.set_item("ee_desired", v3(&|a| a.desired))?;
    d.set_item("ee_error", v3(&|a| a.error))?;
    d.set_item("load_force", v3(&|a| a.load_force))?;
    d.set_item(
        "internal_force",
        Array1::from_iter(
            r.iter()
                .map(|s| ::dlcc::internal_force_of(&s.arms).unwrap_or(f64::NAN)),
        )
        .into_pyarray(py),
    )?;
    let sc = |f: &dyn Fn(&::dlcc::ArmRecord) -> f64| {
        Array2::from_shape_fn((n, arms), |(i, a)| f(&r[i].arms[a])).into_pyarray(py)
    };
    d.set_item("ee_error_norm", sc(&|a| a.error_norm))?;
    d.set_item("load_share", sc(&|a| a.load_share))?;
    Ok(())
}

pub(crate) fn failure<'py>(
    py: Python<'py>,
    f: &Option<::dlcc::simulate::Failure>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(f) = f else { return Ok(None) };
    let d = PyDict::new(py);
    let binding = serde_json::to_value(f.binding)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    d.set_item("binding", binding)?;
    d.set_item("t", f.t)?;
    d.set_item("place", &f.place)?;
    d.set_item("message", &f.message)?;
    Ok(Some(d))
}

fn outcome<'py>(py: Python<'py>, o: &Outcome, d: &Bound<'py, PyDict>) -> PyResult<()> {
    records(py, &o.records, (o.peak_torque.len(), o.max_error.len()), d)?;
    d.set_item("failure", failure(py, &o.failure)?)?;
    d.set_item("max_error", o.max_error.to_vec())?;
    d.set_item("max_error_time", o.max_error_time)?;
    d.set_item("rms_error", o.rms_error.to_vec())?;
    d.set_item("peak_torque", o.peak_torque.as_slice().to_vec())?;
    d.set_item("peak_command", o.peak_command.as_slice().to_vec())?;
    d.set_item("saturated_time", o.saturated_time)?;
    d.set_item("first_clip", o.first_clip)?;
    d.set_item("mean_load_share", o.mean_load_share.to_vec())?;
    d.set_item("simulated_time", o.simulated_time)?;
    Ok(())
}

/// One closed-loop simulation, recorded at `output.record_rate`, as the CLI's
/// `cooparm simulate` (without the file). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, path = None, controller = "osmc", payload = None, timing_name = None))]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
    controller: &str,
    payload: Option<f64>,
    timing_name: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = config(toml, json, path)?;
    let kind: ControllerKind = named(controller)?;
    let timing_kind: Option<TimingKind> = timing_name.map(named).transpose()?;
    let mass = payload.unwrap_or(config.payload.mass);
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(err(
            Kind::InvalidInput,
            format!("payload must be a mass in kg >= 0 (got {mass})"),
        ));
    }
    let (scenario, timing, result) = py.detach(|| -> PyResult<_> {
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        let t = scenario.timing(timing_kind);
        let o = scenario
            .simulate(kind, t, mass, true, None)
            .map_err(dlcc_err)?;
        Ok((scenario, t, o))
    })?;
    let d = PyDict::new(py);
    d.set_item("controller", kind.name())?;
    d.set_item("timing", timing.name())?;
    d.set_item("design", scenario.config.controller.design.name())?;
    d.set_item("payload", mass)?;
    d.set_item("joint_names", scenario.robot.joint_names())?;
    let ees: Vec<&str> = scenario
        .robot
        .chains
        .iter()
        .map(|c| c.end_effector.as_str())
        .collect();
    d.set_item("end_effectors", ees)?;
    outcome(py, &result, &d)?;
    Ok(d)
}

/// The DLCC search of Fig. 8 for every configured controller and timing, in
/// parallel (rayon). `record`: include the time series of the last passing
/// and first failing trial. Releases the GIL.
#[pyfunction]
#[pyo3(name = "dlcc", signature = (toml = None, json = None, path = None, record = false))]
pub(crate) fn run_dlcc<'py>(
    py: Python<'py>,
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
    record: bool,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let config = config(toml, json, path)?;
    let results = py.detach(|| -> PyResult<_> {
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        scenario.dlcc(record, None, &|_| {}).map_err(dlcc_err)
    })?;
    let mut out = Vec::with_capacity(results.len());
    for r in &results {
        let d = PyDict::new(py);
        d.set_item("controller", &r.controller)?;
        d.set_item("timing", &r.timing)?;
        d.set_item("design", config.controller.design.name())?;
        d.set_item("dlcc", r.dlcc)?;
        d.set_item("reached_max", r.reached_max)?;
        d.set_item("failure", failure(py, &r.failure)?)?;
        let trials = serde_json::to_string(&r.trials).map_err(|e| {
            err(
                Kind::Simulation,
                format!("cannot serialise the trials: {e}"),
            )
        })?;
        d.set_item("trials_json", trials)?;
        for (key, trial) in [("last_pass", &r.last_pass), ("first_fail", &r.first_fail)] {
            match trial {
                Some(t) => {
                    let td = PyDict::new(py);
                    td.set_item("payload", t.payload)?;
                    outcome(py, &t.outcome, &td)?;
                    d.set_item(key, td)?;
                }
                None => d.set_item(key, py.None())?,
            }
        }
        out.push(d);
    }
    Ok(out)
}

/// The physical limit of the plant on the configured path.
#[pyfunction]
#[pyo3(signature = (toml = None, json = None, path = None))]
pub(crate) fn physical_limit<'py>(
    py: Python<'py>,
    toml: Option<&str>,
    json: Option<&str>,
    path: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = config(toml, json, path)?;
    let limit = py.detach(|| -> PyResult<_> {
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        scenario.physical_limit().map_err(dlcc_err)
    })?;
    let d = PyDict::new(py);
    d.set_item("payload", limit.payload)?;
    d.set_item("t", limit.t)?;
    d.set_item("joint", &limit.joint)?;
    d.set_item("torque", limit.torque)?;
    Ok(d)
}
