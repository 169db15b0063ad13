//! Our polyhedral contact classification (DESIGN §4, `contact::Classifier`) against parry3d's
//! contact manifolds on random touch poses of box pairs (DESIGN §5 sampling).
//!
//! Parry's cuboid–cuboid manifold clips one face of each box (the faces most aligned with the
//! separating axis) against each other in projection: it reports every vertex of one face that
//! projects inside the other face, and every crossing of two projected face edges, each with a
//! signed distance along the axis. We keep the points with `dist ≤ δ` (the `prediction`) and map
//! each one *geometrically* — not by parry's feature ids — to the elementary contacts it stands
//! for:
//!
//! * the point's local coordinates on each box say which feature of that box it lies on: a
//!   coordinate within `δ` of `±half` is at that extreme, so three extremes make a vertex, two an
//!   edge, one a face (for an edge point this is exactly our `EE` rule's "farther than `δ` from
//!   each end");
//! * a vertex of one box on a feature `X` of the other is an `SV` with every face of the other box
//!   that contains `X` (one for a face point, two for an edge point, three for a vertex point):
//!   that is what the `SV` rule gives for a vertex within `δ` of a face's boundary, where it is
//!   within `δ` of both planes and of both grown polygons;
//! * a point on an edge of each box is an `EE` of those edges if they are not parallel;
//! * anything else (a point on a face of both boxes, or an edge and a face) has no elementary
//!   contact and is reported as `other`; the clipping never makes one, so a nonzero count fails.
//!
//! Several parry points may stand for one elementary contact (the two projected edge crossings
//! beside a vertex just outside a face, say), so the mapped contacts form a set of `ContactId`s
//! built from our own feature indices. Per pose, we compare the number of contacts of each kind
//! (fixed-face/moving-vertex `SV`, moving-face/fixed-vertex `SV`, `EE`) and, more strictly, the
//! sets themselves; both must agree on at least 99 % of the touch poses of every case, and every
//! disagreement is printed.

use comply::contact::{ContactId, ContactKind, PARALLEL_EDGES};
use comply::geometry::{FeatureKind, Polyhedron, Primitive};
use comply::math::{Pose, Pt3, Vec3, to_parry};
use comply::sample::{CpuSampler, draw_sample};
use comply::task::{self, Task};
use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::Cuboid;
use std::collections::BTreeSet;
use std::path::Path;

/// Required fraction of touch poses on which ours and parry's agree.
const REQUIRED: f64 = 0.99;

fn task_text(
    name: &str,
    moving: ([f64; 3], [f64; 3]),
    fixed: ([f64; 3], [f64; 3]),
    direction: [f64; 3],
    travel: f64,
    uncertainty: (f64, f64, f64),
    tolerance: f64,
    seed: u64,
) -> String {
    let v = |a: [f64; 3]| format!("[{}, {}, {}]", a[0], a[1], a[2]);
    format!(
        r#"
name = "{name}"

[moving]
name = "m"
shape = {{ box = {} }}
pose = {{ position = {} }}

[[fixed]]
name = "f"
shape = {{ box = {} }}
pose = {{ position = {} }}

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
        v(moving.0),
        v(moving.1),
        v(fixed.0),
        v(fixed.1),
        v(direction),
        uncertainty.0,
        uncertainty.1,
        uncertainty.2,
    )
}

fn box_size(p: &Primitive) -> Vec3 {
    match p {
        Primitive::Box(size) => Vec3::from(*size),
    }
}

/// The vertices of the feature of a box of half extents `half` that the local point `p` lies on:
/// coordinates within `tol` of `±half` are at that extreme; the others are free.
fn feature_vertices(p: &Vec3, half: &Vec3, tol: f64) -> Vec<usize> {
    (0..8)
        .filter(|&i| {
            (0..3).all(|k| {
                let at_extreme = p[k].abs() >= half[k] - tol;
                let positive = i >> k & 1 == 1;
                !at_extreme || positive == (p[k] > 0.0)
            })
        })
        .collect()
}

/// Vertex `i` of a box of half extents `half`, in its local frame (coordinate `k` is `+half[k]`
/// when bit `k` of `i` is set, as in `geometry::box_polyhedron`).
fn box_vertex(half: &Vec3, i: usize) -> Pt3 {
    Pt3::from(Vec3::from_fn(|k, _| {
        if i >> k & 1 == 1 { half[k] } else { -half[k] }
    }))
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

/// Our index of the box face most aligned with `n` (the face parry's `Cuboid::support_face`
/// picks): `2k` for `+k`, `2k + 1` for `−k`, as in `geometry::box_polyhedron`.
fn support_face(n: &Vec3) -> usize {
    let k = n.iamax();
    2 * k + (n[k] < 0.0) as usize
}

/// Whether parry's clipping of the fixed face `ff` against the moving face `fm` can report the
/// contact `id` at all: its vertex must be one of the clipped face's, its face that face or one
/// beside it (reached when the point lands on the clipped face's edge or vertex), and the
/// edges of an `EE` edges of the clipped faces.
fn visible(
    id: ContactId,
    (ff, fm): (usize, usize),
    fixed: &Polyhedron,
    moving: &Polyhedron,
) -> bool {
    let on = |poly: &Polyhedron, f: usize, vs: &[usize]| {
        vs.iter().all(|v| poly.faces[f].vertices.contains(v))
    };
    let beside = |poly: &Polyhedron, f: usize, g: usize| {
        poly.faces[g]
            .vertices
            .iter()
            .filter(|v| poly.faces[f].vertices.contains(v))
            .count()
            >= 2
    };
    let (xf, xm) = (id.fixed_feature(), id.moving_feature());
    let fv = fixed.feature_vertices(xf);
    let mv = moving.feature_vertices(xm);
    match id.kind() {
        ContactKind::FixedFaceMovingVertex => on(moving, fm, &mv) && beside(fixed, ff, xf.index),
        ContactKind::MovingFaceFixedVertex => on(fixed, ff, &fv) && beside(moving, fm, xm.index),
        ContactKind::EdgeEdge => on(fixed, ff, &fv) && on(moving, fm, &mv),
    }
}

/// The faces of `poly` whose loops contain all of `vertices`.
fn faces_containing(poly: &Polyhedron, vertices: &[usize]) -> Vec<usize> {
    (0..poly.faces.len())
        .filter(|&f| vertices.iter().all(|v| poly.faces[f].vertices.contains(v)))
        .collect()
}

/// One parry point, mapped.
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
    /// Points with no elementary contact (face/face, edge/face, or an interior point).
    other: usize,
    points: Vec<MappedPoint>,
    /// The faces parry clipped (fixed, moving), by our face index, if it made a manifold.
    clipped: Option<(usize, usize)>,
}

/// Parry's manifold points between the moving box at `pose` and fixed piece 0, within `δ`, mapped
/// to elementary contacts (see the module comment).
fn parry_contacts(task: &Task, pose: &Pose) -> ParryContacts {
    let delta = task.contact.tolerance;
    let scene = &task.scene;
    let piece = &scene.pieces[0];
    let (half_f, half_m) = (
        box_size(&piece.primitive) / 2.0,
        box_size(&scene.moving.primitive) / 2.0,
    );
    let g1 = Cuboid::new(to_parry::vector(&half_f));
    let g2 = Cuboid::new(to_parry::vector(&half_m));
    let pose1 = to_parry::pose(&piece.pose);
    let pose2 = to_parry::pose(pose);
    let pos12 = pose1.inv_mul(&pose2);
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    DefaultQueryDispatcher
        .contact_manifolds(&pos12, &g1, &g2, delta, &mut manifolds, &mut None)
        .expect("parry supports cuboid/cuboid manifolds");

    let fixed_poly = &piece.world;
    let moving_poly = &scene.moving.shape;
    // Parry's points lie exactly on its features; this only absorbs rounding.
    let exact = 1e-9 * (half_f.amax() + half_m.amax());
    let mut out = ParryContacts::default();
    for m in &manifolds {
        out.clipped = Some((
            support_face(&to_parry::from_vector(m.local_n1)),
            support_face(&to_parry::from_vector(m.local_n2)),
        ));
        for c in m.points.iter().filter(|c| c.dist <= delta) {
            let mut p1 = to_parry::from_vector(c.local_p1);
            let mut p2 = to_parry::from_vector(c.local_p2);
            let (ef, em) = (
                feature_vertices(&p1, &half_f, exact),
                feature_vertices(&p2, &half_m, exact),
            );
            if let ([a, b], [c, d]) = (&ef[..], &em[..]) {
                // A crossing of the projected face edges, found along the separating axis: the
                // edges' own closest points (which the `EE` rule judges) may lie elsewhere, e.g.
                // at a vertex that touches the other edge. Move to them, in each box's frame.
                let to_f = piece.pose.inverse() * pose;
                let (q1, q2) = closest_points(
                    &box_vertex(&half_f, *a),
                    &box_vertex(&half_f, *b),
                    &(to_f * moving_poly.vertices[*c]),
                    &(to_f * moving_poly.vertices[*d]),
                );
                p1 = q1.coords;
                p2 = (to_f.inverse() * q2).coords;
            }
            let vf = feature_vertices(&p1, &half_f, delta);
            let vm = feature_vertices(&p2, &half_m, delta);
            let kind = |poly: &Polyhedron, vs: &[usize]| match vs.len() {
                1 | 2 | 4 => poly.smallest_feature_containing(vs).map(|f| f.kind),
                _ => None,
            };
            let (Some(kf), Some(km)) = (kind(fixed_poly, &vf), kind(moving_poly, &vm)) else {
                out.other += 1;
                continue;
            };
            let world = piece.pose * Pt3::from(p1);
            out.points.push(MappedPoint {
                fixed: kf,
                moving: km,
                dist: c.dist,
                world,
            });
            let mut implied = false;
            if km == FeatureKind::Vertex {
                for f in faces_containing(fixed_poly, &vf) {
                    out.ids.insert(ContactId::new(
                        ContactKind::FixedFaceMovingVertex,
                        0,
                        f,
                        vm[0],
                    ));
                }
                implied = true;
            }
            if kf == FeatureKind::Vertex {
                for g in faces_containing(moving_poly, &vm) {
                    out.ids.insert(ContactId::new(
                        ContactKind::MovingFaceFixedVertex,
                        0,
                        vf[0],
                        g,
                    ));
                }
                implied = true;
            }
            if kf == FeatureKind::Edge && km == FeatureKind::Edge {
                let ef = fixed_poly.smallest_feature_containing(&vf).unwrap().index;
                let em = moving_poly.smallest_feature_containing(&vm).unwrap().index;
                let dir = |poly: &Polyhedron, e: usize, pose: &Pose| {
                    let [a, b] = poly.edges[e].vertices;
                    (pose * (poly.vertices[b] - poly.vertices[a])).normalize()
                };
                // `piece.world` is already in world coordinates.
                let df = dir(fixed_poly, ef, &Pose::identity());
                let dm = dir(moving_poly, em, pose);
                if df.cross(&dm).norm() > PARALLEL_EDGES {
                    out.ids
                        .insert(ContactId::new(ContactKind::EdgeEdge, 0, ef, em));
                }
                implied = true;
            }
            if !implied {
                out.other += 1;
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
}

fn run_case(task: &Task, samples: u64) -> Outcome {
    let sampler = CpuSampler::new(task);
    let mut classifier = sampler.classifier();
    let mut out = Outcome {
        touches: 0,
        count_agree: 0,
        set_agree: 0,
        kinds_seen: [0; 3],
    };
    for i in 0..samples {
        let draw = draw_sample(task, i);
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
        for k in 0..3 {
            if n_ours[k] > 0 {
                out.kinds_seen[k] += 1;
            }
        }
        let count_ok = n_ours == n_parry && parry.other == 0;
        let set_ok = count_ok && ours == parry.ids;
        out.count_agree += count_ok as usize;
        out.set_agree += set_ok as usize;
        if !set_ok {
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
            let unseen: BTreeSet<ContactId> = match parry.clipped {
                Some(c) => ours
                    .iter()
                    .copied()
                    .filter(|&id| {
                        !visible(id, c, &task.scene.pieces[0].world, &task.scene.moving.shape)
                    })
                    .collect(),
                None => ours.clone(),
            };
            println!(
                "    clipped faces {:?}; ours outside them: {}",
                parry.clipped.map(|(f, m)| (
                    task.scene.pieces[0].world.face_labels[f].clone(),
                    task.scene.moving.shape.face_labels[m].clone()
                )),
                describe(&task.scene, &unseen)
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
    let o = run_case(&task, samples);
    let rate = |n: usize| n as f64 / o.touches as f64;
    println!(
        "[{name}] {} touch poses of {samples}: counts agree {:.4} ({} disagree), sets agree {:.4} \
         ({} disagree); poses with FF/MV SV {}, MF/FV SV {}, EE {}",
        o.touches,
        rate(o.count_agree),
        o.touches - o.count_agree,
        rate(o.set_agree),
        o.touches - o.set_agree,
        o.kinds_seen[0],
        o.kinds_seen[1],
        o.kinds_seen[2],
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

fn parse(text: &str) -> Task {
    task::parse(Path::new("test.toml"), text).expect("the test task is valid")
}

/// A 30 x 35 x 100 mm peg dropped with large tilt on a 200 x 200 x 50 mm block: mostly peg
/// vertices on the block's top face, with the peg's edges and faces on the block's edges when it
/// lands near the rim.
#[test]
fn peg_on_block_agrees_with_parry() {
    let task = parse(&task_text(
        "peg-on-block",
        ([0.03, 0.035, 0.1], [0.085, 0.0, 0.09]),
        ([0.2, 0.2, 0.05], [0.0, 0.0, 0.0]),
        [0.0, 0.0, -1.0],
        0.1,
        (0.03, 0.5, 0.1),
        1e-4,
        11,
    ));
    check("peg-on-block", task, 3000, [true, true, true]);
}

/// A 50 mm cube on a 60 mm cube with large position and orientation errors: vertices, edges and
/// faces of both are touched.
#[test]
fn cube_on_cube_agrees_with_parry() {
    let task = parse(&task_text(
        "cube-on-cube",
        ([0.05, 0.05, 0.05], [0.0, 0.0, 0.09]),
        ([0.06, 0.06, 0.06], [0.0, 0.0, 0.0]),
        [0.0, 0.0, -1.0],
        0.1,
        (0.04, 0.6, 0.1),
        1e-4,
        12,
    ));
    check("cube-on-cube", task, 3000, [true, true, true]);
}

/// A 40 mm cube moved diagonally down onto the corner of a 60 mm cube: many fixed vertices and
/// edges against the moving faces and edges.
#[test]
fn cube_on_corner_agrees_with_parry() {
    let task = parse(&task_text(
        "cube-on-corner",
        ([0.04, 0.04, 0.04], [0.06, 0.06, 0.08]),
        ([0.06, 0.06, 0.06], [0.0, 0.0, 0.0]),
        [-0.5, -0.5, -1.0],
        0.15,
        (0.02, 0.5, 0.2),
        2e-4,
        13,
    ));
    check("cube-on-corner", task, 3000, [true, true, true]);
}
