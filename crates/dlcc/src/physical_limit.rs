//! The physical limit beside the DLCC: the largest payload that perfect
//! tracking of the path could carry with the motors of eq (52).
//!
//! For perfect tracking the actuators must supply the inverse dynamics of the
//! plant along the desired motion, less what the payload's wrench (eq 40)
//! does through the grippers: `u(t; m) = tau(t) - sum_i J_i^T f_e,i(t; m)`.
//! The wrench is linear in the payload mass `m`, and so is each split:
//!
//! - [`LimitModel::Optimal`]: eqs (43)-(46), force and moment balanced (the
//!   rigid grasp of the paper's model; with two or more grippers the split
//!   adds an internal force, even at `m = 0`; one gripper carries the whole
//!   wrench);
//! - [`LimitModel::Equal`]: `1 / N` of the force to each of the `N` grippers,
//!   no internal force;
//! - [`LimitModel::BestInternalForce`]: a rigid grasp whose internal force is
//!   chosen at each instant to fit the motors. The internal forces of `N`
//!   point grips are the null space of the grasp map (dimension 1 for two
//!   grippers, `3 N - 6` for three or more not on one line, none for one).
//!   Every split of a point mass held at two points that balances force and
//!   moment is the optimal one plus an internal force `s e` along the unit
//!   vector `e` from gripper 0 to gripper 1, so `u = u_opt(t; m) + s b(t)`
//!   with `b = -J_0^T e + J_1^T e`,
//!   and the largest `m` at an instant is a two-variable linear programme
//!   (solved exactly by its vertices, [`max_payload_lp`]): the upper bound of
//!   every split, whatever the controllers command, and the limit of a
//!   payload closing the chain ([`crate::closed_chain`]), whose internal
//!   force is whatever the torques make it. One gripper has no internal
//!   force (the optimal split's limit). Three grippers not on one line have
//!   three, `f_i = s_ij e_ij`, `f_j = -s_ij e_ij` along the line between each
//!   pair (the constraint forces of a payload closing the chain between
//!   them), and the programme in `(m, s_01, s_02, s_12)` is solved by the
//!   simplex method ([`crate::simplex`]) from `m = 0`, `s = 0` (so an instant
//!   the optimal split cannot track without a payload bounds the limit to 0);
//!   four or more are refused ([`DlccError::UnsupportedGrippers`]);
//! - [`LimitModel::Ropes`]: the payload hangs on two ropes ([`crate::rope`]) from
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

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use osmc::{DynReference, ARMS};
use scout_dyn::{
    equal_shares, grip_centre, Balance, Data, LoadDistribution, Payload, Robot, Share,
};

use crate::error::{DlccError, Result};
use crate::reference_source::ReferenceSource;
use crate::rope::{PayloadState, Ropes};
use crate::simplex::{LpOutcome, Simplex};

/// How the payload's wrench reaches the grippers, for [`physical_limit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitModel {
    /// The optimal distribution of eqs (43)-(46).
    Optimal,
    /// An equal share to each gripper.
    Equal,
    /// The optimal distribution plus the best internal force at each instant
    /// (one to three grippers).
    BestInternalForce,
    /// The payload swinging on these ropes (two grippers).
    Ropes(Ropes),
}

impl LimitModel {
    /// The model's name in errors.
    fn name(&self) -> &'static str {
        match self {
            LimitModel::Optimal => "the optimal split",
            LimitModel::Equal => "the equal split",
            LimitModel::BestInternalForce => {
                "the best internal force (a payload closing the chain)"
            }
            LimitModel::Ropes(_) => "a payload on ropes",
        }
    }

    /// The grippers the model is written for: `Err` with what it needs when
    /// it cannot split a payload between `grippers` of them.
    fn check_grippers(&self, grippers: usize) -> Result<()> {
        let supported = match self {
            LimitModel::Optimal | LimitModel::Equal => return Ok(()),
            LimitModel::BestInternalForce if grippers <= 3 => return Ok(()),
            LimitModel::Ropes(_) if grippers == ARMS => return Ok(()),
            LimitModel::BestInternalForce => "one to three grippers",
            LimitModel::Ropes(_) => "two grippers, one rope each",
        };
        Err(DlccError::UnsupportedGrippers {
            model: self.name(),
            grippers,
            supported,
        })
    }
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

/// Perfect-tracking actuator torques at one instant, one entry per joint of
/// the robot: `u(m, s) = u0 + m u1 + b s` (`s` the internal forces, N: one
/// along the grippers' line for two grippers, one along each pair's line for
/// three), and the envelope of eq (52) at the desired speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct InstantTorques {
    /// Torques at `m = 0`, `s = 0`.
    pub u0: DVector<f64>,
    /// Change per kg of payload.
    pub u1: DVector<f64>,
    /// Change per newton of each internal force, one column each (n x 3 for
    /// [`LimitModel::BestInternalForce`] with three grippers, else n x 1,
    /// zero unless the model is [`LimitModel::BestInternalForce`] with two
    /// grippers).
    pub b: DMatrix<f64>,
    /// Lower end of the envelope.
    pub lo: DVector<f64>,
    /// Upper end of the envelope.
    pub hi: DVector<f64>,
}

impl InstantTorques {
    /// All zero, for `n` joints and `k` internal forces.
    fn zeros(n: usize, k: usize) -> InstantTorques {
        InstantTorques {
            u0: DVector::zeros(n),
            u1: DVector::zeros(n),
            b: DMatrix::zeros(n, k),
            lo: DVector::zeros(n),
            hi: DVector::zeros(n),
        }
    }
}

/// The workspace of one pass along the path, sized from the robot once.
struct Work {
    /// The plant's kinematics and dynamics.
    data: Data,
    /// The reference's robot's (workspace of [`ReferenceSource`]).
    ref_data: Data,
    /// The reference at the instant.
    r: DynReference,
    /// Each gripper's geometric Jacobian (6 x n).
    jac: Vec<DMatrix<f64>>,
    /// Each gripper's position.
    p: Vec<Vector3<f64>>,
    /// The split of the payload's wrench.
    shares: Vec<Share>,
    /// Inverse-dynamics output.
    tau: DVector<f64>,
}

impl Work {
    fn new(plant: &Robot, reference: &Robot) -> Work {
        let n = plant.dof();
        let grippers = plant.chains.len();
        Work {
            data: plant.data(),
            ref_data: reference.data(),
            r: DynReference::zeros(n),
            jac: vec![DMatrix::zeros(6, n); grippers],
            p: vec![Vector3::zeros(); grippers],
            shares: vec![
                Share {
                    force: Vector3::zeros(),
                    percent: 0.0,
                };
                grippers
            ],
            tau: DVector::zeros(n),
        }
    }

    /// Positions and velocities of the two grippers following the path
    /// exactly at `t` (a payload on ropes).
    fn grippers_at<R: ReferenceSource + ?Sized>(
        &mut self,
        robot: &Robot,
        reference: &R,
        t: f64,
    ) -> Result<GripMotion> {
        reference.reference_into(t.min(reference.duration()), &mut self.ref_data, &mut self.r)?;
        robot.update(&mut self.data, self.r.q.as_slice(), self.r.qd.as_slice())?;
        let mut p = [Vector3::zeros(); ARMS];
        let mut v = [Vector3::zeros(); ARMS];
        for e in 0..ARMS {
            p[e] = robot.ee_pose(&self.data, e)?.translation;
            robot.jacobian_into(&self.data, e, &mut self.jac[e])?;
            v[e] = position_rows_times(&self.jac[e], &self.r.qd);
        }
        Ok((p, v))
    }
}

/// The torques of perfect tracking along `reference`, sampled every `step`
/// seconds (and at its end), for a plant `plant_robot` (the reference's
/// robot with the plant's deviations: the same joints and end effectors)
/// carrying a payload the plant sees as `(1 + payload_deviation) m`; calls
/// `visit(t, torques)` at every sample. Any number of joints and grippers
/// for [`LimitModel::Optimal`] and [`LimitModel::Equal`] (one gripper
/// carries the whole wrench); one to three for
/// [`LimitModel::BestInternalForce`] (one has no internal force); two for
/// [`LimitModel::Ropes`]. Allocates its workspace once.
pub fn perfect_tracking_torques<R: ReferenceSource + ?Sized>(
    plant_robot: &Robot,
    payload_deviation: f64,
    load: &LoadDistribution,
    model: LimitModel,
    reference: &R,
    step: f64,
    visit: &mut dyn FnMut(f64, &InstantTorques),
) -> Result<()> {
    if !(step.is_finite() && step > 0.0) {
        return Err(crate::error::invalid("step", "finite and > 0", step));
    }
    let n = plant_robot.dof();
    let grippers = plant_robot.chains.len();
    let want = reference.robot();
    if grippers == 0
        || want.dof() != n
        || want.chains.len() != grippers
        || plant_robot.actuators.len() != n
        || plant_robot.friction.len() != n
    {
        return Err(DlccError::RobotShape {
            expected: format!(
                "at least one end effector, and the reference's {} joints and {} end effectors \
                 with an actuator and a friction law per joint",
                want.dof(),
                want.chains.len()
            ),
            found: format!(
                "{grippers} end effectors, {n} joints, {} actuators, {} friction laws",
                plant_robot.actuators.len(),
                plant_robot.friction.len()
            ),
        });
    }
    model.check_grippers(grippers)?;
    let mut load = load.clone();
    let mut w = Work::new(plant_robot, want);
    let mut x = InstantTorques::zeros(n, internal_forces(model, grippers));
    let duration = reference.duration();
    let samples = (duration / step).ceil() as usize;
    let unit = Payload::point(1.0 + payload_deviation)?;
    let zero = Vector6::zeros();
    // With ropes: the payload's state per kg, from rest below the start.
    let mut swing = match model {
        LimitModel::Ropes(ropes) => {
            let (p, _) = w.grippers_at(plant_robot, reference, 0.0)?;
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
        if let (LimitModel::Ropes(ropes), Some(s)) = (model, swing.as_mut()) {
            let dt = t - t_swing;
            let steps = (dt / ROPE_SUBSTEP.min(step / 4.0)).ceil() as usize;
            for i in 0..steps {
                let h = dt / steps as f64;
                *s = swing_step(
                    plant_robot,
                    reference,
                    &ropes,
                    t_swing + i as f64 * h,
                    s,
                    h,
                    &mut w,
                )?;
            }
            t_swing = t;
        }
        reference.reference_into(t, &mut w.ref_data, &mut w.r)?;
        let r = &w.r;
        plant_robot.update(&mut w.data, r.q.as_slice(), r.qd.as_slice())?;
        let w1 = unit.wrench_on_arms(
            &plant_robot.gravity,
            &r.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        for e in 0..grippers {
            plant_robot.jacobian_into(&w.data, e, &mut w.jac[e])?;
            w.p[e] = plant_robot.ee_pose(&w.data, e)?.translation;
        }
        x.b.fill(0.0);
        match model {
            LimitModel::Optimal | LimitModel::BestInternalForce => {
                // A point mass held at the grippers (two: on the line
                // through them), as the plant holds it.
                let centre = grip_centre(&w.p, &r.object_position);
                for (wrench, u) in [(&zero, &mut x.u0), (&w1, &mut x.u1)] {
                    load.distribute(
                        plant_robot,
                        &mut w.data,
                        r.qdd.as_slice(),
                        wrench,
                        &centre,
                        Balance::ForceAndMoment,
                        &mut w.shares,
                        u.as_mut_slice(),
                    )?;
                }
                x.u1 -= &x.u0;
                // Two or three grippers: each internal force pulls a pair
                // apart along their line, `f_i = s e`, `f_j = -s e` (one
                // gripper has none; coincident grippers no line).
                if model == LimitModel::BestInternalForce && grippers >= 2 {
                    for (l, &(i, j)) in PAIRS.iter().take(x.b.ncols()).enumerate() {
                        let d = w.p[j] - w.p[i];
                        if d.norm() > 0.0 {
                            let e = d.normalize();
                            let col = &mut x.b.as_mut_slice()[l * n..(l + 1) * n];
                            minus_jt_f(&w.jac, |g| pair_force(g, i, j, &e), col);
                        }
                    }
                }
            }
            LimitModel::Ropes(ropes) => {
                rigid_body_torques(
                    plant_robot,
                    &mut w.data,
                    &r.qd,
                    &r.qdd,
                    &mut w.tau,
                    &mut x.u0,
                )?;
                let s = swing.unwrap_or_default();
                let p = [w.p[0], w.p[1]];
                let v: [Vector3<f64>; ARMS] =
                    std::array::from_fn(|e| position_rows_times(&w.jac[e], &r.qd));
                let f = ropes
                    .forces(&p, &v, &s)
                    .on_grippers(1.0 + payload_deviation);
                minus_jt_f(&w.jac, |i| f[i], x.u1.as_mut_slice());
            }
            LimitModel::Equal => {
                // tau = M qdd + C qd + G + b(qd): the optimal split of a zero
                // wrench returns tau less its internal force, so take the
                // rigid-body terms and friction directly.
                rigid_body_torques(
                    plant_robot,
                    &mut w.data,
                    &r.qd,
                    &r.qdd,
                    &mut w.tau,
                    &mut x.u0,
                )?;
                equal_shares(&w1, &mut w.shares);
                let shares = &w.shares;
                minus_jt_f(&w.jac, |i| shares[i].force, x.u1.as_mut_slice());
            }
        }
        for j in 0..n {
            (x.lo[j], x.hi[j]) = plant_robot.actuators[j].limits(r.qd[j]);
        }
        visit(t, &x);
    }
    Ok(())
}

/// The payload's integration step along the path with ropes (s): the plant
/// step of the simulations.
const ROPE_SUBSTEP: f64 = 2.5e-4;

/// The pairs of grippers whose lines carry the internal forces of
/// [`LimitModel::BestInternalForce`], in the order of the columns of
/// [`InstantTorques::b`].
const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The number of internal forces (columns of [`InstantTorques::b`]).
fn internal_forces(model: LimitModel, grippers: usize) -> usize {
    if model == LimitModel::BestInternalForce && grippers == 3 {
        3
    } else {
        1
    }
}

/// The force on gripper `g` of a unit internal force between grippers `i`
/// and `j` along `e` (from `i` to `j`): `e` on `i`, `-e` on `j`.
fn pair_force(g: usize, i: usize, j: usize, e: &Vector3<f64>) -> Vector3<f64> {
    if g == i {
        *e
    } else if g == j {
        -e
    } else {
        Vector3::zeros()
    }
}

/// `out = -sum_i J_i^T f(i)` with the position rows of each gripper's
/// Jacobian `jac[i]`: the torques the grippers' forces take off the
/// actuators (eq 39).
fn minus_jt_f(jac: &[DMatrix<f64>], f: impl Fn(usize) -> Vector3<f64>, out: &mut [f64]) {
    out.fill(0.0);
    for (i, ji) in jac.iter().enumerate() {
        let fi = f(i);
        for (j, o) in out.iter_mut().enumerate() {
            *o += ji[(0, j)] * fi.x + ji[(1, j)] * fi.y + ji[(2, j)] * fi.z;
        }
    }
    for o in out.iter_mut() {
        *o = -*o;
    }
}

/// The linear velocity of a gripper: the position rows of its Jacobian
/// times the joint speeds.
fn position_rows_times(jac: &DMatrix<f64>, qd: &DVector<f64>) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    for (j, w) in qd.iter().enumerate() {
        for r in 0..3 {
            v[r] += jac[(r, j)] * w;
        }
    }
    v
}

/// `out = M qdd + C qd + G + b(qd)` at the state `data` was updated to, `tau`
/// as workspace.
fn rigid_body_torques(
    robot: &Robot,
    data: &mut Data,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    tau: &mut DVector<f64>,
    out: &mut DVector<f64>,
) -> Result<()> {
    robot.rnea_into(data, qdd.as_slice(), tau)?;
    for j in 0..out.len() {
        out[j] = tau[j] + robot.friction[j].torque(qd[j]);
    }
    Ok(())
}

/// Positions and velocities of both grippers.
type GripMotion = ([Vector3<f64>; ARMS], [Vector3<f64>; ARMS]);

/// One RK4 step of the payload on `ropes` below grippers following the path.
fn swing_step<R: ReferenceSource + ?Sized>(
    robot: &Robot,
    reference: &R,
    ropes: &Ropes,
    t: f64,
    x: &PayloadState,
    h: f64,
    w: &mut Work,
) -> Result<PayloadState> {
    let mut rate = |t: f64, x: &PayloadState| -> Result<PayloadState> {
        let (p, v) = w.grippers_at(robot, reference, t)?;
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
/// split by `model`, sampled every `step` seconds along `reference` (any
/// robot; the grippers each model supports in [`perfect_tracking_torques`]).
pub fn physical_limit<R: ReferenceSource + ?Sized>(
    plant_robot: &Robot,
    payload_deviation: f64,
    load: &LoadDistribution,
    model: LimitModel,
    reference: &R,
    step: f64,
) -> Result<PhysicalLimit> {
    let mut best = PhysicalLimit {
        payload: f64::INFINITY,
        t: 0.0,
        joint: String::new(),
        torque: 0.0,
    };
    let names = plant_robot.joint_names();
    let n = plant_robot.dof();
    let k = internal_forces(model, plant_robot.chains.len());
    let mut lp = InternalForceLp::new(n, k);
    let mut s = vec![0.0; k];
    let mut visit = |t: f64, x: &InstantTorques| {
        let m = if model != LimitModel::BestInternalForce {
            s.fill(0.0);
            max_payload_fixed(x)
        } else if k == 1 {
            let (m, s0) = max_payload_lp(x);
            s[0] = s0;
            m
        } else {
            lp.max_payload(x, &mut s)
        };
        if m < best.payload {
            // The binding joint: the one with the least margin there.
            let (mut j_best, mut margin, mut torque) = (0, f64::INFINITY, 0.0);
            for j in 0..x.u0.len() {
                let mut u = x.u0[j] + x.u1[j] * m;
                for (l, sl) in s.iter().enumerate() {
                    u += x.b[(j, l)] * sl;
                }
                let mj = (x.hi[j] - u).min(u - x.lo[j]);
                if mj < margin {
                    (j_best, margin, torque) = (j, mj, u);
                }
            }
            best.payload = m;
            best.t = t;
            best.joint.clear();
            best.joint
                .push_str(names.get(j_best).copied().unwrap_or_default());
            best.torque = torque;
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
    for j in 0..x.u0.len() {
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

/// Constraint `i` of the programme of [`max_payload_lp`], `a m + c s <= d`:
/// rows `2 j` and `2 j + 1` the upper and lower envelope of joint `j`, row
/// `2 n` the bound `m >= 0`.
fn lp_row(x: &InstantTorques, i: usize) -> (f64, f64, f64) {
    let j = i / 2;
    if j == x.u0.len() {
        (-1.0, 0.0, 0.0)
    } else if i % 2 == 0 {
        (x.u1[j], x.b[(j, 0)], x.hi[j] - x.u0[j])
    } else {
        (-x.u1[j], -x.b[(j, 0)], x.u0[j] - x.lo[j])
    }
}

/// The two-variable linear programme of [`LimitModel::BestInternalForce`]
/// (two grippers: one internal force, the first column of `b`): the largest
/// `m >= 0` for which some internal force `s` keeps
/// `lo <= u0 + m u1 + s b <= hi`, with that `s`. The optimum of a bounded
/// programme lies on a vertex of the feasible polygon, the intersection of
/// two of its edges, so every pair of the `2 n + 1` constraint lines (`n`
/// joints) is tried. `(0, 0)` when no point is feasible (the motors cannot
/// even track without a payload).
pub fn max_payload_lp(x: &InstantTorques) -> (f64, f64) {
    // No internal force moves a torque (b = 0, one gripper): the programme
    // is the one-variable one.
    if x.b.column(0).iter().all(|v| *v == 0.0) {
        return (max_payload_fixed(x), 0.0);
    }
    let rows = 2 * x.u0.len() + 1;
    let scale = (0..rows)
        .fold(0.0_f64, |a, i| a.max(lp_row(x, i).2.abs()))
        .max(1.0);
    let feasible = |m: f64, s: f64| {
        (0..rows).all(|i| {
            let (a, c, d) = lp_row(x, i);
            a * m + c * s <= d + 1e-12 * scale * (1.0 + m.abs() + s.abs())
        })
    };
    let mut best: Option<(f64, f64)> = None;
    for i in 0..rows {
        for k in i + 1..rows {
            let (a1, c1, d1) = lp_row(x, i);
            let (a2, c2, d2) = lp_row(x, k);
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
    best.map_or((0.0, 0.0), |(m, s)| (m.max(0.0), s))
}

/// The programme of [`LimitModel::BestInternalForce`] with several internal
/// forces `s` (three grippers): the largest `m >= 0` for which some `s` keeps
/// `lo <= u0 + m u1 + b s <= hi`, by the simplex method over
/// `(m, s+, s-)` (`s = s+ - s-`) from the origin.
struct InternalForceLp {
    /// Joints.
    n: usize,
    /// Internal forces.
    k: usize,
    /// Two rows per joint, `1 + 2 k` variables.
    simplex: Simplex,
}

impl InternalForceLp {
    fn new(n: usize, k: usize) -> InternalForceLp {
        InternalForceLp {
            n,
            k,
            simplex: Simplex::new(2 * n, 1 + 2 * k),
        }
    }

    /// The largest payload at the instant `x`, the internal forces into `s`;
    /// 0 (and `s = 0`) when `m = 0`, `s = 0` is outside the envelope,
    /// infinite when nothing bounds it.
    fn max_payload(&mut self, x: &InstantTorques, s: &mut [f64]) -> f64 {
        s.fill(0.0);
        let (n, k) = (self.n, self.k);
        let rhs = |i: usize| {
            let j = i / 2;
            if i % 2 == 0 {
                x.hi[j] - x.u0[j]
            } else {
                x.u0[j] - x.lo[j]
            }
        };
        let scale = (0..2 * n).fold(1.0_f64, |a, i| a.max(rhs(i).abs()));
        if (0..2 * n).any(|i| rhs(i) < -1e-12 * scale) {
            return 0.0;
        }
        // Row 2 j: u1_j m + b_j (s+ - s-) <= hi_j - u0_j; row 2 j + 1 the
        // same negated, <= u0_j - lo_j.
        let a = |i: usize, v: usize| {
            let j = i / 2;
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            sign * if v == 0 {
                x.u1[j]
            } else if v <= k {
                x.b[(j, v - 1)]
            } else {
                -x.b[(j, v - 1 - k)]
            }
        };
        let objective = |v: usize| if v == 0 { 1.0 } else { 0.0 };
        match self.simplex.maximize(a, rhs, objective) {
            LpOutcome::Unbounded => f64::INFINITY,
            LpOutcome::Optimal(m) => {
                let z = self.simplex.x();
                for (l, sl) in s.iter_mut().enumerate() {
                    *sl = z[1 + l] - z[1 + k + l];
                }
                m.max(0.0)
            }
        }
    }
}
