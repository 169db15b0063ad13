//! One control period's physics: the actual pose of a stiffness-controlled part whose commanded
//! pose is given. Quasi-static and frictionless: the actual pose minimises the spring energy
//! `½ ΔᵀKΔ` (Δ the displacement from the commanded pose) subject to the non-penetration of every
//! elementary contact within reach, linearised and re-linearised until no contact penetrates by
//! more than δ/10. The contact forces are the multipliers, and the contact wrench on the part
//! is `Σ λᵢ hᵢ = KΔ` (docs/design.md §2 signs: `h` is the unit contact force on the moving part).

use crate::contact::{Classifier, Contact, ContactKind};
use crate::geometry::{Face, Scene, Side};
use crate::math::{Pose, Pt3, Twist, Vec3, Wrench};
use crate::solve::conic::{Cone, ConicProblem, ConicStatus, Sparse, Tolerances, solve_conic};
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
    /// The active contacts at the actual pose with their forces `λ` (N), all ≥ 0.
    pub contacts: Vec<(Contact, f64)>,
    /// The contact wrench on the part about its reference point, `Σ λᵢ hᵢ`.
    pub wrench: Wrench,
    /// The deepest penetration left (m, ≥ 0).
    pub penetration: f64,
    /// The linearisation (1 … 30) whose QP gave this pose.
    pub iterations: usize,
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

/// Settles the part: the actual pose for `commanded`, starting the linearisation at `guess`
/// (the previous period's actual pose). Contacts within `reach` (m) of touching are
/// constrained; the result penetrates by less than `delta / 10`.
pub fn settle(
    scene: &Scene,
    commanded: &Pose,
    guess: &Pose,
    stiffness: &Stiffness,
    delta: f64,
    reach: f64,
) -> Result<Settled, SimError> {
    let mut classifier = Classifier::within(scene, reach, delta / 10.0);
    let mut lin = displacement(commanded, guess);
    // At an edge the contact set can cycle between linearisations (an edge–edge contact that
    // exists at one iterate and not at the next); the best iterate that does not penetrate, the
    // one that moved least, is then the answer.
    let mut best: Option<(f64, Settled)> = None;
    let mut penetration = 0.0;
    for iteration in 1..=MAX_LINEARISATIONS {
        let at = displaced(commanded, &lin);
        let contacts = separating(scene, &at, classifier.classify(&at), delta);
        let reference = Pt3::from(at.translation.vector);
        let h: Vec<Vector6<f64>> = contacts.iter().map(|c| c.h(&reference)).collect();
        let (d, forces) = solve_qp(stiffness, &contacts, &h, &lin)?;
        let pose = displaced(commanded, &d);
        let after = separating(scene, &pose, classifier.classify(&pose), delta);
        penetration = after.iter().map(|c| -c.gap).fold(0.0, f64::max);
        let moved = (d - lin).norm();
        lin = d;
        if penetration >= delta / 10.0 {
            continue;
        }
        if best.as_ref().is_some_and(|(m, _)| *m <= moved) && moved >= delta / 100.0 {
            continue;
        }
        let reference = Pt3::from(pose.translation.vector);
        // Forces belong to the contacts of this linearisation; report them at the settled
        // pose, where the same features touch (within reach).
        let active: Vec<(Contact, f64)> = contacts
            .iter()
            .zip(&forces)
            .filter(|(_, f)| **f > 1e-9)
            .map(|(c, f)| {
                let now = after.iter().find(|a| a.id == c.id).copied().unwrap_or(*c);
                (now, *f)
            })
            .collect();
        let wrench = active
            .iter()
            .map(|(c, f)| c.h(&reference) * *f)
            .sum::<Vector6<f64>>();
        let settled = Settled {
            pose,
            displacement: d,
            contacts: active,
            wrench,
            penetration,
            iterations: iteration,
        };
        // Settled when nothing penetrates and the linearisation point no longer moves.
        if moved < delta / 100.0 {
            return Ok(settled);
        }
        best = Some((moved, settled));
    }
    best.map(|(_, s)| s)
        .ok_or(SimError::NotSettled(penetration, MAX_LINEARISATIONS))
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
            ContactKind::FixedFaceMovingVertex => {
                let piece = scene.polyhedron(Side::Fixed(c.id.piece()));
                c.gap >= farthest(&piece.faces, &c.point) - slack
            }
            ContactKind::MovingFaceFixedVertex => {
                let local = pose.inverse_transform_point(&c.point);
                c.gap >= farthest(&scene.moving.shape.faces, &local) - slack
            }
            ContactKind::EdgeEdge => true,
        })
        .copied()
        .collect()
}

/// The stiffness QP's stopping tolerances, tighter than clarabel's defaults (`1e-8`).
const QP_TOLERANCES: Tolerances = Tolerances {
    gap_abs: 1e-12,
    gap_rel: 1e-10,
    feas: 1e-10,
};

/// `min ½ ΔᵀKΔ` s.t. `gᵢ + hᵢᵀ(Δ − Δ_lin) ≥ 0`; returns Δ and the multipliers.
fn solve_qp(
    k: &Stiffness,
    contacts: &[Contact],
    h: &[Vector6<f64>],
    lin: &Twist,
) -> Result<(Twist, Vec<f64>), SimError> {
    let m = contacts.len();
    if m == 0 {
        return Ok((Vector6::zeros(), Vec::new()));
    }
    let mut p = Sparse::new(6, 6);
    for (j, kj) in k.0.iter().enumerate() {
        p.put(j, j, *kj);
    }
    let mut a = Sparse::new(m, 6);
    for (i, hi) in h.iter().enumerate() {
        for j in 0..6 {
            a.put(i, j, -hi[j]);
        }
    }
    let b: Vec<f64> = contacts
        .iter()
        .zip(h)
        .map(|(c, hi)| c.gap - hi.dot(lin))
        .collect();
    let problem = ConicProblem {
        p,
        q: vec![0.0; 6],
        a,
        b,
        cones: vec![Cone::Nonnegative(m)],
    };
    let solved = solve_conic(&problem, QP_TOLERANCES);
    match solved.status {
        ConicStatus::Solved | ConicStatus::AlmostSolved => {
            Ok((Vector6::from_iterator(solved.x.iter().copied()), solved.z))
        }
        ConicStatus::Rejected(e) => Err(SimError::Solver(format!("setup: {e}"))),
        ConicStatus::Unsolved(other) => Err(SimError::Solver(format!("{other:?}"))),
    }
}
