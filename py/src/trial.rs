//! `cooparm.TrialMonitor`: the trial predicate of the DLCC search
//! ([`dlcc::trial`]) for a plant outside Rust (the MuJoCo search feeds it
//! at every control instant), or over a whole recorded trace. The same code
//! judges the Rust search's trials.

use ::dlcc::scenario::Scenario;
use ::dlcc::trial::{TrialMonitor as Monitor, TrialSample, Verdict};
use osmc::{Joints, ARMS, DOF};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controllers::StepResult;
use crate::convert::{fixed, matrix, ArrayIn};
use crate::errors::{dlcc_err, err, Kind};
use crate::sim::{config, failure};

/// The DLCC trial predicate of a configuration (`[dlcc] error_tolerance`,
/// `torque_criterion`, `max_saturation_time`; the command of each control
/// instant held for `1 / simulation.control_rate`).
#[pyclass(module = "cooparm._core", name = "TrialMonitor", subclass)]
pub(crate) struct TrialMonitor {
    monitor: Monitor,
    scenario: Scenario,
    period: f64,
}

impl TrialMonitor {
    fn verdict<'py>(
        &self,
        py: Python<'py>,
        verdict: Option<Verdict>,
        sample: &TrialSample<'_>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let f = verdict.map(|v| self.monitor.failure(&v, sample, &self.scenario.robot));
        failure(py, &f)
    }
}

/// One row of a judged trace.
struct TraceRow {
    t: f64,
    error_norm: [f64; ARMS],
    clipped: u64,
    torque_unclipped: Joints,
    torque_min: Joints,
    torque_max: Joints,
}

impl TraceRow {
    fn sample(&self, dt: f64) -> TrialSample<'_> {
        TrialSample {
            t: self.t,
            dt,
            error_norm: &self.error_norm,
            clipped: self.clipped,
            torque_unclipped: self.torque_unclipped.as_slice(),
            torque_min: self.torque_min.as_slice(),
            torque_max: self.torque_max.as_slice(),
        }
    }
}

/// Rows of a (N, cols) trace, checked.
fn trace(name: &str, a: &ArrayIn<'_>, n: usize, cols: usize) -> PyResult<nalgebra::DMatrix<f64>> {
    let m = matrix(name, a)?;
    if m.shape() != (n, cols) {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must have shape ({n}, {cols}) (one row per time), got ({}, {})",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    Ok(m)
}

#[pymethods]
impl TrialMonitor {
    #[new]
    #[pyo3(signature = (toml = None, json = None, path = None))]
    fn new(toml: Option<&str>, json: Option<&str>, path: Option<&str>) -> PyResult<Self> {
        let config = config(toml, json, path)?;
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        let monitor = Monitor::new(scenario.stop_rule()).map_err(dlcc_err)?;
        Ok(Self {
            monitor,
            period: 1.0 / config.simulation.control_rate,
            scenario,
        })
    }

    /// Judges one control instant: `ee_error_norm` (2,) E(t) of each arm
    /// (m) under the controller's output `step` (its time, clipping mask
    /// and torques). Returns the failure (a dict: `binding`, `t`, `place`,
    /// `message`) or `None` when the trial goes on. Allocates nothing on
    /// the Rust side unless the trial fails.
    fn observe<'py>(
        &mut self,
        py: Python<'py>,
        ee_error_norm: ArrayIn<'py>,
        step: PyRef<'py, StepResult>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let error_norm: [f64; ARMS] = fixed("ee_error_norm", &ee_error_norm)?;
        let sample = step.trial_sample(self.period, &error_norm);
        let v = self.monitor.observe(&sample);
        self.verdict(py, v, &sample)
    }

    /// Judges a whole trace from a fresh start (the monitor's own state is
    /// left alone): `t` (N,) s, `ee_error_norm` (N, 2) m, `clipped` (N, 6)
    /// (true where a joint was clipped), `torque_unclipped`, `torque_min`,
    /// `torque_max` (N, 6) N m (for the failure's sentence). The first
    /// failure as :meth:`observe` gives it, plus `index` (its row), or
    /// `None`. Runs without the GIL.
    #[allow(clippy::too_many_arguments)]
    fn judge<'py>(
        &self,
        py: Python<'py>,
        t: Vec<f64>,
        ee_error_norm: ArrayIn<'py>,
        clipped: ArrayIn<'py>,
        torque_unclipped: ArrayIn<'py>,
        torque_min: ArrayIn<'py>,
        torque_max: ArrayIn<'py>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let n = t.len();
        crate::convert::check_finite("t", t.iter().copied())?;
        let e = trace("ee_error_norm", &ee_error_norm, n, ARMS)?;
        let c = trace("clipped", &clipped, n, DOF)?;
        let tu = trace("torque_unclipped", &torque_unclipped, n, DOF)?;
        let lo = trace("torque_min", &torque_min, n, DOF)?;
        let hi = trace("torque_max", &torque_max, n, DOF)?;
        if c.iter().any(|&v| v != 0.0 && v != 1.0) {
            return Err(err(
                Kind::InvalidInput,
                "clipped must hold booleans (0 or 1) per joint",
            ));
        }
        let mut monitor = self.monitor.clone();
        monitor.reset();
        let period = self.period;
        let found = py.detach(|| {
            (0..n).find_map(|i| {
                let row = |m: &nalgebra::DMatrix<f64>| Joints::from_fn(|j, _| m[(i, j)]);
                let r = TraceRow {
                    t: t[i],
                    error_norm: std::array::from_fn(|a| e[(i, a)]),
                    clipped: (0..DOF).fold(0u64, |m, j| m | (u64::from(c[(i, j)] != 0.0) << j)),
                    torque_unclipped: row(&tu),
                    torque_min: row(&lo),
                    torque_max: row(&hi),
                };
                monitor.observe(&r.sample(period)).map(|v| (i, v, r))
            })
        });
        let Some((i, v, row)) = found else {
            return Ok(None);
        };
        let sample = row.sample(period);
        let d = self.verdict(py, Some(v), &sample)?;
        if let Some(d) = &d {
            d.set_item("index", i)?;
        }
        Ok(d)
    }

    /// Back to the start of a trial (nothing clipped yet).
    fn reset(&mut self) {
        self.monitor.reset();
    }

    /// Total time with a clipped joint so far (s).
    #[getter]
    fn saturated_time(&self) -> f64 {
        self.monitor.saturated_time()
    }

    /// Largest admissible E(t) (m), `dlcc.error_tolerance`.
    #[getter]
    fn error_tolerance(&self) -> f64 {
        self.monitor.rule().error_tolerance
    }

    /// `dlcc.torque_criterion`: "clip", "envelope" or "saturation_time".
    #[getter]
    fn torque_criterion(&self) -> &'static str {
        self.scenario.config.dlcc.torque_criterion.name()
    }

    /// How long each control instant's command is held (s).
    #[getter]
    fn period(&self) -> f64 {
        self.period
    }

    fn __repr__(&self) -> String {
        format!(
            "TrialMonitor(error_tolerance={}, torque_criterion='{}')",
            self.error_tolerance(),
            self.torque_criterion()
        )
    }
}
