//! Principal contacts (docs/design.md §4): the elementary contacts of a pose grouped by the
//! lowest-dimensional pair of features that holds them, the identity of a contact state; and
//! back, the elementary contacts that stand for a principal one at a pose, for mechanics.
//!
//! The grouping reads ids and the parts' geometry only, never the pose, so that a goal written
//! as elementary labels reduces as the same pose's classification does. The WGSL twin
//! (`shaders/classify.wgsl`) follows the same rules in the same order:
//! - the moving vertices `V` on one fixed face `F` (ascending): one is `FV`; two that are the
//!   ends of a moving edge are `FE` with that edge; else the first moving face (by index) that
//!   holds every vertex of `V` makes `FF`; else each vertex stays an `FV`;
//! - the fixed vertices `U` on one moving face `G`, likewise: `VF`, `EF` with a fixed edge, `FF`
//!   with the first fixed face of the piece that holds `U`, else each `VF`;
//! - `EE` contacts stay as they are;
//! - a fixed face inside the fixed solid ([`mark_hidden_faces`](crate::geometry::mark_hidden_faces))
//!   makes no contact and holds no vertices;
//! - then each feature is lifted to the curved surface or edge chain it is part of
//!   ([`Scene::contact`]): a rim's vertices on a bore's facets are one `CE` contact.
//!
//! A face *holds* a vertex when the vertex lies within [`MEMBER_FRACTION`]·δ of its plane and
//! over its polygon (or region) grown by as much: a geometric test, so that the GPU, which
//! keeps no face–vertex lists, decides the same.

use super::classify::Contact;
use super::id::{ContactId, ContactKind, PrincipalKind};
use super::state::ContactState;
use crate::geometry::Scene;
use crate::math::{Pose, Pt3, Vec3};

/// How close to a face, as a fraction of the contact tolerance δ, a vertex is part of it: far
/// above rounding at the parts' scale in f32 (nanometres), far below any real feature's offset.
pub const MEMBER_FRACTION: f64 = 1e-3;

/// The most elementary contacts that stand for one principal contact in mechanics: a larger
/// patch (a 72-gon cap flat on a floor) keeps this many of its points' 2-D hull vertices.
pub const MAX_POINTS: usize = 32;

fn moving_holds(scene: &Scene, face: usize, vertex: usize, eps: f64) -> bool {
    let shape = &scene.moving.shape;
    let (f, v) = (&shape.faces[face], &shape.vertices[vertex]);
    f.plane_distance(v).abs() <= eps && f.covers(v, eps)
}

fn fixed_holds(scene: &Scene, piece: usize, face: usize, vertex: usize, eps: f64) -> bool {
    let world = &scene.pieces[piece].world;
    let (f, u) = (&world.faces[face], &world.vertices[vertex]);
    f.plane_distance(u).abs() <= eps && f.covers(u, eps)
}

/// The principal contact state of the elementary contacts `ids` (any order, duplicates
/// allowed) in `scene` at contact tolerance `delta` (m); `None` when it has more than
/// [`MAX_CONTACTS`](super::MAX_CONTACTS) principal contacts (an overflow).
pub fn reduce(
    scene: &Scene,
    delta: f64,
    ids: impl IntoIterator<Item = ContactId>,
) -> Option<ContactState> {
    let mut all: Vec<ContactId> = ids.into_iter().collect();
    reduce_in(scene, delta, &mut all)
}

/// The principal state of a pose's classified contacts; allocates nothing for up to 64.
pub fn reduce_contacts(scene: &Scene, delta: f64, contacts: &[Contact]) -> Option<ContactState> {
    const INLINE: usize = 64;
    if contacts.len() <= INLINE {
        let mut buf = [ContactId(0); INLINE];
        for (b, c) in buf.iter_mut().zip(contacts) {
            *b = c.id;
        }
        reduce_in(scene, delta, &mut buf[..contacts.len()])
    } else {
        reduce(scene, delta, contacts.iter().map(|c| c.id))
    }
}

/// The fixed and moving feature fields of an id swapped: VF contacts sorted so are grouped by
/// moving face.
fn swap_fields(id: ContactId) -> ContactId {
    ContactId(id.0 & !0xff_ffff | (id.0 & 0xfff) << 12 | (id.0 >> 12 & 0xfff))
}

/// [`reduce`] on a scratch slice of the ids, which it reorders.
fn reduce_in(scene: &Scene, delta: f64, all: &mut [ContactId]) -> Option<ContactState> {
    all.sort_unstable();
    let eps = MEMBER_FRACTION * delta;
    let mut state = ContactState::EMPTY;
    let mut ok = true;
    // Each principal contact as a person names it: on a curved surface or an edge chain, when a
    // feature is part of one (docs/design.md §3), so that a 72-gon's facets are one contact.
    let mut push = |id: ContactId| state.insert(scene.lift_contact(id));
    // Principal contacts given as such (a goal's `FF` label) stand as they are; duplicates of
    // elementary ones change no group's vertex set but are skipped below.
    for &id in all.iter().filter(|id| !id.is_elementary()) {
        ok &= push(id);
    }
    let elementary = |id: &ContactId| id.is_elementary();
    // FV contacts sort by (piece, fixed face, moving vertex): each face's run is contiguous.
    let fv_end = all
        .iter()
        .position(|id| id.kind() != ContactKind::FixedFaceMovingVertex)
        .unwrap_or(all.len());
    let (fv, rest) = all.split_at_mut(fv_end);
    for run in fv.chunk_by(|a, b| a.0 >> 12 == b.0 >> 12) {
        let (piece, face) = (run[0].piece(), run[0].fixed_feature().index);
        // A face inside the fixed solid (a wall's foot on the floor) is no boundary: its
        // vertices touch the faces around it.
        if scene.pieces[piece].hidden[face] {
            continue;
        }
        let mut vertices = [0usize; 64];
        let n = fill(&mut vertices, run, elementary, |id| {
            id.moving_feature().index
        });
        if n == 0 {
            continue;
        }
        ok &= match vertices.get(..n) {
            Some(v) => group_on_fixed_face(scene, piece, face, v, eps, &mut push),
            None => {
                let v: Vec<usize> = dedup_indices(run, elementary, |id| id.moving_feature().index);
                group_on_fixed_face(scene, piece, face, &v, eps, &mut push)
            }
        };
    }
    let vf_end = rest
        .iter()
        .position(|id| id.kind() != ContactKind::MovingFaceFixedVertex)
        .unwrap_or(rest.len());
    let (vf, ee) = rest.split_at_mut(vf_end);
    // VF contacts sort by fixed vertex first: regroup them by (piece, moving face).
    for id in vf.iter_mut() {
        *id = swap_fields(*id);
    }
    vf.sort_unstable();
    for run in vf.chunk_by(|a, b| a.0 >> 12 == b.0 >> 12) {
        let original = swap_fields(run[0]);
        let (piece, face) = (original.piece(), original.moving_feature().index);
        let fixed_of = |id: ContactId| swap_fields(id).fixed_feature().index;
        let keep = |id: &ContactId| swap_fields(*id).is_elementary();
        let mut vertices = [0usize; 64];
        let n = fill(&mut vertices, run, keep, fixed_of);
        if n == 0 {
            continue;
        }
        ok &= match vertices.get(..n) {
            Some(v) => group_on_moving_face(scene, piece, face, v, eps, &mut push),
            None => {
                let v: Vec<usize> = dedup_indices(run, keep, fixed_of);
                group_on_moving_face(scene, piece, face, &v, eps, &mut push)
            }
        };
    }
    for &id in ee.iter() {
        ok &= push(id);
    }
    ok.then_some(state)
}

/// The distinct indices `index(id)` of the ids of `run` that `keep` keeps, in order, into
/// `out`; their number, or `out.len() + 1` when they do not fit.
fn fill(
    out: &mut [usize],
    run: &[ContactId],
    keep: impl Fn(&ContactId) -> bool,
    index: impl Fn(ContactId) -> usize,
) -> usize {
    let mut n = 0;
    for id in run.iter().filter(|id| keep(id)) {
        let i = index(*id);
        if n > 0 && out[n - 1] == i {
            continue;
        }
        if n == out.len() {
            return n + 1;
        }
        out[n] = i;
        n += 1;
    }
    n
}

fn dedup_indices(
    run: &[ContactId],
    keep: impl Fn(&ContactId) -> bool,
    index: impl Fn(ContactId) -> usize,
) -> Vec<usize> {
    let mut v: Vec<usize> = run
        .iter()
        .filter(|id| keep(id))
        .map(|id| index(*id))
        .collect();
    v.dedup();
    v
}

/// The principal contacts of the moving `vertices` (ascending) on fixed face `face` of `piece`.
fn group_on_fixed_face(
    scene: &Scene,
    piece: usize,
    face: usize,
    vertices: &[usize],
    eps: f64,
    push: &mut impl FnMut(ContactId) -> bool,
) -> bool {
    let moving = &scene.moving.shape;
    let one = |kind, m| ContactId::principal(kind, piece, face, m);
    if let [v] = vertices {
        return push(one(PrincipalKind::FV, *v));
    }
    if let [a, b] = vertices {
        if let Some(e) = moving.edges.iter().position(|e| e.vertices == [*a, *b]) {
            return push(one(PrincipalKind::FE, e));
        }
    }
    if let Some(g) =
        (0..moving.faces.len()).find(|&g| vertices.iter().all(|&v| moving_holds(scene, g, v, eps)))
    {
        return push(one(PrincipalKind::FF, g));
    }
    vertices.iter().all(|&v| push(one(PrincipalKind::FV, v)))
}

/// The principal contacts of the fixed `vertices` (ascending) of `piece` on moving face `face`.
fn group_on_moving_face(
    scene: &Scene,
    piece: usize,
    face: usize,
    vertices: &[usize],
    eps: f64,
    push: &mut impl FnMut(ContactId) -> bool,
) -> bool {
    let fixed = &scene.pieces[piece].world;
    if let [u] = vertices {
        return push(ContactId::principal(PrincipalKind::VF, piece, *u, face));
    }
    if let [a, b] = vertices {
        if let Some(e) = fixed.edges.iter().position(|e| e.vertices == [*a, *b]) {
            return push(ContactId::principal(PrincipalKind::EF, piece, e, face));
        }
    }
    let hidden = &scene.pieces[piece].hidden;
    if let Some(f) = (0..fixed.faces.len()).find(|&f| {
        !hidden[f]
            && vertices
                .iter()
                .all(|&u| fixed_holds(scene, piece, f, u, eps))
    }) {
        return push(ContactId::principal(PrincipalKind::FF, piece, f, face));
    }
    vertices
        .iter()
        .all(|&u| push(ContactId::principal(PrincipalKind::VF, piece, u, face)))
}

/// Whether elementary contact `e` is one of the points of principal contact `p`: the same
/// contact, or a vertex contact on `p`'s face whose vertex lies in `p`'s other feature.
pub fn part_of(scene: &Scene, e: ContactId, p: ContactId) -> bool {
    if e == p {
        return true;
    }
    if p.kind() == ContactKind::Lifted {
        return e.is_elementary() && e.piece() == p.piece() && part_of_lifted(scene, e, p);
    }
    if e.kind() != p.kind() || e.piece() != p.piece() || !e.is_elementary() {
        return false;
    }
    match e.kind() {
        ContactKind::FixedFaceMovingVertex => {
            e.fixed_feature() == p.fixed_feature()
                && scene
                    .moving
                    .shape
                    .feature_vertices(p.moving_feature())
                    .contains(&e.moving_feature().index)
        }
        ContactKind::MovingFaceFixedVertex => {
            e.moving_feature() == p.moving_feature()
                && scene.pieces[p.piece()]
                    .world
                    .feature_vertices(p.fixed_feature())
                    .contains(&e.fixed_feature().index)
        }
        ContactKind::EdgeEdge | ContactKind::Lifted => false,
    }
}

/// [`part_of`] for a lifted principal contact `p`: `e`'s features are, or lie in, `p`'s.
fn part_of_lifted(scene: &Scene, e: ContactId, p: ContactId) -> bool {
    let (world, shape) = (&scene.pieces[p.piece()].world, &scene.moving.shape);
    let (pf, pm) = (p.fixed_feature(), p.moving_feature());
    match e.kind() {
        ContactKind::FixedFaceMovingVertex => {
            world.lift(e.fixed_feature()) == pf
                && shape
                    .feature_vertices(pm)
                    .contains(&e.moving_feature().index)
        }
        ContactKind::MovingFaceFixedVertex => {
            shape.lift(e.moving_feature()) == pm
                && world
                    .feature_vertices(pf)
                    .contains(&e.fixed_feature().index)
        }
        ContactKind::EdgeEdge => {
            world.lift(e.fixed_feature()) == pf && shape.lift(e.moving_feature()) == pm
        }
        ContactKind::Lifted => false,
    }
}

/// How far (in δ) a pose's contacts are looked for when a lifted contact stands for one that is
/// not the pose's own ([`Expansion::Toward`]).
const TOWARD_REACH: f64 = 10.0;

/// The elementary contacts of lifted principal contact `id` with the moving part at `pose`:
/// the pose's elementary contacts within δ ([`Expansion::Own`]; within `TOWARD_REACH`·δ for
/// [`Expansion::Toward`], or when none is within δ) that are part of it ([`part_of`]), at most
/// [`MAX_POINTS`], evenly spread in id order.
fn elementary_of_lifted(
    scene: &Scene,
    id: ContactId,
    pose: &Pose,
    delta: f64,
    at: Expansion,
) -> Vec<ContactId> {
    let within = |reach: f64| -> Vec<ContactId> {
        let mut classifier = super::Classifier::within(scene, reach, delta);
        let mut ids: Vec<ContactId> = classifier
            .classify(pose)
            .iter()
            .map(|c| c.id)
            .filter(|&e| part_of(scene, e, id))
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    };
    let mut ids = match at {
        Expansion::Own => within(delta),
        Expansion::Toward => Vec::new(),
    };
    if ids.is_empty() {
        ids = within(TOWARD_REACH * delta);
    }
    if ids.len() > MAX_POINTS {
        let step = ids.len().div_ceil(MAX_POINTS);
        ids = ids.into_iter().step_by(step).collect();
    }
    ids
}

/// Which corners of a face contact stand for it at a pose ([`elementary_of`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expansion {
    /// The pose is one of the state's own (a representative's): where the faces touch, the
    /// corners within δ, the pose's own elementary contacts.
    Own,
    /// The pose is another state's, or one tested against this state: every corner over the
    /// other face.
    Toward,
}

/// The elementary contacts that stand for principal contact `id` with the moving part at
/// `pose`, for mechanics (force, motion, wrench cones): itself when elementary; a moving edge's
/// two ends on the fixed face (`FE`), a fixed edge's two ends on the moving face (`EF`); for
/// `FF`, the moving face's corners over the fixed face and the fixed face's corners over the
/// moving face (each grown by `delta`, m) — at one of the state's own poses ([`Expansion::Own`])
/// only those within `delta` of the other face's plane — or every moving corner when none is
/// over; at most
/// [`MAX_POINTS`], the extreme ones of the patch kept.
pub fn elementary_of(
    scene: &Scene,
    id: ContactId,
    pose: &Pose,
    delta: f64,
    at: Expansion,
) -> Vec<ContactId> {
    if id.kind() == ContactKind::Lifted {
        return elementary_of_lifted(scene, id, pose, delta, at);
    }
    let piece = id.piece();
    let (fixed, moving) = (id.fixed_feature(), id.moving_feature());
    let fv = |v| ContactId::new(ContactKind::FixedFaceMovingVertex, piece, fixed.index, v);
    let vf = |u| ContactId::new(ContactKind::MovingFaceFixedVertex, piece, u, moving.index);
    let world = &scene.pieces[piece].world;
    let shape = &scene.moving.shape;
    match id.principal_kind() {
        PrincipalKind::FV | PrincipalKind::VF | PrincipalKind::EE => vec![id],
        PrincipalKind::FE => shape.edges[moving.index].vertices.map(fv).to_vec(),
        PrincipalKind::EF => world.edges[fixed.index].vertices.map(vf).to_vec(),
        PrincipalKind::FF => {
            let (f, g) = (&world.faces[fixed.index], &shape.faces[moving.index]);
            // The corners over the other face, with their gaps.
            let mut over: Vec<(ContactId, Pt3, f64)> = g
                .vertices
                .iter()
                .map(|&v| (v, pose * shape.vertices[v]))
                .filter(|(_, x)| f.covers(x, delta))
                .map(|(v, x)| (fv(v), x, f.plane_distance(&x)))
                .collect();
            over.extend(f.vertices.iter().filter_map(|&u| {
                let local = pose.inverse_transform_point(&world.vertices[u]);
                g.covers(&local, delta)
                    .then(|| (vf(u), world.vertices[u], g.plane_distance(&local)))
            }));
            // Where the faces touch, the corners within δ: the pose's own elementary contacts
            // (a representative's, whose force and cone they are); elsewhere every corner over.
            let touching = at == Expansion::Own && over.iter().any(|c| c.2.abs() <= delta);
            let mut points: Vec<(ContactId, Pt3)> = over
                .into_iter()
                .filter(|c| !touching || c.2.abs() <= delta)
                .map(|(id, x, _)| (id, x))
                .collect();
            if points.is_empty() {
                points = g
                    .vertices
                    .iter()
                    .map(|&v| (fv(v), pose * shape.vertices[v]))
                    .collect();
            }
            if points.len() > MAX_POINTS {
                points = extreme_points(points, &f.normal);
            }
            let mut ids: Vec<ContactId> = points.into_iter().map(|(id, _)| id).collect();
            ids.sort_unstable();
            ids
        }
        _ => unreachable!("lifted contacts are expanded above"),
    }
}

/// At most [`MAX_POINTS`] of a planar patch's points (plane normal `normal`): the vertices of
/// their 2-D convex hull, which generate the same frictionless wrench cone, and of those, when
/// still too many, every k-th along the hull from its lowest id.
fn extreme_points(mut points: Vec<(ContactId, Pt3)>, normal: &Vec3) -> Vec<(ContactId, Pt3)> {
    points.sort_unstable_by_key(|(id, _)| *id);
    let u = normal.cross(&Vec3::x());
    let u = if u.norm() > 0.1 {
        u
    } else {
        normal.cross(&Vec3::y())
    }
    .normalize();
    let w = normal.cross(&u);
    let mut flat: Vec<(f64, f64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, (_, p))| (p.coords.dot(&u), p.coords.dot(&w), i))
        .collect();
    flat.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let cross = |o: (f64, f64, usize), a: (f64, f64, usize), b: (f64, f64, usize)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // Andrew's monotone chain.
    let mut hull: Vec<(f64, f64, usize)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64, usize)>> = if pass == 0 {
            Box::new(flat.iter())
        } else {
            Box::new(flat.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    let step = hull.len().div_ceil(MAX_POINTS).max(1);
    let first = (0..hull.len()).min_by_key(|&i| hull[i].2).unwrap_or(0);
    (0..hull.len())
        .step_by(step)
        .map(|k| points[hull[(first + k) % hull.len()].2])
        .collect()
}

/// The elementary contacts that stand for every principal contact of `state` at `pose`, one of
/// the state's own poses (a representative's; [`elementary_of`] with [`Expansion::Own`]),
/// sorted and deduplicated.
pub fn elementary(scene: &Scene, state: &ContactState, pose: &Pose, delta: f64) -> Vec<ContactId> {
    expand(scene, state, pose, delta, Expansion::Own)
}

/// The elementary contacts that `state` would have at `pose`, a pose of another state (a
/// transition's target seen from its source) or a pose to be tested against it (the goal):
/// every corner of a face contact over the other face, whatever its gap.
pub fn elementary_toward(
    scene: &Scene,
    state: &ContactState,
    pose: &Pose,
    delta: f64,
) -> Vec<ContactId> {
    expand(scene, state, pose, delta, Expansion::Toward)
}

fn expand(
    scene: &Scene,
    state: &ContactState,
    pose: &Pose,
    delta: f64,
    at: Expansion,
) -> Vec<ContactId> {
    let mut ids: Vec<ContactId> = state
        .ids()
        .flat_map(|id| elementary_of(scene, id, pose, delta, at))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// The elementary contacts a principal contact groups, wherever the part is: itself when
/// elementary, an edge's two ends on the face (`FE`, `EF`), every corner of the moving face on
/// the fixed face (`FF`).
pub fn points_of(scene: &Scene, id: ContactId) -> Vec<ContactId> {
    if id.kind() == ContactKind::Lifted {
        return points_of_lifted(scene, id);
    }
    let piece = id.piece();
    let (fixed, moving) = (id.fixed_feature(), id.moving_feature());
    let fv = |v| ContactId::new(ContactKind::FixedFaceMovingVertex, piece, fixed.index, v);
    match id.principal_kind() {
        PrincipalKind::FV | PrincipalKind::VF | PrincipalKind::EE => vec![id],
        PrincipalKind::FE | PrincipalKind::FF => scene
            .moving
            .shape
            .feature_vertices(moving)
            .into_iter()
            .map(fv)
            .collect(),
        PrincipalKind::EF => scene.pieces[piece].world.edges[fixed.index]
            .vertices
            .map(|u| ContactId::new(ContactKind::MovingFaceFixedVertex, piece, u, moving.index))
            .to_vec(),
        _ => unreachable!("lifted contacts are expanded above"),
    }
}

/// [`points_of`] for a lifted contact: every vertex of the moving feature on the fixed feature's
/// first face when the fixed one is a face or a surface; else every vertex of the fixed feature
/// on the moving feature's first face; else (two edges or chains) their first edges' crossing.
fn points_of_lifted(scene: &Scene, id: ContactId) -> Vec<ContactId> {
    let piece = id.piece();
    let (world, shape) = (&scene.pieces[piece].world, &scene.moving.shape);
    let (fixed, moving) = (id.fixed_feature(), id.moving_feature());
    if let Some(&f) = world.feature_faces(fixed).first() {
        return shape
            .feature_vertices(moving)
            .into_iter()
            .map(|v| ContactId::new(ContactKind::FixedFaceMovingVertex, piece, f, v))
            .collect();
    }
    if let Some(&g) = shape.feature_faces(moving).first() {
        return world
            .feature_vertices(fixed)
            .into_iter()
            .map(|u| ContactId::new(ContactKind::MovingFaceFixedVertex, piece, u, g))
            .collect();
    }
    let first_edge = |poly: &crate::geometry::Polyhedron, f: crate::geometry::Feature| {
        (0..poly.edges.len()).find(|&e| {
            poly.lift(crate::geometry::Feature {
                kind: crate::geometry::FeatureKind::Edge,
                index: e,
            }) == f
        })
    };
    match (first_edge(world, fixed), first_edge(shape, moving)) {
        (Some(a), Some(b)) => vec![ContactId::new(ContactKind::EdgeEdge, piece, a, b)],
        _ => Vec::new(),
    }
}
