//! Position inverse kinematics of one arm: closed form for the Scout's 3-DOF
//! geometry (Table III), damped least squares for any other chain.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::ModelError;
use crate::model::{Chain, JointKind, Robot};

/// Which of the two elbow solutions of the 3-DOF arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Elbow {
    /// The elbow above the line from the shoulder to the end effector:
    /// `theta3 >= 0` (positive `theta2`, `theta3` lower the arm in the DH
    /// convention of Table III).
    #[default]
    Up,
    /// The elbow below that line: `theta3 <= 0`.
    Down,
}

/// How a solution was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkMethod {
    /// The closed form of the DH geometry of Table III.
    ClosedForm,
    /// Damped least squares on the position Jacobian.
    DampedLeastSquares,
}

/// Joint values of one chain that put its end effector at the target.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The chain's joint values, base to tip.
    pub q: Vec<f64>,
    /// How they were found.
    pub method: IkMethod,
}

/// The DH lengths of a chain with the Scout arm's structure, if it has it.
struct ScoutGeometry {
    d1: f64,
    a2: f64,
    a3: f64,
}

const GEOMETRY_TOL: f64 = 1e-12;

fn scout_geometry(robot: &Robot, chain: &Chain) -> Option<ScoutGeometry> {
    if chain.dof() != 3 {
        return None;
    }
    let b: [&crate::model::Body; 3] = [
        &robot.bodies[chain.joints[0]],
        &robot.bodies[chain.joints[1]],
        &robot.bodies[chain.joints[2]],
    ];
    let z = Vector3::z();
    if b.iter()
        .any(|b| b.kind != JointKind::Revolute || (b.axis - z).norm() > GEOMETRY_TOL)
    {
        return None;
    }
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0); // Rx(-90 deg)
    let t1 = &b[1].origin;
    let t2 = &b[2].origin;
    let tip = chain.tip.translation;
    let ok = (t1.rotation - rx).norm() < GEOMETRY_TOL
        && t1.translation.x.abs() < GEOMETRY_TOL
        && t1.translation.y.abs() < GEOMETRY_TOL
        && (t2.rotation - Matrix3::identity()).norm() < GEOMETRY_TOL
        && t2.translation.y.abs() < GEOMETRY_TOL
        && t2.translation.z.abs() < GEOMETRY_TOL
        && tip.y.abs() < GEOMETRY_TOL
        && tip.z.abs() < GEOMETRY_TOL
        && t2.translation.x > 0.0
        && tip.x > 0.0;
    ok.then_some(ScoutGeometry {
        d1: t1.translation.z,
        a2: t2.translation.x,
        a3: tip.x,
    })
}

fn wrap(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

impl Robot {
    /// Joint values of chain `ee` that place its end-effector point at
    /// `target` (world coordinates).
    ///
    /// For a chain with the Scout arm's structure (Table III: joint 1 about the
    /// vertical, offset `d1`, `alpha1 = -90 deg`, then two parallel joints with
    /// links `a2`, `a3`) the closed form is used: with the target in the arm's
    /// base frame, `theta1 = atan2(y, x)`, `r = sqrt(x^2 + y^2)`, `h = d1 - z`,
    /// `cos theta3 = (r^2 + h^2 - a2^2 - a3^2) / (2 a2 a3)` (the sign of
    /// `theta3` picks the [`Elbow`]), `theta2 = atan2(h, r) - atan2(a3 sin theta3,
    /// a2 + a3 cos theta3)`. A target outside the annulus of radii `|a2 - a3|`
    /// and `a2 + a3` about the shoulder is [`ModelError::Unreachable`]; a
    /// solution outside the joint limits is [`ModelError::OutsideJointLimits`].
    ///
    /// Any other chain is solved by damped least squares from `seed` (or the
    /// middle of the joint ranges).
    pub fn inverse_kinematics(
        &self,
        ee: usize,
        target: &Vector3<f64>,
        elbow: Elbow,
        seed: Option<&[f64]>,
    ) -> Result<IkSolution, ModelError> {
        if !target.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                name: "IK target".into(),
            });
        }
        let chain = self.chain(ee)?.clone();
        let q = match scout_geometry(self, &chain) {
            Some(g) => IkSolution {
                q: self.closed_form(&chain, &g, target, elbow)?,
                method: IkMethod::ClosedForm,
            },
            None => IkSolution {
                q: self.damped_least_squares(ee, &chain, target, seed)?,
                method: IkMethod::DampedLeastSquares,
            },
        };
        for (k, value) in q.q.iter().enumerate() {
            let b = &self.bodies[chain.joints[k]];
            if *value < b.lower || *value > b.upper {
                return Err(ModelError::OutsideJointLimits {
                    joint: b.joint.clone(),
                    value: *value,
                    lower: b.lower,
                    upper: b.upper,
                });
            }
        }
        Ok(q)
    }

    fn closed_form(
        &self,
        chain: &Chain,
        g: &ScoutGeometry,
        target: &Vector3<f64>,
        elbow: Elbow,
    ) -> Result<Vec<f64>, ModelError> {
        // Arm base frame = frame of joint 1 at q1 = 0.
        let base = &self.bodies[chain.joints[0]].origin;
        let p = base.rotation.transpose() * (target - base.translation);
        let r_xy = (p.x * p.x + p.y * p.y).sqrt();
        let theta1 = if r_xy < 1e-12 { 0.0 } else { p.y.atan2(p.x) };
        let (r, h) = (r_xy, g.d1 - p.z);
        let distance = (r * r + h * h).sqrt();
        let d = (r * r + h * h - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3);
        if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&d) {
            return Err(ModelError::Unreachable {
                distance,
                reach_min: (g.a2 - g.a3).abs(),
                reach_max: g.a2 + g.a3,
            });
        }
        let c3 = d.clamp(-1.0, 1.0);
        let solve = |theta3: f64| {
            let theta2 = h.atan2(r) - (g.a3 * theta3.sin()).atan2(g.a2 + g.a3 * theta3.cos());
            (wrap(theta2), theta3)
        };
        let (theta2, theta3) = match elbow {
            Elbow::Up => solve(c3.acos()),
            Elbow::Down => solve(-c3.acos()),
        };
        Ok(vec![theta1, theta2, theta3])
    }

    fn damped_least_squares(
        &self,
        ee: usize,
        chain: &Chain,
        target: &Vector3<f64>,
        seed: Option<&[f64]>,
    ) -> Result<Vec<f64>, ModelError> {
        const ITERATIONS: usize = 500;
        const TOL: f64 = 1e-12;
        let n = self.dof();
        let mut q = vec![0.0; n];
        for &k in &chain.joints {
            let b = &self.bodies[k];
            q[k] = if b.lower.is_finite() && b.upper.is_finite() {
                0.5 * (b.lower + b.upper)
            } else {
                0.0
            };
        }
        if let Some(s) = seed {
            crate::data::check_len("IK seed", s.len(), chain.dof())?;
            crate::data::check_finite("IK seed", s)?;
            for (&k, v) in chain.joints.iter().zip(s) {
                q[k] = *v;
            }
        }
        let mut data = self.data();
        let zeros = vec![0.0; n];
        let mut jac = DMatrix::zeros(6, n);
        let mut lambda = 1e-2;
        let mut residual = f64::INFINITY;
        for _ in 0..ITERATIONS {
            self.update(&mut data, &q, &zeros)?;
            let e = target - self.ee_pose(&data, ee)?.translation;
            residual = e.norm();
            if residual < TOL {
                return Ok(chain.joints.iter().map(|&k| q[k]).collect());
            }
            self.jacobian_into(&data, ee, &mut jac)?;
            let jp = nalgebra::Matrix3xX::from_fn(chain.dof(), |r, c| jac[(r, chain.joints[c])]);
            // Joints pinned at a limit that the step would push past drop out
            // of the step (a small active-set loop), so the iteration does not
            // stall against a limit.
            let mut free = vec![true; chain.dof()];
            let mut trial = q.clone();
            for _ in 0..=chain.dof() {
                let mut jf = jp.clone();
                for (c, f) in free.iter().enumerate() {
                    if !f {
                        jf.column_mut(c).fill(0.0);
                    }
                }
                let jjt = &jf * jf.transpose() + Matrix3::identity() * (lambda * lambda);
                let Some(inv) = jjt.try_inverse() else {
                    break;
                };
                let step: DVector<f64> = jf.transpose() * (inv * e);
                let mut pinned = false;
                for (c, &k) in chain.joints.iter().enumerate() {
                    let b = &self.bodies[k];
                    let v = q[k] + step[c];
                    trial[k] = v.clamp(b.lower, b.upper);
                    if free[c] && trial[k] != v {
                        free[c] = false;
                        pinned = true;
                    }
                }
                if !pinned {
                    break;
                }
            }
            self.update(&mut data, &trial, &zeros)?;
            let e_trial = (target - self.ee_pose(&data, ee)?.translation).norm();
            if e_trial < residual {
                q = trial;
                lambda = (lambda * 0.3).max(1e-12);
            } else {
                lambda *= 4.0;
                if lambda > 1e6 {
                    break;
                }
            }
        }
        Err(ModelError::IkNoConvergence {
            iterations: ITERATIONS,
            residual,
        })
    }
}
