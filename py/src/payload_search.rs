//! `cooparm.PayloadSearch`: which payloads the DLCC search tries and in what
//! order ([`dlcc::payload_search`]), for a plant outside Rust (the MuJoCo
//! search runs its trials). The same code walks the Rust search's grid.

use ::dlcc::payload_search::PayloadSearch as Walk;
use ::dlcc::scenario::Scenario;
use pyo3::prelude::*;

use crate::errors::{dlcc_err, err, Kind};
use crate::sim::config;

/// The DLCC search's payload grid of a configuration (`[dlcc]
/// start_payload`, `step`, `refinement`, `max_payload`).
#[pyclass(module = "cooparm._core", name = "PayloadSearch", subclass)]
pub(crate) struct PayloadSearch {
    walk: Walk,
    round: Vec<u64>,
}

fn kg(grams: u64) -> f64 {
    grams as f64 / 1000.0
}

#[pymethods]
impl PayloadSearch {
    #[new]
    #[pyo3(signature = (toml = None, json = None, path = None, width = 1))]
    fn new(
        toml: Option<&str>,
        json: Option<&str>,
        path: Option<&str>,
        width: usize,
    ) -> PyResult<Self> {
        let config = config(toml, json, path)?;
        let scenario = Scenario::new(&config).map_err(dlcc_err)?;
        let walk = Walk::new(&scenario.search_grid(), width).map_err(dlcc_err)?;
        let round = walk.round();
        Ok(Self { walk, round })
    }

    /// The payloads (kg, ascending) of the next round; empty when the
    /// search is over.
    fn round(&self) -> Vec<f64> {
        self.round.iter().copied().map(kg).collect()
    }

    /// Reports the verdicts of the round's trials (`True`: passed), in its
    /// order; returns how many count (up to the first failure).
    fn report(&mut self, passed: Vec<bool>) -> PyResult<usize> {
        if passed.len() != self.round.len() {
            return Err(err(
                Kind::Shape,
                format!(
                    "report {} verdicts, one per payload of the round (got {})",
                    self.round.len(),
                    passed.len()
                ),
            ));
        }
        let used = self.walk.report(&self.round, &passed);
        self.round = self.walk.round();
        Ok(used)
    }

    /// True when no trial is left.
    #[getter]
    fn done(&self) -> bool {
        self.walk.is_done()
    }

    /// The largest payload that passed (kg), the DLCC once done; `None` if
    /// none did.
    #[getter]
    fn last_pass(&self) -> Option<f64> {
        self.walk.last_pass().map(kg)
    }

    /// The smallest payload that failed (kg); `None` if none did.
    #[getter]
    fn first_fail(&self) -> Option<f64> {
        self.walk.first_fail().map(kg)
    }
}
