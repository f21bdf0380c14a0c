//! The payload and its optimal distribution between the arms, eqs (40)-(46).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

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

/// The point about which [`Balance::ForceAndMoment`] is taken for a
/// point-mass payload held at the grippers `grippers`: the point nearest to
/// `object` where forces at the grippers can balance the weight of a mass
/// placed there.
///
/// - One gripper: the gripper itself (a point contact makes no moment about
///   itself, and a force through any other point needs one).
/// - Grippers on one line (two grippers always): the point of the line
///   nearest to `object`, [`centre_on_grip_line`] (the moment about the line
///   cannot be made, and a force through the line has none).
/// - Three or more grippers not on one line: `object` itself (point forces at
///   three non-collinear points produce any wrench, eq 43 has full rank).
///
/// Grippers count as collinear when every one is within `1e-12` of the
/// largest spacing from the line through the first and the farthest; all at
/// one point gives that point. `object` for no gripper.
pub fn grip_centre(grippers: &[Vector3<f64>], object: &Vector3<f64>) -> Vector3<f64> {
    match grippers {
        [] => *object,
        [p] => *p,
        [a, b] => centre_on_grip_line(a, b, object),
        [first, ..] => {
            let mut far = Vector3::zeros();
            for p in grippers {
                let d = p - first;
                if d.norm_squared() > far.norm_squared() {
                    far = d;
                }
            }
            let len = far.norm();
            if len == 0.0 {
                return *first;
            }
            let e = far / len;
            let collinear = grippers.iter().all(|p| {
                let r = p - first;
                (r - e * r.dot(&e)).norm() <= 1e-12 * len
            });
            if collinear {
                centre_on_grip_line(first, &(first + far), object)
            } else {
                *object
            }
        }
    }
}

/// The optimal split of a payload's wrench between the grippers, eqs (39)-(46).
///
/// Gripper `i` sees the force `f_e,i` at its end-effector point, and the
/// actuators must supply (eq 39)
/// `u = tau - sum_i J_i^T f_e,i`, `tau = M q_ddot + C q_dot + G + b`,
/// with `J_i` the 3 x n position Jacobian of gripper `i` over the whole
/// robot's joints (zero outside its chain). The split minimises
/// `1/2 u^T Qbar u` subject to the balance of the wrench (eq 43), either the
/// force `sum_i f_e,i = f_e` ([`Balance::Force`]) or also the moment
/// `sum_i (p_i - p_obj) x f_e,i = n_e` ([`Balance::ForceAndMoment`]).
///
/// With `J = [J_1; ...; J_N]` (3N x n), `H = J Qbar J^T`, `g = J Qbar tau`
/// and `A = [A_1 ... A_N]`, `A_i = [I; (p_i - p_obj) x]`, stationarity
/// (eq 44) gives `f = H^-1 (g - A^T gamma)` and the constraint the
/// multiplier (eq 45) `gamma = (A H^-1 A^T)^+ (A H^-1 g - w)`; for square,
/// invertible `J_i` this is the paper's eq (46).
///
/// **Weights.** One `Qbar_i` per chain, over that chain's joints; the
/// robot's `Qbar` is their sum `sum_i P_i^T Qbar_i P_i` (`P_i` picks chain
/// `i`'s joints), so each chain's cost `u_i^T Qbar_i u_i` is counted and a
/// joint shared by several chains (a torso) is weighted by every chain that
/// rides on it (identity weights give it the number of those chains).
///
/// **Paths.** With independent chains `Qbar` and `H` are block-diagonal and
/// the distribution is solved chain by chain (`H_i = J_i Qbar_i J_i^T`,
/// 3 x 3 each); chains sharing joints couple `H` and the whole 3N x 3N
/// problem is solved by a Cholesky factorisation in a workspace made here.
/// [`LoadDistribution::new_coupled`] takes the whole-robot path also for
/// independent chains (the same problem; it checks one path against the
/// other). One gripper needs no solve: the force balance fixes
/// `f_e,1 = f_e`.
///
/// `H` must be invertible (with two or more grippers): a singular arm is
/// [`ModelError::Singular`], never a NaN. A moment the grippers cannot make
/// (about the line through two grippers, or any moment of one gripper about
/// another point, [`ModelError::SingleGripperMoment`]) is an error; take the
/// moment about [`grip_centre`] for a point-mass payload.
#[derive(Debug, Clone)]
pub struct LoadDistribution {
    /// Weight `Qbar_i` of each chain (d_i x d_i, symmetric positive definite).
    weights: Vec<DMatrix<f64>>,
    // Workspace of the per-chain path, one entry per chain.
    h_inv: Vec<Matrix3<f64>>,
    g: Vec<Vector3<f64>>,
    /// `tau = tau_rb + b` of the step.
    tau: Vec<f64>,
    /// RNEA output of [`LoadDistribution::distribute`].
    tau_rb: Vec<f64>,
    /// The grippers' positions `p_i` of the step.
    grippers: Vec<Vector3<f64>>,
    /// The whole-robot workspace, when the chains share joints or it is asked.
    coupled: Option<Coupled>,
}

/// Workspace of the whole-robot formulation (3N x n and 3N x 3N), made once.
#[derive(Debug, Clone)]
struct Coupled {
    /// `Qbar = sum_i P_i^T Qbar_i P_i` (n x n).
    w: DMatrix<f64>,
    /// `J = [J_1; ...; J_N]` (3N x n).
    j: DMatrix<f64>,
    /// `J Qbar` (3N x n).
    jw: DMatrix<f64>,
    /// `H = J Qbar J^T`, then its Cholesky factor (lower triangle).
    h: DMatrix<f64>,
    /// `g = J Qbar tau`, then `H^-1 g` (3N).
    y: DVector<f64>,
    /// `A^T`, then `H^-1 A^T` (3N x 6).
    x: DMatrix<f64>,
}

impl Coupled {
    fn new(robot: &Robot, weights: &[DMatrix<f64>]) -> Coupled {
        let n = robot.dof();
        let m = 3 * robot.chains.len();
        let mut w = DMatrix::zeros(n, n);
        for (q, chain) in weights.iter().zip(&robot.chains) {
            for (a, &ka) in chain.joints.iter().enumerate() {
                for (b, &kb) in chain.joints.iter().enumerate() {
                    w[(ka, kb)] += q[(a, b)];
                }
            }
        }
        Coupled {
            w,
            j: DMatrix::zeros(m, n),
            jw: DMatrix::zeros(m, n),
            h: DMatrix::zeros(m, m),
            y: DVector::zeros(m),
            x: DMatrix::zeros(m, 6),
        }
    }

    /// Eqs (44)-(46) on the whole robot: `H = J Qbar J^T` (3N x 3N, coupled
    /// through shared joints) factored by Cholesky in the workspace.
    #[allow(clippy::too_many_arguments)]
    fn forces(
        &mut self,
        tau: &[f64],
        grippers: &[Vector3<f64>],
        robot: &Robot,
        data: &Data,
        wrench: &Vector6<f64>,
        object: &Vector3<f64>,
        balance: Balance,
        shares: &mut [Share],
    ) -> Result<(), ModelError> {
        let cp = self;
        let n = robot.dof();
        let m = 3 * robot.chains.len();
        cp.j.fill(0.0);
        for (c, chain) in robot.chains.iter().enumerate() {
            let p = grippers[c];
            for &k in &chain.joints {
                let col = jacobian_column(data, k, &p);
                for r in 0..3 {
                    cp.j[(3 * c + r, k)] = col[r];
                }
            }
        }
        // J Qbar by hand: a dynamic-size product would allocate packing buffers.
        for a in 0..m {
            for k in 0..n {
                let mut sum = 0.0;
                for l in 0..n {
                    sum += cp.j[(a, l)] * cp.w[(l, k)];
                }
                cp.jw[(a, k)] = sum;
            }
        }
        for a in 0..m {
            for b in 0..=a {
                let mut sum = 0.0;
                for k in 0..n {
                    sum += cp.jw[(a, k)] * cp.j[(b, k)];
                }
                cp.h[(a, b)] = sum;
            }
            let mut sum = 0.0;
            for k in 0..n {
                sum += cp.jw[(a, k)] * tau[k];
            }
            cp.y[a] = sum;
        }
        cholesky_in_place(&mut cp.h).ok_or(ModelError::Singular {
            what: "grippers' Jacobian J Qbar J^T (an arm is at a singular posture)",
        })?;
        // A^T: column r < 3 picks force axis r of every gripper, column
        // 3 + r row r of (p_i - p_obj) x.
        cp.x.fill(0.0);
        for (c, p) in grippers.iter().enumerate() {
            let rx = (p - object).cross_matrix();
            for r in 0..3 {
                cp.x[(3 * c + r, r)] = 1.0;
                for col in 0..3 {
                    cp.x[(3 * c + col, 3 + r)] = rx[(r, col)];
                }
            }
        }
        // S = A H^-1 A^T and rhs = A H^-1 g - w.
        let mut s = Matrix6::<f64>::zeros();
        let mut rhs = Vector6::<f64>::zeros();
        for col in 0..6 {
            cholesky_solve_in_place(&cp.h, cp.x.column_mut(col));
        }
        cholesky_solve_in_place(&cp.h, cp.y.column_mut(0));
        for (c, p) in grippers.iter().enumerate() {
            let rx = (p - object).cross_matrix();
            // A_i = [I; rx] applied to the 3 rows of gripper i.
            for col in 0..6 {
                let xi = Vector3::new(
                    cp.x[(3 * c, col)],
                    cp.x[(3 * c + 1, col)],
                    cp.x[(3 * c + 2, col)],
                );
                let ax = rx * xi;
                for r in 0..3 {
                    s[(r, col)] += xi[r];
                    s[(3 + r, col)] += ax[r];
                }
            }
            let yi = Vector3::new(cp.y[3 * c], cp.y[3 * c + 1], cp.y[3 * c + 2]);
            let ay = rx * yi;
            for r in 0..3 {
                rhs[r] += yi[r];
                rhs[3 + r] += ay[r];
            }
        }
        // Symmetric up to rounding; make it exactly so for the eigen-solve.
        let s = (s + s.transpose()) * 0.5;
        rhs -= wrench;
        let gamma = multiplier(grippers, object, balance, &s, &rhs)?;
        // f = H^-1 g - H^-1 A^T gamma.
        for (c, share) in shares.iter_mut().enumerate() {
            let mut f = Vector3::zeros();
            for r in 0..3 {
                let mut v = cp.y[3 * c + r];
                for col in 0..6 {
                    v -= cp.x[(3 * c + r, col)] * gamma[col];
                }
                f[r] = v;
            }
            share.force = f;
        }
        Ok(())
    }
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

/// Column `k` of the position Jacobian of the point `p`: `v_k + w_k x p`
/// from the joint's world-frame motion subspace.
fn jacobian_column(data: &Data, k: usize, p: &Vector3<f64>) -> Vector3<f64> {
    let st = &data.bodies[k].s;
    let w = Vector3::new(st[0], st[1], st[2]);
    Vector3::new(st[3], st[4], st[5]) + w.cross(p)
}

impl LoadDistribution {
    /// A distribution with one weight matrix `Qbar_i` per chain (Table IV:
    /// identity for both arms). Chains sharing joints take the whole-robot
    /// path, independent chains the per-chain one.
    pub fn new(robot: &Robot, weights: Vec<DMatrix<f64>>) -> Result<LoadDistribution, ModelError> {
        Self::checked(robot, weights, !robot.chains_independent())
    }

    /// As [`Self::new`], always on the whole-robot path (3N x 3N `H`), also
    /// for independent chains, where it solves the same problem as the
    /// per-chain path.
    pub fn new_coupled(
        robot: &Robot,
        weights: Vec<DMatrix<f64>>,
    ) -> Result<LoadDistribution, ModelError> {
        Self::checked(robot, weights, true)
    }

    /// Identity weights for every chain (Table IV).
    pub fn identity(robot: &Robot) -> LoadDistribution {
        let weights = robot
            .chains
            .iter()
            .map(|c| DMatrix::identity(c.dof(), c.dof()))
            .collect();
        Self::assemble(robot, weights, !robot.chains_independent())
    }

    fn checked(
        robot: &Robot,
        weights: Vec<DMatrix<f64>>,
        coupled: bool,
    ) -> Result<LoadDistribution, ModelError> {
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
        Ok(Self::assemble(robot, weights, coupled))
    }

    fn assemble(robot: &Robot, weights: Vec<DMatrix<f64>>, coupled: bool) -> LoadDistribution {
        let e = robot.chains.len();
        LoadDistribution {
            coupled: coupled.then(|| Coupled::new(robot, &weights)),
            weights,
            h_inv: vec![Matrix3::zeros(); e],
            g: vec![Vector3::zeros(); e],
            tau: vec![0.0; robot.dof()],
            tau_rb: vec![0.0; robot.dof()],
            grippers: vec![Vector3::zeros(); e],
        }
    }

    /// Whether this distribution solves the whole-robot problem (chains
    /// sharing joints, or made by [`Self::new_coupled`]).
    pub fn is_coupled(&self) -> bool {
        self.coupled.is_some()
    }

    /// Splits `wrench` (from [`Payload::wrench_on_arms`]) between the grippers
    /// at the `(q, q_dot)` of the last [`Robot::update`] and joint
    /// accelerations `qdd`, the moment taken about `object`; writes each
    /// gripper's share into `shares` and the optimal actuator torques
    /// `u = tau - sum_i J_i^T f_e,i` into `u`. Allocation-free.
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
        check_len("load-distribution workspace", self.tau_rb.len(), n)?;
        // tau = M qdd + C qd + G for every arm at once.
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
        check_len("load-distribution weights", self.weights.len(), e)?;
        check_len("load-distribution workspace", self.grippers.len(), e)?;
        for (w, c) in self.weights.iter().zip(&robot.chains) {
            check_len("load-distribution weight rows", w.nrows(), c.dof())?;
        }
        if let Some(cp) = &self.coupled {
            check_len("load-distribution workspace rows", cp.j.nrows(), 3 * e)?;
            check_len("load-distribution workspace columns", cp.j.ncols(), n)?;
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
        for c in 0..e {
            self.grippers[c] = robot.ee_pose(data, c)?.translation;
        }
        if e == 1 {
            // The force balance alone fixes the single gripper's force.
            shares[0].force = Vector3::new(wrench[0], wrench[1], wrench[2]);
        } else if let Some(cp) = self.coupled.as_mut() {
            cp.forces(
                &self.tau,
                &self.grippers,
                robot,
                data,
                wrench,
                object,
                balance,
                shares,
            )?;
        } else {
            self.per_chain_forces(robot, data, wrench, object, balance, shares)?;
        }
        self.finish(robot, data, wrench, object, balance, shares, u)
    }

    /// Eqs (44)-(46) chain by chain (block-diagonal `Qbar` and `H`).
    fn per_chain_forces(
        &mut self,
        robot: &Robot,
        data: &Data,
        wrench: &Vector6<f64>,
        object: &Vector3<f64>,
        balance: Balance,
        shares: &mut [Share],
    ) -> Result<(), ModelError> {
        let mut s = Matrix6::<f64>::zeros();
        let mut rhs = Vector6::<f64>::zeros();
        for (c, chain) in robot.chains.iter().enumerate() {
            let p = self.grippers[c];
            // H = J Qbar J^T and g = J Qbar tau over the chain's columns.
            let q = &self.weights[c];
            let mut h = Matrix3::zeros();
            let mut g = Vector3::zeros();
            for (a, &ka) in chain.joints.iter().enumerate() {
                let ja = jacobian_column(data, ka, &p);
                for (b, &kb) in chain.joints.iter().enumerate() {
                    let w = q[(a, b)];
                    if w == 0.0 {
                        continue;
                    }
                    let jb = jacobian_column(data, kb, &p);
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
        let gamma = multiplier(&self.grippers, object, balance, &s, &rhs)?;
        let gamma_f = Vector3::new(gamma[0], gamma[1], gamma[2]);
        let gamma_n = Vector3::new(gamma[3], gamma[4], gamma[5]);
        for (c, p) in self.grippers.iter().enumerate() {
            let r = (p - object).cross_matrix();
            let at_gamma = gamma_f + r.transpose() * gamma_n;
            shares[c].force = self.h_inv[c] * (self.g[c] - at_gamma);
        }
        Ok(())
    }

    /// `u = tau - sum_i J_i^T f_e,i`, the shares' percentages, and the check
    /// that the forces balance the wrench.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        robot: &Robot,
        data: &Data,
        wrench: &Vector6<f64>,
        object: &Vector3<f64>,
        balance: Balance,
        shares: &mut [Share],
        u: &mut [f64],
    ) -> Result<(), ModelError> {
        u.copy_from_slice(&self.tau);
        let total = Vector3::new(wrench[0], wrench[1], wrench[2]);
        let total_sq = total.norm_squared();
        let mut balance_error = Vector6::<f64>::zeros();
        // The size of the terms summed, for the rounding of the balance.
        let mut magnitude = wrench.norm();
        for (c, chain) in robot.chains.iter().enumerate() {
            let p = self.grippers[c];
            let f = shares[c].force;
            let arm = (p - object).cross(&f);
            let term = Vector6::new(f.x, f.y, f.z, arm.x, arm.y, arm.z);
            magnitude += term.norm();
            balance_error += term;
            shares[c].percent = if total_sq > 0.0 {
                100.0 * f.dot(&total) / total_sq
            } else {
                0.0
            };
            for &k in &chain.joints {
                u[k] -= jacobian_column(data, k, &p).dot(&f);
            }
        }
        balance_error -= wrench;
        // The force balance holds by construction (the solve of the
        // multiplier); with the moment a rank-deficient constraint may leave
        // a part of the wrench unbalanced, and that is refused: an error
        // above 1e-6 of the sum of the grippers' forces and moments. Rounding
        // stays below that even in a poorly conditioned posture (2e-9 of it
        // seen where an unstable loop had thrown the arms far off the path),
        // and an unbalanced moment is of the order of the wrench itself.
        if balance == Balance::ForceAndMoment && balance_error.norm() > 1e-6 * (1.0 + magnitude) {
            if robot.chains.len() == 1 {
                return Err(ModelError::SingleGripperMoment {
                    end_effector: robot.chains[0].end_effector.clone(),
                    distance: (self.grippers[0] - object).norm(),
                    moment: balance_error.norm(),
                });
            }
            return Err(ModelError::Singular {
                what: "grasp: the point contacts cannot balance the payload's moment about the line through them",
            });
        }
        Ok(())
    }
}

/// The multiplier `gamma` of eq (45) from `S = A H^-1 A^T` and
/// `rhs = A H^-1 g - w` (6 x 6 and 6; only the force rows for
/// [`Balance::Force`], where `S` is the sum of the grippers' compliances and
/// positive definite).
fn multiplier(
    grippers: &[Vector3<f64>],
    object: &Vector3<f64>,
    balance: Balance,
    s: &Matrix6<f64>,
    rhs: &Vector6<f64>,
) -> Result<Vector6<f64>, ModelError> {
    if balance == Balance::Force {
        let s3: Matrix3<f64> = s.fixed_view::<3, 3>(0, 0).into_owned();
        let r3 = Vector3::new(rhs[0], rhs[1], rhs[2]);
        let gm = invert_spd3(&s3).ok_or(ModelError::Singular {
            what: "sum of arm compliances",
        })? * r3;
        return Ok(Vector6::new(gm.x, gm.y, gm.z, 0.0, 0.0, 0.0));
    }
    if let Some(gm) = two_contact_multiplier(grippers, object, s, rhs) {
        return Ok(gm);
    }
    // With grippers on one line the moment about that line cannot be
    // produced: S has rank 5. A pseudo-inverse gives the multiplier, and the
    // balance check refuses a wrench that needs that moment.
    let eig = s.symmetric_eigen();
    let cut = 1e-10 * eig.eigenvalues.abs().max();
    let mut gm = Vector6::zeros();
    for k in 0..6 {
        let lam = eig.eigenvalues[k];
        if lam > cut {
            let v = eig.eigenvectors.column(k);
            gm += v * (v.dot(rhs) / lam);
        }
    }
    Ok(gm)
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
    grippers: &[Vector3<f64>],
    object: &Vector3<f64>,
    s: &Matrix6<f64>,
    rhs: &Vector6<f64>,
) -> Option<Vector6<f64>> {
    let [a, b] = grippers else {
        return None;
    };
    let d = b - a;
    let len = d.norm();
    if len == 0.0 {
        return None;
    }
    let e = d / len;
    // The object's distance from the line, against the grippers' spacing.
    let off = (object - a) - e * (object - a).dot(&e);
    if off.norm() > 1e-12 * len {
        return None;
    }
    let v = Vector6::new(0.0, 0.0, 0.0, e.x, e.y, e.z);
    let sigma = s.trace() / 6.0;
    let m = s + v * v.transpose() * sigma;
    let r = rhs - v * v.dot(rhs);
    m.cholesky().map(|c| c.solve(&r))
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

/// Cholesky factorisation `H = L L^T` in place (lower triangle of `h`), `None`
/// when a pivot falls below `1e-12` of the largest diagonal entry (a
/// rank-deficient `H`: an arm at a singular posture) or is not finite.
fn cholesky_in_place(h: &mut DMatrix<f64>) -> Option<()> {
    let m = h.nrows();
    let mut scale: f64 = 0.0;
    for k in 0..m {
        scale = scale.max(h[(k, k)].abs());
    }
    for k in 0..m {
        let mut d = h[(k, k)];
        for p in 0..k {
            d -= h[(k, p)] * h[(k, p)];
        }
        if !d.is_finite() || d <= 1e-12 * scale {
            return None;
        }
        let l = d.sqrt();
        h[(k, k)] = l;
        for i in k + 1..m {
            let mut v = h[(i, k)];
            for p in 0..k {
                v -= h[(i, p)] * h[(k, p)];
            }
            h[(i, k)] = v / l;
        }
    }
    Some(())
}

/// Solves `L L^T x = b` in place with the factor of [`cholesky_in_place`].
fn cholesky_solve_in_place<S>(
    l: &DMatrix<f64>,
    mut b: nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::U1, S>,
) where
    S: nalgebra::StorageMut<f64, nalgebra::Dyn, nalgebra::U1>,
{
    let m = l.nrows();
    for i in 0..m {
        let mut v = b[i];
        for p in 0..i {
            v -= l[(i, p)] * b[p];
        }
        b[i] = v / l[(i, i)];
    }
    for i in (0..m).rev() {
        let mut v = b[i];
        for p in i + 1..m {
            v -= l[(p, i)] * b[p];
        }
        b[i] = v / l[(i, i)];
    }
}
