//! A run of an outside plant (the MuJoCo plant of `cooparm.mujoco`) written
//! as cooparm's MCAP recording: the per-step channels of `cooparm simulate`
//! through [`dlcc::McapRecorder::write_step`], plus the plant's own channels.

use std::collections::BTreeMap;

use ::dlcc::{ArmRecord, McapRecorder, StepRecord};
use nalgebra::Vector3;
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use osmc::{ARMS, DOF};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{dlcc_err, err, Kind};

/// `result[key]` as a float64 array of shape `(n, rest...)`.
fn field<'py>(
    result: &Bound<'py, PyDict>,
    key: &str,
    rest: &[usize],
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let item = result.get_item(key)?.ok_or_else(|| {
        err(
            Kind::InvalidInput,
            format!("the run has no '{key}' (pass the dict of cooparm.mujoco.simulate)"),
        )
    })?;
    let np = result.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (item, "float64"))?;
    let a: PyReadonlyArrayDyn<'py, f64> = arr.extract()?;
    if a.shape().len() != rest.len() + 1 || a.shape()[1..] != *rest {
        return Err(err(
            Kind::Shape,
            format!("'{key}' must have shape (N, {rest:?}), got {:?}", a.shape()),
        ));
    }
    Ok(a)
}

/// Writes `result` to the MCAP file `path`: the configuration and the URDF
/// attached, `metadata` as the `run` record, every sample on the channels of
/// `cooparm simulate`, and each `(topic, schema name, JSON Schema, messages)`
/// of `extra` (one JSON object per sample). Returns the written path.
#[pyfunction]
pub(crate) fn write_recording(
    path: &str,
    result: &Bound<'_, PyDict>,
    urdf: &str,
    config_toml: &str,
    extra: Vec<(String, String, String, Vec<String>)>,
    metadata: BTreeMap<String, String>,
) -> PyResult<String> {
    let t = field(result, "t", &[])?;
    let joints: Vec<_> = [
        "q",
        "qd",
        "q_des",
        "qd_des",
        "torque",
        "torque_unclipped",
        "torque_min",
        "torque_max",
        "s",
        "clipped",
    ]
    .iter()
    .map(|k| field(result, k, &[DOF]))
    .collect::<PyResult<_>>()?;
    let arm3: Vec<_> = ["ee_position", "ee_desired", "ee_error", "load_force"]
        .iter()
        .map(|k| field(result, k, &[ARMS, 3]))
        .collect::<PyResult<_>>()?;
    let arm1: Vec<_> = ["ee_error_norm", "load_share"]
        .iter()
        .map(|k| field(result, k, &[ARMS]))
        .collect::<PyResult<_>>()?;
    let t = t.as_array();
    let n = t.len();
    for a in joints
        .iter()
        .map(|a| a.shape()[0])
        .chain(arm3.iter().map(|a| a.shape()[0]))
    {
        if a != n {
            return Err(err(
                Kind::Shape,
                format!("every per-sample array needs {n} rows, one has {a}"),
            ));
        }
    }
    let j: Vec<_> = joints.iter().map(|a| a.as_array()).collect();
    let a3: Vec<_> = arm3.iter().map(|a| a.as_array()).collect();
    let a1: Vec<_> = arm1.iter().map(|a| a.as_array()).collect();
    let names: Vec<String> = result
        .get_item("joint_names")?
        .map(|v| v.extract())
        .transpose()?
        .unwrap_or_else(|| (0..DOF).map(|k| format!("joint{k}")).collect());
    let schemas: Vec<serde_json::Value> = extra
        .iter()
        .map(|(topic, _, schema, msgs)| {
            if msgs.len() != n {
                return Err(err(
                    Kind::Shape,
                    format!("{topic} needs {n} messages, got {}", msgs.len()),
                ));
            }
            serde_json::from_str(schema)
                .map_err(|e| err(Kind::InvalidInput, format!("schema of {topic}: {e}")))
        })
        .collect::<PyResult<_>>()?;
    let mut rec = McapRecorder::create(path, names).map_err(dlcc_err)?;
    rec.attach_config(config_toml).map_err(dlcc_err)?;
    rec.attach_urdf(urdf).map_err(dlcc_err)?;
    rec.metadata("run", metadata).map_err(dlcc_err)?;
    let row = |a: &numpy::ndarray::ArrayViewD<'_, f64>, i: usize| {
        nalgebra::DVector::from_fn(DOF, |k, _| a[[i, k]])
    };
    for i in 0..n {
        let mut clipped = 0u64;
        for k in 0..DOF {
            if j[9][[i, k]] != 0.0 {
                clipped |= 1 << k;
            }
        }
        let arms: Vec<ArmRecord> = (0..ARMS)
            .map(|e| {
                let v = |a: &numpy::ndarray::ArrayViewD<'_, f64>| {
                    Vector3::new(a[[i, e, 0]], a[[i, e, 1]], a[[i, e, 2]])
                };
                ArmRecord {
                    position: v(&a3[0]),
                    desired: v(&a3[1]),
                    error: v(&a3[2]),
                    load_force: v(&a3[3]),
                    error_norm: a1[0][[i, e]],
                    load_share: a1[1][[i, e]],
                }
            })
            .collect();
        let r = StepRecord {
            t: t[i],
            q: row(&j[0], i),
            qd: row(&j[1], i),
            q_des: row(&j[2], i),
            qd_des: row(&j[3], i),
            torque: row(&j[4], i),
            torque_unclipped: row(&j[5], i),
            torque_min: row(&j[6], i),
            torque_max: row(&j[7], i),
            s: row(&j[8], i),
            clipped,
            arms,
        };
        rec.write_step("", &r).map_err(dlcc_err)?;
        for ((topic, schema_name, _, msgs), schema) in extra.iter().zip(&schemas) {
            let m: serde_json::Value = serde_json::from_str(&msgs[i]).map_err(|e| {
                err(
                    Kind::InvalidInput,
                    format!("message {i} of {topic} is not JSON: {e}"),
                )
            })?;
            rec.write_json(topic, schema_name, schema, t[i], m)
                .map_err(dlcc_err)?;
        }
    }
    let written = rec.finish().map_err(dlcc_err)?;
    Ok(written.display().to_string())
}

/// The internal force of a two-gripper grasp at each sample (N,):
/// `load_force` (N, 2, 3), the force the payload exerts on each gripper, and
/// `ee_position` (N, 2, 3), the grippers' positions, as in the `load_share`
/// channel of the MCAP recording (`dlcc::internal_force`).
#[pyfunction]
pub(crate) fn internal_force<'py>(
    py: Python<'py>,
    load_force: PyReadonlyArrayDyn<'py, f64>,
    ee_position: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let shape = load_force.shape().to_vec();
    for (name, a) in [("load_force", &load_force), ("ee_position", &ee_position)] {
        if a.shape().len() != 3 || a.shape()[1..] != [ARMS, 3] || a.shape()[0] != shape[0] {
            return Err(err(
                Kind::Shape,
                format!(
                    "{name} must have shape (N, {ARMS}, 3) like load_force, got {:?}",
                    a.shape()
                ),
            ));
        }
    }
    let (f, p) = (load_force.as_array(), ee_position.as_array());
    let out: Vec<f64> = (0..shape[0])
        .map(|i| {
            let arms: [ArmRecord; ARMS] = std::array::from_fn(|a| ArmRecord {
                position: Vector3::from_fn(|k, _| p[[i, a, k]]),
                load_force: Vector3::from_fn(|k, _| f[[i, a, k]]),
                ..ArmRecord::default()
            });
            ::dlcc::internal_force(&arms)
        })
        .collect();
    Ok(numpy::ndarray::Array1::from(out).into_pyarray(py))
}
