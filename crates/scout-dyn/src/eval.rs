//! One-shot evaluations that allocate their results: convenient outside the
//! control loop (scripts, tests, bindings). The loop uses [`Robot::update`]
//! with a [`crate::Data`] made once, or [`Robot::terms`].

use nalgebra::{DMatrix, DVector, Matrix3xX, Vector6};

use crate::error::ModelError;
use crate::model::Robot;
use crate::spatial::Transform;

impl Robot {
    /// Mass matrix `M(q)`.
    pub fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, &vec![0.0; self.dof()])?;
        let mut m = DMatrix::zeros(self.dof(), self.dof());
        self.mass_matrix_into(&data, &mut m)?;
        Ok(m)
    }

    /// Coriolis matrix `C(q, q_dot)`.
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, qd)?;
        let mut c = DMatrix::zeros(self.dof(), self.dof());
        self.coriolis_matrix_into(&mut data, &mut c)?;
        Ok(c)
    }

    /// Gravity torque `G(q)`.
    pub fn gravity_torque(&self, q: &[f64]) -> Result<DVector<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, &vec![0.0; self.dof()])?;
        let mut g = DVector::zeros(self.dof());
        self.gravity_into(&data, &mut g)?;
        Ok(g)
    }

    /// Inverse dynamics `M q_ddot + C q_dot + G`.
    pub fn rnea(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<DVector<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, qd)?;
        let mut tau = DVector::zeros(self.dof());
        self.rnea_into(&mut data, qdd, &mut tau)?;
        Ok(tau)
    }

    /// Forward kinematics: world pose of end effector `ee`.
    pub fn forward_kinematics(&self, q: &[f64], ee: usize) -> Result<Transform, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, &vec![0.0; self.dof()])?;
        self.ee_pose(&data, ee)
    }

    /// Geometric Jacobian (6 x n) of end effector `ee`.
    pub fn jacobian(&self, q: &[f64], ee: usize) -> Result<DMatrix<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, &vec![0.0; self.dof()])?;
        let mut j = DMatrix::zeros(6, self.dof());
        self.jacobian_into(&data, ee, &mut j)?;
        Ok(j)
    }

    /// Position Jacobian (3 x n): the linear rows of [`Robot::jacobian`].
    pub fn position_jacobian(&self, q: &[f64], ee: usize) -> Result<Matrix3xX<f64>, ModelError> {
        let j = self.jacobian(q, ee)?;
        Ok(Matrix3xX::from_fn(self.dof(), |r, c| j[(r, c)]))
    }

    /// `J_dot(q, q_dot) q_dot` of end effector `ee` (linear, then angular).
    pub fn jacobian_dot_qd(
        &self,
        q: &[f64],
        qd: &[f64],
        ee: usize,
    ) -> Result<Vector6<f64>, ModelError> {
        let mut data = self.data();
        self.update(&mut data, q, qd)?;
        let mut out = Vector6::zeros();
        self.jacobian_dot_qd_into(&data, ee, &mut out)?;
        Ok(out)
    }

    /// SDC matrices `(A, B)` of eqs (48)-(50) at `x = [q; q_dot]`.
    pub fn sdc(&self, q: &[f64], qd: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
        let n = self.dof();
        let mut data = self.data();
        self.update(&mut data, q, qd)?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        let mut b = DMatrix::zeros(2 * n, n);
        self.sdc_into(&mut data, &mut a, &mut b)?;
        Ok((a, b))
    }
}
