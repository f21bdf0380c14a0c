//! The weighting Qbar of eq (44) and the share between the arms: for
//! `Qbar_r = w I`, `Qbar_l = I / w` over a range of `w`, the right arm's mean
//! share of the payload's force along the default Z path at the physical
//! limit payload, and the physical limit of the plant with that split
//! (perfect tracking, `dlcc::physical_limit`).
//!
//! `cargo run --release -p dlcc --example share_sweep`

use dlcc::physical_limit::LimitModel;
use dlcc::scenario::Scenario;
use dlcc::Config;
use nalgebra::{Matrix3, Vector3};
use osmc::{ARMS, DOF};
use scout_dyn::{Balance, LoadDistribution, Payload, Share};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "{:>8} {:>12} {:>16} {:>12}",
        "w", "Qbar_r/Qbar_l", "right share %", "limit kg"
    );
    for w in [0.25, 0.5, 0.71, 1.0, 1.41, 2.0, 4.0] {
        let mut c = Config::default();
        c.controller.qbar_right = vec![w; 3];
        c.controller.qbar_left = vec![1.0 / w; 3];
        let s = Scenario::new(&c)?;
        let limit = s.physical_limit_of(LimitModel::Optimal)?;
        // Mean share of the right arm along the path at the limit payload.
        let weights = [Matrix3::identity() * w, Matrix3::identity() * (1.0 / w)]
            .iter()
            .map(|m| nalgebra::DMatrix::from_fn(3, 3, |i, j| m[(i, j)]))
            .collect();
        let mut load = LoadDistribution::new(&s.robot, weights)?;
        let payload = Payload::point(limit.payload)?;
        let mut data = s.robot.data();
        let mut shares = [Share {
            force: Vector3::zeros(),
            percent: 0.0,
        }; ARMS];
        let mut u = [0.0; DOF];
        let (mut sum, mut n) = (0.0, 0);
        for k in 0..=600 {
            let r = s
                .scout_reference("the Scout's reference")
                .expect("the Scout")
                .at(k as f64 * 0.01)?;
            s.robot.update(&mut data, r.q.as_slice(), r.qd.as_slice())?;
            let wrench = payload.wrench_on_arms(
                &s.robot.gravity,
                &r.object_acceleration,
                &Vector3::zeros(),
                &Vector3::zeros(),
            );
            load.distribute(
                &s.robot,
                &mut data,
                r.qdd.as_slice(),
                &wrench,
                &r.object_position,
                Balance::ForceAndMoment,
                &mut shares,
                &mut u,
            )?;
            sum += shares[0].percent;
            n += 1;
        }
        println!(
            "{w:>8.2} {:>12.3} {:>16.1} {:>12.3}",
            w * w,
            sum / n as f64,
            limit.payload
        );
    }
    Ok(())
}
