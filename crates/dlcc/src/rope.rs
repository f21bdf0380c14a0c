//! A payload hanging on two ropes, one from each gripper: the plant's model of
//! the paper's experiment ("the small basket (connected by two ropes to the
//! Scout's arms)", section 6), where the arms feel only the rope forces.
//!
//! The payload is a point mass with its own states (position and velocity of
//! its centre). Each rope runs from its gripper to an anchor on the payload,
//! a fixed offset from the centre in world axes: the payload translates and
//! does not rotate (the moment of the rope forces about the centre is not
//! modelled; with both anchors at the centre the forces pass through the
//! point mass and there is none).
//!
//! A rope pulls only along itself, and only when stretched: a one-sided
//! spring-damper with its stiffness proportional to the payload's mass,
//! `T_i = m max(0, w^2 s_i + 2 zeta w s_dot_i)` for a stretch `s_i > 0`,
//! zero otherwise (a slack rope carries nothing, and no rope ever pushes).
//! With [`ROPE_FREQUENCY`] `w` a rope stretches by `g / w^2` = 0.025 mm
//! under the payload's whole weight: against ropes of decimetres the
//! inextensible rope's geometry, pendulum period included, is kept to 1e-4
//! relative, and the axial mode (at most `w sqrt(2 (1 + m / m_grip))` with
//! the gripper's effective mass `m_grip`) stays far inside the stability
//! region of RK4 at the plant step of 0.25 ms (and is damped by the
//! L-stable ROS2). Proportional to the mass, the law gives the payload an
//! acceleration independent of its mass: its motion for given gripper
//! motions is the same at every mass, zero included, and the forces on the
//! grippers are `m` times a function of the states (continuous at `m = 0`;
//! linear in `m` for the physical limit).

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::error::{invalid, Result};
use osmc::ARMS;

/// The axial natural frequency of one rope carrying the whole payload (rad/s):
/// 100 Hz.
pub const ROPE_FREQUENCY: f64 = 2.0 * std::f64::consts::PI * 100.0;

/// Damping ratio of that axial mode.
pub const ROPE_DAMPING: f64 = 0.7;

/// Position and velocity of the payload's centre (world, m and m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PayloadState {
    /// Position of the centre.
    pub p: Vector3<f64>,
    /// Velocity of the centre.
    pub v: Vector3<f64>,
}

/// The two ropes: their length and where they end on the payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ropes {
    /// Unstretched length of each rope (m).
    pub length: f64,
    /// Where rope `i` ends on the payload, relative to its centre (world
    /// axes, m), right then left.
    pub anchors: [Vector3<f64>; ARMS],
}

/// The ropes' state at one instant, per kg of payload.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RopeForces {
    /// Tension of each rope per kg of payload (N/kg), never negative.
    pub tension: [f64; ARMS],
    /// Unit vector along each rope from its anchor on the payload to its
    /// gripper (zero when the rope has no length).
    pub direction: [Vector3<f64>; ARMS],
}

impl RopeForces {
    /// Force the payload exerts on each gripper (N) for a payload of `mass`:
    /// `-m T_i u_i`, towards the payload along the rope.
    pub fn on_grippers(&self, mass: f64) -> [Vector3<f64>; ARMS] {
        std::array::from_fn(|i| -self.direction[i] * (mass * self.tension[i]))
    }

    /// Acceleration of the payload's centre: gravity plus the rope pulls
    /// (independent of the mass).
    pub fn payload_acceleration(&self, gravity: &Vector3<f64>) -> Vector3<f64> {
        let mut a = *gravity;
        for i in 0..ARMS {
            a += self.direction[i] * self.tension[i];
        }
        a
    }
}

impl Ropes {
    /// Ropes of `length` ending at `anchors` on the payload; errors name the
    /// configuration keys.
    pub fn new(length: f64, anchors: [Vector3<f64>; ARMS]) -> Result<Ropes> {
        if !(length.is_finite() && length > 0.0) {
            return Err(invalid("payload.rope_length", "finite and > 0", length));
        }
        if anchors.iter().any(|a| !a.iter().all(|x| x.is_finite())) {
            return Err(invalid(
                "payload.rope_attachments",
                "finite",
                format!("{anchors:?}"),
            ));
        }
        Ok(Ropes { length, anchors })
    }

    /// The ropes' tensions and directions per kg of payload for grippers at
    /// `grip` moving at `grip_velocity` and the payload in `payload`.
    pub fn forces(
        &self,
        grip: &[Vector3<f64>; ARMS],
        grip_velocity: &[Vector3<f64>; ARMS],
        payload: &PayloadState,
    ) -> RopeForces {
        let mut out = RopeForces::default();
        for i in 0..ARMS {
            let d = grip[i] - (payload.p + self.anchors[i]);
            let len = d.norm();
            if len == 0.0 {
                continue;
            }
            let u = d / len;
            out.direction[i] = u;
            let stretch = len - self.length;
            if stretch > 0.0 {
                let rate = u.dot(&(grip_velocity[i] - payload.v));
                let w = ROPE_FREQUENCY;
                out.tension[i] = (w * w * stretch + 2.0 * ROPE_DAMPING * w * rate).max(0.0);
            }
        }
        out
    }

    /// Where the payload hangs at rest below grippers at `grip` under
    /// `gravity`: the lowest point at which each rope, stretched by its own
    /// tension, reaches its gripper. `payload.rope_length` is refused when
    /// the ropes cannot both reach the payload (shorter than half the
    /// distance between the points the payload's centre is tied to through
    /// each rope).
    pub fn hanging(
        &self,
        grip: &[Vector3<f64>; ARMS],
        gravity: &Vector3<f64>,
    ) -> Result<Vector3<f64>> {
        let g = gravity.norm();
        if g == 0.0 || !g.is_finite() {
            return Err(invalid("gravity", "finite and non-zero", g));
        }
        let down = gravity / g;
        // The centre is at distance r_i (the stretched length) from c_i.
        let c: [Vector3<f64>; ARMS] = std::array::from_fn(|i| grip[i] - self.anchors[i]);
        let short = || {
            invalid(
                "payload.rope_length",
                format!(
                    "> half the distance between the ropes' ends on the payload as seen from the grippers ({:.4} m), so that both ropes reach it",
                    0.5 * (c[1] - c[0]).norm()
                ),
                self.length,
            )
        };
        if self.length <= 0.5 * (c[1] - c[0]).norm() {
            return Err(short());
        }
        let w2 = ROPE_FREQUENCY * ROPE_FREQUENCY;
        let mut r = [self.length + g / (2.0 * w2); ARMS];
        let mut p = c[0] + down * r[0];
        // The stretch is 1e-4 of the length: each pass shrinks the residual
        // by about that much.
        for _ in 0..8 {
            p = lowest_common_point(&c, &r, &down).ok_or_else(short)?;
            let u: [Vector3<f64>; ARMS] = std::array::from_fn(|i| (c[i] - p).normalize());
            let t = static_tensions(&u, &(-gravity));
            for i in 0..ARMS {
                r[i] = self.length + t[i].max(0.0) / w2;
            }
        }
        Ok(p)
    }
}

/// The lowest point (along `down`) at distance `r_i` from both `c_i`; `None`
/// when the spheres do not meet in more than a point.
fn lowest_common_point(
    c: &[Vector3<f64>; ARMS],
    r: &[f64; ARMS],
    down: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let d = c[1] - c[0];
    let dist = d.norm();
    if dist <= 1e-12 * (r[0] + r[1]) {
        // Parallel ropes from one point: straight down.
        return Some(c[0] + down * r[0]);
    }
    let e = d / dist;
    let x = (dist * dist + r[0] * r[0] - r[1] * r[1]) / (2.0 * dist);
    let h2 = r[0] * r[0] - x * x;
    let side = down - e * e.dot(down);
    if h2 <= 0.0 || side.norm() <= 1e-9 {
        return None;
    }
    Some(c[0] + e * x + side.normalize() * h2.sqrt())
}

/// Tensions per kg `T_i >= 0` with `sum_i T_i u_i = lift` (the rope pulls
/// that hold a payload against gravity, `lift = -g`); parallel ropes share
/// equally (equal stretch).
fn static_tensions(u: &[Vector3<f64>; ARMS], lift: &Vector3<f64>) -> [f64; ARMS] {
    if u[0].cross(&u[1]).norm() <= 1e-9 {
        let t = lift.dot(&u[0]) / 2.0;
        return [t; ARMS];
    }
    let a = Matrix2::new(
        u[0].dot(&u[0]),
        u[0].dot(&u[1]),
        u[1].dot(&u[0]),
        u[1].dot(&u[1]),
    );
    let b = Vector2::new(u[0].dot(lift), u[1].dot(lift));
    let t = a.lu().solve(&b).unwrap_or_else(Vector2::zeros);
    [t[0], t[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

    fn vertical(length: f64) -> Ropes {
        // Anchors under the grippers: the ropes hang vertically.
        Ropes::new(
            length,
            [Vector3::new(0.0, -0.15, 0.0), Vector3::new(0.0, 0.15, 0.0)],
        )
        .expect("ropes")
    }

    fn grippers() -> [Vector3<f64>; ARMS] {
        [
            Vector3::new(0.05, -0.15, 0.3),
            Vector3::new(0.05, 0.15, 0.3),
        ]
    }

    /// RK4 of the payload with the grippers held at `grip`.
    fn rk4(ropes: &Ropes, grip: &[Vector3<f64>; ARMS], x: &PayloadState, h: f64) -> PayloadState {
        let still = [Vector3::zeros(); ARMS];
        let rate = |x: &PayloadState| PayloadState {
            p: x.v,
            v: ropes.forces(grip, &still, x).payload_acceleration(&G),
        };
        let add = |x: &PayloadState, k: &PayloadState, s: f64| PayloadState {
            p: x.p + k.p * s,
            v: x.v + k.v * s,
        };
        let k1 = rate(x);
        let k2 = rate(&add(x, &k1, h / 2.0));
        let k3 = rate(&add(x, &k2, h / 2.0));
        let k4 = rate(&add(x, &k3, h));
        PayloadState {
            p: x.p + (k1.p + k2.p * 2.0 + k3.p * 2.0 + k4.p) * (h / 6.0),
            v: x.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0),
        }
    }

    #[test]
    fn at_rest_on_two_vertical_ropes_the_tensions_carry_the_weight() {
        let ropes = vertical(0.2);
        let grip = grippers();
        let p = ropes.hanging(&grip, &G).expect("hangs");
        // Straight below the grippers' midpoint, a rope length (and its
        // stretch) down.
        assert!((p.x - 0.05).abs() < 1e-12 && p.y.abs() < 1e-12);
        assert!((0.3 - p.z - 0.2).abs() < 1e-4);
        let rest = PayloadState {
            p,
            v: Vector3::zeros(),
        };
        let mass = 0.7;
        let f = ropes.forces(&grip, &[Vector3::zeros(); ARMS], &rest);
        let on = f.on_grippers(mass);
        let total = on[0] + on[1];
        // The grippers carry the weight m g, straight down, half each.
        let weight = mass * 9.81;
        assert!((total - G * mass).norm() <= 1e-9 * weight, "{total}");
        assert!((on[0] - on[1]).norm() <= 1e-9 * weight);
        assert!(f.payload_acceleration(&G).norm() <= 1e-9 * 9.81);
    }

    #[test]
    fn a_v_of_ropes_holds_the_payload_at_rest_with_its_rope_tensions() {
        // Both ropes tied at the centre: 0.3 m apart at the top, 0.2 m long.
        let ropes = Ropes::new(0.2, [Vector3::zeros(); ARMS]).expect("ropes");
        let grip = grippers();
        let p = ropes.hanging(&grip, &G).expect("hangs");
        let depth = (0.2f64 * 0.2 - 0.15 * 0.15).sqrt();
        assert!((0.3 - p.z - depth).abs() < 1e-3, "{p}");
        let f = ropes.forces(
            &grip,
            &[Vector3::zeros(); ARMS],
            &PayloadState {
                p,
                v: Vector3::zeros(),
            },
        );
        assert!(f.payload_acceleration(&G).norm() <= 1e-9 * 9.81);
        // Each rope's tension from statics: T cos(theta) = g / 2.
        let cos = (0.3 - p.z) / (grip[0] - p).norm();
        for t in f.tension {
            assert!((t * cos - 9.81 / 2.0).abs() < 1e-9 * 9.81, "{t}");
        }
    }

    #[test]
    fn released_from_an_offset_it_swings_with_the_pendulum_period() {
        let length = 0.2;
        let ropes = vertical(length);
        let grip = grippers();
        let rest = ropes.hanging(&grip, &G).expect("hangs");
        // 2 degrees across the grippers' line (both ropes stay parallel).
        let angle = 2f64.to_radians();
        let l = 0.3 - rest.z;
        let mut x = PayloadState {
            p: Vector3::new(rest.x + l * angle.sin(), rest.y, 0.3 - l * angle.cos()),
            v: Vector3::zeros(),
        };
        let h = 2.5e-4;
        let mut t = 0.0;
        let mut crossings = Vec::new();
        let mut prev = x.p.x - rest.x;
        while crossings.len() < 7 && t < 10.0 {
            x = rk4(&ropes, &grip, &x, h);
            t += h;
            let now = x.p.x - rest.x;
            if prev.signum() != now.signum() {
                // Linear interpolation of the crossing.
                crossings.push(t - h * now / (now - prev));
            }
            prev = now;
        }
        assert_eq!(crossings.len(), 7);
        let period = (crossings[6] - crossings[0]) / 3.0;
        let expected = 2.0 * std::f64::consts::PI * (length / 9.81).sqrt();
        assert!(
            (period - expected).abs() < 0.01 * expected,
            "{period} s against {expected} s"
        );
    }

    #[test]
    fn a_thrown_payload_slackens_its_ropes_and_flies_freely() {
        let ropes = vertical(0.2);
        let grip = grippers();
        let rest = ropes.hanging(&grip, &G).expect("hangs");
        let mut x = PayloadState {
            p: rest,
            v: Vector3::new(0.0, 0.0, 1.5),
        };
        let still = [Vector3::zeros(); ARMS];
        let h = 2.5e-4;
        let (mut slack_steps, mut taut_again) = (0, false);
        for _ in 0..8000 {
            let f = ropes.forces(&grip, &still, &x);
            assert!(f.tension.iter().all(|t| *t >= 0.0));
            if f.tension == [0.0; ARMS] {
                slack_steps += 1;
                // Slack: nothing on the grippers, the payload in free flight.
                assert_eq!(f.on_grippers(1.0), [Vector3::zeros(); ARMS]);
                assert_eq!(f.payload_acceleration(&G), G);
            } else if slack_steps > 0 {
                taut_again = true;
            }
            x = rk4(&ropes, &grip, &x, h);
        }
        // Thrown up at 1.5 m/s, it flies for about 2 v / g = 0.3 s.
        assert!(slack_steps as f64 * h > 0.25, "{slack_steps}");
        assert!(taut_again);
    }

    #[test]
    fn bad_ropes_are_refused_naming_the_key() {
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            let e = Ropes::new(bad, [Vector3::zeros(); ARMS]).expect_err("bad length");
            assert!(e.to_string().contains("payload.rope_length"), "{e}");
        }
        let e = Ropes::new(0.2, [Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()])
            .expect_err("bad anchor");
        assert!(e.to_string().contains("payload.rope_attachments"), "{e}");
        // 0.3 m between the grippers, ropes tied at the centre: 0.15 m is too short.
        let short = Ropes::new(0.15, [Vector3::zeros(); ARMS]).expect("ropes");
        let e = short.hanging(&grippers(), &G).expect_err("cannot reach");
        assert!(e.to_string().contains("payload.rope_length"), "{e}");
    }
}
