//! Test support: plants, references and a closed-loop integrator.
#![allow(dead_code)]

use osmc::{Controller, Joints, Reference, State, StepOutput};
use scout_dyn::Robot;

/// A slow joint-space reference: `q0 + a sin(w t)` per joint.
pub fn slow_reference(t: f64, q0: &[f64; 6]) -> Reference {
    let (a, w) = (0.2, 1.5);
    let mut r = Reference::default();
    for k in 0..6 {
        let phase = 0.3 * k as f64;
        r.q[k] = q0[k] + a * ((w * t + phase).sin() - phase.sin());
        r.qd[k] = a * w * (w * t + phase).cos();
        r.qdd[k] = -a * w * w * (w * t + phase).sin();
    }
    r
}

/// A torque disturbance as a function of time and state.
pub type Disturbance = Box<dyn Fn(f64, &State) -> Joints>;

/// A plant: a robot model plus a torque disturbance.
pub struct Plant {
    pub robot: Robot,
    pub data: scout_dyn::Data,
    pub disturbance: Disturbance,
}

impl Plant {
    pub fn new(robot: Robot) -> Plant {
        let data = robot.data();
        Plant {
            robot,
            data,
            disturbance: Box::new(|_, _| Joints::zeros()),
        }
    }

    /// `q_ddot` of the plant under `tau` (plus its disturbance).
    pub fn acceleration(&mut self, t: f64, state: &State, tau: &Joints) -> Joints {
        self.robot
            .update(&mut self.data, state.q.as_slice(), state.qd.as_slice())
            .expect("plant update");
        let total = tau + (self.disturbance)(t, state);
        let mut qdd = Joints::zeros();
        self.robot
            .forward_dynamics(&mut self.data, total.as_slice(), qdd.as_mut_slice())
            .expect("plant dynamics");
        qdd
    }
}

/// The nominal Scout with every body's mass and inertia scaled by `1 + eps_b`
/// and friction by `1 + eps_f`.
pub fn perturbed_scout(eps: &[f64; 6], eps_f: f64) -> Robot {
    let mut r = Robot::scout();
    for (b, e) in r.bodies.iter_mut().zip(eps) {
        b.mass *= 1.0 + e;
        b.inertia *= 1.0 + e;
    }
    for f in r.friction.iter_mut() {
        f.viscous *= 1.0 + eps_f;
        f.dynamic *= 1.0 + eps_f;
        f.static_ *= 1.0 + eps_f;
    }
    r
}

/// Closed-loop run, the controller evaluated at every RK4 stage (continuous
/// loop) with its gain recomputed every `gain_period` seconds. Returns the
/// largest joint error and the largest |s| seen after `settle` seconds.
pub fn run(
    controller: &mut dyn Controller,
    plant: &mut Plant,
    reference: &dyn Fn(f64) -> Reference,
    duration: f64,
    h: f64,
    gain_period: f64,
    settle: f64,
) -> (f64, f64) {
    let r0 = reference(0.0);
    let mut x = State { q: r0.q, qd: r0.qd };
    let mut out = StepOutput::default();
    let mut max_err: f64 = 0.0;
    let mut max_s: f64 = 0.0;
    let steps = (duration / h).round() as usize;
    let mut next_gain = 0.0;
    for i in 0..steps {
        let t = i as f64 * h;
        let mut f = |tt: f64,
                     s: &State,
                     update: bool,
                     plant: &mut Plant,
                     out: &mut StepOutput|
         -> (Joints, Joints) {
            let r = reference(tt);
            if update {
                controller.step(tt, s, &r, out).expect("control step");
            } else {
                controller
                    .step_holding_gain(tt, s, &r, out)
                    .expect("control step");
            }
            (s.qd, plant.acceleration(tt, s, &out.torque))
        };
        let update = t + 1e-12 >= next_gain;
        if update {
            next_gain += gain_period;
        }
        let (k1q, k1v) = f(t, &x, update, plant, &mut out);
        let err = (x.q - reference(t).q).abs().max();
        if t >= settle {
            max_err = max_err.max(err);
            max_s = max_s.max(out.s.abs().max());
        }
        let x2 = State {
            q: x.q + k1q * (h / 2.0),
            qd: x.qd + k1v * (h / 2.0),
        };
        let (k2q, k2v) = f(t + h / 2.0, &x2, false, plant, &mut out);
        let x3 = State {
            q: x.q + k2q * (h / 2.0),
            qd: x.qd + k2v * (h / 2.0),
        };
        let (k3q, k3v) = f(t + h / 2.0, &x3, false, plant, &mut out);
        let x4 = State {
            q: x.q + k3q * h,
            qd: x.qd + k3v * h,
        };
        let (k4q, k4v) = f(t + h, &x4, false, plant, &mut out);
        x.q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        x.qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
    }
    (max_err, max_s)
}
