//! The simulated Scout behind the emulator: the rigid-body model of
//! `scout-dyn` (eq 39 with the friction of eq 41), driven through the motor
//! model of eq (52) ([`crate::motor`]) by the applied duties, integrated with
//! fixed-step classical Runge-Kutta (RK4).
//!
//! The duties are held constant over a step (zero-order hold, as the Due's
//! PWM holds them between Commands); the motor torque
//! `tau_stall (d - w / w_nl)` is re-evaluated at every RK4 stage with the
//! stage's speed, so the back-EMF damping is integrated, not lagged.
//!
//! The joints have hard stops at the URDF limits (a joint reaching one stays
//! there with its speed into the stop removed): a real arm hits its end
//! stops instead of winding its potentiometer past the rail.

use scout_dyn::{Data, ModelError, Robot};

use crate::motor::{MotorError, MotorModel};
use crate::JOINTS;

/// Default plant step: 0.1 ms.
pub const DEFAULT_PLANT_STEP: f64 = 1e-4;

/// Errors of the emulator's plant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmulatorPlantError {
    /// The robot is not a six-joint model.
    #[error("the plant needs a {expected}-joint robot, got {found}")]
    Joints {
        /// Needed.
        expected: usize,
        /// Found.
        found: usize,
    },
    /// The step is not finite and positive.
    #[error("plant step {0} s must be finite and positive")]
    Step(f64),
    /// The initial state is not finite.
    #[error("initial state is not finite")]
    NonFinite,
    /// The motor model could not be built.
    #[error(transparent)]
    Motor(#[from] MotorError),
    /// The dynamics failed (singular mass matrix, non-finite state).
    #[error("the dynamics failed")]
    Model(#[from] ModelError),
}

/// The simulated Scout behind the emulator: driven by PWM duties through
/// the motor model, with hard stops at the joint limits.
#[derive(Debug, Clone)]
pub struct EmulatorPlant {
    robot: Robot,
    data: Data,
    motor: MotorModel,
    dt: f64,
    t: f64,
    q: [f64; JOINTS],
    qd: [f64; JOINTS],
    lower: [f64; JOINTS],
    upper: [f64; JOINTS],
}

type State = ([f64; JOINTS], [f64; JOINTS]);

impl EmulatorPlant {
    /// A plant of `robot` at rest at `q0`, step `dt` seconds.
    pub fn new(robot: Robot, q0: [f64; JOINTS], dt: f64) -> Result<Self, EmulatorPlantError> {
        if robot.dof() != JOINTS {
            return Err(EmulatorPlantError::Joints {
                expected: JOINTS,
                found: robot.dof(),
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(EmulatorPlantError::Step(dt));
        }
        if q0.iter().any(|v| !v.is_finite()) {
            return Err(EmulatorPlantError::NonFinite);
        }
        let motor = MotorModel::new(&robot.actuators)?;
        let mut lower = [f64::NEG_INFINITY; JOINTS];
        let mut upper = [f64::INFINITY; JOINTS];
        for (j, b) in robot.bodies.iter().enumerate().take(JOINTS) {
            if let (Some(l), Some(u)) = (lower.get_mut(j), upper.get_mut(j)) {
                *l = b.lower;
                *u = b.upper;
            }
        }
        let data = robot.data();
        Ok(Self {
            robot,
            data,
            motor,
            dt,
            t: 0.0,
            q: q0,
            qd: [0.0; JOINTS],
            lower,
            upper,
        })
    }

    /// The Scout ([`Robot::scout`]) at rest at `q0`.
    pub fn scout(q0: [f64; JOINTS], dt: f64) -> Result<Self, EmulatorPlantError> {
        Self::new(Robot::scout(), q0, dt)
    }

    /// Simulated time, seconds.
    pub const fn time(&self) -> f64 {
        self.t
    }
    /// The step, seconds.
    pub const fn step_size(&self) -> f64 {
        self.dt
    }
    /// Joint angles, rad.
    pub const fn q(&self) -> [f64; JOINTS] {
        self.q
    }
    /// Joint speeds, rad/s.
    pub const fn qd(&self) -> [f64; JOINTS] {
        self.qd
    }
    /// The robot model.
    pub const fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The motor model.
    pub const fn motor(&self) -> &MotorModel {
        &self.motor
    }

    fn deriv(
        &mut self,
        q: &[f64; JOINTS],
        qd: &[f64; JOINTS],
        duty: &[i16; JOINTS],
    ) -> Result<State, EmulatorPlantError> {
        let tau = self.motor.torques(duty, qd);
        let mut qdd = [0.0; JOINTS];
        self.robot.update(&mut self.data, q, qd)?;
        self.robot
            .forward_dynamics(&mut self.data, &tau, &mut qdd)?;
        Ok((*qd, qdd))
    }

    /// One RK4 step of `dt` with the duties held.
    pub fn step(&mut self, duty: &[i16; JOINTS]) -> Result<(), EmulatorPlantError> {
        let h = self.dt;
        let (q0, v0) = (self.q, self.qd);
        let axpy = |x: &[f64; JOINTS], a: f64, y: &[f64; JOINTS]| {
            let mut o = *x;
            for (oi, yi) in o.iter_mut().zip(y) {
                *oi += a * yi;
            }
            o
        };
        let (k1q, k1v) = self.deriv(&q0, &v0, duty)?;
        let (k2q, k2v) = self.deriv(&axpy(&q0, 0.5 * h, &k1q), &axpy(&v0, 0.5 * h, &k1v), duty)?;
        let (k3q, k3v) = self.deriv(&axpy(&q0, 0.5 * h, &k2q), &axpy(&v0, 0.5 * h, &k2v), duty)?;
        let (k4q, k4v) = self.deriv(&axpy(&q0, h, &k3q), &axpy(&v0, h, &k3v), duty)?;
        for j in 0..JOINTS {
            let (Some(q), Some(v)) = (self.q.get_mut(j), self.qd.get_mut(j)) else {
                continue;
            };
            let g = |a: &[f64; JOINTS]| a.get(j).copied().unwrap_or(0.0);
            *q += h / 6.0 * (g(&k1q) + 2.0 * g(&k2q) + 2.0 * g(&k3q) + g(&k4q));
            *v += h / 6.0 * (g(&k1v) + 2.0 * g(&k2v) + 2.0 * g(&k3v) + g(&k4v));
            let (lo, hi) = (
                self.lower.get(j).copied().unwrap_or(f64::NEG_INFINITY),
                self.upper.get(j).copied().unwrap_or(f64::INFINITY),
            );
            if *q > hi {
                *q = hi;
                *v = v.min(0.0);
            } else if *q < lo {
                *q = lo;
                *v = v.max(0.0);
            }
        }
        if self.q.iter().chain(&self.qd).any(|v| !v.is_finite()) {
            return Err(EmulatorPlantError::NonFinite);
        }
        self.t += h;
        Ok(())
    }

    /// Holds the joints still (speeds zero) and moves the clock on to `t`,
    /// in whole steps: a braked plant.
    pub fn hold_until(&mut self, t: f64) {
        self.qd = [0.0; JOINTS];
        let steps = ((t - self.t) / self.dt).floor();
        if steps >= 1.0 {
            self.t += steps * self.dt;
        }
    }

    /// Steps until the simulated time reaches `t` (to within half a step),
    /// duties held; returns the number of steps taken.
    pub fn advance_to(&mut self, t: f64, duty: &[i16; JOINTS]) -> Result<u64, EmulatorPlantError> {
        let mut n = 0;
        while self.t + 0.5 * self.dt <= t {
            self.step(duty)?;
            n += 1;
        }
        Ok(n)
    }
}
