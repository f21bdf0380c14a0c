//! One control step of each controller, for each gain source, allocates
//! nothing once the controller exists and has taken its first step (the
//! workspaces, the warm-start history and the PSA terms are made then): a
//! counting global allocator watches 500 steps along a smooth trajectory.
#![allow(unsafe_code)] // GlobalAlloc is an unsafe trait.
#![allow(clippy::unwrap_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use osmc::{
    Controller, GainSource, Horizon, Osmc, PsaForm, Reference, Sdre, Settings, State, StepOutput,
};
use scout_dyn::Robot;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Count only on the test's own thread (const-initialised: no allocation).
    static WATCH: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if WATCH.with(|w| w.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const Q0: [f64; 6] = [0.0, -0.32, -1.37, 0.0, -0.32, -1.37];
const Q1: [f64; 6] = [0.25, -0.6, -1.1, -0.25, -0.6, -1.1];

fn inputs(t: f64) -> (State, Reference) {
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
    r.object_acceleration = nalgebra::Vector3::new(0.1, 0.0, -0.05);
    r.object_position = nalgebra::Vector3::new(0.05, 0.0, 0.3);
    (s, r)
}

fn allocations_per_run(mut ctrl: Box<dyn Controller>) -> usize {
    let mut out = StepOutput::default();
    let (s, r) = inputs(0.0);
    ctrl.step(0.0, &s, &r, &mut out).unwrap();
    let steps: Vec<(f64, State, Reference)> = (1..=500)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (s, r) = inputs(t);
            (t, s, r)
        })
        .collect();
    ALLOCATIONS.store(0, Ordering::SeqCst);
    WATCH.with(|w| w.set(true));
    for (t, s, r) in &steps {
        ctrl.step(*t, s, r, &mut out).unwrap();
    }
    WATCH.with(|w| w.set(false));
    ALLOCATIONS.load(Ordering::SeqCst)
}

#[test]
fn control_steps_do_not_allocate() {
    let base = Settings {
        payload_mass: 0.5,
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
    let cases: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "osmc exact finite",
            Box::new(Osmc::new(Robot::scout(), &with(GainSource::Exact, finite)).unwrap()),
        ),
        (
            "osmc exact steady",
            Box::new(Osmc::new(Robot::scout(), &with(GainSource::Exact, Horizon::Steady)).unwrap()),
        ),
        (
            "osmc psa series",
            Box::new(Osmc::new(Robot::scout(), &with(series, Horizon::Steady)).unwrap()),
        ),
        (
            "osmc frozen",
            Box::new(
                Osmc::new(Robot::scout(), &with(GainSource::Frozen, Horizon::Steady)).unwrap(),
            ),
        ),
        (
            "sdre exact",
            Box::new(Sdre::new(Robot::scout(), &with(GainSource::Exact, Horizon::Steady)).unwrap()),
        ),
        (
            "sdre psa series",
            Box::new(Sdre::new(Robot::scout(), &with(series, Horizon::Steady)).unwrap()),
        ),
    ];
    let mut failures = Vec::new();
    for (name, ctrl) in cases {
        let n = allocations_per_run(ctrl);
        eprintln!("{name}: {n} allocations in 500 steps");
        if n != 0 {
            failures.push(format!("{name}: {n}"));
        }
    }
    assert!(failures.is_empty(), "allocating steps: {failures:?}");
}
