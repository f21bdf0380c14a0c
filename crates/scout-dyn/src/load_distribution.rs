//! The payload and its optimal distribution between the arms, eqs (40)-(46).

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

use crate::data::{check_finite, check_len, Data};
use crate::error::ModelError;
use crate::model::Robot;

/// A rigid payload held by the end effectors (eq 40): mass `m_p` and, about
/// its centre of mass, the inertia `I_p` (zero for the point load of the
/// paper's experiment, section 4.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Mass `m_p` (kg).
    pub mass: f64,
    /// Rotational inertia `I_p` about the centre of mass, world axes (kg m^2).
    pub inertia: Matrix3<f64>,
}

impl Payload {
    /// A point mass (the paper's "spot load").
    pub fn point(mass: f64) -> Result<Payload, ModelError> {
        Payload::new(mass, Matrix3::zeros())
    }

    /// A payload with inertia; `mass >= 0`, `inertia` symmetric positive
    /// semi-definite.
    pub fn new(mass: f64, inertia: Matrix3<f64>) -> Result<Payload, ModelError> {
        if !mass.is_finite() || !inertia.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                name: "payload".into(),
            });
        }
        if mass < 0.0 {
            return Err(ModelError::NonPositiveMass {
                link: "payload".into(),
                mass,
            });
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        if (inertia - sym).abs().max() > 1e-12 * inertia.abs().max().max(1e-300)
            || sym.symmetric_eigenvalues().min() < -1e-15
        {
            return Err(ModelError::InertiaNotPositiveDefinite {
                link: "payload".into(),
                min_eigenvalue: sym.symmetric_eigenvalues().min(),
            });
        }
        // The principal moments of a rigid body are sums of second moments
        // of its mass, I_1 = int (y^2 + z^2) dm and so on, hence
        // I_1 + I_2 - I_3 = 2 int z^2 dm >= 0.
        let mut moments: [f64; 3] = sym.symmetric_eigenvalues().into();
        moments.sort_by(f64::total_cmp);
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9) {
            return Err(ModelError::InertiaTriangleInequality {
                link: "payload".into(),
                moments,
            });
        }
        Ok(Payload { mass, inertia: sym })
    }

    /// Eq (40): the wrench `f_e = sum_i f_e,i` that the object exerts on the
    /// arms, `[force; moment about its centre]`, for the object's motion
    /// (acceleration `a`, angular velocity `w`, angular acceleration `w_dot`):
    ///
    /// `force = -m_p (a - g)`, `moment = -(I_p w_dot + w x I_p w)`,
    ///
    /// with `g` the gravity vector (the paper's `m_p g` term is the weight).
    pub fn wrench_on_arms(
        &self,
        gravity: &Vector3<f64>,
        a: &Vector3<f64>,
        w: &Vector3<f64>,
        w_dot: &Vector3<f64>,
    ) -> Vector6<f64> {
        let f = -(a - gravity) * self.mass;
        let n = -(self.inertia * w_dot + w.cross(&(self.inertia * w)));
        Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
    }
}

/// What the distribution must balance: the total force only (a point load:
/// the arms' moments about the object are free), or force and moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Balance {
    /// `sum_i f_e,i = f_e` (3 constraints).
    Force,
    /// Also `sum_i (p_i - p_obj) x f_e,i = n_e` (6 constraints).
    ForceAndMoment,
}

/// How a payload's wrench is split between the arms' grippers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LoadSplit {
    /// The optimal distribution of eqs (43)-(46) ([`LoadDistribution`]),
    /// balancing force and moment: with a rigid grasp it may add an internal
    /// force along the line between the grippers, even with no payload.
    #[default]
    Optimal,
    /// Each of the `n` grippers carries `f_e / n` (the textbook halving for two
    /// arms): no internal force.
    Equal,
}

/// The equal split of `wrench`'s force between `shares.len()` grippers: each
/// gets `f_e / n` and `100 / n` percent.
pub fn equal_shares(wrench: &Vector6<f64>, shares: &mut [Share]) {
    let n = shares.len().max(1) as f64;
    let f = Vector3::new(wrench[0], wrench[1], wrench[2]) / n;
    for s in shares.iter_mut() {
        *s = Share {
            force: f,
            percent: 100.0 / n,
        };
    }
}

/// The point of the line through the two grippers `a`, `b` closest to
/// `object`: where a point-mass payload held at two points hangs. Forces at
/// two points balance the moment of a force through a point of their line
/// (the moment about the line itself is zero), so [`Balance::ForceAndMoment`]
/// about this point is always feasible, also when tracking errors move the
/// grippers off the desired centre's line. `object` when `a == b`.
pub fn centre_on_grip_line(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    object: &Vector3<f64>,
) -> Vector3<f64> {
    let d = b - a;
    let dd = d.norm_squared();
    if dd == 0.0 {
        return *object;
    }
    a + d * ((object - a).dot(&d) / dd)
}

/// The optimal split of a payload's wrench between the arms, eqs (43)-(46).
///
/// Each arm `i` sees the force `f_e,i` at its end-effector point, and its
/// actuators must supply (eq 39)
/// `u_i = tau_i - J_i^T f_e,i`, `tau_i = M_i q_ddot_i + C_i q_dot_i + G_i + b_i`.
/// The split minimises `1/2 sum_i u_i^T Qbar_i u_i` subject to the balance of
/// the wrench (eq 43). The stationarity condition (eq 44) gives
/// `f_e,i = H_i^-1 (J_i Qbar_i tau_i - A_i^T gamma)` with
/// `H_i = J_i Qbar_i J_i^T` and `A_i = [I; (p_i - p_obj) x]`, and the
/// constraint gives the multiplier (eq 45)
/// `gamma = (sum_i A_i H_i^-1 A_i^T)^-1 (sum_i A_i H_i^-1 J_i Qbar_i tau_i - w)`.
/// For square, invertible `J_i` this is the paper's eq (46). Here `J_i` is the
/// position Jacobian (3 x d_i); it need not be square, only `H_i` must be
/// invertible: a singular arm is [`ModelError::Singular`], never a NaN.
#[derive(Debug, Clone)]
pub struct LoadDistribution {
    /// Weight `Qbar_i` of each chain (d_i x d_i, symmetric positive definite).
    weights: Vec<DMatrix<f64>>,
    // Workspace, one entry per chain.
    h_inv: Vec<Matrix3<f64>>,
    g: Vec<Vector3<f64>>,
    tau: Vec<f64>,
    /// RNEA output of [`LoadDistribution::distribute`].
    tau_rb: Vec<f64>,
}

/// The result of one distribution, eq (46).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    /// Force `f_e,i` the object exerts on the arm's end effector (N).
    pub force: Vector3<f64>,
    /// The arm's share of the total force in percent: the projection
    /// `100 f_e,i . f_e / |f_e|^2` (the shares add up to 100).
    pub percent: f64,
}

impl LoadDistribution {
    /// A distribution with one weight matrix `Qbar_i` per chain (Table IV:
    /// identity for both arms).
    pub fn new(robot: &Robot, weights: Vec<DMatrix<f64>>) -> Result<LoadDistribution, ModelError> {
        check_len(
            "load-distribution weights",
            weights.len(),
            robot.chains.len(),
        )?;
        for (w, c) in weights.iter().zip(&robot.chains) {
            check_len("load-distribution weight rows", w.nrows(), c.dof())?;
            check_len("load-distribution weight columns", w.ncols(), c.dof())?;
            check_finite("load-distribution weight", w.as_slice())?;
            if (w - w.transpose()).abs().max() > 1e-12 * w.abs().max()
                || w.clone().cholesky().is_none()
            {
                return Err(ModelError::Singular {
                    what: "load-distribution weight Qbar (must be symmetric positive definite)",
                });
            }
        }
        let e = robot.chains.len();
        Ok(LoadDistribution {
            weights,
            h_inv: vec![Matrix3::zeros(); e],
            g: vec![Vector3::zeros(); e],
            tau: vec![0.0; robot.dof()],
            tau_rb: vec![0.0; robot.dof()],
        })
    }

    /// Identity weights for every chain (Table IV).
    pub fn identity(robot: &Robot) -> LoadDistribution {
        let weights = robot
            .chains
            .iter()
            .map(|c| DMatrix::identity(c.dof(), c.dof()))
            .collect();
        LoadDistribution {
            weights,
            h_inv: vec![Matrix3::zeros(); robot.chains.len()],
            g: vec![Vector3::zeros(); robot.chains.len()],
            tau: vec![0.0; robot.dof()],
            tau_rb: vec![0.0; robot.dof()],
        }
    }

    /// Splits `wrench` (from [`Payload::wrench_on_arms`]) between the arms at
    /// the `(q, q_dot)` of the last [`Robot::update`] and joint accelerations
    /// `qdd`; writes each arm's share into `shares` and the optimal actuator
    /// torques `u = tau - J^T f_e` into `u`. Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub fn distribute(
        &mut self,
        robot: &Robot,
        data: &mut Data,
        qdd: &[f64],
        wrench: &Vector6<f64>,
        object: &Vector3<f64>,
        balance: Balance,
        shares: &mut [Share],
        u: &mut [f64],
    ) -> Result<(), ModelError> {
        let n = robot.dof();
        check_len("load-distribution workspace", self.tau.len(), n)?;
        // tau = M qdd + C qd + G for every arm at once.
        // Same length as `tau` (checked above): both are made for the robot.
        let mut tau = std::mem::take(&mut self.tau_rb);
        let mut tau_vec = nalgebra::DVectorViewMut::from_slice(&mut tau, n);
        let r = robot.rnea_into(data, qdd, &mut tau_vec);
        let out = r.and_then(|_| {
            self.distribute_torques(robot, data, &tau, wrench, object, balance, shares, u)
        });
        self.tau_rb = tau;
        out
    }

    /// As [`Self::distribute`] with the rigid-body inverse dynamics
    /// `tau_rb = M qdd + C qd + G` already known (a controller that has M, C
    /// and G of the step saves the RNEA pass); friction is added here.
    #[allow(clippy::too_many_arguments)]
    pub fn distribute_torques(
        &mut self,
        robot: &Robot,
        data: &mut Data,
        tau_rb: &[f64],
        wrench: &Vector6<f64>,
        object: &Vector3<f64>,
        balance: Balance,
        shares: &mut [Share],
        u: &mut [f64],
    ) -> Result<(), ModelError> {
        let n = robot.dof();
        let e = robot.chains.len();
        check_len("shares", shares.len(), e)?;
        check_len("u", u.len(), n)?;
        check_len("tau_rb", tau_rb.len(), n)?;
        check_len("load-distribution workspace", self.tau.len(), n)?;
        if let Some((joint, first, second)) = shared_joint(robot) {
            return Err(ModelError::ChainsShareJoint {
                what: "the load distribution (eqs 43-46)",
                joint: robot.bodies[joint].joint.clone(),
                first: robot.chains[first].end_effector.clone(),
                second: robot.chains[second].end_effector.clone(),
            });
        }
        if !wrench.iter().chain(object.iter()).all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                name: "payload wrench".into(),
            });
        }
        if !tau_rb.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                name: "inverse-dynamics torques".into(),
            });
        }
        for k in 0..n {
            self.tau[k] = tau_rb[k] + robot.friction[k].torque(data.qd[k]);
        }
        let rows = match balance {
            Balance::Force => 3,
            Balance::ForceAndMoment => 6,
        };
        let mut s = Matrix6::<f64>::zeros();
        let mut rhs = Vector6::<f64>::zeros();
        for (c, chain) in robot.chains.iter().enumerate() {
            let p = robot.ee_pose(data, c)?.translation;
            let jcols = |k: usize| {
                let st = &data.bodies[k].s;
                let w = Vector3::new(st[0], st[1], st[2]);
                Vector3::new(st[3], st[4], st[5]) + w.cross(&p)
            };
            // H = J Qbar J^T and g = J Qbar tau over the chain's columns.
            let q = &self.weights[c];
            let mut h = Matrix3::zeros();
            let mut g = Vector3::zeros();
            for (a, &ka) in chain.joints.iter().enumerate() {
                let ja = jcols(ka);
                for (b, &kb) in chain.joints.iter().enumerate() {
                    let w = q[(a, b)];
                    if w == 0.0 {
                        continue;
                    }
                    let jb = jcols(kb);
                    h += ja * jb.transpose() * w;
                    g += ja * (w * self.tau[kb]);
                }
            }
            let h_inv = invert_spd3(&h).ok_or(ModelError::Singular {
                what: "arm Jacobian J Qbar J^T (the arm is at a singular posture)",
            })?;
            self.h_inv[c] = h_inv;
            self.g[c] = g;
            // A H^-1 A^T and A H^-1 g with A = [I; r x].
            let r = (p - object).cross_matrix();
            let hg = h_inv * g;
            let mut a_mat = nalgebra::Matrix6x3::<f64>::zeros();
            a_mat
                .fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            a_mat.fixed_view_mut::<3, 3>(3, 0).copy_from(&r);
            s += a_mat * h_inv * a_mat.transpose();
            rhs += a_mat * hg;
        }
        rhs -= wrench;
        let gamma = if rows == 3 {
            let s3: Matrix3<f64> = s.fixed_view::<3, 3>(0, 0).into_owned();
            let r3 = Vector3::new(rhs[0], rhs[1], rhs[2]);
            let gm = invert_spd3(&s3).ok_or(ModelError::Singular {
                what: "sum of arm compliances",
            })? * r3;
            Vector6::new(gm.x, gm.y, gm.z, 0.0, 0.0, 0.0)
        } else if let Some(gm) = two_contact_multiplier(robot, data, object, &s, &rhs)? {
            gm
        } else {
            // With two point contacts the moment about the line through them
            // cannot be produced: S has rank 5. A pseudo-inverse gives the
            // multiplier, and the balance check below refuses a wrench that
            // needs that moment.
            let eig = s.symmetric_eigen();
            let cut = 1e-10 * eig.eigenvalues.abs().max();
            let mut gm = Vector6::zeros();
            for k in 0..6 {
                let lam = eig.eigenvalues[k];
                if lam > cut {
                    let v = eig.eigenvectors.column(k);
                    gm += v * (v.dot(&rhs) / lam);
                }
            }
            gm
        };
        let total = Vector3::new(wrench[0], wrench[1], wrench[2]);
        let total_sq = total.norm_squared();
        let mut balance_error = Vector6::<f64>::zeros();
        // The size of the terms summed, for the rounding of the balance.
        let mut magnitude = wrench.norm();
        for (c, chain) in robot.chains.iter().enumerate() {
            let p = robot.ee_pose(data, c)?.translation;
            let r = (p - object).cross_matrix();
            let gamma_f = Vector3::new(gamma[0], gamma[1], gamma[2]);
            let gamma_n = Vector3::new(gamma[3], gamma[4], gamma[5]);
            let at_gamma = gamma_f + r.transpose() * gamma_n;
            let f = self.h_inv[c] * (self.g[c] - at_gamma);
            let arm = (p - object).cross(&f);
            let term = Vector6::new(f.x, f.y, f.z, arm.x, arm.y, arm.z);
            magnitude += term.norm();
            balance_error += term;
            shares[c] = Share {
                force: f,
                percent: if total_sq > 0.0 {
                    100.0 * f.dot(&total) / total_sq
                } else {
                    0.0
                },
            };
            for &k in &chain.joints {
                let st = &data.bodies[k].s;
                let w = Vector3::new(st[0], st[1], st[2]);
                let jk = Vector3::new(st[3], st[4], st[5]) + w.cross(&p);
                u[k] = self.tau[k] - jk.dot(&f);
            }
        }
        balance_error -= wrench;
        // The force balance holds by construction (the 3 x 3 solve above);
        // with the moment the rank-5 pseudo-inverse may leave a part of the
        // wrench unbalanced, and that is refused: an error above 1e-6 of the
        // sum of the grippers' forces and moments. Rounding stays below that
        // even in a poorly conditioned posture (2e-9 of it seen where an
        // unstable loop had thrown the arms far off the path), and an
        // unbalanced moment is of the order of the wrench itself.
        if balance == Balance::ForceAndMoment && balance_error.norm() > 1e-6 * (1.0 + magnitude) {
            return Err(ModelError::Singular {
                what: "grasp: the point contacts cannot balance the payload's moment about the line through them",
            });
        }
        Ok(())
    }
}

/// The multiplier of [`Balance::ForceAndMoment`] for two grippers with the
/// object on the line through them (`None` otherwise: the general
/// pseudo-inverse then applies). `S = sum_i A_i H_i^-1 A_i^T` then has the
/// null vector `v = [0; e]`, `e` the line's direction (a moment about the
/// line moves neither gripper), and `(S + sigma v v^T) gamma = rhs - v (v .
/// rhs)` with `sigma = trace(S) / 6` gives the minimum-norm solution of `S
/// gamma = rhs` by one Cholesky factorisation instead of an eigen-
/// decomposition: `v^T gamma = v^T rhs' = 0` because `v^T S = 0`.
fn two_contact_multiplier(
    robot: &Robot,
    data: &Data,
    object: &Vector3<f64>,
    s: &Matrix6<f64>,
    rhs: &Vector6<f64>,
) -> Result<Option<Vector6<f64>>, ModelError> {
    if robot.chains.len() != 2 {
        return Ok(None);
    }
    let a = robot.ee_pose(data, 0)?.translation;
    let b = robot.ee_pose(data, 1)?.translation;
    let d = b - a;
    let len = d.norm();
    if len == 0.0 {
        return Ok(None);
    }
    let e = d / len;
    // The object's distance from the line, against the grippers' spacing.
    let off = (object - a) - e * (object - a).dot(&e);
    if off.norm() > 1e-12 * len {
        return Ok(None);
    }
    let v = Vector6::new(0.0, 0.0, 0.0, e.x, e.y, e.z);
    let sigma = s.trace() / 6.0;
    let m = s + v * v.transpose() * sigma;
    let r = rhs - v * v.dot(rhs);
    Ok(m.cholesky().map(|c| c.solve(&r)))
}

/// Inverse of a symmetric positive definite 3x3 matrix, `None` if it is not
/// numerically so (`det / trace^3` below 1e-14, about a 1e-7 ratio of the
/// smallest to the largest eigenvalue).
fn invert_spd3(h: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let inv = crate::spd3::spd3_inverse(h)?;
    let d = h.determinant();
    let scale = h.trace().powi(3);
    if d.is_nan() || d <= 1e-14 * scale {
        return None;
    }
    Some(inv)
}

/// A joint on two chains `(joint, chain, other chain)`, if any; without
/// allocating (the chains' joint lists are ascending).
fn shared_joint(robot: &Robot) -> Option<(usize, usize, usize)> {
    for (a, ca) in robot.chains.iter().enumerate() {
        for (b, cb) in robot.chains.iter().enumerate().skip(a + 1) {
            let (mut i, mut k) = (0, 0);
            while i < ca.joints.len() && k < cb.joints.len() {
                match ca.joints[i].cmp(&cb.joints[k]) {
                    std::cmp::Ordering::Less => i += 1,
                    std::cmp::Ordering::Greater => k += 1,
                    std::cmp::Ordering::Equal => return Some((ca.joints[i], a, b)),
                }
            }
        }
    }
    None
}
