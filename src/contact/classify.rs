//! Classification of a pose into elementary contacts by the rules of docs/design.md §4.

use super::id::{ContactId, ContactKind};
use crate::geometry::{Aabb, Polyhedron, Scene};
use crate::math::{Pose, Pt3, Vec3};
use nalgebra::Vector6;

/// Edges closer to parallel than this (`|ê₁ × ê₂|`) make no `EE` contact.
pub const PARALLEL_EDGES: f64 = 1e-3;

/// One elementary contact at a pose, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Which features touch: the kind, the fixed piece and a feature of each part.
    pub id: ContactId,
    /// The contact point (m): the vertex of an `SV`, the midpoint of the closest points of an `EE`.
    pub point: Pt3,
    /// Unit normal from the fixed part toward the moving part.
    pub normal: Vec3,
    /// Signed separation along `normal` (m); negative is penetration.
    pub gap: f64,
}

impl Contact {
    /// `h = [n; ρ × n]` with `ρ = r − p`, `p` the moving part's reference point: the unit contact
    /// force on the moving part as a wrench about `p`.
    pub fn h(&self, reference: &Pt3) -> Vector6<f64> {
        let rho = self.point - reference;
        let m = rho.cross(&self.normal);
        Vector6::new(self.normal.x, self.normal.y, self.normal.z, m.x, m.y, m.z)
    }
}

/// Classifies poses of a scene's moving part; holds scratch space so that classifying a pose
/// allocates nothing once warm. One per thread.
pub struct Classifier<'s> {
    scene: &'s Scene,
    delta: f64,
    /// How far (m) outside its polygon a vertex's projection may fall and still touch a face.
    grow: f64,
    moving_world: Vec<Pt3>,
    /// Moving vertices near the current piece.
    near: Vec<usize>,
    /// The current piece's edges near the moving part, with their bounds.
    near_edges: Vec<(usize, Aabb)>,
    contacts: Vec<Contact>,
}

impl<'s> Classifier<'s> {
    /// `delta`: the contact tolerance δ (m), for gaps and for how far outside a face's polygon a
    /// vertex still touches it (docs/design.md §4).
    pub fn new(scene: &'s Scene, delta: f64) -> Self {
        Self::within(scene, delta, delta)
    }

    /// Contacts with gaps up to `reach` (m) whose vertex lies over its face grown by only `grow`
    /// (m, at most `reach`): the simulator's candidates, which must not support a vertex that
    /// has slid off a face's edge.
    pub fn within(scene: &'s Scene, reach: f64, grow: f64) -> Self {
        Classifier {
            scene,
            delta: reach,
            grow: grow.min(reach),
            moving_world: Vec::with_capacity(scene.moving.shape.vertices.len()),
            near: Vec::new(),
            near_edges: Vec::new(),
            contacts: Vec::with_capacity(2 * super::MAX_CONTACTS),
        }
    }

    /// Every elementary contact of the moving part at `pose` with every fixed piece, in the order
    /// pieces, then fixed-face/moving-vertex, moving-face/fixed-vertex and edge/edge pairs.
    /// More than [`super::MAX_CONTACTS`] entries is an overflow for the caller to count.
    pub fn classify(&mut self, pose: &Pose) -> &[Contact] {
        let (delta, grow) = (self.delta, self.grow);
        let moving = &self.scene.moving.shape;
        self.contacts.clear();
        self.moving_world.clear();
        self.moving_world
            .extend(moving.vertices.iter().map(|v| pose * v));
        let bounds = Aabb::from_points(&self.moving_world);
        // Culling below is exact: a vertex within δ of a plane and over its face grown by δ lies
        // within 2δ of the face's part's bounds; segments within δ have bounds within δ.
        let reach = 2.0 * delta;
        for (pi, piece) in self.scene.pieces.iter().enumerate() {
            // 2δ, not δ: a fixed corner within δ of two of the moving part's face planes is up
            // to √2 δ from its bounds (a cull at δ made states depend on the frame).
            if !bounds.overlaps(&piece.aabb, reach) {
                continue;
            }
            let fixed = &piece.world;
            self.near.clear();
            self.near.extend(
                (0..self.moving_world.len())
                    .filter(|&v| piece.aabb.contains(&self.moving_world[v], reach)),
            );
            let (center, half) = (
                Pt3::from((bounds.min.coords + bounds.max.coords) / 2.0),
                (bounds.max - bounds.min) / 2.0,
            );
            for (fi, face) in fixed.faces.iter().enumerate() {
                // A plane farther than δ from every point of the moving bounds touches no vertex.
                if face.plane_distance(&center).abs() > face.normal.abs().dot(&half) + delta {
                    continue;
                }
                for &vi in &self.near {
                    let v = &self.moving_world[vi];
                    let gap = face.plane_distance(v);
                    if gap.abs() <= delta && face.covers(v, grow) {
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::FixedFaceMovingVertex, pi, fi, vi),
                            point: *v,
                            normal: face.normal,
                            gap,
                        });
                    }
                }
            }
            for (ui, u) in fixed.vertices.iter().enumerate() {
                if !bounds.contains(u, reach) {
                    continue;
                }
                let ul = pose.inverse_transform_point(u);
                for (gi, face) in moving.faces.iter().enumerate() {
                    let gap = face.plane_distance(&ul);
                    if gap.abs() <= delta && face.covers(&ul, grow) {
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::MovingFaceFixedVertex, pi, ui, gi),
                            point: *u,
                            normal: -(pose.rotation * face.normal),
                            gap,
                        });
                    }
                }
            }
            self.near_edges.clear();
            self.near_edges
                .extend(fixed.edges.iter().enumerate().filter_map(|(fj, e)| {
                    let b = Aabb::from_points([
                        &fixed.vertices[e.vertices[0]],
                        &fixed.vertices[e.vertices[1]],
                    ]);
                    b.overlaps(&bounds, delta).then_some((fj, b))
                }));
            if self.near_edges.is_empty() {
                continue;
            }
            for (ei, edge) in moving.edges.iter().enumerate() {
                let [a, b] = edge.vertices;
                let (p1, q1) = (self.moving_world[a], self.moving_world[b]);
                let moving_box = Aabb::from_points([&p1, &q1]);
                if !moving_box.overlaps(&piece.aabb, delta) {
                    continue;
                }
                for &(fj, ref fixed_box) in &self.near_edges {
                    if !moving_box.overlaps(fixed_box, delta) {
                        continue;
                    }
                    let fedge = &fixed.edges[fj];
                    let (p2, q2) = (
                        fixed.vertices[fedge.vertices[0]],
                        fixed.vertices[fedge.vertices[1]],
                    );
                    if let Some((point, normal, gap)) = edge_edge(p1, q1, p2, q2, delta) {
                        let [fa, fb] = fedge.faces.map(|f| fixed.faces[f].normal);
                        let [ma, mb] = edge.faces.map(|f| pose.rotation * moving.faces[f].normal);
                        let (n, gap) =
                            edge_edge_normal(&normal, gap, [fa, fb], [ma, mb], &point, fixed);
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::EdgeEdge, pi, fj, ei),
                            point,
                            normal: n,
                            gap,
                        });
                    }
                }
            }
        }
        &self.contacts
    }
}

/// The unit normal nearest `n` in an edge's normal cone, the arc from `a` to `b` (the normals of
/// the edge's faces; `n` perpendicular to the edge): `n` itself when `n = αa + βb` with
/// `α, β ≥ 0`, else the nearer face normal.
pub(super) fn clamp_to_normal_cone(n: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let ab = a.cross(b);
    let alpha = n.cross(b).dot(&ab);
    let beta = a.cross(n).dot(&ab);
    if alpha >= 0.0 && beta >= 0.0 {
        *n
    } else if n.dot(a) >= n.dot(b) {
        *a
    } else {
        *b
    }
}

/// Below this `|n̂ · b̂|` (the line–line normal against the edges' outward bisector) an `EE`
/// contact's orientation is ambiguous: two nearly parallel edges, one lying across the other.
const AMBIGUOUS_ORIENTATION: f64 = 0.1;

/// The normal and gap of an `EE` contact from the line–line normal `normal` (unoriented) and the
/// lines' separation `gap` along it, the fixed edge's face normals `fixed_faces` and the moving
/// edge's (world): the line–line normal turned away from the fixed piece and clamped to the fixed
/// edge's normal cone, the gap projected on it. Where the orientation is ambiguous (nearly
/// parallel edges, the line–line normal nearly perpendicular to both edges' bisectors, as a peg's
/// bottom edge lying across a hole's rim), the sign of the line–line normal flips with a
/// nanometre of motion, and with it the contact's side: there the contact pushes along the fixed
/// edge's bisector, its gap the closest points' separation along it, taken as ≥ 0 (the vertex
/// contacts at the edges' ends bound the penetration).
pub(super) fn edge_edge_normal(
    normal: &Vec3,
    gap: f64,
    fixed_faces: [Vec3; 2],
    moving_faces: [Vec3; 2],
    point: &Pt3,
    fixed: &Polyhedron,
) -> (Vec3, f64) {
    let [fa, fb] = fixed_faces;
    let [ma, mb] = moving_faces;
    let outward = fa + fb - ma - mb;
    if outward.norm() > 1e-9 && normal.dot(&outward).abs() < AMBIGUOUS_ORIENTATION * outward.norm()
    {
        let bisector = (fa + fb).try_normalize(1e-12).unwrap_or(fa);
        return (bisector, (gap * normal.dot(&bisector)).abs());
    }
    let s = oriented_sign(normal, &outward, point, fixed);
    // The line–line normal of two edges that cross in a face–face contact's boundary, or of
    // nearly parallel edges, can leave the fixed edge's normal cone; the contact pushes along the
    // cone's nearest normal.
    let n = clamp_to_normal_cone(&(normal * s), &fa, &fb);
    (n, gap * s * n.dot(&(normal * s)))
}

/// `+1` or `−1`: the sign that turns `normal` away from the fixed piece's interior, judged by
/// `outward`, the fixed edge's outward direction less the moving edge's (the sums of their faces'
/// normals), else by the fixed piece's centroid. The moving edge's share keeps the sign when the
/// line–line normal is nearly perpendicular to the fixed edge's bisector (a peg's bottom edge
/// across a hole's rim at a small tilt), where the fixed edge's alone flips with a nanometre of
/// motion and a contact's gap with it.
pub(super) fn oriented_sign(normal: &Vec3, outward: &Vec3, point: &Pt3, fixed: &Polyhedron) -> f64 {
    let by_faces = normal.dot(outward);
    let score = if by_faces.abs() > 1e-9 {
        by_faces
    } else {
        normal.dot(&(point - fixed.centroid()))
    };
    if score < 0.0 { -1.0 } else { 1.0 }
}

/// The `EE` rule for segments `p1q1` (moving) and `p2q2` (fixed): not parallel, closest points
/// within `delta` of each other and farther than `delta` from every end. Returns the midpoint of
/// the closest points, the unit normal `ê₁ × ê₂` (unoriented) and the gap along it (moving minus
/// fixed closest point).
fn edge_edge(p1: Pt3, q1: Pt3, p2: Pt3, q2: Pt3, delta: f64) -> Option<(Pt3, Vec3, f64)> {
    let (d1, d2) = (q1 - p1, q2 - p2);
    let (l1, l2) = (d1.norm(), d2.norm());
    let cross = d1.cross(&d2);
    let sin = cross.norm() / (l1 * l2);
    if sin <= PARALLEL_EDGES {
        return None;
    }
    let n = cross / (sin * l1 * l2);
    // Closest points of the two lines from cross products, not from `a·e − b²`, which loses
    // precision as sin² for nearly parallel edges (the WGSL twin runs in f32).
    let w = p2 - p1;
    let nn = cross.norm_squared();
    let s = w.cross(&d2).dot(&cross) / nn;
    let t = w.cross(&d1).dot(&cross) / nn;
    let interior = |u: f64, len: f64| u * len > delta && (1.0 - u) * len > delta;
    if !interior(s, l1) || !interior(t, l2) {
        return None;
    }
    // The lines' separation along n: moving minus fixed closest point.
    let gap = -w.dot(&n);
    if gap.abs() > delta {
        return None;
    }
    let (c1, c2) = (p1 + d1 * s, p2 + d2 * t);
    Some((Pt3::from((c1.coords + c2.coords) / 2.0), n, gap))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_at_their_midpoints() {
        let (point, n, gap) = edge_edge(
            Pt3::new(-1.0, 0.0, 0.001),
            Pt3::new(1.0, 0.0, 0.001),
            Pt3::new(0.0, -1.0, 0.0),
            Pt3::new(0.0, 1.0, 0.0),
            0.01,
        )
        .unwrap();
        assert!((point - Pt3::new(0.0, 0.0, 0.0005)).norm() < 1e-12);
        assert!((n.z.abs() - 1.0).abs() < 1e-12);
        assert!((gap.abs() - 0.001).abs() < 1e-12);
    }

    #[test]
    fn normals_outside_an_edge_cone_go_to_the_nearer_face_normal() {
        // The edge along x between faces +z and +y: its cone is the quarter arc from +z to +y.
        let (a, b) = (Vec3::z(), Vec3::y());
        let inside = Vec3::new(0.0, 0.6, 0.8);
        assert_eq!(clamp_to_normal_cone(&inside, &a, &b), inside);
        let past_z = Vec3::new(0.0, -0.1, 1.0).normalize();
        assert_eq!(clamp_to_normal_cone(&past_z, &a, &b), a);
        let past_y = Vec3::new(0.0, 1.0, -0.3).normalize();
        assert_eq!(clamp_to_normal_cone(&past_y, &a, &b), b);
    }

    #[test]
    fn closest_points_near_an_end_are_not_edge_edge() {
        let hit = edge_edge(
            Pt3::new(-1.0, 0.0, 0.0),
            Pt3::new(1.0, 0.0, 0.0),
            Pt3::new(0.0, 0.005, 0.0),
            Pt3::new(0.0, 1.0, 0.0),
            0.01,
        );
        assert!(hit.is_none());
    }

    #[test]
    fn nearly_parallel_edges_across_each_other_keep_their_side() {
        // A peg's bottom edge (faces −x, −z, tilted 0.01 rad about z) lying across a wall's top
        // inner edge (faces +x, +z), both along y: the line–line normal is nearly perpendicular
        // to both bisectors, and its sign flips with a nanometre of motion. The contact must not:
        // it pushes along the wall edge's bisector with a gap ≥ 0, whichever sign it was given.
        let fixed = crate::geometry::box_polyhedron([0.01, 0.08, 0.02]).unwrap();
        let (fa, fb) = (Vec3::x(), Vec3::z());
        let tilt = 0.01f64;
        let (ma, mb) = (
            -Vec3::new(tilt.cos(), tilt.sin(), 0.0),
            Vec3::new(0.0, 0.0, -1.0),
        );
        let normal = Vec3::new(0.7037, 0.0, -0.7105).normalize();
        let point = Pt3::new(0.005, 0.0, 0.01);
        let a = edge_edge_normal(&normal, 1.3e-4, [fa, fb], [ma, mb], &point, &fixed);
        let b = edge_edge_normal(&-normal, -1.3e-4, [fa, fb], [ma, mb], &point, &fixed);
        let c = edge_edge_normal(&normal, -1.3e-4, [fa, fb], [ma, mb], &point, &fixed);
        assert_eq!(a, b);
        assert!(
            (a.0 - Vec3::new(1.0, 0.0, 1.0).normalize()).norm() < 1e-12,
            "{a:?}"
        );
        assert!(a.1 >= 0.0 && a.1 < 1e-5 && c.1 >= 0.0, "{a:?} {c:?}");
        // A clear crossing (normal along the bisector) keeps its line–line normal and gap.
        let clear = Vec3::new(1.0, 0.0, 1.0).normalize();
        let d = edge_edge_normal(&-clear, -2e-4, [fa, fb], [ma, mb], &point, &fixed);
        assert!(
            (d.0 - clear).norm() < 1e-12 && (d.1 - 2e-4).abs() < 1e-12,
            "{d:?}"
        );
    }
}
