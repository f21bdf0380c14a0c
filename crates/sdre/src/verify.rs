//! Acceptance of a CARE answer: the relative residual, the symmetry and the
//! Hurwitz certificate of the closed loop (see [`crate::checks`]) behind
//! every [`CareReport`], and the report of a problem solved as independent
//! subsystems, assembled from theirs. A candidate that fails is an error:
//! no unverified gain leaves the crate.

#![allow(non_snake_case)]

use crate::blas1::fro;
use crate::care::{CareMethod, CareReport};
use crate::checks::{
    care_residual_into, certify_hurwitz, max_real_eigenvalue, StabilityCertificate,
};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::newton_kleinman::NkWork;
use crate::problem::RiccatiProblem;
use crate::settings::Settings;
use nalgebra::DefaultAllocator;

/// The worst of two subsystem reports (see [`CareReport`]).
pub(crate) fn combine(a: Option<CareReport>, r: CareReport) -> CareReport {
    let Some(a) = a else {
        return r;
    };
    CareReport {
        method: if a.method == CareMethod::Schur || r.method == CareMethod::Schur {
            CareMethod::Schur
        } else if a.method == CareMethod::Sda || r.method == CareMethod::Sda {
            CareMethod::Sda
        } else {
            CareMethod::NewtonKleinman
        },
        iterations: a.iterations.max(r.iterations),
        refinement_steps: a.refinement_steps.max(r.refinement_steps),
        residual: a.residual.max(r.residual),
        asymmetry: a.asymmetry.max(r.asymmetry),
        stability: match (a.stability, r.stability) {
            (x @ StabilityCertificate::NearImaginaryAxis { .. }, _) => x,
            (_, y) => y,
        },
        fell_back: a.fell_back || r.fell_back,
        gamma: match (a.gamma, r.gamma) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        },
        subsystems: 1,
        norms: [0, 1, 2, 3].map(|i| a.norms[i].hypot(r.norms[i])),
    }
}

/// The whole problem's report from the combined subsystem reports:
/// `count` subsystems, `lyapunov` of them certified by Lyapunov's theorem;
/// otherwise the assembled closed loop's eigenvalues (rare: `Q` singular
/// on a subsystem).
pub(crate) fn finish_split<D: StateDim>(
    all: CareReport,
    count: usize,
    lyapunov: usize,
    p: &RiccatiProblem<D>,
    K: &Mat<D>,
) -> Result<CareReport>
where
    DefaultAllocator: StateAlloc<D>,
{
    let mut report = all;
    report.subsystems = count;
    let [e, q, ak, ksk] = report.norms;
    report.residual = e / (q + 2.0 * ak + ksk).max(1e-300);
    report.stability = if lyapunov == count {
        StabilityCertificate::Lyapunov
    } else if let StabilityCertificate::NearImaginaryAxis { .. } = report.stability {
        report.stability
    } else {
        let mut acl = p.A.clone();
        acl -= &p.S * K;
        StabilityCertificate::Eigenvalues {
            max_real_part: max_real_eigenvalue(&acl)?,
        }
    };
    Ok(report)
}

/// Checks `K`: residual, symmetry, Hurwitz certificate. `known` is the
/// `(residual, scale)` of `K` when `nk.res` and `nk.t1` already hold its
/// residual matrix and `K S K` (the last Newton-Kleinman step computed
/// them), else they are computed here. `scratch` is overwritten.
/// `how`: method, iterations, refinement steps, shift.
#[allow(clippy::too_many_arguments)]
pub(crate) fn verify<D: StateDim>(
    settings: &Settings,
    nk: &mut NkWork<D>,
    scratch: &mut Mat<D>,
    p: &RiccatiProblem<D>,
    K: &Mat<D>,
    known: Option<(f64, f64)>,
    asym: f64,
    how: (CareMethod, usize, usize, Option<f64>),
) -> Result<CareReport>
where
    DefaultAllocator: StateAlloc<D>,
{
    let (residual, scale) = match known {
        Some(k) => k,
        None => care_residual_into(&p.A, &p.S, &p.Q, K, &mut nk.res, &mut nk.t1, &mut nk.t2),
    };
    if residual.is_nan() || residual > settings.residual_tol {
        return Err(SdreError::ResidualTooLarge {
            residual,
            tol: settings.residual_tol,
        });
    }
    if asym > 1e-8 {
        return Err(SdreError::NotSymmetric {
            name: "K (solver output)",
            asymmetry: asym,
        });
    }
    // nk.t1 holds K S K and nk.t2 S K after care_residual_into.
    let stability = certify_hurwitz(
        &p.A,
        &p.Q,
        K,
        &nk.t1,
        &nk.t2,
        &nk.res,
        scale,
        settings.axis_margin,
        scratch,
    )?;
    let (method, iterations, refinement_steps, gamma) = how;
    // The norms behind the residual (nk.t1 holds K S K, see above), for
    // assembling the residual of independent subsystems.
    let q = fro(p.Q.as_slice());
    let ksk = fro(nk.t1.as_slice());
    let norms = [residual * scale, q, 0.5 * (scale - q - ksk).max(0.0), ksk];
    Ok(CareReport {
        method,
        iterations,
        refinement_steps,
        residual,
        asymmetry: asym,
        stability,
        fell_back: false,
        gamma,
        subsystems: 1,
        norms,
    })
}
