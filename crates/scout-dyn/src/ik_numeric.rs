//! Numerical position inverse kinematics of the whole robot: every end
//! effector at its target at once, joint limits respected, redundancy
//! resolved toward a rest posture.
//!
//! The end effectors' position Jacobians are stacked into one `3 m x n`
//! matrix `J` ([`Robot::stacked_position_jacobian_into`]), so chains that
//! share joints (a torso) are solved jointly. Two phases, both deterministic:
//!
//! 1. **Reach**: Levenberg-Marquardt on the stacked residual
//!    `e = p_target - f(q)` from the seed, `dq = J_f^T (J_f J_f^T + lambda^2 I)^-1 e`,
//!    where `J_f` is `J` with the columns of the joints pinned at a limit
//!    zeroed (a small active set: a joint the step would push past its limit
//!    is pinned there and the step recomputed).
//! 2. **Rest**: on the solution set, steps toward the rest posture
//!    projected on the null space of `J`, `z = (I - J^+ J)(q_rest - q)`,
//!    each followed by phase 1 to return to the targets, until the projected
//!    step vanishes: the solution is then a posture nearest the rest posture
//!    (locally) among those that reach the targets.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::data::{check_finite, check_len, Data};
use crate::error::ModelError;
use crate::model::Robot;

/// Settings of [`Robot::inverse_kinematics_all`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Largest admissible distance between the end effectors and their
    /// targets, over all of them (Euclidean norm of the stacked residual, m).
    /// Default 1e-12 m: a thousand times the rounding of a metre-sized arm.
    pub tolerance: f64,
    /// Levenberg-Marquardt iterations of each reach phase. Default 500.
    pub max_iterations: usize,
    /// Steps toward the rest posture. Default 200.
    pub max_rest_steps: usize,
    /// The rest phase ends when the projected step toward the rest posture
    /// is shorter than this (rad or m). Default 1e-10.
    pub rest_tolerance: f64,
    /// Largest change of any joint in one iteration (rad or m). Default
    /// 0.2: small enough that the linearisation holds, large enough to cross
    /// a workspace in a few dozen iterations.
    pub max_step: f64,
    /// Smallest admissible singular value of an end effector's position
    /// Jacobian at the solution (m/rad). Default 1e-4 m/rad.
    pub min_singular_value: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 500,
            max_rest_steps: 200,
            rest_tolerance: 1e-10,
            max_step: 0.2,
            min_singular_value: 1e-4,
        }
    }
}

/// How a reach phase ended.
struct Reach {
    residual: f64,
    iterations: usize,
    converged: bool,
}

/// Buffers of one solve.
struct Work {
    data: Data,
    zeros: Vec<f64>,
    jac: DMatrix<f64>,
    e: DVector<f64>,
    targets: Vec<Vector3<f64>>,
}

impl Robot {
    /// Joint values (in the order of `q`) that put every end effector's point
    /// at its target at once: `targets[i]` (world, m) for end effector `i`.
    ///
    /// The solve starts from `rest` clamped into the joint limits and ends at
    /// a posture inside the limits nearest to `rest` (locally) among those
    /// that reach the targets (see the module documentation).
    ///
    /// Errors: [`ModelError::IkTargetUnreachable`] (the end effector farthest
    /// from its target and that distance) when no posture reaches the
    /// targets even ignoring the limits; [`ModelError::OutsideJointLimits`]
    /// naming the joint farthest outside its range when only a posture
    /// outside the limits reaches them; [`ModelError::IkSingular`] when the
    /// posture found is (nearly) singular; size and finiteness errors for
    /// bad arguments.
    pub fn inverse_kinematics_all(
        &self,
        targets: &[Vector3<f64>],
        rest: &[f64],
        settings: &IkSettings,
    ) -> Result<Vec<f64>, ModelError> {
        let n = self.dof();
        let m = self.chains.len();
        check_len("IK targets", targets.len(), m)?;
        check_len("IK rest posture", rest.len(), n)?;
        check_finite("IK rest posture", rest)?;
        for t in targets {
            check_finite("IK target", t.as_slice())?;
        }
        check_settings(settings)?;
        let mut w = Work {
            data: self.data(),
            zeros: vec![0.0; n],
            jac: DMatrix::zeros(3 * m, n),
            e: DVector::zeros(3 * m),
            targets: targets.to_vec(),
        };
        let mut q: Vec<f64> = rest
            .iter()
            .zip(&self.bodies)
            .map(|(v, b)| v.clamp(b.lower, b.upper))
            .collect();
        let reach = self.reach(&mut w, &mut q, settings, true)?;
        if !reach.converged {
            return Err(self.diagnose(&mut w, q, settings, &reach)?);
        }
        self.rest_phase(&mut w, &mut q, rest, settings)?;
        self.check_singular(&mut w, &q, settings)?;
        Ok(q)
    }

    /// Residual `targets - f(q)` into `w.e`; its norm.
    fn residual(&self, w: &mut Work, q: &[f64]) -> Result<f64, ModelError> {
        self.update(&mut w.data, q, &w.zeros)?;
        for (i, t) in w.targets.iter().enumerate() {
            let p = self.ee_pose(&w.data, i)?.translation;
            w.e.fixed_rows_mut::<3>(3 * i).copy_from(&(t - p));
        }
        Ok(w.e.norm())
    }

    /// Phase 1: Levenberg-Marquardt toward the targets from `q`, inside the
    /// limits when `limits`.
    fn reach(
        &self,
        w: &mut Work,
        q: &mut [f64],
        settings: &IkSettings,
        limits: bool,
    ) -> Result<Reach, ModelError> {
        let n = self.dof();
        let mut lambda = 1e-3;
        let mut residual = self.residual(w, q)?;
        let mut trial = q.to_vec();
        let mut free = vec![true; n];
        for it in 0..settings.max_iterations {
            if residual < settings.tolerance {
                return Ok(Reach {
                    residual,
                    iterations: it,
                    converged: true,
                });
            }
            self.stacked_position_jacobian_into(&w.data, &mut w.jac)?;
            free.fill(true);
            let mut dq = DVector::zeros(n);
            // Pin the joints the step would push past a limit, one round per
            // newly pinned joint at most.
            for _ in 0..=n {
                let jf = masked(&w.jac, &free);
                let Some(step) = damped_step(&jf, &w.e, lambda) else {
                    break;
                };
                dq = step;
                let mut pinned = false;
                if limits {
                    for (k, b) in self.bodies.iter().enumerate() {
                        let v = q[k] + dq[k];
                        if free[k] && (v < b.lower || v > b.upper) {
                            free[k] = false;
                            pinned = true;
                        }
                    }
                }
                if !pinned {
                    break;
                }
            }
            cap(&mut dq, settings.max_step);
            for (k, b) in self.bodies.iter().enumerate() {
                let v = q[k] + dq[k];
                trial[k] = if limits { v.clamp(b.lower, b.upper) } else { v };
            }
            let r = self.residual(w, &trial)?;
            if r < residual {
                q.copy_from_slice(&trial);
                residual = r;
                lambda = (lambda * 0.3).max(1e-12);
            } else {
                lambda *= 4.0;
                if lambda > 1e6 {
                    // Stalled: restore `w.e` to the residual at `q`.
                    self.residual(w, q)?;
                    return Ok(Reach {
                        residual,
                        iterations: it,
                        converged: false,
                    });
                }
                self.residual(w, q)?;
            }
        }
        Ok(Reach {
            converged: residual < settings.tolerance,
            residual,
            iterations: settings.max_iterations,
        })
    }

    /// Why phase 1 failed at `stall`: a joint limit if the targets are
    /// reached from there without the limits, else the end effector farthest
    /// from its target at the closest posture found.
    fn diagnose(
        &self,
        w: &mut Work,
        stall: Vec<f64>,
        settings: &IkSettings,
        stalled: &Reach,
    ) -> Result<ModelError, ModelError> {
        let mut q = stall.clone();
        let free = self.reach(w, &mut q, settings, false)?;
        if free.converged {
            let worst = self
                .bodies
                .iter()
                .zip(&q)
                .map(|(b, &v)| (b, v, (b.lower - v).max(v - b.upper)))
                .max_by(|a, b| a.2.total_cmp(&b.2));
            if let Some((b, value, excess)) = worst {
                if excess > 0.0 {
                    return Ok(ModelError::OutsideJointLimits {
                        joint: b.joint.clone(),
                        value,
                        lower: b.lower,
                        upper: b.upper,
                    });
                }
            }
        }
        let best = if free.residual < stalled.residual {
            q
        } else {
            stall
        };
        self.residual(w, &best)?;
        let (i, residual) = (0..self.chains.len())
            .map(|i| (i, w.e.fixed_rows::<3>(3 * i).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        Ok(ModelError::IkTargetUnreachable {
            end_effector: self.chains[i].end_effector.clone(),
            residual,
            iterations: stalled.iterations + free.iterations,
        })
    }

    /// Phase 2: null-space steps toward `rest`, each back onto the targets.
    fn rest_phase(
        &self,
        w: &mut Work,
        q: &mut [f64],
        rest: &[f64],
        settings: &IkSettings,
    ) -> Result<(), ModelError> {
        let n = self.dof();
        let mut gain = 1.0;
        let mut candidate = q.to_vec();
        for _ in 0..settings.max_rest_steps {
            self.residual(w, q)?;
            self.stacked_position_jacobian_into(&w.data, &mut w.jac)?;
            // Joints at a limit that the rest posture pulls outward stay.
            let free: Vec<bool> = (0..n)
                .map(|k| {
                    let b = &self.bodies[k];
                    let pull = rest[k].clamp(b.lower, b.upper) - q[k];
                    !((q[k] <= b.lower && pull < 0.0) || (q[k] >= b.upper && pull > 0.0))
                })
                .collect();
            let jf = masked(&w.jac, &free);
            let z0 = DVector::from_fn(n, |k, _| {
                if free[k] {
                    let b = &self.bodies[k];
                    rest[k].clamp(b.lower, b.upper) - q[k]
                } else {
                    0.0
                }
            });
            let Some(back) = damped_step(&jf, &(&jf * &z0), 1e-9) else {
                return Ok(());
            };
            let mut z = z0 - back;
            if z.norm() < settings.rest_tolerance {
                return Ok(());
            }
            z *= gain;
            cap(&mut z, settings.max_step);
            for (k, b) in self.bodies.iter().enumerate() {
                candidate[k] = (q[k] + z[k]).clamp(b.lower, b.upper);
            }
            let before: f64 = dist2(q, rest);
            let reach = self.reach(w, &mut candidate, settings, true)?;
            if reach.converged && dist2(&candidate, rest) < before {
                q.copy_from_slice(&candidate);
                gain = (gain * 2.0).min(1.0);
            } else {
                gain *= 0.5;
                if gain < 1e-6 {
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// Smallest singular value of each end effector's position Jacobian and
    /// of their stack, against the threshold.
    fn check_singular(
        &self,
        w: &mut Work,
        q: &[f64],
        settings: &IkSettings,
    ) -> Result<(), ModelError> {
        self.residual(w, q)?;
        self.stacked_position_jacobian_into(&w.data, &mut w.jac)?;
        let m = self.chains.len();
        for i in 0..m {
            let ji = w.jac.rows(3 * i, 3).into_owned();
            let sigma = smallest_singular_value(&ji);
            if sigma.is_nan() || sigma < settings.min_singular_value {
                return Err(ModelError::IkSingular {
                    end_effector: self.chains[i].end_effector.clone(),
                    sigma_min: sigma,
                    threshold: settings.min_singular_value,
                });
            }
        }
        let sigma = smallest_singular_value(&w.jac);
        if m > 1 && (sigma.is_nan() || sigma < settings.min_singular_value) {
            let names: Vec<&str> = self
                .chains
                .iter()
                .map(|c| c.end_effector.as_str())
                .collect();
            return Err(ModelError::IkSingular {
                end_effector: names.join("+"),
                sigma_min: sigma,
                threshold: settings.min_singular_value,
            });
        }
        Ok(())
    }
}

fn check_settings(s: &IkSettings) -> Result<(), ModelError> {
    let positive = |name: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ModelError::NonFinite {
                name: format!("IK setting {name} (must be > 0 and finite, got {v})"),
            })
        }
    };
    positive("tolerance", s.tolerance)?;
    positive("rest_tolerance", s.rest_tolerance)?;
    positive("max_step", s.max_step)?;
    positive("min_singular_value", s.min_singular_value)
}

/// `jac` with the columns of pinned joints zeroed.
fn masked(jac: &DMatrix<f64>, free: &[bool]) -> DMatrix<f64> {
    let mut j = jac.clone();
    for (c, f) in free.iter().enumerate() {
        if !f {
            j.column_mut(c).fill(0.0);
        }
    }
    j
}

/// `J^T (J J^T + lambda^2 I)^-1 e`, `None` if the damped matrix is singular.
fn damped_step(j: &DMatrix<f64>, e: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let rows = j.nrows();
    let a = j * j.transpose() + DMatrix::identity(rows, rows) * (lambda * lambda);
    let y = a.cholesky()?.solve(e);
    let dq = j.transpose() * y;
    dq.iter().all(|v| v.is_finite()).then_some(dq)
}

/// Scales `dq` so that no component exceeds `max` in size.
fn cap(dq: &mut DVector<f64>, max: f64) {
    let big = dq.amax();
    if big > max {
        *dq *= max / big;
    }
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Smallest singular value of a wide matrix (`rows <= cols`): the square
/// root of the smallest eigenvalue of `J J^T`.
pub fn smallest_singular_value(j: &DMatrix<f64>) -> f64 {
    let g = j * j.transpose();
    g.symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(0.0)
        .sqrt()
}
