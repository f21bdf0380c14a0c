//! The drive adaptor's state observer ([`Estimator::Observer`](crate::Estimator)).

use osmc::{Joints, State};
use scout_dyn::{Data, Robot};

use crate::error::Result;

/// The drive adaptor's state observer.
///
/// Per step `k` (period `T`), with the angles `q_k` measured at `t_k`:
///
/// 1. correct the prediction for `t_k`: `e = q_k - q^-`,
///    `q^ = q^- + alpha e`, `qd^ = qd^- + (beta / T) e`;
/// 2. predict to `t_{k+1}` with the nominal model under the torque applied
///    during `[t_k, t_{k+1}]` (the one commanded at the previous step):
///    semi-implicit Euler, `qd^- = qd^ + T a`, `q^- = q^ + T qd^-`,
///    `a = M^-1 (tau - C qd - G - b(qd))` (eq 39 with the friction of
///    eq 41);
/// 3. the controller computes the command for `t_{k+1}` at the predicted
///    state (the one period of delay compensated).
///
/// Why: the 12-bit angles move one count (1.28 mrad) at a time, so at the
/// path's slow starts and stops the filtered difference is exactly zero
/// for several periods; the controllers' friction compensation (eq 51,
/// `sgn(q_dot)`) then vanishes and the OSMC correction, bounded by
/// `K_corr` from 20 % of the friction, cannot break the joint loose. The
/// model keeps the speed estimate moving with the torque.
#[derive(Debug, Clone)]
pub struct Observer {
    alpha: f64,
    beta: f64,
    period: f64,
    q: Joints,
    qd: Joints,
    /// Torque applied during the coming period.
    tau: Joints,
    started: bool,
}

impl Observer {
    /// An observer for a loop of `rate_hz`.
    pub fn new(alpha: f64, beta: f64, rate_hz: f64) -> Self {
        Self {
            alpha,
            beta,
            period: 1.0 / rate_hz,
            q: Joints::zeros(),
            qd: Joints::zeros(),
            tau: Joints::zeros(),
            started: false,
        }
    }

    /// Corrects with the angles measured now and predicts one period ahead
    /// under the torque being applied; returns the predicted state.
    pub fn update(&mut self, robot: &Robot, data: &mut Data, q: &Joints) -> Result<State> {
        if !self.started {
            // At rest where it was first seen (the drive loop arms a still arm).
            self.q = *q;
            self.qd = Joints::zeros();
            self.started = true;
        } else {
            let e = q - self.q;
            self.q += e * self.alpha;
            self.qd += e * (self.beta / self.period);
        }
        robot.update(data, self.q.as_slice(), self.qd.as_slice())?;
        let mut qdd = [0.0; 6];
        robot.forward_dynamics(data, self.tau.as_slice(), &mut qdd)?;
        let qdd = Joints::from_column_slice(&qdd);
        self.qd += qdd * self.period;
        self.q += self.qd * self.period;
        Ok(State {
            q: self.q,
            qd: self.qd,
        })
    }

    /// The torque commanded for the next period (what the plant will feel).
    pub fn commanded(&mut self, tau: &Joints) {
        self.tau = *tau;
    }
}
