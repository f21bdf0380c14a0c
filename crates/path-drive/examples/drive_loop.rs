//! The Z path through the drive loop's model (`path_drive::simulate_loop`:
//! the emulator's plant, ADC quantisation, velocity filter, one period of
//! command delay, ideal timing), with the loop's defects switched on and
//! off one at a time: the diagnosis in docs/scenario.md (drive section).
//!
//! `cargo run --release -p path-drive --example drive_loop [osmc|sdre] [rate_hz ...]`
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::Config;
use due_link::calibration::Calibration;
use path_drive::{
    simulate_loop, tracking, DriveOptions, Estimator, LambdaChoice, LoopModel, PathController,
    SdreWeights, VelocitySource, DEFAULT_LAMBDA_T, DEFAULT_SDRE_POLE_PERIOD,
};

/// Where the emulated arms rest before the homing move (the tests' too).
const HOME_OFFSET: [f64; 6] = [0.1, 0.15, -0.15, -0.1, 0.15, -0.15];

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let args: Vec<String> = std::env::args().collect();
    let kind = match args.get(1).map(String::as_str) {
        Some("sdre") => ControllerKind::Sdre,
        _ => ControllerKind::Osmc,
    };
    let rates: Vec<f64> = args.iter().skip(2).filter_map(|s| s.parse().ok()).collect();
    let rates = if rates.is_empty() {
        vec![200.0, 1000.0]
    } else {
        rates
    };
    let scenario = Scenario::new(&Config::default())?;
    let start = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)?
        .q;
    let q0: [f64; 6] = std::array::from_fn(|j| start[j] + HOME_OFFSET[j]);
    let cal = Calibration::default();
    for rate in rates {
        let drive = LoopModel::drive(rate);
        let variants: Vec<(&str, LoopModel)> = vec![
            ("drive loop", drive),
            (
                "no quantisation",
                LoopModel {
                    quantise: false,
                    ..drive
                },
            ),
            (
                "true velocity",
                LoopModel {
                    velocity: VelocitySource::Plant,
                    ..drive
                },
            ),
            (
                "filter 100 Hz",
                LoopModel {
                    velocity: VelocitySource::Filter(100.0),
                    ..drive
                },
            ),
            ("no delay", LoopModel { delay: 0, ..drive }),
            (
                "ideal (none of these)",
                LoopModel {
                    quantise: false,
                    velocity: VelocitySource::Plant,
                    delay: 0,
                    ..drive
                },
            ),
        ];
        let lambdas = [
            LambdaChoice::Config,
            LambdaChoice::PerPeriod(0.5),
            LambdaChoice::PerPeriod(DEFAULT_LAMBDA_T),
            LambdaChoice::PerPeriod(0.1),
        ];
        for (lambda, estimator) in lambdas
            .iter()
            .flat_map(|l| [(*l, Estimator::Measured), (*l, Estimator::default())])
        {
            let mut opts = DriveOptions {
                rate_hz: rate,
                lambda,
                estimator,
                check_stability: false,
                ..DriveOptions::default()
            };
            if kind == ControllerKind::Sdre {
                let paper = DriveOptions {
                    rate_hz: rate,
                    estimator,
                    ..DriveOptions::default()
                };
                match PathController::new(&scenario, kind, &paper) {
                    Ok(_) => println!("sdre {rate} Hz: Table IV weights accepted"),
                    Err(e) => println!("sdre {rate} Hz, Table IV weights: {e}"),
                }
                opts.sdre_weights = SdreWeights::RateLimited {
                    pole_period: DEFAULT_SDRE_POLE_PERIOD,
                };
                opts.check_stability = true;
            }
            for (name, model) in &variants {
                let mut ctrl = PathController::new(&scenario, kind, &opts)?;
                let steps = (ctrl.duration() * rate).round() as usize + 1;
                let t0 = std::time::Instant::now();
                let run = simulate_loop(&mut ctrl, &scenario.robot, q0, model, &cal, steps);
                let wall = t0.elapsed().as_secs_f64();
                match run {
                    Ok(samples) => {
                        let from = nalgebra::SVector::<f64, 6>::from(q0);
                        let tr = tracking(
                            scenario
                                .scout_reference("the Scout's reference")
                                .expect("the Scout"),
                            &from,
                            samples.iter().map(|s| (s.t, s.q_true)),
                        )?;
                        println!(
                            "{} {rate:>6} Hz lambda {:>7.1} R x {:.3e} {:<9}: {name:<22} max E {:>8.3} mm, rms {:>7.3} mm, max joint err {:.4} rad ({wall:.1} s)",
                            kind.name(),
                            ctrl.lambda().unwrap_or(f64::NAN),
                            ctrl.r_scale().unwrap_or(1.0),
                            if estimator == Estimator::Measured { "measured" } else { "observer" },
                            tr.max_ee_error * 1e3,
                            tr.rms_ee_error * 1e3,
                            tr.max_joint_error,
                        );
                    }
                    Err(e) => println!("{} {rate} Hz: {name}: {e}", kind.name()),
                }
            }
            if kind == ControllerKind::Sdre && estimator != Estimator::Measured {
                break;
            }
        }
    }
    Ok(())
}
