//! Calibration, motor model and fault-spec parsing: round trips, the eq (52)
//! consistency of the motor model, and every typed error.
#![allow(clippy::unwrap_used, missing_docs)]

use std::time::Duration;

use due_link::calibration::{
    Calibration, CalibrationConfig, CalibrationError, JointCalibrationConfig, DEFAULT_GAIN,
};
use due_link::faults::{Corrupter, Direction, FaultSpec, FaultSpecError};
use due_link::motor::{duty_to_wire, wire_to_duty, MotorModel};
use due_link::JOINTS;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn nonlinear_config() -> CalibrationConfig {
    let mut cfg = CalibrationConfig::default();
    cfg.joints[1] = JointCalibrationConfig {
        offset: 0.2,
        gain: -4.5,
        poly: vec![0.15, -0.3],
    };
    cfg.joints[4] = JointCalibrationConfig {
        offset: -0.1,
        gain: 5.0,
        poly: vec![0.0, 0.5, 0.2],
    };
    cfg
}

#[test]
fn counts_to_angle_to_counts_is_identity_at_every_count() {
    let cal = Calibration::from_config(&nonlinear_config()).unwrap();
    for j in 0..JOINTS {
        let c = cal.joint(j).unwrap();
        for n in 0..=4095u16 {
            let q = c.angle(n).unwrap();
            assert_eq!(c.counts_for_angle(q).unwrap(), n, "joint {j} count {n}");
        }
    }
}

#[test]
fn angle_to_counts_to_angle_within_half_a_count() {
    let cal = Calibration::from_config(&nonlinear_config()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for j in 0..JOINTS {
        let c = cal.joint(j).unwrap();
        let (lo, hi) = c.range();
        for _ in 0..2000 {
            let q = rng.random_range(lo..=hi);
            let exact = c.counts_exact(q).unwrap();
            // The exact inverse reproduces q to rounding.
            let back = {
                let n = exact.floor() as u16;
                let (a, b) = (c.angle(n).unwrap(), c.angle((n + 1).min(4095)).unwrap());
                a + (b - a) * (exact - f64::from(n))
            };
            // Linear interpolation between counts: within the curvature error.
            assert!((back - q).abs() < 1e-5, "joint {j}: {back} vs {q}");
            // Rounded to the nearest count.
            let n = c.counts_for_angle(q).unwrap();
            assert!((f64::from(n) - exact).abs() <= 0.5 + 1e-9, "{n} vs {exact}");
        }
    }
}

#[test]
fn default_is_300_degrees_centred() {
    let cal = Calibration::default();
    let c = cal.joint(0).unwrap();
    let (lo, hi) = c.range();
    assert!((hi - lo - DEFAULT_GAIN).abs() < 1e-12);
    assert!((lo + hi).abs() < 1e-12);
    assert_eq!(c.counts_for_angle(0.0).unwrap(), 2048); // 2047.5 rounds up
    assert_eq!(
        cal.counts_saturating(&[10.0; JOINTS]),
        ([4095; JOINTS], 0x3F)
    );
    assert_eq!(cal.counts_saturating(&[-10.0; JOINTS]), ([0; JOINTS], 0x3F));
    let (_, m) = cal.counts_saturating(&[0.1; JOINTS]);
    assert_eq!(m, 0);
}

#[test]
fn negative_gain_saturates_at_the_right_rails() {
    let cal = Calibration::from_config(&nonlinear_config()).unwrap();
    let c = cal.joint(1).unwrap();
    // gain < 0: count 0 is the largest angle.
    assert!(c.angle(0).unwrap() > c.angle(4095).unwrap());
    assert_eq!(c.counts_saturating(100.0), (0, true));
    assert_eq!(c.counts_saturating(-100.0), (4095, true));
}

#[test]
fn toml_config_parses_with_defaults() {
    let text = r#"
adc_bits = 12
[[joints]]
offset = 0.1
[[joints]]
gain = -5.0
[[joints]]
poly = [0.05]
[[joints]]
[[joints]]
[[joints]]
"#;
    let cal = Calibration::from_toml_str(text).unwrap();
    assert!((cal.joint(0).unwrap().angle(2048).unwrap() - 0.1).abs() < 0.01);
    assert!(cal.joint(1).unwrap().angle(0).unwrap() > 0.0);
    let empty = Calibration::from_toml_str("").unwrap();
    assert_eq!(empty, Calibration::default());
}

#[test]
fn calibration_errors_are_typed() {
    let five = "[[joints]]\n[[joints]]\n[[joints]]\n[[joints]]\n[[joints]]\n";
    assert_eq!(
        Calibration::from_toml_str(five),
        Err(CalibrationError::JointCount {
            expected: 6,
            found: 5
        })
    );
    assert!(matches!(
        Calibration::from_toml_str("bogus = 1"),
        Err(CalibrationError::Toml(_))
    ));
    let mut cfg = CalibrationConfig::default();
    cfg.joints[2].gain = f64::NAN;
    assert_eq!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::NonFinite {
            joint: 2,
            field: "gain"
        })
    );
    let mut cfg = CalibrationConfig::default();
    cfg.joints[3].offset = f64::INFINITY;
    assert!(matches!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::NonFinite { joint: 3, .. })
    ));
    let mut cfg = CalibrationConfig::default();
    cfg.joints[0].poly = vec![0.0, f64::NAN];
    assert!(matches!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::NonFinite {
            joint: 0,
            field: "poly"
        })
    ));
    let mut cfg = CalibrationConfig::default();
    cfg.joints[5].gain = 0.0;
    assert_eq!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::ZeroGain { joint: 5 })
    );
    // P'(x) = 1 + 2 a x vanishes at x = -1 / (2 a) = 0.25 for a = -2.
    let mut cfg = CalibrationConfig::default();
    cfg.joints[4].poly = vec![-2.0];
    match Calibration::from_config(&cfg) {
        Err(CalibrationError::NonMonotone { joint: 4, count }) => {
            let x = f64::from(count) / 4095.0 - 0.5;
            assert!((x - 0.25).abs() < 2e-3, "non-monotone reported at x = {x}");
        }
        other => panic!("expected NonMonotone, got {other:?}"),
    }
    let cfg = CalibrationConfig {
        adc_bits: 20,
        ..CalibrationConfig::default()
    };
    assert_eq!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::AdcBits(20))
    );
    let mut cfg = CalibrationConfig::default();
    cfg.joints[0].poly = vec![0.0; 9];
    assert!(matches!(
        Calibration::from_config(&cfg),
        Err(CalibrationError::PolyTooLong { joint: 0, found: 9 })
    ));
    let cal = Calibration::default();
    let c = cal.joint(0).unwrap();
    assert!(matches!(
        c.angle(4096),
        Err(CalibrationError::CountsOutOfRange { counts: 4096, .. })
    ));
    assert!(matches!(
        c.counts_for_angle(3.0),
        Err(CalibrationError::AngleOutOfRange { .. })
    ));
    assert!(matches!(
        c.counts_for_angle(f64::NAN),
        Err(CalibrationError::NonFinite { .. })
    ));
    assert!(cal.angles(&[0, 0, 0, 0, 0, 5000]).is_err());
}

#[test]
fn motor_full_duty_is_exactly_eq_52() {
    let robot = scout_dyn::Robot::scout();
    let m = MotorModel::new(&robot.actuators).unwrap();
    for (j, a) in robot.actuators.iter().enumerate() {
        for &w in &[-6.0, -3.0, -1.0, 0.0, 0.5, 2.9, 3.0, 5.85, 7.0] {
            let (lo, hi) = a.limits(w);
            assert!((m.torque(j, 1.0, w).unwrap() - hi).abs() < 1e-12);
            assert!((m.torque(j, -1.0, w).unwrap() - lo).abs() < 1e-12);
            // Zero duty: pure back-EMF braking, the midpoint of the envelope.
            assert!((m.torque(j, 0.0, w).unwrap() - 0.5 * (lo + hi)).abs() < 1e-12);
        }
    }
}

#[test]
fn motor_round_trip_and_saturation_match_clip_torques() {
    let robot = scout_dyn::Robot::scout();
    let m = MotorModel::new(&robot.actuators).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(52);
    for _ in 0..20_000 {
        let j = rng.random_range(0..JOINTS);
        let w = rng.random_range(-8.0..8.0);
        let tau = rng.random_range(-2.5..2.5);
        let (d, clipped) = m.duty(j, tau, w).unwrap();
        let (clip, was_clipped) = robot.actuators[j].clip(tau, w);
        assert_eq!(clipped, was_clipped, "joint {j} tau {tau} w {w}");
        assert!((m.torque(j, d, w).unwrap() - clip).abs() < 1e-12);
        // Through the wire: one 1/32767 step of duty is stall/32767 N m.
        let back = m.torque(j, wire_to_duty(duty_to_wire(d)), w).unwrap();
        let q = robot.actuators[j].stall_torque / 32767.0;
        assert!((back - clip).abs() <= 0.5 * q + 1e-12);
    }
    // Array form: the saturation mask matches the joints outside the envelope.
    let tau = [0.0, 5.0, -5.0, 0.1, 0.0, 0.0];
    let qd = [0.0; JOINTS];
    let (duty, mask) = m.duties(&tau, &qd).unwrap();
    assert_eq!(mask, 0b110);
    assert_eq!(duty[1], 32767);
    assert_eq!(duty[2], -32767);
    let tau_back = m.torques(&duty, &qd);
    assert!((tau_back[3] - 0.1).abs() < 1e-4);
    assert!(m.duty(0, f64::NAN, 0.0).is_err());
    assert!(m.duty(0, 0.0, f64::INFINITY).is_err());
    assert!(MotorModel::new(&robot.actuators[..5]).is_err());
    assert_eq!(duty_to_wire(f64::NAN), 0);
    assert_eq!(duty_to_wire(2.0), 32767);
    assert_eq!(wire_to_duty(i16::MIN), -1.0);
}

#[test]
fn fault_spec_parses_the_documented_example() {
    let s = FaultSpec::parse(
        "flip=0.01,drop=0.001,dup=0.001,insert=0.001,delay=2ms,stall=500ms@3s,disconnect@5s",
    )
    .unwrap();
    assert_eq!(s.flip, 0.01);
    assert_eq!(s.drop, 0.001);
    assert_eq!(s.dup, 0.001);
    assert_eq!(s.insert, 0.001);
    assert_eq!(s.delay, Duration::from_millis(2));
    assert_eq!(
        s.stall,
        Some((Duration::from_millis(500), Duration::from_secs(3)))
    );
    assert_eq!(s.disconnect, Some(Duration::from_secs(5)));
    assert_eq!(s.dir, Direction::Both);
    assert_eq!(FaultSpec::parse("").unwrap(), FaultSpec::none());
    assert_eq!(FaultSpec::parse(" none ").unwrap(), FaultSpec::none());
    let s = FaultSpec::parse(" flip = 0.5 , dir=rx, delay=250us ").unwrap();
    assert_eq!((s.flip, s.dir), (0.5, Direction::Rx));
    assert_eq!(s.delay, Duration::from_micros(250));
    assert_eq!(
        FaultSpec::parse("flip=0.1,from=2s").unwrap().from,
        Duration::from_secs(2)
    );
    assert_eq!(
        FaultSpec::parse("disconnect@1.5s").unwrap().disconnect,
        Some(Duration::from_millis(1500))
    );
}

#[test]
fn fault_spec_errors_are_typed() {
    use FaultSpecError as E;
    let e = |s: &str| FaultSpec::parse(s).unwrap_err();
    assert_eq!(e("flip=0.1,,drop=0.1"), E::EmptyItem { index: 1 });
    assert_eq!(e("flip=0.1,"), E::EmptyItem { index: 1 });
    assert_eq!(e("bitrot=0.1"), E::UnknownKey("bitrot".into()));
    assert_eq!(e("flip=0.1,flip=0.2"), E::Duplicate("flip".into()));
    assert!(matches!(e("flip"), E::MissingValue { .. }));
    assert!(matches!(e("flip="), E::MissingValue { .. }));
    assert!(matches!(e("flip=1.5"), E::BadProbability { .. }));
    assert!(matches!(e("flip=-0.1"), E::BadProbability { .. }));
    assert!(matches!(e("drop=NaN"), E::BadProbability { .. }));
    assert!(matches!(e("delay=2"), E::BadDuration { .. }));
    assert!(matches!(e("delay=2min"), E::BadDuration { .. }));
    assert!(matches!(e("delay=-1ms"), E::BadDuration { .. }));
    assert!(matches!(e("delay=infs"), E::BadDuration { .. }));
    assert!(matches!(e("stall=500ms"), E::MissingValue { .. }));
    assert!(matches!(e("stall=500ms@x"), E::BadDuration { .. }));
    assert!(matches!(e("disconnect=5s"), E::MissingValue { .. }));
    assert_eq!(e("dir=up"), E::BadDirection("up".into()));
    // Messages say what is wrong.
    assert!(e("bitrot=0.1").to_string().contains("bitrot"));
}

#[test]
fn corrupter_rates_and_seeding() {
    let spec = FaultSpec::parse("flip=0.01,drop=0.002,dup=0.003,insert=0.004").unwrap();
    let data = vec![0x55u8; 1_000_000];
    let mut a = Corrupter::new(&spec, 9);
    let mut out_a = Vec::new();
    a.apply(&data, &mut out_a);
    let s = a.stats();
    let near = |n: u64, p: f64| {
        let mean = p * 1e6;
        (n as f64 - mean).abs() < 5.0 * mean.sqrt()
    };
    assert!(near(s.flipped, 0.01 * 0.998), "{s:?}");
    assert!(near(s.dropped, 0.002), "{s:?}");
    assert!(near(s.duplicated, 0.003 * 0.998), "{s:?}");
    assert!(near(s.inserted, 0.004 * 0.998), "{s:?}");
    assert_eq!(
        out_a.len() as u64,
        1_000_000 - s.dropped + s.duplicated + s.inserted
    );
    // Same seed, same stream; another seed, another one.
    let mut b = Corrupter::new(&spec, 9);
    let mut out_b = Vec::new();
    b.apply(&data, &mut out_b);
    assert_eq!(out_a, out_b);
    let mut c = Corrupter::new(&spec, 10);
    let mut out_c = Vec::new();
    c.apply(&data, &mut out_c);
    assert_ne!(out_a, out_c);
}

#[test]
fn plant_rk4_is_fourth_order_and_stops_at_the_limits() {
    use due_link::emulator_plant::EmulatorPlant;
    let q0 = [0.3, -0.6, 0.9, -0.2, -0.5, 1.0];
    let duty = [3000, -5000, 4000, -3000, 6000, -2000];
    // Without friction: eq (41)'s sign function jumps at zero speed, where
    // no fixed-step method keeps its order.
    let mut smooth = scout_dyn::Robot::scout();
    smooth.friction.fill(scout_dyn::Friction::ZERO);
    let run = |dt: f64| {
        let mut p = EmulatorPlant::new(smooth.clone(), q0, dt).unwrap();
        p.advance_to(0.2, &duty).unwrap();
        (p.q(), p.time())
    };
    let (a, ta) = run(4e-4);
    let (b, tb) = run(2e-4);
    let (c, tc) = run(1e-4);
    assert!((ta - 0.2).abs() < 1e-9 && (tb - 0.2).abs() < 1e-9 && (tc - 0.2).abs() < 1e-9);
    let e1 = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let e2 = b
        .iter()
        .zip(&c)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    // Halving the step divides the error by about 2^4 = 16.
    eprintln!("step-halving differences {e1:.3e}, {e2:.3e}");
    assert!(e2 < 1e-9, "{e2}");
    assert!(e1 / e2 > 12.0, "order ratio {}", e1 / e2);
    // Full duty drives joint 2 (+-120 degrees) into its stop and holds it there.
    let mut p = EmulatorPlant::scout([0.0; JOINTS], 1e-4).unwrap();
    p.advance_to(3.0, &[0, 32767, 0, 0, -32767, 0]).unwrap();
    let limit = 2.094;
    assert!((p.q()[1] - limit).abs() < 1e-9, "{:?}", p.q());
    assert!((p.q()[4] + limit).abs() < 1e-9, "{:?}", p.q());
    assert!(p.qd()[1] <= 0.0 && p.qd()[4] >= 0.0);
    assert!(EmulatorPlant::scout([f64::NAN; JOINTS], 1e-4).is_err());
    assert!(EmulatorPlant::scout([0.0; JOINTS], 0.0).is_err());
}
