//! The motion SOCP of docs/design.md §7: a twist that maintains some contacts and pushes others —
//! acquires (approaches) them, loses (leaves) them, or follows a tracking direction — with the
//! largest margin `t` for a unit scaled twist.
//!
//! ```text
//! maximise t  over (v, t)
//! s.t.  h_mᵀ v = 0   (m ∈ maintain),   g_pᵀ v ≥ t   (p ∈ push),   ‖S v‖₂ ≤ 1
//! ```
//!
//! A transition `N_i → N_j` maintains `M = N_i ∩ N_j` and pushes `−h_a` (`a ∈ A = N_j \ N_i`,
//! acquire: `−h_aᵀv ≥ t`) and `h_l` (`l ∈ L = N_i \ N_j`, lose: `h_lᵀv ≥ t`), every `h` evaluated
//! at the source state's representative pose (for features that do not touch there, at their
//! closest points: [`crate::contact::evaluate`]). Goal tracking with `goal.track = u` maintains
//! the goal's contacts and pushes `[u; 0]`, so that `t = uᵀv` is maximised.
//!
//! Each row keeps its contact and [`Role`]; rows are kept in world units (`h = [n; ρ × n]`, `v = [v; ω]`); `hᵀv = ĥᵀv̂` (see
//! [`super::scale`]), so the SOCP is solved in the scaled twist `v̂ = S v`, where `‖S v‖ ≤ 1` is
//! a plain second-order cone. clarabel sees: a zero cone for an orthonormal basis of the
//! maintained rows (redundant rows, as of four coplanar contacts, are dropped), a nonnegative cone
//! for the pushed rows, and a second-order cone `(1, v̂)`. Most transitions between the states
//! of a large task are impossible; a cheap certificate ([`infeasibility_certificate`]) proves
//! many of them so without clarabel, which decides all the others.

use super::conic::{Cone, ConicProblem, Sparse, Tolerances, solve_conic};
use super::scale::Scale;
use crate::contact::{ContactId, ContactState, elementary, elementary_toward, evaluate};
use crate::geometry::Scene;
use crate::math::{Pose, Pt3, Twist, Vec3};
use nalgebra::{DMatrix, Vector6};
use serde::{Deserialize, Serialize};

/// The margin a transition must beat to be feasible (default `1e-6`, m/s for a unit `‖S v‖`).
pub const DEFAULT_MARGIN: f64 = 1e-6;

/// What a constraint row asks of a twist `v`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// `hᵀv = 0`.
    Maintain,
    /// `hᵀv ≥ t`: the contact opens.
    Lose,
    /// `−hᵀv ≥ t`: the contact closes.
    Acquire,
    /// `hᵀv ≥ t` with `h = [u; 0]`: progress along the tracking direction `u`.
    Track,
}

/// One row: `h = [n; ρ × n]` of a contact (or `[u; 0]` for tracking), world units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// What the row asks of the twist.
    pub role: Role,
    /// The elementary contact (`ContactId.0`); none for a tracking row.
    pub contact: Option<u32>,
    /// `h = [n; ρ × n]` (`n` unit, `ρ × n` in m) of the contact at the motion's pose, about
    /// the reference point, world axes; `[u; 0]` for a tracking row. Stored unsigned: an
    /// `Acquire` row pushes `−h`.
    pub h: [f64; 6],
}

impl Row {
    /// The row as `g` in `gᵀv ≥ t` (pushed rows) or `hᵀv = 0` (maintained).
    fn signed(&self) -> Vector6<f64> {
        let h = Vector6::from(self.h);
        if self.role == Role::Acquire { -h } else { h }
    }
}

/// The constraint rows of one motion, world units: `h` against `v = [v; ω]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MotionConstraints {
    /// The rows, in the order built: a transition's source contacts (maintained or lost) by id,
    /// then the acquired ones; tracking and holding rows in the state's order, the tracking row
    /// last; a [`joint`](Self::joint) motion's parts' rows in turn, repeated contacts dropped.
    pub rows: Vec<Row>,
}

/// How far a twist is from satisfying a [`MotionConstraints`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstraintCheck {
    /// `max |hᵀv|` over the maintained rows (0 when there are none).
    pub maintain: f64,
    /// `min gᵀv` over the pushed rows — `hᵀv` to lose or track, `−hᵀv` to acquire (+∞ when
    /// there are none).
    pub push: f64,
}

fn row(scene: &Scene, role: Role, id: ContactId, pose: &Pose) -> Row {
    let reference = Pt3::from(pose.translation.vector);
    Row {
        role,
        contact: Some(id.0),
        h: evaluate(scene, id, pose).h(&reference).into(),
    }
}

impl MotionConstraints {
    /// The transition `from → to` with the moving part at `pose` (`from`'s representative pose),
    /// contact tolerance `delta` (m). Each state's principal contacts stand as elementary
    /// contacts, all evaluated at `pose`: `from`'s its own there ([`elementary`]); `to`'s those
    /// it makes at its own representative pose `to_pose` when given — the contacts a sample of
    /// it had, as the elementary states of version 1 were — else every corner its face contacts
    /// would have from `pose` ([`elementary_toward`]). Either way a face going flat from one of
    /// its edges keeps the edge's two points and acquires the others.
    pub fn transition(
        scene: &Scene,
        delta: f64,
        pose: &Pose,
        from: &ContactState,
        to: &ContactState,
        to_pose: Option<&Pose>,
    ) -> Self {
        let from = elementary(scene, from, pose, delta);
        let to = match to_pose {
            Some(at) => elementary(scene, to, at, delta),
            None => elementary_toward(scene, to, pose, delta),
        };
        let has = |set: &[ContactId], id: &ContactId| set.binary_search(id).is_ok();
        let mut rows = Vec::with_capacity(from.len() + to.len());
        for id in &from {
            let role = if has(&to, id) {
                Role::Maintain
            } else {
                Role::Lose
            };
            rows.push(row(scene, role, *id, pose));
        }
        for id in to.iter().filter(|id| !has(&from, id)) {
            rows.push(row(scene, Role::Acquire, *id, pose));
        }
        MotionConstraints { rows }
    }

    /// Tracking the unit direction `track` (world) while maintaining every contact of `state`.
    pub fn tracking(
        scene: &Scene,
        delta: f64,
        pose: &Pose,
        state: &ContactState,
        track: &Vec3,
    ) -> Self {
        let mut rows: Vec<Row> = elementary(scene, state, pose, delta)
            .into_iter()
            .map(|id| row(scene, Role::Maintain, id, pose))
            .collect();
        rows.push(Row {
            role: Role::Track,
            contact: None,
            h: [track.x, track.y, track.z, 0.0, 0.0, 0.0],
        });
        MotionConstraints { rows }
    }

    /// Maintaining every contact of `state`, nothing pushed.
    pub fn holding(scene: &Scene, delta: f64, pose: &Pose, state: &ContactState) -> Self {
        MotionConstraints {
            rows: elementary(scene, state, pose, delta)
                .into_iter()
                .map(|id| row(scene, Role::Maintain, id, pose))
                .collect(),
        }
    }

    /// One twist for several motions, or `None` when they ask opposite things of one contact
    /// (maintain it and open it, open it and close it). The motions come from states that one
    /// sensed wrench cannot tell apart, each evaluated at its own representative pose: for a
    /// contact they share in one role, the first part's row stands for all (near-duplicate
    /// equalities from slightly different poses would otherwise over-constrain the twist, and a
    /// maintained row at one pose against an opened one at another would admit a spurious
    /// small margin). Tracking rows are all kept. Put the most trusted part first.
    pub fn joint<'a>(parts: impl IntoIterator<Item = &'a MotionConstraints>) -> Option<Self> {
        let mut rows: Vec<Row> = Vec::new();
        let mut seen: rustc_hash::FxHashMap<u32, Role> = Default::default();
        for p in parts {
            for r in &p.rows {
                match r.contact {
                    None => rows.push(*r),
                    Some(c) => match seen.get(&c) {
                        Some(role) if *role != r.role => return None,
                        Some(_) => {}
                        None => {
                            seen.insert(c, r.role);
                            rows.push(*r);
                        }
                    },
                }
            }
        }
        Some(MotionConstraints { rows })
    }

    fn maintained(&self) -> impl Iterator<Item = Vector6<f64>> + '_ {
        self.rows
            .iter()
            .filter(|r| r.role == Role::Maintain)
            .map(Row::signed)
    }

    fn pushed(&self) -> impl Iterator<Item = Vector6<f64>> + '_ {
        self.rows
            .iter()
            .filter(|r| r.role != Role::Maintain)
            .map(Row::signed)
    }

    /// How well the twist `v = [v; ω]` (world units, any scale) meets the rows.
    pub fn check(&self, v: &Twist) -> ConstraintCheck {
        ConstraintCheck {
            maintain: self
                .maintained()
                .map(|h| h.dot(v).abs())
                .fold(0.0, f64::max),
            push: self
                .pushed()
                .map(|g| g.dot(v))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Whether `v` maintains every maintained row to `tolerance` and pushes every pushed row
    /// strictly (`gᵀv > 0`).
    pub fn satisfied_by(&self, v: &Twist, tolerance: f64) -> bool {
        let c = self.check(v);
        c.maintain <= tolerance && c.push > 0.0
    }
}

/// How a motion SOCP ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MotionStatus {
    /// `t* > margin`: the motion exists.
    Feasible,
    /// Solved, but `t* ≤ margin`: no twist does it.
    Infeasible,
    /// clarabel did not solve it (its status or setup error, as text), or there was nothing to
    /// push. Treated as infeasible, and counted.
    Failed(String),
}

/// The answer of a motion SOCP.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSolution {
    /// Feasible, infeasible, or failed.
    pub status: MotionStatus,
    /// `min gᵀv` of the returned twist (m/s): the achieved `t`.
    pub margin: f64,
    /// The twist `[v; ω]`, normalised to `‖S v‖ = 1` (zero when none was found).
    pub twist: Twist,
    /// Infeasibility was certified by the screen ([`infeasibility_certificate`]), without
    /// clarabel.
    pub screened: bool,
    /// The screen's nearest point gave the optimum, certified ([`NEAREST_TOLERANCE`]), without
    /// clarabel.
    pub nearest: bool,
}

/// The relative gap `(‖p‖ − min_i q_iᵀ v) / ‖p‖` below which the screen's nearest point `p`
/// answers the motion SOCP, `v = p / ‖p‖`: clarabel's own tolerances (1e-8).
pub const NEAREST_TOLERANCE: f64 = 1e-8;

impl MotionSolution {
    /// Whether the status is [`MotionStatus::Feasible`] (`t* > margin`).
    pub fn is_feasible(&self) -> bool {
        self.status == MotionStatus::Feasible
    }
}

/// An orthonormal basis (rows) of the span of `rows`, by SVD; rank by a relative cutoff.
fn orthonormal_rows(rows: &[Vector6<f64>]) -> Vec<Vector6<f64>> {
    if rows.is_empty() {
        return Vec::new();
    }
    let m = DMatrix::from_fn(rows.len(), 6, |i, j| rows[i][j]);
    let svd = m.svd(false, true);
    #[allow(
        clippy::expect_used,
        reason = "v_t is computed because svd(false, true) asks for it"
    )]
    let vt = svd.v_t.expect("requested");
    let top = svd.singular_values.max();
    (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] > 1e-9 * top)
        .map(|k| Vector6::from_fn(|j, _| vt[(k, j)]))
        .collect()
}

/// Solves the motion SOCP of `c`; feasible when `t* > margin`. The screen's nearest point
/// ([`nearest_point`]) decides most problems: infeasible when its norm is at most `margin`,
/// solved when it is certified optimal; clarabel solves the rest.
pub fn solve_motion(c: &MotionConstraints, scale: Scale, margin: f64) -> MotionSolution {
    let fail = |why: String| MotionSolution {
        status: MotionStatus::Failed(why),
        margin: 0.0,
        twist: Twist::zeros(),
        screened: false,
        nearest: false,
    };
    if c.rows.iter().any(|r| r.h.iter().any(|v| !v.is_finite())) {
        return fail("a non-finite constraint row".into());
    }
    let push: Vec<Vector6<f64>> = c.pushed().map(|g| scale.wrench(&g)).collect();
    if push.is_empty() {
        return fail("nothing to push: the margin is unbounded".into());
    }
    let maintain = orthonormal_rows(&c.maintained().map(|h| scale.wrench(&h)).collect::<Vec<_>>());
    let nearest = nearest_point(&maintain, &push);
    if nearest.is_some_and(|p| p.norm() <= margin) {
        return MotionSolution {
            status: MotionStatus::Infeasible,
            margin: 0.0,
            twist: Twist::zeros(),
            screened: true,
            nearest: false,
        };
    }
    if let Some(solved) =
        nearest.and_then(|p| at_nearest_point(&maintain, &push, &p, scale, margin))
    {
        return solved;
    }
    solve_socp(&maintain, &push, scale, margin)
}

/// Pushed rows up to this many go to the Gram-form NNLS of [`nearest_point`]; more to the dense
/// one.
const GRAM_COLUMNS: usize = 48;

/// A bound on the SOCP's optimum without solving it: the norm of [`nearest_point`]. `None` when
/// the NNLS proposes nothing usable.
pub fn infeasibility_certificate(maintain: &[Vector6<f64>], push: &[Vector6<f64>]) -> Option<f64> {
    nearest_point(maintain, push).map(|p| p.norm())
}

/// The point of `conv{q_i}` nearest the origin, as far as the NNLS finds it. With `P` the
/// projector onto the maintained rows' null space (`maintain` orthonormal) and `q_i = P g_i` the
/// pushed rows projected there,
///
/// ```text
/// t* = max_{‖z‖ ≤ 1, z ∈ range P} min_i q_iᵀ z = dist(0, conv{q_i})   when that is positive,
/// ```
///
/// (minimax over the simplex; by Gordan's alternative, when the origin is in the hull no twist
/// pushes every row and `t* ≤ 0`). So any convex combination `p = Σ λ_i q_i` bounds
/// `t* ≤ ‖p‖`. NNLS on `min_{μ ≥ 0} ‖Σ μ_i q_i‖² + w² (Σ μ_i − 1)²` proposes the combination
/// `λ = μ / Σ μ`: writing `μ = s λ`, the objective at the best `s` is
/// `w² ‖Qλ‖² / (w² + ‖Qλ‖²)`, increasing in `‖Qλ‖`, so its exact minimiser is the nearest point
/// for any `w`. The bound holds whatever the NNLS's accuracy, since `‖p‖` is computed from the
/// combination itself; [`solve_motion`] certifies its optimality before answering with it.
pub fn nearest_point(maintain: &[Vector6<f64>], push: &[Vector6<f64>]) -> Option<Vector6<f64>> {
    if push.is_empty() {
        return None;
    }
    let project = |g: &Vector6<f64>| {
        let mut q = *g;
        for h in maintain {
            q -= h * h.dot(g);
        }
        q
    };
    let q: Vec<Vector6<f64>> = push.iter().map(project).collect();
    let lambda = if q.len() <= GRAM_COLUMNS {
        // On the Gram matrix `qᵢᵀqⱼ + w²` with `w` the largest `‖qᵢ‖`, so that neither part
        // drowns the other; no allocation but `q`'s.
        let w = q.iter().map(|v| v.norm()).fold(0.0, f64::max);
        if !(w > 0.0 && w.is_finite()) {
            return None;
        }
        let mut gram = [[0.0f64; GRAM_COLUMNS]; GRAM_COLUMNS];
        let mut atb = [0.0f64; GRAM_COLUMNS];
        for i in 0..q.len() {
            atb[i] = w * w;
            for j in 0..=i {
                let v = q[i].dot(&q[j]) + w * w;
                gram[i][j] = v;
                gram[j][i] = v;
            }
        }
        let x = super::nnls::gram_nnls(&gram, &atb, q.len(), 1e-13 * w * w)?;
        x[..q.len()].to_vec()
    } else {
        let w = 10.0 * q.iter().map(|v| v.norm()).fold(1.0, f64::max);
        let a = DMatrix::from_fn(7, q.len(), |i, j| if i < 6 { q[j][i] } else { w });
        let mut b = nalgebra::DVector::zeros(7);
        b[6] = w;
        super::nnls::nnls_dense(&a, &b)?
    };
    let sum: f64 = lambda.iter().sum();
    if !(sum > 0.0 && sum.is_finite()) {
        return None;
    }
    Some(q.iter().zip(&lambda).map(|(v, l)| v * (l / sum)).sum())
}

/// The SOCP's answer at the nearest point `p` (scaled, `‖p‖ > 0`) when it is certified: the
/// twist `v = p / ‖p‖`, projected onto the maintained rows' null space and normalised, attains
/// `t = min_i g_iᵀ v`, and `t* ≤ ‖p‖` since `p ∈ conv{q_i}`; so when
/// `‖p‖ − t ≤ NEAREST_TOLERANCE · ‖p‖`, `v` is optimal to that tolerance (the optimum is unique:
/// the ball is strictly convex). `None` otherwise, for clarabel.
fn at_nearest_point(
    maintain: &[Vector6<f64>],
    push: &[Vector6<f64>],
    p: &Vector6<f64>,
    scale: Scale,
    margin: f64,
) -> Option<MotionSolution> {
    let bound = p.norm();
    let v = on_null_space(maintain, *p)?;
    let t = push.iter().map(|g| g.dot(&v)).fold(f64::INFINITY, f64::min);
    (bound - t <= NEAREST_TOLERANCE * bound).then(|| answered(&v, t, scale, margin, true))
}

/// The answer with scaled twist `v` (`‖v‖ = 1` or zero) attaining `t = min_i g_iᵀ v`.
fn answered(v: &Vector6<f64>, t: f64, scale: Scale, margin: f64, nearest: bool) -> MotionSolution {
    MotionSolution {
        status: if t > margin {
            MotionStatus::Feasible
        } else {
            MotionStatus::Infeasible
        },
        margin: t,
        twist: scale.unscale_twist(v),
        screened: false,
        nearest,
    }
}

/// `v` projected exactly onto the maintained rows' null space (`maintain` orthonormal), then
/// normalised; `None` when nothing of it is left.
fn on_null_space(maintain: &[Vector6<f64>], mut v: Vector6<f64>) -> Option<Vector6<f64>> {
    for h in maintain {
        v -= h * h.dot(&v);
    }
    let norm = v.norm();
    (norm > 1e-12).then(|| v / norm)
}

/// clarabel on the SOCP with orthonormal maintained rows and pushed rows, scaled.
fn solve_socp(
    maintain: &[Vector6<f64>],
    push: &[Vector6<f64>],
    scale: Scale,
    margin: f64,
) -> MotionSolution {
    let fail = |why: String| MotionSolution {
        status: MotionStatus::Failed(why),
        margin: 0.0,
        twist: Twist::zeros(),
        screened: false,
        nearest: false,
    };
    let (nm, np) = (maintain.len(), push.len());
    // Variables (v̂, t); minimise −t.
    let n = 7;
    let mut q = vec![0.0; n];
    q[6] = -1.0;
    let m = nm + np + 7;
    let mut a = Sparse::new(m, n);
    for (i, h) in maintain.iter().enumerate() {
        for j in 0..6 {
            a.put(i, j, h[j]);
        }
    }
    for (i, g) in push.iter().enumerate() {
        for j in 0..6 {
            a.put(nm + i, j, -g[j]);
        }
        a.put(nm + i, 6, 1.0);
    }
    // s = b − A x = (1, v̂) in the second-order cone.
    for j in 0..6 {
        a.put(nm + np + 1 + j, j, -1.0);
    }
    let mut b = vec![0.0; m];
    b[nm + np] = 1.0;
    let mut cones = Vec::with_capacity(3);
    if nm > 0 {
        cones.push(Cone::Zero(nm));
    }
    cones.push(Cone::Nonnegative(np));
    cones.push(Cone::SecondOrder(7));
    let problem = ConicProblem {
        p: Sparse::new(n, n),
        q,
        a,
        b,
        cones,
    };
    let solved = solve_conic(&problem, Tolerances::default());
    if let Some(why) = solved.status.failure() {
        return fail(why);
    }
    let x = &solved.x;
    // Project exactly onto the maintained rows' null space, then onto ‖v̂‖ = 1.
    let v = on_null_space(maintain, Vector6::from_fn(|j, _| x[j])).unwrap_or_else(Vector6::zeros);
    let t = push.iter().map(|g| g.dot(&v)).fold(f64::INFINITY, f64::min);
    answered(&v, t, scale, margin, false)
}

/// [`solve_motion`] without the screen: clarabel decides every problem (for tests and
/// comparisons).
pub fn solve_motion_clarabel(c: &MotionConstraints, scale: Scale, margin: f64) -> MotionSolution {
    let push: Vec<Vector6<f64>> = c.pushed().map(|g| scale.wrench(&g)).collect();
    if push.is_empty() || c.rows.iter().any(|r| r.h.iter().any(|v| !v.is_finite())) {
        return solve_motion(c, scale, margin);
    }
    let maintain = orthonormal_rows(&c.maintained().map(|h| scale.wrench(&h)).collect::<Vec<_>>());
    solve_socp(&maintain, &push, scale, margin)
}
