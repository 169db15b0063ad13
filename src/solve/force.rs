//! The force signature's QP (docs/design.md §6), in the scaled wrench space (see [`super::scale`]):
//!
//! ```text
//! x* = argmin_{x ≥ 0} ‖ŵ_e + Ŵ x‖²        (= (w_e + W x)ᵀ D⁻¹ (w_e + W x))
//! ```
//!
//! `Ŵ`'s columns are the contacts' scaled `ĥ`, `x` the contact force magnitudes (N, the same in
//! both spaces), `ŵ_e` the scaled applied wrench. The contact wrench is `ŵ_c = Ŵ x*`; the
//! residual `ŵ_e + Ŵ x*` is the unbalanced part. `x*` is not unique when `Ŵ` is rank-deficient
//! (four coplanar contacts of a face), but `ŵ_c` and the residual are: they are the projection of
//! `−ŵ_e` on the cone spanned by the columns. Compare solutions by those, never by `x`.
//!
//! Two solvers: clarabel (the reference) and a Lawson–Hanson NNLS ([`super::nnls`]) whose answer
//! is accepted only when it passes a KKT certificate, else clarabel decides.

use super::conic::{Cone, ConicProblem, ConicStatus, Sparse, Tolerances, solve_conic};
use super::nnls::{kkt_certified, nnls};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// How to solve the force QP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ForceMethod {
    /// Lawson–Hanson NNLS, accepted when its KKT certificate holds, else clarabel (default).
    #[default]
    CheckedNnls,
    /// clarabel only.
    Clarabel,
}

/// How a force solve ended. A solve that does not converge is a status, never a panic.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ForceStatus {
    /// Solved to full accuracy (NNLS with a KKT certificate, or clarabel `Solved`).
    Solved,
    /// clarabel's `AlmostSolved`: usable, at reduced accuracy.
    Inaccurate,
    /// No usable solution: clarabel's status or setup error, as text.
    Failed(String),
}

impl ForceStatus {
    /// Whether the solution may be used: `Solved` or `Inaccurate`, not `Failed`.
    pub fn is_usable(&self) -> bool {
        !matches!(self, ForceStatus::Failed(_))
    }
}

/// Which solver produced a [`ForceSolution`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceSolver {
    /// The checked Lawson–Hanson NNLS, its KKT certificate passed; also named by a solve refused
    /// for non-finite input, which no solver ran.
    Nnls,
    /// clarabel: asked for it, or the NNLS gave no certified answer.
    Clarabel,
}

/// The answer of the force QP, scaled space.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceSolution {
    /// Contact force magnitudes (N), one per column; zero when the solve failed.
    pub x: Vec<f64>,
    /// `ŵ_c = Ŵ x*`: the contact wrench on the moving part, scaled `[f; m/L]` (N).
    pub wrench: Vector6<f64>,
    /// `ŵ_e + ŵ_c`: the unbalanced wrench, scaled (N).
    pub residual: Vector6<f64>,
    /// Solved, inaccurate (usable) or failed.
    pub status: ForceStatus,
    /// Which solver gave the answer.
    pub solver: ForceSolver,
}

/// Solves the force QP for scaled contact columns `columns` and scaled applied wrench `applied`.
pub fn solve_force(
    columns: &[Vector6<f64>],
    applied: &Vector6<f64>,
    method: ForceMethod,
) -> ForceSolution {
    let finite = applied.iter().all(|v| v.is_finite())
        && columns.iter().all(|c| c.iter().all(|v| v.is_finite()));
    if !finite {
        return ForceSolution {
            x: vec![0.0; columns.len()],
            wrench: Vector6::zeros(),
            residual: *applied,
            status: ForceStatus::Failed("non-finite contact or applied wrench".into()),
            solver: ForceSolver::Nnls,
        };
    }
    if method == ForceMethod::CheckedNnls {
        let b = -applied;
        if let Some(x) = nnls(columns, &b).filter(|x| kkt_certified(columns, &b, x)) {
            return solution(columns, applied, x, ForceStatus::Solved, ForceSolver::Nnls);
        }
    }
    solve_force_clarabel(columns, applied)
}

fn solution(
    columns: &[Vector6<f64>],
    applied: &Vector6<f64>,
    x: Vec<f64>,
    status: ForceStatus,
    solver: ForceSolver,
) -> ForceSolution {
    let wrench: Vector6<f64> = columns.iter().zip(&x).map(|(h, xi)| h * *xi).sum();
    ForceSolution {
        x,
        wrench,
        residual: applied + wrench,
        status,
        solver,
    }
}

/// The force QP's stopping tolerances, tighter than clarabel's defaults (`1e-8`).
const QP_TOLERANCES: Tolerances = Tolerances {
    gap_abs: 1e-10,
    gap_rel: 1e-10,
    feas: 1e-10,
};

/// The QP with clarabel, lifted to keep it well conditioned whatever `Ŵ`'s rank:
/// variables `(x, r)`, minimise `½‖r‖²` subject to `r − Ŵx = ŵ_e` (zero cone) and `x ≥ 0`
/// (nonnegative cone).
pub fn solve_force_clarabel(columns: &[Vector6<f64>], applied: &Vector6<f64>) -> ForceSolution {
    let k = columns.len();
    if k == 0 {
        return solution(
            columns,
            applied,
            Vec::new(),
            ForceStatus::Solved,
            ForceSolver::Clarabel,
        );
    }
    let n = k + 6;
    let mut p = Sparse::new(n, n);
    for i in k..n {
        p.put(i, i, 1.0);
    }
    let mut a = Sparse::new(6 + k, n);
    for (j, h) in columns.iter().enumerate() {
        for i in 0..6 {
            a.put(i, j, -h[i]);
        }
        a.put(6 + j, j, -1.0);
    }
    for i in 0..6 {
        a.put(i, k + i, 1.0);
    }
    let mut b: Vec<f64> = applied.iter().copied().collect();
    b.extend(std::iter::repeat_n(0.0, k));
    let problem = ConicProblem {
        p,
        q: vec![0.0; n],
        a,
        b,
        cones: vec![Cone::Zero(6), Cone::Nonnegative(k)],
    };
    let solved = solve_conic(&problem, QP_TOLERANCES);
    let status = match &solved.status {
        ConicStatus::Solved => ForceStatus::Solved,
        ConicStatus::AlmostSolved => ForceStatus::Inaccurate,
        failed => {
            return ForceSolution {
                x: vec![0.0; k],
                wrench: Vector6::zeros(),
                residual: *applied,
                status: ForceStatus::Failed(
                    failed
                        .failure()
                        .unwrap_or_else(|| "clarabel gave no solution".to_string()),
                ),
                solver: ForceSolver::Clarabel,
            };
        }
    };
    let x = solved.x[..k].iter().map(|v| v.max(0.0)).collect();
    solution(columns, applied, x, status, ForceSolver::Clarabel)
}
