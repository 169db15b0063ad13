//! Our polyhedral contact classification (docs/design.md §4, `contact::Classifier`) against parry3d's
//! contact manifolds on random touch poses of box pairs (docs/design.md §5 sampling): kinds and counts of
//! the elementary contacts, and the sets themselves, must agree on at least 99 % of the touch
//! poses of every case; every disagreement is printed.
//!
//! Parry's cuboid–cuboid manifold clips one face of each box, the one most aligned with the
//! separating axis, against the other in projection along that axis. It reports (a) every vertex
//! of one clipped face that projects inside the other, and (b) every crossing of two projected
//! face edges, each with its distance along the axis. It has no notion of our tolerance δ: its
//! inside test is strict, and it measures along its axis rather than along a face normal or
//! between closest points. So its points are mapped *geometrically* (by where they lie on each
//! box, never by parry's feature ids) to the elementary contacts they stand for, with the
//! distances that the rules measure:
//!
//! * (a) a vertex point: the partner is the vertex's foot on the other clipped face's plane
//!   (distance = the plane distance). If within δ, the foot's local coordinates say which feature
//!   of that box it lies on (coordinates within δ of `±half` are at that extreme: one makes a
//!   face, two an edge, three a vertex), and the vertex makes an `SV` with each face containing
//!   that feature that passes the `SV` rule (a vertex within δ of a face's boundary touches both
//!   faces there);
//! * (b) a crossing: the two edges' own closest points (distance = the segment distance, as the
//!   `EE` rule measures). If within δ and farther than δ from every end, the edges make an `EE`
//!   when not parallel; a closest point within δ of an end stands for that end vertex, as in (a).
//!   As the rule describes a touch near an edge's end by that end's `SV`s, each end of the two
//!   edges is also tried against the other edge's faces: parry misses an end that lies just
//!   outside the other clipped face (strict inside test) when the crossing is over δ away.
//!
//! Parry decides which vertices and edge pairs are candidates (and its SAT which faces are
//! clipped); the rules' own predicates, written here independently in each box's local
//! coordinates, decide the δ-borderline. A point that stands for no elementary contact (on a
//! face of both boxes, say) counts as a disagreement. The comparison is sharp: our classifier run
//! with a tolerance 20 % off disagrees on about 5 % of the poses (`a_wrong_tolerance_disagrees`).
//!
//! Inherent residue: parry's projection can miss an `EE` whose projected edges do not cross at
//! all (nearly parallel edges in a plane tilted to the axis) although their segment distance is
//! within δ; this is about 1 touch pose in 10⁴.

use comply::contact::{Classifier, ContactId, ContactKind, PARALLEL_EDGES};
use comply::geometry::{FeatureKind, Primitive};
use comply::math::{Pose, Pt3, Vec3, to_parry};
use comply::sample::{CpuSampler, draw_sample};
use comply::task::{self, Task};
use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::Cuboid;
use std::collections::BTreeSet;
use std::path::Path;

/// Required fraction of touch poses on which ours and parry's agree.
const REQUIRED: f64 = 0.99;

/// Samples drawn per case (most of them touch).
const SAMPLES: u64 = 20_000;

/// One test case: a moving box dropped on one fixed box.
struct Case {
    name: &'static str,
    /// The moving box's size and nominal position (m).
    moving: ([f64; 3], [f64; 3]),
    /// The fixed box's size, position (m) and rotation vector (rad).
    fixed: ([f64; 3], [f64; 3], [f64; 3]),
    direction: [f64; 3],
    travel: f64,
    /// Position (m), orientation (rad) and velocity-direction (rad) uncertainty.
    uncertainty: [f64; 3],
    tolerance: f64,
    seed: u64,
}

impl Case {
    fn task(&self) -> Task {
        let v = |a: [f64; 3]| format!("[{}, {}, {}]", a[0], a[1], a[2]);
        let text = format!(
            r#"
name = "{name}"

[moving]
name = "m"
shape = {{ box = {} }}
pose = {{ position = {} }}

[[fixed]]
name = "f"
shape = {{ box = {} }}
pose = {{ position = {}, rotation = {} }}

[motion]
direction = {}
travel = {travel}

[uncertainty]
position = {}
orientation = {}
velocity = {}
force = 0.5

[contact]
tolerance = {tolerance}
applied_force = 10.0
length_scale = 0.05

[sampling]
seed = {seed}
"#,
            v(self.moving.0),
            v(self.moving.1),
            v(self.fixed.0),
            v(self.fixed.1),
            v(self.fixed.2),
            v(self.direction),
            self.uncertainty[0],
            self.uncertainty[1],
            self.uncertainty[2],
            name = self.name,
            travel = self.travel,
            tolerance = self.tolerance,
            seed = self.seed,
        );
        task::parse(Path::new("test.toml"), &text).expect("the test task is valid")
    }
}

fn box_size(p: &Primitive) -> Vec3 {
    match p {
        Primitive::Box(size) => Vec3::from(*size),
        Primitive::Convex(_) | Primitive::Surface(_) => panic!("these tests build box tasks only"),
    }
}

/// Vertex `i` of a box of half extents `half`, in its local frame (coordinate `k` is `+half[k]`
/// when bit `k` of `i` is set, as in `geometry::box_polyhedron`).
fn box_vertex(half: &Vec3, i: usize) -> Pt3 {
    Pt3::from(Vec3::from_fn(|k, _| {
        if i >> k & 1 == 1 { half[k] } else { -half[k] }
    }))
}

/// The vertices of the feature of a box of half extents `half` that the local point `p` lies on:
/// coordinates within `tol` of `±half` are at that extreme; the others are free. One vertex is a
/// vertex, two an edge, four a face, eight the interior.
fn feature_vertices(p: &Pt3, half: &Vec3, tol: f64) -> Vec<usize> {
    (0..8)
        .filter(|&i| {
            (0..3).all(|k| {
                let at_extreme = p[k].abs() >= half[k] - tol;
                !at_extreme || (i >> k & 1 == 1) == (p[k] > 0.0)
            })
        })
        .collect()
}

/// Our indices (`2k` for `+k`, `2k + 1` for `−k`, as in `geometry::box_polyhedron`) of the box
/// faces that contain all of `vertices`.
fn faces_containing(vertices: &[usize]) -> Vec<usize> {
    (0..6)
        .filter(|f| {
            let (k, positive) = (f / 2, f & 1 == 0);
            vertices.iter().all(|v| (v >> k & 1 == 1) == positive)
        })
        .collect()
}

/// The `SV` rule of docs/design.md §4 for a box of half extents `half`, its face `f` and a point `p` in
/// the box's frame: the signed plane distance is in `[−δ, δ]` and the projection lies inside the
/// face grown by `δ`.
fn sv_rule(p: &Pt3, half: &Vec3, f: usize, delta: f64) -> bool {
    let (k, s) = (f / 2, if f & 1 == 0 { 1.0 } else { -1.0 });
    (s * p[k] - half[k]).abs() <= delta && (0..3).all(|j| j == k || p[j].abs() <= half[j] + delta)
}

/// `p` (a point in a box's frame) moved along the normal of the box's face `f` onto its plane.
fn onto_plane(p: &Pt3, half: &Vec3, f: usize) -> Pt3 {
    let (k, s) = (f / 2, if f & 1 == 0 { 1.0 } else { -1.0 });
    let mut q = *p;
    q[k] = s * half[k];
    q
}

/// Our index of the box face most aligned with `n` (the face parry's `Cuboid::support_face`
/// clips).
fn support_face(n: &Vec3) -> usize {
    let k = n.iamax();
    2 * k + (n[k] < 0.0) as usize
}

/// The closest points of segments `p1q1` and `p2q2` (Ericson, Real-Time Collision Detection
/// §5.1.9), for non-degenerate segments.
fn closest_points(p1: &Pt3, q1: &Pt3, p2: &Pt3, q2: &Pt3) -> (Pt3, Pt3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (b, c) = (d1.dot(&d2), d1.dot(&r));
    let denom = a * e - b * b;
    let mut s = if denom > 1e-12 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (p1 + d1 * s, p2 + d2 * t)
}

/// One parry point as the mapping saw it (for the printout).
#[derive(Debug)]
struct MappedPoint {
    fixed: FeatureKind,
    moving: FeatureKind,
    dist: f64,
    world: Pt3,
}

#[derive(Default)]
struct ParryContacts {
    ids: BTreeSet<ContactId>,
    /// Mapped points that stand for no elementary contact (not a vertex of either box and not an
    /// edge of both): the clipping should never make one.
    other: usize,
    points: Vec<MappedPoint>,
    /// The faces parry clipped (fixed, moving), by our face index.
    clipped: Vec<(usize, usize)>,
}

/// Parry's candidates are asked for (and kept) within this many δ along its separating axis.
/// That is not the distance the rules measure (the plane distance for `SV`, the segment distance
/// for `EE`): for a crossing of nearly parallel edges the axis distance can be several times the
/// segment distance. Each candidate is then decided by the rule's own distance, so widening this
/// only adds candidates. (With 1, about 0.1–0.3 % of the poses disagree for that reason alone.)
const PREDICTION: f64 = 5.0;

/// The fixed piece and the moving part, both in the fixed piece's local frame.
struct Pair {
    half_f: Vec3,
    half_m: Vec3,
    /// The moving part's local frame in the fixed piece's local frame.
    t: Pose,
    delta: f64,
}

impl Pair {
    fn moving_vertex(&self, i: usize) -> Pt3 {
        self.t * box_vertex(&self.half_m, i)
    }

    fn kind(vertices: &[usize]) -> Option<FeatureKind> {
        match vertices.len() {
            1 => Some(FeatureKind::Vertex),
            2 => Some(FeatureKind::Edge),
            4 => Some(FeatureKind::Face),
            _ => None,
        }
    }

    /// The elementary contacts that a touch between the point `qf` of the fixed box and the point
    /// `qm` of the moving box (both in the fixed frame) stands for.
    fn implied(&self, qf: &Pt3, qm: &Pt3, dist: f64, out: &mut ParryContacts) {
        let delta = self.delta;
        if (qf - qm).norm() > delta {
            // Not a touch within δ (parry's axis distance was, but the points are not).
            return;
        }
        let vf = feature_vertices(qf, &self.half_f, delta);
        let vm = feature_vertices(&self.t.inverse_transform_point(qm), &self.half_m, delta);
        let (Some(kf), Some(km)) = (Self::kind(&vf), Self::kind(&vm)) else {
            out.other += 1;
            return;
        };
        out.points.push(MappedPoint {
            fixed: kf,
            moving: km,
            dist,
            world: Pt3::from(qf.coords),
        });
        let mut any = false;
        if km == FeatureKind::Vertex {
            // A moving vertex on a fixed face, edge or vertex: an `SV` with each fixed face there
            // whose plane it is within δ of.
            let v = self.moving_vertex(vm[0]);
            for f in faces_containing(&vf) {
                if sv_rule(&v, &self.half_f, f, delta) {
                    out.ids.insert(ContactId::new(
                        ContactKind::FixedFaceMovingVertex,
                        0,
                        f,
                        vm[0],
                    ));
                }
            }
            any = true;
        }
        if kf == FeatureKind::Vertex {
            let u = self
                .t
                .inverse_transform_point(&box_vertex(&self.half_f, vf[0]));
            for g in faces_containing(&vm) {
                if sv_rule(&u, &self.half_m, g, delta) {
                    out.ids.insert(ContactId::new(
                        ContactKind::MovingFaceFixedVertex,
                        0,
                        vf[0],
                        g,
                    ));
                }
            }
            any = true;
        }
        if kf == FeatureKind::Edge && km == FeatureKind::Edge {
            let df = box_vertex(&self.half_f, vf[1]) - box_vertex(&self.half_f, vf[0]);
            let dm = self.moving_vertex(vm[1]) - self.moving_vertex(vm[0]);
            let sin = df.cross(&dm).norm() / (df.norm() * dm.norm());
            if sin > PARALLEL_EDGES {
                out.ids.insert(ContactId::new(
                    ContactKind::EdgeEdge,
                    0,
                    edge_index(&vf),
                    edge_index(&vm),
                ));
            }
            any = true;
        }
        if !any {
            out.other += 1;
        }
    }
}

/// Our index of the box edge between two vertices (`geometry::box_polyhedron` sorts edges by
/// their vertex pairs).
fn edge_index(vertices: &[usize]) -> usize {
    let mut edges: Vec<[usize; 2]> = (0..8)
        .flat_map(|a| (0..3).map(move |k| [a, a | 1 << k]))
        .filter(|[a, b]| a != b)
        .collect();
    edges.sort();
    let key = [vertices[0].min(vertices[1]), vertices[0].max(vertices[1])];
    edges
        .iter()
        .position(|&e| e == key)
        .expect("adjacent vertices")
}

/// Parry's manifold points between the moving box at `pose` and fixed piece 0, mapped to
/// elementary contacts (see the module comment).
fn parry_contacts(task: &Task, pose: &Pose) -> ParryContacts {
    let delta = task.contact.tolerance;
    let scene = &task.scene;
    let piece = &scene.pieces[0];
    let pair = Pair {
        half_f: box_size(&piece.primitive) / 2.0,
        half_m: box_size(&scene.moving.primitive) / 2.0,
        t: piece.pose.inverse() * pose,
        delta,
    };
    let g1 = Cuboid::new(to_parry::vector(&pair.half_f));
    let g2 = Cuboid::new(to_parry::vector(&pair.half_m));
    let pos12 = to_parry::pose(&piece.pose).inv_mul(&to_parry::pose(pose));
    let prediction = PREDICTION * delta;
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    DefaultQueryDispatcher
        .contact_manifolds(&pos12, &g1, &g2, prediction, &mut manifolds, &mut None)
        .expect("parry supports cuboid/cuboid manifolds");

    // Parry's points lie exactly on its features; this only absorbs rounding.
    let exact = 1e-9 * (pair.half_f.amax() + pair.half_m.amax());
    let mut out = ParryContacts::default();
    for m in &manifolds {
        let (face_f, face_m) = (
            support_face(&to_parry::from_vector(m.local_n1)),
            support_face(&to_parry::from_vector(m.local_n2)),
        );
        out.clipped.push((face_f, face_m));
        for c in m.points.iter().filter(|c| c.dist <= prediction) {
            let pf = Pt3::from(to_parry::from_vector(c.local_p1));
            let pm = pair.t * Pt3::from(to_parry::from_vector(c.local_p2));
            let ef = feature_vertices(&pf, &pair.half_f, exact);
            let em = feature_vertices(&pair.t.inverse_transform_point(&pm), &pair.half_m, exact);
            let ([a, b], [c2, d]) = (&ef[..], &em[..]) else {
                // A vertex of one clipped face inside the other's projection, its partner point
                // found along the separating axis. The `SV` rule measures along the face's normal
                // instead, so the partner is the vertex's foot on the other clipped face's plane.
                if em.len() == 1 {
                    let foot = onto_plane(&pm, &pair.half_f, face_f);
                    pair.implied(&foot, &pm, c.dist, &mut out);
                }
                if ef.len() == 1 {
                    let local = pair.t.inverse_transform_point(&pf);
                    let foot = pair.t * onto_plane(&local, &pair.half_m, face_m);
                    pair.implied(&pf, &foot, c.dist, &mut out);
                }
                if em.len() != 1 && ef.len() != 1 {
                    out.other += 1;
                }
                continue;
            };
            // A crossing of the projected face edges, found along the separating axis. The `EE`
            // rule judges the edges' own closest points, which may lie elsewhere: at a vertex
            // that touches the other edge, say. Move to them.
            let (fa, fb) = (box_vertex(&pair.half_f, *a), box_vertex(&pair.half_f, *b));
            let (mc, md) = (pair.moving_vertex(*c2), pair.moving_vertex(*d));
            let (qf, qm) = closest_points(&fa, &fb, &mc, &md);
            pair.implied(&qf, &qm, c.dist, &mut out);
            // The rule describes a touch near an edge's end by that end's `SV` contacts, which
            // parry may not report: the end can lie just outside the other clipped face (parry's
            // inside test is strict; the rule grows the face by δ) with the projected crossing
            // farther than δ from it. So each end of the two edges is tried against the faces of
            // the other edge.
            for u in [*a, *b] {
                let local = pair.t.inverse_transform_point(&box_vertex(&pair.half_f, u));
                for g in faces_containing(&em) {
                    if sv_rule(&local, &pair.half_m, g, delta) {
                        out.ids
                            .insert(ContactId::new(ContactKind::MovingFaceFixedVertex, 0, u, g));
                    }
                }
            }
            for v in [*c2, *d] {
                for f in faces_containing(&ef) {
                    if sv_rule(&pair.moving_vertex(v), &pair.half_f, f, delta) {
                        out.ids
                            .insert(ContactId::new(ContactKind::FixedFaceMovingVertex, 0, f, v));
                    }
                }
            }
        }
    }
    out
}

/// Contacts per kind: fixed-face/moving-vertex `SV`, moving-face/fixed-vertex `SV`, `EE`.
fn counts(ids: impl IntoIterator<Item = ContactId>) -> [usize; 3] {
    let mut n = [0; 3];
    for id in ids {
        n[id.kind() as usize] += 1;
    }
    n
}

fn describe(scene: &comply::geometry::Scene, ids: &BTreeSet<ContactId>) -> String {
    use comply::geometry::Side;
    ids.iter()
        .map(|id| {
            let kind = match id.kind() {
                ContactKind::EdgeEdge => "EE",
                _ => "SV",
            };
            format!(
                "{kind} {} / {}",
                scene.label(id.fixed_side(), id.fixed_feature()),
                scene.label(Side::Moving, id.moving_feature())
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

struct Outcome {
    touches: usize,
    count_agree: usize,
    set_agree: usize,
    /// Touch poses per kind present in our classification: [FF/MV, MF/FV, EE].
    kinds_seen: [usize; 3],
    /// Touch poses where we or parry find more than one elementary contact, and of them those
    /// where the sets agree.
    several: usize,
    several_agree: usize,
}

/// Compares our classification with tolerance `ours_delta` against parry's at the task's
/// tolerance on the touch poses of samples `0..samples`, printing the disagreements if `print`.
fn run_case(task: &Task, samples: u64, ours_delta: f64, print: bool) -> Outcome {
    let sampler = CpuSampler::new(task);
    let mut classifier = Classifier::new(&task.scene, ours_delta);
    let mut out = Outcome {
        touches: 0,
        count_agree: 0,
        set_agree: 0,
        kinds_seen: [0; 3],
        several: 0,
        several_agree: 0,
    };
    for i in 0..samples {
        let draw = draw_sample(task, task.sampling.seed, i);
        let Ok(pose) = sampler.touch_pose(&draw) else {
            continue;
        };
        out.touches += 1;
        let contacts = classifier.classify(&pose);
        let ours: BTreeSet<ContactId> = contacts.iter().map(|c| c.id).collect();
        let parry = parry_contacts(task, &pose);
        let (n_ours, n_parry) = (
            counts(ours.iter().copied()),
            counts(parry.ids.iter().copied()),
        );
        for (seen, n) in out.kinds_seen.iter_mut().zip(n_ours) {
            *seen += (n > 0) as usize;
        }
        let count_ok = n_ours == n_parry && parry.other == 0;
        let set_ok = count_ok && ours == parry.ids;
        out.count_agree += count_ok as usize;
        out.set_agree += set_ok as usize;
        if ours.len() > 1 || parry.ids.len() > 1 {
            out.several += 1;
            out.several_agree += set_ok as usize;
        }
        if !set_ok && print {
            println!(
                "[{}] sample {i}: {} (counts SV_ff {} SV_mf {} EE {} vs parry {} {} {}, other {})",
                task.name,
                if count_ok {
                    "sets differ"
                } else {
                    "counts differ"
                },
                n_ours[0],
                n_ours[1],
                n_ours[2],
                n_parry[0],
                n_parry[1],
                n_parry[2],
                parry.other,
            );
            let t = pose.translation.vector;
            let r = pose.rotation.scaled_axis();
            println!(
                "    pose: position [{:.6}, {:.6}, {:.6}] rotation [{:.6}, {:.6}, {:.6}]",
                t.x, t.y, t.z, r.x, r.y, r.z
            );
            println!("    ours:  {}", describe(&task.scene, &ours));
            for c in contacts {
                println!(
                    "        {:?} gap {:+.3e} at [{:.5}, {:.5}, {:.5}]",
                    c.id.kind(),
                    c.gap,
                    c.point.x,
                    c.point.y,
                    c.point.z
                );
            }
            println!("    parry: {}", describe(&task.scene, &parry.ids));
            let label = |(f, m): &(usize, usize)| {
                format!(
                    "{}/{}",
                    task.scene.pieces[0].world.face_labels[*f],
                    task.scene.moving.shape.face_labels[*m]
                )
            };
            println!(
                "    parry clipped faces (fixed/moving): {}",
                parry
                    .clipped
                    .iter()
                    .map(label)
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            for p in &parry.points {
                println!(
                    "        {:?}(fixed)/{:?}(moving) dist {:+.3e} at [{:.5}, {:.5}, {:.5}]",
                    p.fixed, p.moving, p.dist, p.world.x, p.world.y, p.world.z
                );
            }
        }
    }
    out
}

fn check(name: &str, task: Task, samples: u64, expect_kinds: [bool; 3]) {
    let o = run_case(&task, samples, task.contact.tolerance, true);
    let rate = |n: usize| n as f64 / o.touches as f64;
    println!(
        "[{name}] {} touch poses of {samples}: counts agree {:.5} ({} disagree), sets agree {:.5} \
         ({} disagree); poses with FF/MV SV {}, MF/FV SV {}, EE {}; with several contacts {}, \
         their sets agree {:.5}",
        o.touches,
        rate(o.count_agree),
        o.touches - o.count_agree,
        rate(o.set_agree),
        o.touches - o.set_agree,
        o.kinds_seen[0],
        o.kinds_seen[1],
        o.kinds_seen[2],
        o.several,
        o.several_agree as f64 / o.several as f64,
    );
    assert!(o.touches as u64 >= samples / 2, "[{name}] too few touches");
    for (k, &want) in expect_kinds.iter().enumerate() {
        if want {
            assert!(
                o.kinds_seen[k] >= 20,
                "[{name}] contact kind {k} appears on only {} poses",
                o.kinds_seen[k]
            );
        }
    }
    assert!(
        rate(o.count_agree) >= REQUIRED,
        "[{name}] kinds and counts agree on only {:.4} of touch poses",
        rate(o.count_agree)
    );
    assert!(
        rate(o.set_agree) >= REQUIRED,
        "[{name}] contact sets agree on only {:.4} of touch poses",
        rate(o.set_agree)
    );
}

/// A 30 x 35 x 100 mm peg dropped with large tilt near the corner of a 200 x 200 x 50 mm block:
/// mostly peg vertices on the block's top face, and the peg's edges and faces on the block's
/// edges and corner vertex when it lands over the rim.
#[test]
fn peg_on_block_agrees_with_parry() {
    let case = Case {
        name: "peg-on-block",
        moving: ([0.03, 0.035, 0.1], [0.085, 0.085, 0.09]),
        fixed: ([0.2, 0.2, 0.05], [0.0; 3], [0.0; 3]),
        direction: [0.0, 0.0, -1.0],
        travel: 0.1,
        uncertainty: [0.03, 0.5, 0.1],
        tolerance: 1e-4,
        seed: 11,
    };
    check(case.name, case.task(), SAMPLES, [true, true, true]);
}

/// A 50 mm cube on a 60 mm cube (turned, so that the fixed piece's world frame is not its local
/// one) with large position and orientation errors: vertices, edges and faces of both are touched.
#[test]
fn cube_on_cube_agrees_with_parry() {
    let case = Case {
        name: "cube-on-cube",
        moving: ([0.05, 0.05, 0.05], [0.0, 0.0, 0.09]),
        fixed: ([0.06, 0.06, 0.06], [0.0; 3], [0.1, -0.05, 0.3]),
        direction: [0.0, 0.0, -1.0],
        travel: 0.1,
        uncertainty: [0.04, 0.6, 0.1],
        tolerance: 1e-4,
        seed: 12,
    };
    check(case.name, case.task(), SAMPLES, [true, true, true]);
}

/// A 40 mm cube moved diagonally down onto the corner of a 60 mm cube, with a coarser δ: many
/// fixed vertices and edges against the moving faces and edges, and many poses with several
/// contacts.
const CUBE_ON_CORNER: Case = Case {
    name: "cube-on-corner",
    moving: ([0.04, 0.04, 0.04], [0.06, 0.06, 0.08]),
    fixed: ([0.06, 0.06, 0.06], [0.0; 3], [0.0; 3]),
    direction: [-0.5, -0.5, -1.0],
    travel: 0.15,
    uncertainty: [0.02, 0.5, 0.2],
    tolerance: 2e-4,
    seed: 13,
};

#[test]
fn cube_on_corner_agrees_with_parry() {
    check(
        CUBE_ON_CORNER.name,
        CUBE_ON_CORNER.task(),
        SAMPLES,
        [true, true, true],
    );
}

/// The comparison can fail: our classifier run with a tolerance 20 % off (as a wrong δ in the
/// classifier would be) disagrees with parry's mapping at the task's δ on well over 1 % of the
/// touch poses.
#[test]
fn a_wrong_tolerance_disagrees() {
    let task = CUBE_ON_CORNER.task();
    let delta = task.contact.tolerance;
    for factor in [0.8, 1.25] {
        let o = run_case(&task, SAMPLES / 4, factor * delta, false);
        let rate = o.count_agree as f64 / o.touches as f64;
        println!(
            "[cube-on-corner] ours at {factor} δ: kinds and counts agree on {rate:.4} of {} \
             touch poses ({} with several contacts)",
            o.touches, o.several
        );
        assert!(
            rate < REQUIRED - 0.02,
            "a classifier at {factor} δ still agrees on {rate:.4} of the poses"
        );
    }
}
