//! The Scout fixtures of the tests and benches: postures, a smooth
//! trajectory with states near it, the controllers of one control step,
//! and the nominal SDC problem (eqs 48-50) with the paper's weights.
#![allow(non_snake_case)]

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, SMatrix, Vector3};
use osmc::nominal::NominalModel;
use osmc::{
    Controller, Design, GainSource, Horizon, Joints, Osmc, PsaForm, Reference, Sdre, Settings,
    State,
};
use scout_dyn::Robot;
use sdre::PsaSettings;

/// 12 x 12, the size of the Scout's state.
pub type M12 = SMatrix<f64, 12, 12>;

/// The Z path's start posture (Down elbow, docs/scenario.md), rad.
pub const Q0: [f64; 6] = [0.0, -0.32, -1.37, 0.0, -0.32, -1.37];

/// A posture further along the Z path, rad: where the PSA series of the
/// control-step fixtures ends.
pub const Q1: [f64; 6] = [0.25, -0.6, -1.1, -0.25, -0.6, -1.1];

/// Joint angles (rad) with no zero and no mirrored arms, at which the model
/// calls are timed and watched (with [`STATE_QD`]).
pub const STATE_Q: [f64; 6] = [0.1, -0.4, 0.8, -0.2, -0.5, 0.9];

/// Joint speeds (rad/s) going with [`STATE_Q`].
pub const STATE_QD: [f64; 6] = [0.3, -0.2, 0.1, 0.05, 0.4, -0.3];

/// At time `t` (s): a smooth reference about [`Q0`] (joint `k` moves by
/// `0.1 sin(1.3 t + k)` rad, with its derivatives), with an object
/// acceleration and position for the load feed-forward, and a state a
/// little off it (as the measured state of a control loop).
pub fn state_and_reference(t: f64) -> (State, Reference) {
    let mut r = Reference::default();
    let mut s = State::default();
    for k in 0..6 {
        let a = (1.3 * t + k as f64).sin();
        r.q[k] = Q0[k] + 0.1 * a;
        r.qd[k] = 0.13 * (1.3 * t + k as f64).cos();
        r.qdd[k] = -0.169 * a;
        s.q[k] = r.q[k] + 1e-3 * (k as f64 - 2.5);
        s.qd[k] = r.qd[k] - 2e-3;
    }
    r.object_acceleration = Vector3::new(0.1, 0.0, -0.05);
    r.object_position = Vector3::new(0.05, 0.0, 0.3);
    (s, r)
}

/// The controllers of one control step along [`state_and_reference`], one
/// for each controller and gain source (and the discrete-time design at
/// 1 kHz, `step_discrete`), as `(group, name, controller)`: the
/// paper's settings with a 0.5 kg payload assumed; the PSA series runs from
/// [`Q0`] to [`Q1`] at order 4. What `benches/control_step.rs` times (its
/// ids are `group/name`) and osmc's no-allocation test watches.
///
/// # Panics
/// When a controller cannot be made (the settings are fixed and valid).
pub fn control_step_cases() -> Vec<(&'static str, &'static str, Box<dyn Controller>)> {
    let base = Settings {
        payload_mass: 0.5,
        load_split: scout_dyn::LoadSplit::Optimal,
        ..Settings::default()
    };
    let series = GainSource::Psa {
        max_order: 4,
        form: PsaForm::Series {
            from: Q0.into(),
            to: Q1.into(),
        },
    };
    let finite = base.horizon;
    let with = |gain, horizon| Settings {
        gain,
        horizon,
        ..base.clone()
    };
    let osmc = |s: Settings| -> Box<dyn Controller> {
        Box::new(Osmc::new(Robot::scout(), &s).expect("osmc controller"))
    };
    let sdre = |s: Settings| -> Box<dyn Controller> {
        Box::new(Sdre::new(Robot::scout(), &s).expect("sdre controller"))
    };
    let steady = Horizon::Steady;
    // The discrete-time design for the 1 kHz loop the fixtures step at.
    let discrete = Settings {
        design: Design::Discrete { period: 1e-3 },
        ..with(GainSource::Exact, steady)
    };
    vec![
        (
            "osmc",
            "step_exact_finite",
            osmc(with(GainSource::Exact, finite)),
        ),
        (
            "osmc",
            "step_exact_steady",
            osmc(with(GainSource::Exact, steady)),
        ),
        ("osmc", "step_psa_series", osmc(with(series, steady))),
        (
            "osmc",
            "step_frozen",
            osmc(with(GainSource::Frozen, steady)),
        ),
        ("osmc", "step_discrete", osmc(discrete.clone())),
        (
            "sdre-controller",
            "step_exact",
            sdre(with(GainSource::Exact, steady)),
        ),
        (
            "sdre-controller",
            "step_psa_series",
            sdre(with(series, steady)),
        ),
        (
            "sdre-controller",
            "step_frozen",
            sdre(with(GainSource::Frozen, steady)),
        ),
        ("sdre-controller", "step_discrete", sdre(discrete)),
    ]
}

/// The Scout's SDC problem: `x_dot = A x + B u` with weights `Q`, `R`, and
/// `S = B R^-1 B^T`.
pub struct ScoutSdc {
    /// State matrix.
    pub A: M12,
    /// Input matrix.
    pub B: SMatrix<f64, 12, 6>,
    /// `B R^-1 B^T`.
    pub S: M12,
    /// State weight.
    pub Q: M12,
    /// Input weight.
    pub R: SMatrix<f64, 6, 6>,
}

/// The nominal SDC pair (eqs 48-50) of the Scout model
/// (`osmc::nominal::NominalModel` on `Robot::scout()`) at the posture [`Q0`]
/// with every joint speed 0.1 rad/s, with the paper's weights (Table IV:
/// `osmc::Settings::default()`).
///
/// # Panics
/// When the model cannot be evaluated there (it can: fixed inputs).
pub fn scout_sdc() -> ScoutSdc {
    let settings = Settings::default();
    let mut nominal = NominalModel::new(Robot::scout(), &settings.R, &settings.load_weights, 0.0)
        .expect("nominal model");
    let state = State {
        q: Joints::from_column_slice(&Q0),
        qd: Joints::from_element(0.1),
    };
    nominal
        .evaluate(&state, &Reference::default())
        .expect("nominal SDC pair");
    ScoutSdc {
        A: nominal.step.A,
        B: nominal.step.B,
        S: nominal.step.S,
        Q: settings.Q,
        R: settings.R,
    }
}

/// `a` with each entry changed by -1 %, -0.5 %, 0, +0.5 % or +1 % (a fixed
/// pattern): the next control step's state matrix, for warm starts.
pub fn perturbed<R: Dim, C: Dim>(a: &OMatrix<f64, R, C>) -> OMatrix<f64, R, C>
where
    DefaultAllocator: Allocator<R, C>,
{
    a.map_with_location(|i, j, x| x * (1.0 + 0.01 * (((i * 7 + j * 3) % 5) as f64 - 2.0) / 2.0))
}

/// The PSA series of the solver fixtures (about [`scout_sdc`] along
/// [`damping_block`]): order 6 with every term kept, for `|g| <= 1`.
pub const PSA_SERIES: PsaSettings = PsaSettings {
    max_order: 6,
    tol: 1e-300,
    g_max: 1.0,
};

/// The velocity block of `a` alone (rows and columns 6 to 11, the damping
/// of the joints' speeds), zero elsewhere: the direction `dA0` of the PSA
/// fixtures, `A(g) = A + g dA0`.
pub fn damping_block(a: &M12) -> M12 {
    let mut d = M12::zeros();
    d.fixed_view_mut::<6, 6>(6, 6)
        .copy_from(&a.fixed_view::<6, 6>(6, 6));
    d
}
