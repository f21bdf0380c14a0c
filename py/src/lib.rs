//! # cooparm-py: the Python module `cooparm._core`
//!
//! Bindings only: numpy arrays in, `sdre` / `scout-dyn` / `dlcc` calls,
//! numpy arrays out, and each Rust error variant mapped onto the Python
//! exception tree of [`errors`]. No logic lives here; the pure-Python layer
//! (`python/cooparm/__init__.py`) adds config conversion and the MCAP reader.
//! Every input is checked for shape and finiteness before a core call, and
//! nothing here unwraps, so no panic reaches Python.
#![allow(non_snake_case)]

mod controllers;
mod convert;
mod errors;
mod load;
mod model;
mod payload_search;
mod recording;
mod sim;
mod solvers;
mod trial;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add("SCOUT_URDF", scout_dyn::SCOUT_URDF)?;
    m.add(
        "SCOUT_END_EFFECTORS",
        scout_dyn::SCOUT_END_EFFECTORS.to_vec(),
    )?;
    m.add("GRAVITY", scout_dyn::GRAVITY)?;
    m.add(
        "PLANT_SIGN_SMOOTHING",
        ::dlcc::perturbed_plant::PLANT_SIGN_SMOOTHING,
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(solvers::care, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::care_residual, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::care_settings, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::dare, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::dare_residual, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::dlqr, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::discretise_zoh, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::dlyap, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::lyap, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::sylvester, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::expm, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::finite_horizon_gain, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::psa_series, m)?)?;
    m.add_function(wrap_pyfunction!(solvers::psa_general, m)?)?;
    m.add_class::<solvers::PsaSeries>()?;
    m.add_class::<solvers::PsaGeneral>()?;
    m.add_class::<model::Robot>()?;
    m.add_class::<controllers::Osmc>()?;
    m.add_class::<controllers::Sdre>()?;
    m.add_class::<controllers::StepResult>()?;
    m.add_class::<trial::TrialMonitor>()?;
    m.add_class::<payload_search::PayloadSearch>()?;
    m.add_class::<load::Payload>()?;
    m.add_class::<load::LoadDistribution>()?;
    m.add_function(wrap_pyfunction!(sim::default_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(sim::config_toml, m)?)?;
    m.add_function(wrap_pyfunction!(sim::config_json, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_dlcc, m)?)?;
    m.add_function(wrap_pyfunction!(sim::physical_limit, m)?)?;
    m.add_function(wrap_pyfunction!(recording::write_recording, m)?)?;
    m.add_function(wrap_pyfunction!(recording::internal_force, m)?)?;
    Ok(())
}
