//! The physical limit beside the DLCC: the largest payload that perfect
//! tracking of the path could carry with the motors of eq (52).
//!
//! For perfect tracking the actuators must supply the inverse dynamics of the
//! plant along the desired motion, less what the payload's wrench (eq 40)
//! does through the grippers: `u(t; m) = tau(t) - sum_i J_i^T f_e,i(t; m)`.
//! The wrench is linear in the payload mass `m`, and so is each split:
//!
//! - [`LimitModel::Optimal`]: eqs (43)-(46), force and moment balanced (the
//!   rigid grasp of the paper's model; the split adds an internal force along
//!   the line between the grippers, even at `m = 0`);
//! - [`LimitModel::Equal`]: half the force to each gripper, no internal force;
//! - [`LimitModel::BestInternalForce`]: a rigid grasp whose internal force is
//!   chosen at each instant to fit the motors. Every split of a point mass
//!   held at two points that balances force and moment is the optimal one
//!   plus an internal force `s e` along the unit vector `e` between the
//!   grippers, so `u = u_opt(t; m) + s b(t)` with `b = -J_R^T e + J_L^T e`,
//!   and the largest `m` at an instant is a two-variable linear programme
//!   (solved exactly by its vertices, [`max_payload_lp`]): the upper bound of
//!   every split, whatever the controllers command, and the limit of a
//!   payload closing the chain ([`crate::closed_chain`]), whose internal
//!   force is whatever the torques make it;
//! - [`LimitModel::Ropes`]: the payload hangs on ropes ([`crate::rope`]) from
//!   grippers that follow the path exactly, and swings: its motion is
//!   integrated along the path (RK4 at a quarter of the sampling step, at
//!   most 0.25 ms) from rest below the start, and the arms carry the rope
//!   forces `f_i(t)` instead of a split of eq (40). The rope law makes the
//!   payload's motion the same at every mass and the forces `m` times a
//!   function of it, so they too are linear in `m`.
//!
//! With `u(t; m) = u_0(t) + m u_1(t)` each joint at each instant bounds `m` by
//! the torque-speed envelope at the desired speed; the smallest bound over
//! the path is the limit: no controller can carry more while tracking the
//! path exactly in a plant that splits the load that way.

use nalgebra::{SMatrix, Vector3, Vector6};
use osmc::{Joints, ARMS, DOF};
use scout_dyn::{equal_shares, Balance, LoadDistribution, Payload, Robot, Share};

use crate::error::{DlccError, Result};
use crate::path::JointReference;
use crate::rope::{PayloadState, Ropes};

/// How the payload's wrench reaches the grippers, for [`physical_limit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitModel {
    /// The optimal distribution of eqs (43)-(46).
    Optimal,
    /// Half to each gripper.
    Equal,
    /// The optimal distribution plus the best internal force at each instant.
    BestInternalForce,
    /// The payload swinging on these ropes.
    Ropes(Ropes),
}

/// The physical limit and where it binds.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalLimit {
    /// Largest payload (kg) whose perfect-tracking torques stay in the envelope.
    pub payload: f64,
    /// Time (s) on the path where the binding joint reaches its limit.
    pub t: f64,
    /// The binding joint.
    pub joint: String,
    /// The torque needed there at the limit payload (N m).
    pub torque: f64,
}

/// Perfect-tracking actuator torques at one instant: `u(m, s) = u0 + m u1 +
/// s b` (`s` the internal force along the grippers' line, N), and the
/// envelope of eq (52) at the desired speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantTorques {
    /// Torques at `m = 0`, `s = 0`.
    pub u0: Joints,
    /// Change per kg of payload.
    pub u1: Joints,
    /// Change per newton of internal force (zero unless the model is
    /// [`LimitModel::BestInternalForce`]).
    pub b: Joints,
    /// Lower end of the envelope.
    pub lo: Joints,
    /// Upper end of the envelope.
    pub hi: Joints,
}

/// The torques of perfect tracking along `reference`, sampled every `step`
/// seconds (and at its end), for a plant `plant_robot` carrying a payload the
/// plant sees as `(1 + payload_deviation) m`; calls `visit(t, torques)` at
/// every sample.
pub fn perfect_tracking_torques(
    plant_robot: &Robot,
    payload_deviation: f64,
    load: &LoadDistribution,
    model: LimitModel,
    reference: &JointReference,
    step: f64,
    visit: &mut dyn FnMut(f64, &InstantTorques),
) -> Result<()> {
    if !(step.is_finite() && step > 0.0) {
        return Err(crate::error::invalid("step", "finite and > 0", step));
    }
    if plant_robot.chains.len() != ARMS || plant_robot.dof() != DOF {
        return Err(DlccError::RobotShape {
            expected: format!("{ARMS} arms, {DOF} joints"),
            found: format!(
                "{} arms, {} joints",
                plant_robot.chains.len(),
                plant_robot.dof()
            ),
        });
    }
    let mut load = load.clone();
    let mut data = plant_robot.data();
    let mut ref_data = reference.robot().data();
    let duration = reference.path().duration();
    let samples = (duration / step).ceil() as usize;
    let unit = Payload::point(1.0 + payload_deviation)?;
    let mut shares = [Share {
        force: Vector3::zeros(),
        percent: 0.0,
    }; ARMS];
    let mut jac = [SMatrix::<f64, 6, DOF>::zeros(); ARMS];
    let zero = Vector6::zeros();
    // With ropes: the payload's state per kg, from rest below the start.
    let mut swing = match model {
        LimitModel::Ropes(ropes) => {
            let (p, _) = grippers_at(plant_robot, reference, 0.0, &mut data, &mut ref_data)?;
            Some(PayloadState {
                p: ropes.hanging(&p, &plant_robot.gravity)?,
                v: Vector3::zeros(),
            })
        }
        _ => None,
    };
    let mut t_swing = 0.0;
    for k in 0..=samples {
        let t = (k as f64 * step).min(duration);
        if let (LimitModel::Ropes(ropes), Some(x)) = (model, swing.as_mut()) {
            let dt = t - t_swing;
            let n = (dt / ROPE_SUBSTEP.min(step / 4.0)).ceil() as usize;
            for i in 0..n {
                let h = dt / n as f64;
                *x = swing_step(
                    plant_robot,
                    reference,
                    &ropes,
                    t_swing + i as f64 * h,
                    x,
                    h,
                    &mut data,
                    &mut ref_data,
                )?;
            }
            t_swing = t;
        }
        let r = reference.at_with(t, &mut ref_data)?;
        plant_robot.update(&mut data, r.q.as_slice(), r.qd.as_slice())?;
        let w1 = unit.wrench_on_arms(
            &plant_robot.gravity,
            &r.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        let mut p = [Vector3::zeros(); ARMS];
        for e in 0..ARMS {
            plant_robot.jacobian_into(&data, e, &mut jac[e])?;
            p[e] = plant_robot.ee_pose(&data, e)?.translation;
        }
        // u = u_base - sum_i J_i^T f_i, J_i the position rows of arm i.
        let jt_f = |f: &[Vector3<f64>; ARMS]| -> Joints {
            let mut out = Joints::zeros();
            for e in 0..ARMS {
                for j in 0..DOF {
                    out[j] +=
                        jac[e][(0, j)] * f[e].x + jac[e][(1, j)] * f[e].y + jac[e][(2, j)] * f[e].z;
                }
            }
            out
        };
        let mut u0 = Joints::zeros();
        let mut u1 = Joints::zeros();
        let mut b = Joints::zeros();
        match model {
            LimitModel::Optimal | LimitModel::BestInternalForce => {
                for (w, u) in [(&zero, &mut u0), (&w1, &mut u1)] {
                    load.distribute(
                        plant_robot,
                        &mut data,
                        r.qdd.as_slice(),
                        w,
                        &r.object_position,
                        Balance::ForceAndMoment,
                        &mut shares,
                        u.as_mut_slice(),
                    )?;
                }
                u1 -= u0;
                if model == LimitModel::BestInternalForce {
                    let e = (p[1] - p[0]).normalize();
                    b = -jt_f(&[e, -e]);
                }
            }
            LimitModel::Ropes(ropes) => {
                u0 = rigid_body_torques(plant_robot, &mut data, &r.qd, &r.qdd)?;
                let x = swing.unwrap_or_default();
                let v: [Vector3<f64>; ARMS] =
                    std::array::from_fn(|e| jac[e].fixed_rows::<3>(0) * r.qd);
                let f = ropes
                    .forces(&p, &v, &x)
                    .on_grippers(1.0 + payload_deviation);
                u1 = -jt_f(&f);
            }
            LimitModel::Equal => {
                // tau = M qdd + C qd + G + b(qd): the optimal split of a zero
                // wrench returns tau less its internal force, so take the
                // rigid-body terms and friction directly.
                u0 = rigid_body_torques(plant_robot, &mut data, &r.qd, &r.qdd)?;
                equal_shares(&w1, &mut shares);
                u1 = -jt_f(&[shares[0].force, shares[1].force]);
            }
        }
        let mut lo = Joints::zeros();
        let mut hi = Joints::zeros();
        for j in 0..DOF {
            (lo[j], hi[j]) = plant_robot.actuators[j].limits(r.qd[j]);
        }
        visit(t, &InstantTorques { u0, u1, b, lo, hi });
    }
    Ok(())
}

/// The payload's integration step along the path with ropes (s): the plant
/// step of the simulations.
const ROPE_SUBSTEP: f64 = 2.5e-4;

/// `M qdd + C qd + G + b(qd)` at the state `data` was updated to.
fn rigid_body_torques(
    robot: &Robot,
    data: &mut scout_dyn::Data,
    qd: &Joints,
    qdd: &Joints,
) -> Result<Joints> {
    let mut tau = [0.0; DOF];
    let mut tau_view = nalgebra::DVectorViewMut::from_slice(&mut tau, DOF);
    robot.rnea_into(data, qdd.as_slice(), &mut tau_view)?;
    Ok(Joints::from_fn(|j, _| {
        tau[j] + robot.friction[j].torque(qd[j])
    }))
}

/// Positions and velocities of both grippers.
type GripMotion = ([Vector3<f64>; ARMS], [Vector3<f64>; ARMS]);

/// Positions and velocities of the grippers following the path exactly at `t`.
fn grippers_at(
    robot: &Robot,
    reference: &JointReference,
    t: f64,
    data: &mut scout_dyn::Data,
    ref_data: &mut scout_dyn::Data,
) -> Result<GripMotion> {
    let r = reference.at_with(t.min(reference.path().duration()), ref_data)?;
    robot.update(data, r.q.as_slice(), r.qd.as_slice())?;
    let mut p = [Vector3::zeros(); ARMS];
    let mut v = [Vector3::zeros(); ARMS];
    let mut jac = SMatrix::<f64, 6, DOF>::zeros();
    for e in 0..ARMS {
        p[e] = robot.ee_pose(data, e)?.translation;
        robot.jacobian_into(data, e, &mut jac)?;
        v[e] = jac.fixed_rows::<3>(0) * r.qd;
    }
    Ok((p, v))
}

/// One RK4 step of the payload on `ropes` below grippers following the path.
#[allow(clippy::too_many_arguments)]
fn swing_step(
    robot: &Robot,
    reference: &JointReference,
    ropes: &Ropes,
    t: f64,
    x: &PayloadState,
    h: f64,
    data: &mut scout_dyn::Data,
    ref_data: &mut scout_dyn::Data,
) -> Result<PayloadState> {
    let mut rate = |t: f64, x: &PayloadState| -> Result<PayloadState> {
        let (p, v) = grippers_at(robot, reference, t, data, ref_data)?;
        Ok(PayloadState {
            p: x.v,
            v: ropes.forces(&p, &v, x).payload_acceleration(&robot.gravity),
        })
    };
    let add = |k: &PayloadState, s: f64| PayloadState {
        p: x.p + k.p * s,
        v: x.v + k.v * s,
    };
    let k1 = rate(t, x)?;
    let k2 = rate(t + h / 2.0, &add(&k1, h / 2.0))?;
    let k3 = rate(t + h / 2.0, &add(&k2, h / 2.0))?;
    let k4 = rate(t + h, &add(&k3, h))?;
    Ok(PayloadState {
        p: x.p + (k1.p + k2.p * 2.0 + k3.p * 2.0 + k4.p) * (h / 6.0),
        v: x.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0),
    })
}

/// Computes the [`PhysicalLimit`] of `plant_robot` (the plant model: deviations
/// applied) carrying a payload whose mass the plant sees as `(1 + payload_deviation) m`,
/// split by `model`, sampled every `step` seconds along `reference`.
pub fn physical_limit(
    plant_robot: &Robot,
    payload_deviation: f64,
    load: &LoadDistribution,
    model: LimitModel,
    reference: &JointReference,
    step: f64,
) -> Result<PhysicalLimit> {
    let mut best = PhysicalLimit {
        payload: f64::INFINITY,
        t: 0.0,
        joint: String::new(),
        torque: 0.0,
    };
    let names = plant_robot.joint_names();
    let name = |j: usize| names.get(j).map(|s| s.to_string()).unwrap_or_default();
    let mut visit = |t: f64, x: &InstantTorques| {
        let (m, s) = if model == LimitModel::BestInternalForce {
            max_payload_lp(x)
        } else {
            (max_payload_fixed(x), 0.0)
        };
        if m < best.payload {
            // The binding joint: the one with the least margin there.
            let u = x.u0 + x.u1 * m + x.b * s;
            let (mut j_best, mut margin) = (0, f64::INFINITY);
            for j in 0..DOF {
                let mj = (x.hi[j] - u[j]).min(u[j] - x.lo[j]);
                if mj < margin {
                    (j_best, margin) = (j, mj);
                }
            }
            best = PhysicalLimit {
                payload: m,
                t,
                joint: name(j_best),
                torque: u[j_best],
            };
        }
    };
    perfect_tracking_torques(
        plant_robot,
        payload_deviation,
        load,
        model,
        reference,
        step,
        &mut visit,
    )?;
    Ok(best)
}

/// The largest `m >= 0` with `lo <= u0 + m u1 <= hi` (0 if `m = 0` already
/// leaves the envelope, infinite if nothing bounds it).
fn max_payload_fixed(x: &InstantTorques) -> f64 {
    let mut m = f64::INFINITY;
    for j in 0..DOF {
        let bound = if x.u0[j] > x.hi[j] || x.u0[j] < x.lo[j] {
            0.0
        } else if x.u1[j] > 0.0 {
            (x.hi[j] - x.u0[j]) / x.u1[j]
        } else if x.u1[j] < 0.0 {
            (x.lo[j] - x.u0[j]) / x.u1[j]
        } else {
            f64::INFINITY
        };
        m = m.min(bound);
    }
    m
}

/// The two-variable linear programme of [`LimitModel::BestInternalForce`]:
/// the largest `m >= 0` for which some internal force `s` keeps `lo <= u0 + m
/// u1 + s b <= hi`, with that `s`. The optimum of a bounded programme lies on
/// a vertex of the feasible polygon, the intersection of two of its edges, so
/// every pair of the `2 DOF + 1` constraint lines is tried. `(0, 0)` when no
/// point is feasible (the motors cannot even track without a payload).
pub fn max_payload_lp(x: &InstantTorques) -> (f64, f64) {
    // Constraints a m + c s <= d.
    let mut rows = [(0.0, 0.0, 0.0); 2 * DOF + 1];
    for j in 0..DOF {
        rows[2 * j] = (x.u1[j], x.b[j], x.hi[j] - x.u0[j]);
        rows[2 * j + 1] = (-x.u1[j], -x.b[j], x.u0[j] - x.lo[j]);
    }
    rows[2 * DOF] = (-1.0, 0.0, 0.0);
    let scale = rows.iter().fold(0.0_f64, |a, r| a.max(r.2.abs())).max(1.0);
    let feasible = |m: f64, s: f64| {
        rows.iter()
            .all(|(a, c, d)| a * m + c * s <= d + 1e-12 * scale * (1.0 + m.abs() + s.abs()))
    };
    let mut best: Option<(f64, f64)> = None;
    for i in 0..rows.len() {
        for k in i + 1..rows.len() {
            let (a1, c1, d1) = rows[i];
            let (a2, c2, d2) = rows[k];
            let det = a1 * c2 - a2 * c1;
            if det.abs() <= 1e-14 * (a1.abs() + c1.abs()) * (a2.abs() + c2.abs()) {
                continue;
            }
            let m = (d1 * c2 - d2 * c1) / det;
            let s = (a1 * d2 - a2 * d1) / det;
            if feasible(m, s) && best.is_none_or(|(bm, _)| m > bm) {
                best = Some((m, s));
            }
        }
    }
    // No vertex: the internal force moves no torque (b = 0), and the
    // programme is the one-variable one.
    if x.b.iter().all(|v| *v == 0.0) {
        return (max_payload_fixed(x), 0.0);
    }
    best.map_or((0.0, 0.0), |(m, s)| (m.max(0.0), s))
}
