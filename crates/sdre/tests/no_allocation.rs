//! For a fixed size (`Const<12>`, the Scout problem) the control-loop calls
//! allocate nothing once their workspaces exist: a counting global allocator
//! watches cold and warm CARE solves, the finite-horizon gain, expm, the
//! Lyapunov solver, both PSA evaluations, and the discrete-time chain
//! (zero-order hold of the pair, the DARE cold and warm-started, the
//! Stein solver). The dynamic-size kernels of larger coupled problems
//! (blocked products, LU and triangular solves) allocate nothing either:
//! the CARE solver (cold and warm), expm and the Lyapunov solver at 24 to
//! 96 states.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]

use nalgebra::{DMatrix, Dyn, SMatrix, U12, U6};
use sdre::{
    CareSolver, DareProblem, DareSolver, Expm, FiniteHorizon, LyapunovSolver, PsaGeneral,
    PsaSeries, PsaSettings, RiccatiProblem, Settings, SteinSolver, Zoh,
};
use test_support::coupled::scout_shaped;
use test_support::scout::{damping_block, perturbed, scout_sdc, PSA_SERIES};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

type M12 = SMatrix<f64, 12, 12>;

#[test]
fn control_loop_calls_do_not_allocate() {
    let sdc = scout_sdc();
    let (A, B, Q, R) = (sdc.A, sdc.B, sdc.Q, sdc.R);
    let p = RiccatiProblem::new(&A, &B, &Q, &R).unwrap();
    let A2 = perturbed(&A);
    let mut solver = CareSolver::<U12>::new(12, Settings::default()).unwrap();
    let K0 = solver.solve_cold(&p).unwrap().K;
    let mut fh = FiniteHorizon::<U12>::new(12, Settings::default()).unwrap();
    let mut ex = Expm::<U12>::new(12);
    let Acl = A - p.s() * K0;
    let mut lyap = LyapunovSolver::new(&Acl).unwrap();
    let C = -(Q + K0 * p.s() * K0);
    let dA0 = damping_block(&A);
    let series = PsaSeries::new(&p, &dA0, None, PSA_SERIES).unwrap();
    let mut general = PsaGeneral::new(&p, PsaSettings::default()).unwrap();
    let (mut X, mut Y, mut Kp) = (M12::zeros(), M12::zeros(), M12::zeros());
    let F = M12::zeros();
    let A3 = A + dA0 * 0.01;
    let mut zoh = Zoh::new(12, 6);
    let (mut Ad, mut Bd) = (M12::zeros(), SMatrix::<f64, 12, 6>::zeros());
    zoh.discretise(&A, &B, 1e-3, &mut Ad, &mut Bd).unwrap();
    let mut pd = DareProblem::new(&Ad, &Bd, &Q, &R).unwrap();
    let mut dare = DareSolver::<U12, U6>::new(12, 6, Settings::default()).unwrap();
    let cold = dare.solve(&pd).unwrap();
    let (Kd, Xd) = (cold.K, cold.X);
    let Adcl = Ad - Bd * Kd;
    let mut stein = SteinSolver::new(&Adcl).unwrap();
    let mut acc = 0.0;
    let mut body = |acc: &mut f64, i: usize| {
        let a = if i % 2 == 0 { &A2 } else { &A };
        let pq = RiccatiProblem::new(a, &B, &Q, &R).unwrap();
        *acc += solver.solve_cold(&pq).unwrap().K[(0, 0)];
        *acc += solver.solve_from(&pq, &K0).unwrap().K[(0, 0)];
        *acc += solver.solve(&pq).unwrap().K[(0, 0)];
        *acc += fh.gain(&pq, &F, 0.5).unwrap().K_dot[(0, 0)];
        ex.compute(&Acl, 6.0, &mut Y).unwrap();
        lyap.refactor(&Acl).unwrap();
        lyap.solve_into(&C, &mut X).unwrap();
        series.eval_into(0.3, &mut Kp).unwrap();
        *acc += general.eval(&A3, None).unwrap().K[(0, 0)] + X[(0, 0)] + Y[(0, 0)] + Kp[(0, 0)];
        zoh.discretise(a, &B, 1e-3, &mut Ad, &mut Bd).unwrap();
        pd.set_pair(&Ad, &Bd).unwrap();
        *acc += dare.solve(&pd).unwrap().X[(0, 0)];
        *acc += dare.solve_from(&pd, &Xd).unwrap().X[(0, 0)];
        stein.refactor(&Adcl).unwrap();
        stein.solve_into(&C, &mut X).unwrap();
    };
    body(&mut acc, 0); // warm-up: nothing lazily allocated may hide in the first call
    let n = test_support::allocations_in(|| {
        for i in 0..20 {
            body(&mut acc, i);
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "heap allocations in the control-loop calls");
}

#[test]
fn dense_kernels_do_not_allocate() {
    for n in [24usize, 48, 96] {
        let f = scout_shaped(n);
        let p = RiccatiProblem::from_s(&f.A, &f.S, &f.Q).unwrap();
        let mut care = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
        let K = care.solve_cold(&p).unwrap().K;
        let Acl = &f.A - &f.S * &K;
        let mut Kc = DMatrix::zeros(n, n);
        let mut ex = Expm::<Dyn>::new(n);
        let mut lyap = LyapunovSolver::new(&Acl).unwrap();
        let (mut X, mut Y) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut body = || {
            // A cold solve (the doubling with its blocked solves and
            // triangular products), then a warm one.
            care.reset();
            care.solve_predicted_into(&p, None, &mut Kc).unwrap();
            care.solve_predicted_into(&p, None, &mut Kc).unwrap();
            ex.compute(&f.A, 0.01, &mut Y).unwrap();
            ex.compute(&Acl, 6.0, &mut Y).unwrap();
            lyap.refactor(&Acl).unwrap();
            lyap.solve_into(&f.Q, &mut X).unwrap();
            X[(0, 0)] + Y[(0, 0)] + Kc[(0, 0)]
        };
        body();
        let count = test_support::allocations_in(|| {
            for _ in 0..5 {
                assert!(body().is_finite());
            }
        });
        assert_eq!(count, 0, "heap allocations in the dense kernels at n = {n}");
    }
}
