//! End-effector kinematics: pose, geometric Jacobian, `J_dot q_dot`.

use nalgebra::{DMatrix, Dim, Matrix, StorageMut, Vector3, Vector6};

use crate::data::{check_len, Data};
use crate::error::ModelError;
use crate::model::{Chain, Robot};
use crate::spatial::{angular, linear, Transform};

impl Robot {
    pub(crate) fn chain(&self, ee: usize) -> Result<&Chain, ModelError> {
        self.chains.get(ee).ok_or(ModelError::NoSuchEndEffector {
            index: ee,
            count: self.chains.len(),
        })
    }

    /// World pose of end effector `ee` (forward kinematics) at the state of the
    /// last [`Robot::update`].
    pub fn ee_pose(&self, data: &Data, ee: usize) -> Result<Transform, ModelError> {
        let chain = self.chain(ee)?;
        check_len("data", data.bodies.len(), self.dof())?;
        Ok(data.bodies[chain.body()].pose.compose(&chain.tip))
    }

    /// Geometric Jacobian of end effector `ee` (6 x n, rows: linear velocity of
    /// the end-effector point in world axes, then angular velocity), the
    /// `J_i` of eqs (39)-(46). Columns of joints off the chain are zero.
    pub fn jacobian_into<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
        &self,
        data: &Data,
        ee: usize,
        out: &mut Matrix<f64, R, C, S>,
    ) -> Result<(), ModelError> {
        let n = self.dof();
        check_len("Jacobian rows", out.nrows(), 6)?;
        check_len("Jacobian columns", out.ncols(), n)?;
        let p = self.ee_pose(data, ee)?.translation;
        let chain = self.chain(ee)?;
        out.fill(0.0);
        for &j in &chain.joints {
            let s = &data.bodies[j].s;
            let w = angular(s);
            let v = linear(s) + w.cross(&p);
            for r in 0..3 {
                out[(r, j)] = v[r];
                out[(r + 3, j)] = w[r];
            }
        }
        Ok(())
    }

    /// `J_dot q_dot` of end effector `ee` into `out`: the classical
    /// acceleration of the end-effector point (linear, then angular) when
    /// `q_ddot = 0`, at the state of the last [`Robot::update`].
    pub fn jacobian_dot_qd_into(
        &self,
        data: &Data,
        ee: usize,
        out: &mut Vector6<f64>,
    ) -> Result<(), ModelError> {
        let p = self.ee_pose(data, ee)?.translation;
        let chain = self.chain(ee)?;
        let mut a = Vector6::zeros();
        for &j in &chain.joints {
            a += data.bodies[j].sdot * data.qd[j];
        }
        let v = &data.bodies[chain.body()].v;
        let w: Vector3<f64> = angular(v);
        let p_dot = linear(v) + w.cross(&p);
        let alpha = angular(&a);
        let p_ddot = linear(&a) + alpha.cross(&p) + w.cross(&p_dot);
        *out = Vector6::new(
            p_ddot[0], p_ddot[1], p_ddot[2], alpha[0], alpha[1], alpha[2],
        );
        Ok(())
    }

    /// Position Jacobians of all end effectors stacked (`3 m x n` for `m`
    /// end effectors: rows `3 i .. 3 i + 3` are the linear rows of
    /// [`Robot::jacobian_into`] for end effector `i`), at the state of the
    /// last [`Robot::update`]. A joint shared by two chains (a torso) has a
    /// non-zero column in both row blocks.
    pub fn stacked_position_jacobian_into(
        &self,
        data: &Data,
        out: &mut DMatrix<f64>,
    ) -> Result<(), ModelError> {
        check_len("stacked Jacobian rows", out.nrows(), 3 * self.chains.len())?;
        check_len("stacked Jacobian columns", out.ncols(), self.dof())?;
        check_len("data", data.bodies.len(), self.dof())?;
        out.fill(0.0);
        for (i, chain) in self.chains.iter().enumerate() {
            let p = data.bodies[chain.body()]
                .pose
                .compose(&chain.tip)
                .translation;
            for &j in &chain.joints {
                let s = &data.bodies[j].s;
                let v = linear(s) + angular(s).cross(&p);
                for r in 0..3 {
                    out[(3 * i + r, j)] = v[r];
                }
            }
        }
        Ok(())
    }
}
