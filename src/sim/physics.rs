//! One control period's physics: the actual pose of a stiffness-controlled part whose commanded
//! pose is given. Quasi-static: the actual pose minimises the spring energy `½ ΔᵀKΔ` (Δ the
//! displacement from the commanded pose) subject to the non-penetration of every elementary
//! contact within reach, linearised and re-linearised until no contact penetrates by more than
//! δ/10. The contact forces are the multipliers, and the contact wrench on the part is
//! `Σ λᵢ hᵢ = KΔ` (docs/design.md §2 signs: `h` is the unit contact force on the moving part).
//! The frictionless QP is a least-distance problem, solved exactly ([`crate::solve::ldp`]) and by
//! clarabel where that declines (docs/design.md §9).
//!
//! With Coulomb friction μ (docs/design.md §15) each contact's constraint is Anitescu's
//! relaxation, as in Pang & Tedrake's convex quasi-dynamic model: `gᵢ + hᵢᵀδΔ ≥ μ ‖Tᵢᵀ s‖`, `s`
//! the part's motion in this period and `Tᵢ` the contact's two tangential wrench directions, a
//! second-order cone. Its multiplier is a force in the friction cone `‖f_t‖ ≤ μ f_n`, and the
//! QP's optimality is the Coulomb law: a contact sticks while the spring's tangential pull is
//! within the cone and slides against it otherwise. The relaxation's price: a sliding contact
//! separates by `μ ‖slip‖` per period.

use crate::contact::{Classifier, Contact, ContactKind};
use crate::geometry::{Face, Scene, Side};
use crate::math::{Pose, Pt3, Twist, Vec3, Wrench, force_wrench, tangents};
use crate::solve::conic::{Cone, ConicProblem, ConicStatus, Sparse, Tolerances, solve_conic};
use crate::solve::{ldp, nnls};
use nalgebra::{Translation3, UnitQuaternion, Vector6};

/// The diagonal stiffness `K` of the controller: `[kx, ky, kz]` in N/m for the reference point's
/// displacement, `[krx, kry, krz]` in N·m/rad for the rotation, world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stiffness(pub Vector6<f64>);

/// The settled state of one period.
#[derive(Clone, Debug)]
pub struct Settled {
    /// The actual pose.
    pub pose: Pose,
    /// The displacement `Δ = [δp; δθ]` of the actual pose from the commanded one.
    pub displacement: Twist,
    /// The active contacts at the actual pose with their normal forces `λ` (N), all ≥ 0.
    pub contacts: Vec<(Contact, f64)>,
    /// The friction force of each of `contacts` (N, world axes, on the moving part, orthogonal
    /// to its normal, at most μ λ long); zero without friction.
    pub friction: Vec<Vec3>,
    /// The contact wrench on the part about its reference point, `Σ λᵢ hᵢ`.
    pub wrench: Wrench,
    /// The deepest penetration left (m, ≥ 0).
    pub penetration: f64,
    /// The linearisation (1 … 30) whose QP gave this pose.
    pub iterations: usize,
    /// Whether no linearisation gave a pose that does not penetrate, so the part was held where
    /// it was (the guess), its contacts pushing back the spring as far as they can.
    pub held: bool,
}

/// Why [`settle`] found no actual pose; a trial ends as [`Failure::Physics`](super::Failure).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// clarabel did not solve the stiffness QP: its setup error or its status, as text.
    #[error("the contact QP failed: {0}")]
    Solver(String),
    /// No linearisation left the part penetrating by less than `δ/10`: the deepest penetration
    /// of the last iterate (m) and the number of linearisations tried (30).
    #[error("the pose did not settle: {0:.3e} m of penetration left after {1} linearisations")]
    NotSettled(f64, usize),
}

/// `Δ = [p − p_c; log(R R_cᵀ)]`: the displacement of `pose` from `commanded`, world axes.
pub fn displacement(commanded: &Pose, pose: &Pose) -> Twist {
    let dp = pose.translation.vector - commanded.translation.vector;
    let dr = (pose.rotation * commanded.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The pose displaced from `commanded` by `Δ = [δp; δθ]`: `p = p_c + δp`, `R = exp(δθ) R_c`.
pub fn displaced(commanded: &Pose, d: &Twist) -> Pose {
    let dp = Vec3::new(d[0], d[1], d[2]);
    let dr = Vec3::new(d[3], d[4], d[5]);
    Pose::from_parts(
        Translation3::from(commanded.translation.vector + dp),
        UnitQuaternion::from_scaled_axis(dr) * commanded.rotation,
    )
}

const MAX_LINEARISATIONS: usize = 30;

/// How the contacts of a settle behave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactModel {
    /// The contact tolerance δ (m): the result penetrates by less than δ/10.
    pub delta: f64,
    /// Contacts within this gap (m) of touching are constrained.
    pub reach: f64,
    /// The Coulomb friction coefficient μ ≥ 0 at every elementary contact; 0 is the
    /// frictionless QP itself, not a cone of zero width.
    pub friction: f64,
}

impl ContactModel {
    /// The simulator's model for tolerance δ and friction μ: reach 4δ.
    pub fn of(delta: f64, friction: f64) -> Self {
        ContactModel {
            delta,
            reach: 4.0 * delta,
            friction,
        }
    }
}

/// How far the actual pose may move from the previous one in one period (docs/design.md §9): a
/// quasi-static step is bounded by the commanded motion plus δ, so that a contact set the
/// linearisation gets wrong cannot throw the part across the scene in one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimit {
    /// The largest change of each translation component (m).
    pub translation: f64,
    /// The largest change of each rotation-vector component (rad).
    pub rotation: f64,
}

impl StepLimit {
    /// No limit.
    pub const NONE: StepLimit = StepLimit {
        translation: f64::INFINITY,
        rotation: f64::INFINITY,
    };

    /// The limit of a period whose commanded pose moved from `from` to `to`: that motion plus
    /// `delta` for the translation, plus `delta / length` for the rotation (`length` the
    /// task's length scale L, m).
    pub fn of_command(from: &Pose, to: &Pose, delta: f64, length: f64) -> Self {
        let d = displacement(from, to);
        StepLimit {
            translation: d.fixed_rows::<3>(0).norm() + delta,
            rotation: d.fixed_rows::<3>(3).norm() + delta / length,
        }
    }
}

/// Settles the part: the actual pose for `commanded`, starting the linearisation at `guess`
/// (the previous period's actual pose, from which friction measures the slip) and moving from it
/// at most `limit`. Contacts within `model.reach` (m) of touching are constrained; the result
/// penetrates by less than `model.delta / 10`. Within the limit the pose minimises the spring
/// energy; a pose the limit holds back is not in equilibrium with the spring, and its wrench is
/// the contacts' alone.
pub fn settle(
    scene: &Scene,
    commanded: &Pose,
    guess: &Pose,
    stiffness: &Stiffness,
    model: &ContactModel,
    limit: StepLimit,
) -> Result<Settled, SimError> {
    let ContactModel {
        delta,
        reach,
        friction,
    } = *model;
    let mut classifier = Classifier::within(scene, reach, delta / 10.0);
    let start = displacement(commanded, guess);
    let slack = delta / 10.0;
    // A sequential QP that accepts only iterates that do not penetrate (by more than δ/10): an
    // iterate that does is rejected, its contacts become constraints linearised there, and the
    // trust region around the accepted point halves. Every contact met in this period stays a
    // constraint, linearised where it was last seen (a cutting plane in Δ): without them the
    // contact set can cycle, an edge–edge contact that exists at one iterate and not at the
    // next, its rotation pushing a vertex through a wall, which pushes it back. The answer is the
    // last accepted iterate: the spring's minimum when the steps have converged, else where the
    // step limit or the trust region held the part.
    let mut cuts: Vec<Cut> = Vec::new();
    let mut lin = start;
    let mut seen = contacts_at(scene, &mut classifier, commanded, &lin, delta);
    // The guess is the last period's accepted pose, so an edge–edge contact found deep there is
    // the EE test's discontinuity that `reachable` discards within a settle (a pair of edges
    // whose closest points left an edge's end), not a penetration to undo. Undoing it threw the
    // part by up to δ plus the command (a peg in peg_in_hole's hole against the far wall, a
    // wedge `over_force` at rect_peg_tray's mouth), and with friction that jump's own slip must
    // open the contacts across the hole by μ‖slip‖, which has no solution (`physics`).
    seen.retain(|c| c.id.kind() != ContactKind::EdgeEdge || c.gap > -slack);
    let mut feasible = seen.iter().all(|c| c.gap > -slack);
    let start_feasible = feasible;
    let start_contacts = seen.clone();
    let mut accepted: Option<Settled> = None;
    let mut radius = 1.0;
    let mut penetration = 0.0;
    for iteration in 1..=MAX_LINEARISATIONS {
        add_cuts(&mut cuts, &seen, commanded, &lin, iteration);
        let region = Region {
            start,
            limit,
            centre: lin,
            radius: if feasible { radius } else { f64::INFINITY },
        };
        // Stale cuts can contradict the fresh ones (a contact seen two iterates ago on the far
        // side of an edge): then only the latest contacts constrain it.
        let solved = match solve_qp(stiffness, &cuts, &region, friction) {
            Err(_) if cuts.iter().any(|k| k.iteration < iteration) => {
                cuts.retain(|k| k.iteration == iteration);
                solve_qp(stiffness, &cuts, &region, friction)
            }
            solved => solved,
        };
        let (d, forces) = match (solved, accepted) {
            (Ok(solved), kept) => {
                accepted = kept;
                solved
            }
            (Err(_), Some(settled)) => return Ok(settled),
            (Err(e), None) => return Err(e),
        };
        let pose = displaced(commanded, &d);
        let mut after = contacts_at(scene, &mut classifier, commanded, &d, delta);
        if feasible {
            after.retain(|c| reachable(c, &displaced(commanded, &lin), &lin, &d, slack));
        }
        penetration = after.iter().map(|c| -c.gap).fold(0.0, f64::max);
        let moved = (d - lin).norm();
        if penetration >= slack && feasible {
            // Rejected: learn its contacts, shrink the region around the accepted point.
            add_cuts(&mut cuts, &after, commanded, &d, iteration);
            radius *= 0.5;
            continue;
        }
        lin = d;
        seen = after;
        if penetration >= slack {
            // No accepted point yet (the guess penetrated): linearise again where it went.
            continue;
        }
        feasible = true;
        let reference = Pt3::from(pose.translation.vector);
        // Forces belong to the cuts; report them at the settled pose, where the same features
        // touch (within reach), or where the cut's contact was last seen.
        let (active, tangential): (Vec<(Contact, f64)>, Vec<Vec3>) = cuts
            .iter()
            .zip(&forces)
            .filter(|(_, f)| f.normal > 1e-9)
            .map(|(k, f)| {
                let now = seen
                    .iter()
                    .find(|a| a.id == k.contact.id)
                    .copied()
                    .unwrap_or(k.contact);
                ((now, f.normal), f.tangential)
            })
            .unzip();
        let wrench = active
            .iter()
            .zip(&tangential)
            .map(|((c, f), t)| c.h(&reference) * *f + force_wrench(&c.point, t, &reference))
            .sum::<Vector6<f64>>();
        let settled = Settled {
            pose,
            displacement: d,
            contacts: active,
            friction: tangential,
            wrench,
            penetration,
            iterations: iteration,
            held: false,
        };
        // Settled when nothing penetrates and the linearisation point no longer moves.
        if moved < delta / 100.0 {
            return Ok(settled);
        }
        accepted = Some(settled);
    }
    match accepted {
        Some(settled) => Ok(settled),
        None if start_feasible => {
            let touching: Vec<Contact> = start_contacts
                .into_iter()
                .filter(|c| c.gap <= delta)
                .collect();
            Ok(held_at(guess, &start, &touching, stiffness))
        }
        None => Err(SimError::NotSettled(penetration, MAX_LINEARISATIONS)),
    }
}

/// The part held at `pose` (displaced by `d` from the commanded pose): the contact forces
/// `λ ≥ 0` that balance the spring best, in the energy norm: `min ‖K^{-1/2}(Σλh − KΔ)‖` (in
/// equilibrium the contact wrench is `KΔ`). Normal forces only, with or without friction: a
/// held part is the model's failure, and its wrench a best guess (ten held periods in twenty
/// end the trial).
fn held_at(pose: &Pose, d: &Twist, contacts: &[Contact], stiffness: &Stiffness) -> Settled {
    let reference = Pt3::from(pose.translation.vector);
    let root = stiffness.0.map(f64::sqrt);
    let inverse = root.map(|r| if r > 0.0 { 1.0 / r } else { 0.0 });
    let columns: Vec<Vector6<f64>> = contacts
        .iter()
        .map(|c| c.h(&reference).component_mul(&inverse))
        .collect();
    let target = d.component_mul(&root);
    let forces = nnls(&columns, &target).unwrap_or_else(|| vec![0.0; contacts.len()]);
    let active: Vec<(Contact, f64)> = contacts
        .iter()
        .zip(&forces)
        .filter(|(_, f)| **f > 1e-9)
        .map(|(c, f)| (*c, *f))
        .collect();
    let wrench = active
        .iter()
        .map(|(c, f)| c.h(&reference) * *f)
        .sum::<Vector6<f64>>();
    Settled {
        pose: *pose,
        displacement: *d,
        friction: vec![Vec3::zeros(); active.len()],
        contacts: active,
        wrench,
        penetration: contacts.iter().map(|c| -c.gap).fold(0.0, f64::max),
        iterations: MAX_LINEARISATIONS,
        held: true,
    }
}

/// Whether contact `c`, found at the pose displaced by `d`, can have been reached from the
/// accepted pose `from` (displaced by `lin`, where nothing penetrated by more than `slack`): its
/// point moved at most `|δp| + |δθ| ρ` (`ρ` its distance from `from`'s reference point), so it
/// cannot penetrate deeper than that. A deeper one is the `EE` test's discontinuity — a pair of
/// edges whose closest points move off an edge's end (where the vertex contacts take over) shows
/// up 0.3 mm deep after a move of 10⁻⁷ m — and rejecting the move for it froze a peg sliding down
/// a wall.
fn reachable(c: &Contact, from: &Pose, lin: &Twist, d: &Twist, slack: f64) -> bool {
    let step = d - lin;
    let rho = (c.point - Pt3::from(from.translation.vector)).norm();
    let bound = step.fixed_rows::<3>(0).norm() + step.fixed_rows::<3>(3).norm() * rho;
    c.gap >= -slack - 2.0 * bound
}

/// The contacts within reach at the pose displaced from `commanded` by `d` whose face separates
/// the parts there ([`separating`]).
fn contacts_at(
    scene: &Scene,
    classifier: &mut Classifier,
    commanded: &Pose,
    d: &Twist,
    delta: f64,
) -> Vec<Contact> {
    let pose = displaced(commanded, d);
    separating(scene, &pose, classifier.classify(&pose), delta)
}

/// Adds (or refreshes) the cuts of `contacts`, seen at the pose displaced by `lin`.
fn add_cuts(
    cuts: &mut Vec<Cut>,
    contacts: &[Contact],
    commanded: &Pose,
    lin: &Twist,
    iteration: usize,
) {
    let reference = Pt3::from(displaced(commanded, lin).translation.vector);
    for c in contacts {
        let cut = Cut {
            contact: *c,
            h: c.h(&reference),
            lin: *lin,
            reference,
            iteration,
        };
        match cuts.iter_mut().find(|k| k.contact.id == c.id) {
            Some(k) => *k = cut,
            None => cuts.push(cut),
        }
    }
}

/// Where a settle's QP may put Δ: within `limit` of the guess's `start`, and within `radius`
/// times the limit of the accepted point `centre` (the trust region; infinite before a point is
/// accepted).
#[derive(Clone, Copy, Debug)]
struct Region {
    start: Twist,
    limit: StepLimit,
    centre: Twist,
    radius: f64,
}

impl Region {
    /// The interval of component `j`.
    fn interval(&self, j: usize) -> (f64, f64) {
        let r = if j < 3 {
            self.limit.translation
        } else {
            self.limit.rotation
        };
        let (mut lo, mut hi) = (self.start[j] - r, self.start[j] + r);
        if self.radius.is_finite() && r.is_finite() {
            lo = lo.max(self.centre[j] - self.radius * r);
            hi = hi.min(self.centre[j] + self.radius * r);
        }
        (lo, hi)
    }
}

/// The contacts whose face separates the two parts at `pose`: a vertex–face contact is kept only
/// when its face is, within `delta / 10`, the face of its piece (or of the moving part) the
/// vertex is farthest outside of. Within the simulator's reach a vertex just above a block's top
/// face near its edge is also within reach of the side face's plane, on the inner side; that
/// plane does not separate the vertex from the block, and constraining it would push the vertex
/// out sideways through the top face.
fn separating(scene: &Scene, pose: &Pose, contacts: &[Contact], delta: f64) -> Vec<Contact> {
    let slack = delta / 10.0;
    let farthest = |faces: &[Face], x: &Pt3| {
        faces
            .iter()
            .map(|f| f.plane_distance(x))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    contacts
        .iter()
        .filter(|c| match c.id.kind() {
            ContactKind::FixedFaceMovingVertex
                if scene.pieces[c.id.piece()].primitive.is_surface() =>
            {
                !beyond_a_convex_edge(scene, c, contacts, slack)
            }
            ContactKind::FixedFaceMovingVertex => {
                let piece = scene.polyhedron(Side::Fixed(c.id.piece()));
                c.gap >= farthest(&piece.faces, &c.point) - slack
                    && !scene.pieces[c.id.piece()].hidden[c.id.fixed_feature().index]
            }
            ContactKind::MovingFaceFixedVertex => {
                let local = pose.inverse_transform_point(&c.point);
                c.gap >= farthest(&scene.moving.shape.faces, &local) - slack
            }
            ContactKind::EdgeEdge | ContactKind::Lifted => true,
        })
        .copied()
        .collect()
}

/// For a vertex–face contact `c` on a fixed surface (a non-convex solid, where no one face's
/// plane separates a point from the whole part): whether the same vertex touches a face next to
/// `c`'s across a convex edge and lies farther outside that face's plane (by more than `slack`).
/// Across a convex edge the solid is the intersection of the two faces' half-spaces, as on a
/// convex piece, and only the farther face separates; across a concave one (a hole's floor
/// meeting its wall) it is their union, and the vertex must stay outside both.
fn beyond_a_convex_edge(scene: &Scene, c: &Contact, contacts: &[Contact], slack: f64) -> bool {
    let (piece, face) = (c.id.piece(), c.id.fixed_feature().index);
    let edges = &scene.pieces[piece].world.edges;
    contacts.iter().any(|o| {
        o.id.kind() == ContactKind::FixedFaceMovingVertex
            && o.id.piece() == piece
            && o.id.moving_feature() == c.id.moving_feature()
            && o.gap > c.gap + slack
            && {
                let other = o.id.fixed_feature().index;
                let pair = [face.min(other), face.max(other)];
                edges.iter().any(|e| e.faces == pair)
            }
    })
}

/// The stiffness QP's stopping tolerances, tighter than clarabel's defaults (`1e-8`).
const QP_TOLERANCES: Tolerances = Tolerances {
    gap_abs: 1e-12,
    gap_rel: 1e-10,
    feas: 1e-10,
};

/// One contact's non-penetration, linearised at `lin`: `g + hᵀ(Δ − Δ_lin) ≥ 0`, `h` about the
/// reference point of the pose displaced by `lin`.
#[derive(Clone, Copy, Debug)]
struct Cut {
    contact: Contact,
    h: Vector6<f64>,
    lin: Twist,
    /// The reference point `h` is about: the pose displaced by `lin`'s.
    reference: Pt3,
    /// The linearisation that last saw the contact (1 …).
    iteration: usize,
}

/// One cut's multipliers: its normal force (N, ≥ 0) and its friction force on the moving part
/// (N, world axes; zero without friction).
#[derive(Clone, Copy, Debug)]
struct CutForce {
    normal: f64,
    tangential: Vec3,
}

/// `min ½ ΔᵀKΔ` s.t. every cut and Δ within `region`, component by component; returns Δ and the
/// cuts' forces. Without friction the exact least-distance solver answers ([`least_distance`])
/// where it can, and clarabel otherwise, each cut one nonnegative row; with μ > 0 it is the cone
/// `(g + hᵀ(Δ − Δ_lin), μ t₁ᵀ(Δ − Δ₀), μ t₂ᵀ(Δ − Δ₀)) ∈ Q³` (Δ₀ = `region.start`, the guess:
/// the slip is measured from the previous period's pose), whose dual `(λ, z₁, z₂)` gives the
/// friction force `μ (z₁ t₁ + z₂ t₂)`.
fn solve_qp(
    k: &Stiffness,
    cuts: &[Cut],
    region: &Region,
    friction: f64,
) -> Result<(Twist, Vec<CutForce>), SimError> {
    let m = cuts.len();
    let intervals: Vec<(usize, f64, f64)> = (0..6)
        .map(|j| {
            let (lo, hi) = region.interval(j);
            (j, lo, hi)
        })
        .filter(|(_, lo, hi)| lo.is_finite() || hi.is_finite())
        .collect();
    if m == 0 && intervals.is_empty() {
        return Ok((Vector6::zeros(), Vec::new()));
    }
    if friction == 0.0 {
        if let Some(solved) = least_distance(k, cuts, &intervals) {
            return Ok(solved);
        }
    }
    let mut p = Sparse::new(6, 6);
    for (j, kj) in k.0.iter().enumerate() {
        p.put(j, j, *kj);
    }
    let per_cut = if friction > 0.0 { 3 } else { 1 };
    let contact_rows = per_cut * m;
    let rows = contact_rows + 2 * intervals.len();
    let mut a = Sparse::new(rows, 6);
    let mut b = Vec::with_capacity(rows);
    let mut cones = Vec::with_capacity(m + 1);
    // Each cut's two tangents (world), whose wrench rows about its h's reference point it adds.
    let mut tangents_of: Vec<[Vec3; 2]> = Vec::with_capacity(m);
    for (i, cut) in cuts.iter().enumerate() {
        let row = per_cut * i;
        for j in 0..6 {
            a.put(row, j, -cut.h[j]);
        }
        b.push(cut.contact.gap - cut.h.dot(&cut.lin));
        if friction > 0.0 {
            let (t1, t2) = tangents(&cut.contact.normal);
            for (r, t) in [t1, t2].iter().enumerate() {
                let jt = force_wrench(&cut.contact.point, t, &cut.reference);
                for j in 0..6 {
                    a.put(row + 1 + r, j, -friction * jt[j]);
                }
                b.push(-friction * jt.dot(&region.start));
            }
            tangents_of.push([t1, t2]);
            cones.push(Cone::SecondOrder(3));
        }
    }
    if friction == 0.0 && m > 0 {
        cones.push(Cone::Nonnegative(m));
    }
    // Δⱼ ≤ hiⱼ and −Δⱼ ≤ −loⱼ (an empty interval is a box no Δ satisfies: infeasible).
    for (k, &(j, lo, hi)) in intervals.iter().enumerate() {
        a.put(contact_rows + 2 * k, j, 1.0);
        b.push(hi.min(1e6));
        a.put(contact_rows + 2 * k + 1, j, -1.0);
        b.push((-lo).min(1e6));
    }
    if !intervals.is_empty() {
        cones.push(Cone::Nonnegative(2 * intervals.len()));
    }
    let problem = ConicProblem {
        p,
        q: vec![0.0; 6],
        a,
        b,
        cones,
    };
    let solved = solve_conic(&problem, QP_TOLERANCES);
    match solved.status {
        ConicStatus::Solved | ConicStatus::AlmostSolved => {
            let forces = (0..m)
                .map(|i| {
                    let z = &solved.z[per_cut * i..per_cut * (i + 1)];
                    let tangential = match tangents_of.get(i) {
                        Some([t1, t2]) => (t1 * z[1] + t2 * z[2]) * friction,
                        None => Vec3::zeros(),
                    };
                    CutForce {
                        normal: z[0],
                        tangential,
                    }
                })
                .collect();
            Ok((Vector6::from_iterator(solved.x.iter().copied()), forces))
        }
        ConicStatus::Rejected(e) => Err(SimError::Solver(format!("setup: {e}"))),
        ConicStatus::Unsolved(other) => Err(SimError::Solver(format!("{other:?}"))),
    }
}

/// The frictionless stiffness QP by [`ldp::solve`], exactly: each cut `hᵀΔ ≥ hᵀΔ_lin − g`, each
/// finite bound of `intervals` a row. `None` (clarabel decides) where it declines: more rows
/// than it takes, rows it finds contradictory, or an answer that fails its KKT check.
fn least_distance(
    k: &Stiffness,
    cuts: &[Cut],
    intervals: &[(usize, f64, f64)],
) -> Option<(Twist, Vec<CutForce>)> {
    let mut rows: Vec<ldp::Row> = cuts
        .iter()
        .map(|cut| ldp::Row {
            c: cut.h,
            d: cut.h.dot(&cut.lin) - cut.contact.gap,
        })
        .collect();
    for &(j, lo, hi) in intervals {
        let e = Vector6::from_fn(|i, _| if i == j { 1.0 } else { 0.0 });
        if hi.is_finite() {
            rows.push(ldp::Row { c: -e, d: -hi });
        }
        if lo.is_finite() {
            rows.push(ldp::Row { c: e, d: lo });
        }
    }
    let solved = ldp::solve(&k.0, &rows).ok()?;
    let forces = solved.multipliers[..cuts.len()]
        .iter()
        .map(|&normal| CutForce {
            normal,
            tangential: Vec3::zeros(),
        })
        .collect();
    Some((solved.x, forces))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactId;

    #[test]
    fn no_contact_penetrates_deeper_than_the_step_that_found_it() {
        // From an accepted pose at the origin, a step of 10⁻⁷ m and 10⁻⁶ rad: a contact 10 mm
        // from the reference point moves at most ~1.1·10⁻⁸ m, so 0.3 mm of penetration is not a
        // contact the step made, while a graze within δ/10 is.
        let from = Pose::identity();
        let lin = Twist::zeros();
        let d = Vector6::new(1e-7, 0.0, 0.0, 0.0, 1e-6, 0.0);
        let contact = |gap: f64| Contact {
            id: ContactId::new(ContactKind::EdgeEdge, 1, 2, 3),
            point: Pt3::new(0.01, 0.0, 0.0),
            normal: Vec3::x(),
            gap,
        };
        let slack = 2e-5;
        assert!(!reachable(&contact(-3e-4), &from, &lin, &d, slack));
        assert!(reachable(&contact(-1e-5), &from, &lin, &d, slack));
        assert!(reachable(&contact(1e-4), &from, &lin, &d, slack));
        // A long step can reach deep: 1 mm of translation, 0.3 mm of penetration.
        let far = Vector6::new(1e-3, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(reachable(&contact(-3e-4), &from, &lin, &far, slack));
    }
}
