//! Solver benches on the Scout SDC problem (12 states, 6 inputs): cold and
//! warm CARE (A changed by 1 % per call), Lyapunov 12x12, the discrete-time
//! DARE and discrete Lyapunov solve (within 2x of `care_cold` and
//! `lyapunov_12`), expm 12x12, the finite-horizon gain with K-dot (warm), the
//! PSA online evaluation; the same on one arm's 6-state problem and on a
//! coupled 12-state problem; and the whole-matrix kernels on coupled problems
//! of the Scout's shape at 24, 48 and 96 states (`sdre-dense`).
//! Budgets: benches/budgets.toml (wall time), benches/instruction_budgets.toml
//! (instructions).
//!
//! The fixture is the real nominal SDC pair (eqs. 48-50) of the Scout model
//! at the Z path's start posture with every joint speed 0.1 rad/s, with the
//! paper's weights (`test_support::scout::scout_sdc`).
#![allow(non_snake_case)]

mod harness;

use criterion::{criterion_group, Criterion};
use nalgebra::{DMatrix, Dyn, SMatrix, U12, U6};
use sdre::{
    discretise_zoh, max_real_eigenvalue, CareSolver, DareProblem, DareSolver, Expm, FiniteHorizon,
    LyapunovSolver, PsaGeneral, PsaSeries, PsaSettings, RiccatiProblem, Settings, SteinSolver,
};
use std::hint::black_box;
use test_support::coupled::scout_shaped;
use test_support::scout::{damping_block, perturbed, scout_sdc, M12, PSA_SERIES};

fn solvers(c: &mut Criterion) {
    let sdc = scout_sdc();
    let (A, B, S, Q, R) = (sdc.A, sdc.B, sdc.S, sdc.Q, sdc.R);
    let p = RiccatiProblem::new(&A, &B, &Q, &R).expect("problem");
    let mut solver = CareSolver::<U12>::new(12, Settings::default()).expect("solver");
    let K0 = solver.solve_cold(&p).expect("cold").K;
    let Acl = A - p.s() * K0;
    let fastest = max_real_eigenvalue(&(-Acl)).expect("eig");
    let slowest = max_real_eigenvalue(&Acl).expect("eig");
    eprintln!(
        "Scout fixture: closed-loop poles from {slowest:.3e} to {:.3e} rad/s, ||A_cl||_1 = {:.3e}",
        -fastest,
        Acl.abs().column_sum().max()
    );

    let mut g = harness::Group::new(c, "sdre");
    let mut body = || {
        black_box(solver.solve_cold(black_box(&p)).expect("cold").K);
    };
    g.bench("care_cold", &mut body);
    // Warm: each call changes A by 1 % from the previous call (alternating
    // between A and its perturbation) and warm-starts from the last solution.
    let A2 = perturbed(&A);
    let mut pw = RiccatiProblem::from_s(&A, &S, &Q).expect("problem");
    let mut flip = false;
    solver.solve(&p).expect("warm");
    let mut body = || {
        flip = !flip;
        pw.set_pair(if flip { &A2 } else { &A }, &S).expect("set");
        black_box(solver.solve(black_box(&pw)).expect("warm").K);
    };
    g.bench("care_warm", &mut body);

    let C = -(Q + K0 * p.s() * K0);
    // Lyapunov 12x12 including the Schur factorisation.
    let mut lw = LyapunovSolver::new(&Acl).expect("schur");
    let mut X = M12::zeros();
    let mut body = || {
        lw.refactor(black_box(&Acl)).expect("schur");
        lw.solve_into(black_box(&C), &mut X).expect("lyap");
        black_box(&X);
    };
    g.bench("lyapunov_12", &mut body);
    let mut lf = LyapunovSolver::new(&Acl).expect("schur");
    let mut body = || lf.solve_into(black_box(&C), &mut X).expect("lyap");
    g.bench("lyapunov_12_prefactored", &mut body);

    // Discrete time: the SDC pair discretised exactly over one 1 ms period
    // (zero-order hold), its DARE (cold, like care_cold), and the discrete
    // Lyapunov equation of its closed loop A_d' X A_d - X = C (Schur form
    // included, like lyapunov_12).
    let (Ad, Bd) = discretise_zoh(&A, &B, 1e-3).expect("zoh");
    let pd = DareProblem::new(&Ad, &Bd, &Q, &R).expect("dare problem");
    let mut dsolver = DareSolver::<U12, U6>::new(12, 6, Settings::default()).expect("dare");
    let Kd = dsolver.solve(&pd).expect("dare").K;
    let mut body = || {
        black_box(dsolver.solve(black_box(&pd)).expect("dare").X);
    };
    g.bench("dare_12", &mut body);
    let Adcl = Ad - Bd * Kd;
    let Cd = -(Q + Kd.transpose() * R * Kd);
    let mut sw = SteinSolver::new(&Adcl).expect("schur");
    let mut body = || {
        sw.refactor(black_box(&Adcl)).expect("schur");
        sw.solve_into(black_box(&Cd), &mut X).expect("dlyap");
        black_box(&X);
    };
    g.bench("dlyap_12", &mut body);

    let mut ew = Expm::<U12>::new(12);
    let mut Y = M12::zeros();
    // Moderate argument: one 10 ms control step of the open loop.
    let mut body = || ew.compute(black_box(&A), 0.01, &mut Y).expect("expm");
    g.bench("expm_12", &mut body);
    // Stiff: the closed loop over the finite horizon (tau = 6 s).
    let mut body = || ew.compute(black_box(&Acl), 6.0, &mut Y).expect("expm");
    g.bench("expm_12_stiff", &mut body);

    let mut fh = FiniteHorizon::<U12>::new(12, Settings::default()).expect("fh");
    let F = M12::zeros();
    let mut t = 0.0;
    fh.gain(&p, &F, 6.0).expect("fh");
    let mut pf = RiccatiProblem::from_s(&A, &S, &Q).expect("problem");
    let mut flip = false;
    // Warm: A changes by 1 % per call, tau = 6 s - t with t advancing 1 ms.
    let mut body = || {
        flip = !flip;
        t += 1e-3;
        if t > 5.9 {
            t = 0.0;
        }
        pf.set_pair(if flip { &A2 } else { &A }, &S).expect("set");
        black_box(fh.gain(black_box(&pf), &F, 6.0 - t).expect("fh").K_dot);
    };
    g.bench("finite_horizon_warm", &mut body);

    // PSA: A(x) = A0 + g dA0 with dA0 the damping block; terms precomputed
    // offline, evaluation online.
    let dA0 = damping_block(&A);
    let series = PsaSeries::new(&p, &dA0, None, PSA_SERIES).expect("psa");
    let mut Kp = M12::zeros();
    g.bench("psa_online", || {
        series.eval_into(black_box(0.3), &mut Kp).expect("psa")
    });
    let mut general = PsaGeneral::new(
        &p,
        PsaSettings {
            max_order: 6,
            tol: 1e-10,
            g_max: 1.0,
        },
    )
    .expect("psa");
    let A3 = A + dA0 * 0.01;
    g.bench("psa_general_online", || {
        black_box(general.eval(black_box(&A3), None).expect("psa").K)
    });
    g.finish();
    arm_solvers(c, &A, &S, &Q);
    whole_solvers(c, &A, &S, &Q);
    dense_solvers(c);
}

/// The whole-matrix kernels beyond the Scout: coupled problems of its shape
/// (`test_support::coupled`, every joint coupled through a dense inverse
/// inertia) at n = 24, 48, 96, `Dyn` sizes. `care_cold_<n>`: a cold solve
/// with the default settings (SDA, Newton refinement, checks);
/// `care_warm_<n>`: warm from the last solution with A changed by 1 % per
/// call; `lyapunov_<n>`: Schur form of the closed loop and one solve;
/// `expm_<n>`: `exp(0.01 A)`.
fn dense_solvers(c: &mut Criterion) {
    let mut g = harness::Group::new(c, "sdre-dense");
    for n in [24usize, 48, 96] {
        let f = scout_shaped(n);
        let p = RiccatiProblem::from_s(&f.A, &f.S, &f.Q).expect("problem");
        let mut solver = CareSolver::<Dyn>::new(n, Settings::default()).expect("solver");
        let sol = solver.solve_cold(&p).expect("cold");
        assert_eq!(
            sol.report.subsystems, 1,
            "the coupled fixture must not split"
        );
        let K0 = sol.K;
        let mut body = || {
            black_box(solver.solve_cold(black_box(&p)).expect("cold").K);
        };
        g.bench(&format!("care_cold_{n}"), &mut body);
        let A2 = perturbed(&f.A);
        let mut pw = p.clone();
        let mut flip = false;
        let mut body = || {
            flip = !flip;
            pw.set_pair(if flip { &A2 } else { &f.A }, &f.S)
                .expect("set");
            black_box(solver.solve(black_box(&pw)).expect("warm").K);
        };
        g.bench(&format!("care_warm_{n}"), &mut body);
        let Acl = &f.A - &f.S * &K0;
        let C = -(&f.Q + &K0 * &f.S * &K0);
        let mut lw = LyapunovSolver::new(&Acl).expect("schur");
        let mut X = DMatrix::zeros(n, n);
        let mut body = || {
            lw.refactor(black_box(&Acl)).expect("schur");
            lw.solve_into(black_box(&C), &mut X).expect("lyap");
            black_box(&X);
        };
        g.bench(&format!("lyapunov_{n}"), &mut body);
        let mut ew = Expm::<Dyn>::new(n);
        let mut Y = DMatrix::zeros(n, n);
        let mut body = || ew.compute(black_box(&f.A), 0.01, &mut Y).expect("expm");
        g.bench(&format!("expm_{n}"), &mut body);
    }
    g.finish();
}

type M6 = SMatrix<f64, 6, 6>;

/// The 6-state problem of one arm (states `[q_1..3, q_dot_1..3]` of the
/// right arm): what the controllers solve, twice per step, because the arms
/// are dynamically independent (`osmc::gain`).
fn arm_solvers(c: &mut Criterion, A: &M12, S: &M12, Q: &M12) {
    let idx = [0usize, 1, 2, 6, 7, 8];
    let gather = |m: &M12| M6::from_fn(|i, j| m[(idx[i], idx[j])]);
    let (A6, S6, Q6) = (gather(A), gather(S), gather(Q));
    let A6b = perturbed(&A6);
    let p = RiccatiProblem::from_s(&A6, &S6, &Q6).expect("problem");
    let mut solver = CareSolver::<U6>::new(6, Settings::default()).expect("solver");
    let K0 = solver.solve_cold(&p).expect("cold").K;
    let mut g = harness::Group::new(c, "sdre-arm");
    let mut body = || {
        black_box(solver.solve_cold(black_box(&p)).expect("cold").K);
    };
    g.bench("care_cold", &mut body);
    let mut pw = p.clone();
    let mut flip = false;
    let mut body = || {
        flip = !flip;
        pw.set_pair(if flip { &A6b } else { &A6 }, &S6)
            .expect("set");
        black_box(solver.solve(black_box(&pw)).expect("warm").K);
    };
    g.bench("care_warm", &mut body);
    let Acl = A6 - S6 * K0;
    let C = -(Q6 + K0 * S6 * K0);
    let mut lw = LyapunovSolver::new(&Acl).expect("schur");
    let mut X = M6::zeros();
    let mut body = || {
        lw.refactor(black_box(&Acl)).expect("schur");
        lw.solve_into(black_box(&C), &mut X).expect("lyap");
        black_box(&X);
    };
    g.bench("lyapunov", &mut body);
    let mut fh = FiniteHorizon::<U6>::new(6, Settings::default()).expect("fh");
    let F = M6::zeros();
    let mut t = 0.0;
    let mut flip = false;
    let mut body = || {
        flip = !flip;
        t += 1e-3;
        if t > 5.9 {
            t = 0.0;
        }
        pw.set_pair(if flip { &A6b } else { &A6 }, &S6)
            .expect("set");
        black_box(fh.gain(black_box(&pw), &F, 6.0 - t).expect("fh").K_dot);
    };
    g.bench("finite_horizon_warm", &mut body);
    g.finish();
}

/// The same 12-state problem with one structural coupling between the arms
/// (`A[q_1, q_4] = 1e-9`, numerically negligible), so nothing splits: the
/// cost of the whole-matrix kernels, for problems whose subsystems really
/// are coupled.
fn whole_solvers(c: &mut Criterion, A: &M12, S: &M12, Q: &M12) {
    let mut A = *A;
    A[(0, 3)] = 1e-9;
    let A2 = perturbed(&A);
    let p = RiccatiProblem::from_s(&A, S, Q).expect("problem");
    let mut solver = CareSolver::<U12>::new(12, Settings::default()).expect("solver");
    let sol = solver.solve_cold(&p).expect("cold");
    assert_eq!(
        sol.report.subsystems, 1,
        "the coupled fixture must not split"
    );
    let K0 = sol.K;
    let mut g = harness::Group::new(c, "sdre-whole");
    let mut body = || {
        black_box(solver.solve_cold(black_box(&p)).expect("cold").K);
    };
    g.bench("care_cold", &mut body);
    let mut pw = p.clone();
    let mut flip = false;
    let mut body = || {
        flip = !flip;
        pw.set_pair(if flip { &A2 } else { &A }, S).expect("set");
        black_box(solver.solve(black_box(&pw)).expect("warm").K);
    };
    g.bench("care_warm", &mut body);
    let Acl = A - S * K0;
    let C = -(Q + K0 * S * K0);
    let mut lw = LyapunovSolver::new(&Acl).expect("schur");
    let mut X = M12::zeros();
    let mut body = || {
        lw.refactor(black_box(&Acl)).expect("schur");
        lw.solve_into(black_box(&C), &mut X).expect("lyap");
        black_box(&X);
    };
    g.bench("lyapunov_12", &mut body);
    let mut ew = Expm::<U12>::new(12);
    let mut Y = M12::zeros();
    let mut body = || ew.compute(black_box(&A), 0.01, &mut Y).expect("expm");
    g.bench("expm_12", &mut body);
    let mut fh = FiniteHorizon::<U12>::new(12, Settings::default()).expect("fh");
    let F = M12::zeros();
    fh.gain(&p, &F, 6.0).expect("fh");
    let (mut t, mut flip) = (0.0, false);
    let mut body = || {
        flip = !flip;
        t += 1e-3;
        if t > 5.9 {
            t = 0.0;
        }
        pw.set_pair(if flip { &A2 } else { &A }, S).expect("set");
        black_box(fh.gain(black_box(&pw), &F, 6.0 - t).expect("fh").K_dot);
    };
    g.bench("finite_horizon_warm", &mut body);
    g.finish();
}

criterion_group!(benches, solvers);
fn main() {
    harness::main(&[benches]);
}
