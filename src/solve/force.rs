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
//!
//! With Coulomb friction μ (docs/design.md §15) each contact carries a force `(λ, φ₁, φ₂)` in
//! its normal and two tangents, in the cone `‖φ‖ ≤ μ λ`: the QP becomes a second-order cone
//! program, [`solve_force_friction`], solved by clarabel.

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
    /// Contact force magnitudes (N), one per column; with friction, each contact's normal force
    /// λ. Zero when the solve failed.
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

/// One contact's scaled wrench frame: `[ĥ_n, ĥ_t₁, ĥ_t₂]`, the wrenches of a unit force along
/// its normal and its two tangents, about the reference point.
pub type ContactFrame = [Vector6<f64>; 3];

/// The force problem with Coulomb friction μ, in clarabel: variables `(f₁ … f_k, r)`,
/// `fᵢ = (λᵢ, φᵢ₁, φᵢ₂)` each contact's force in its frame, minimise `½‖r‖²` subject to
/// `r − Σ [ĥ_n ĥ_t₁ ĥ_t₂]ᵢ fᵢ = ŵ_e` (zero cone) and `(μ λᵢ, φᵢ₁, φᵢ₂) ∈ Q³` (second-order
/// cones). `μ = 0` is the frictionless QP. The solution's `x` are the normal forces λ.
pub fn solve_force_friction(
    frames: &[ContactFrame],
    applied: &Vector6<f64>,
    mu: f64,
) -> ForceSolution {
    let k = frames.len();
    let finite = applied.iter().all(|v| v.is_finite())
        && frames
            .iter()
            .flatten()
            .all(|c| c.iter().all(|v| v.is_finite()))
        && mu.is_finite()
        && mu >= 0.0;
    let failed = |why: String| ForceSolution {
        x: vec![0.0; k],
        wrench: Vector6::zeros(),
        residual: *applied,
        status: ForceStatus::Failed(why),
        solver: ForceSolver::Clarabel,
    };
    if !finite {
        return failed("non-finite contact or applied wrench, or friction".into());
    }
    if k == 0 {
        return solution(
            &[],
            applied,
            Vec::new(),
            ForceStatus::Solved,
            ForceSolver::Clarabel,
        );
    }
    let n = 3 * k + 6;
    let mut p = Sparse::new(n, n);
    for i in 3 * k..n {
        p.put(i, i, 1.0);
    }
    let mut a = Sparse::new(6 + 3 * k, n);
    for (c, frame) in frames.iter().enumerate() {
        for (d, h) in frame.iter().enumerate() {
            for i in 0..6 {
                a.put(i, 3 * c + d, -h[i]);
            }
        }
        a.put(6 + 3 * c, 3 * c, -mu);
        a.put(6 + 3 * c + 1, 3 * c + 1, -1.0);
        a.put(6 + 3 * c + 2, 3 * c + 2, -1.0);
    }
    for i in 0..6 {
        a.put(i, 3 * k + i, 1.0);
    }
    let mut b: Vec<f64> = applied.iter().copied().collect();
    b.extend(std::iter::repeat_n(0.0, 3 * k));
    let mut cones = vec![Cone::Zero(6)];
    cones.extend(std::iter::repeat_n(Cone::SecondOrder(3), k));
    let problem = ConicProblem {
        p,
        q: vec![0.0; n],
        a,
        b,
        cones,
    };
    let solved = solve_conic(&problem, QP_TOLERANCES);
    let status = match &solved.status {
        ConicStatus::Solved => ForceStatus::Solved,
        ConicStatus::AlmostSolved => ForceStatus::Inaccurate,
        other => {
            return failed(
                other
                    .failure()
                    .unwrap_or_else(|| "clarabel gave no solution".to_string()),
            );
        }
    };
    let f = &solved.x[..3 * k];
    let wrench: Vector6<f64> = frames
        .iter()
        .enumerate()
        .map(|(c, [hn, t1, t2])| hn * f[3 * c] + t1 * f[3 * c + 1] + t2 * f[3 * c + 2])
        .sum();
    ForceSolution {
        x: (0..k).map(|c| f[3 * c].max(0.0)).collect(),
        wrench,
        residual: applied + wrench,
        status,
        solver: ForceSolver::Clarabel,
    }
}

/// The generators of the inner pyramid of each contact's friction cone, as scaled wrenches:
/// `ĥ_n ± μ ĥ_t₁` and `ĥ_n ± μ ĥ_t₂` (the cone's edges in its tangent axes). Every wrench of
/// those forces is a nonnegative combination of them; the pyramid holds every force of the cone
/// whose tangential part is at most `μ λ / √2`, and every force along the tangent axes up to
/// `μ λ`. With `μ = 0` it is each contact's `ĥ_n` alone.
pub fn friction_generators(frames: &[ContactFrame], mu: f64) -> Vec<Vector6<f64>> {
    if mu == 0.0 {
        return frames.iter().map(|[hn, _, _]| *hn).collect();
    }
    frames
        .iter()
        .flat_map(|[hn, t1, t2]| [hn + t1 * mu, hn - t1 * mu, hn + t2 * mu, hn - t2 * mu])
        .collect()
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
