//! Classification of a pose into elementary contacts by the rules of DESIGN §4.

use super::id::{ContactId, ContactKind};
use crate::geometry::{Aabb, Polyhedron, Scene};
use crate::math::{Pose, Pt3, Vec3};
use nalgebra::Vector6;

/// Edges closer to parallel than this (`|ê₁ × ê₂|`) make no `EE` contact.
pub const PARALLEL_EDGES: f64 = 1e-3;

/// One elementary contact at a pose, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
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
    moving_world: Vec<Pt3>,
    fixed_local: Vec<Pt3>,
    contacts: Vec<Contact>,
}

impl<'s> Classifier<'s> {
    /// `delta`: the contact tolerance δ (m).
    pub fn new(scene: &'s Scene, delta: f64) -> Self {
        Classifier {
            scene,
            delta,
            moving_world: Vec::with_capacity(scene.moving.shape.vertices.len()),
            fixed_local: Vec::new(),
            contacts: Vec::with_capacity(2 * super::MAX_CONTACTS),
        }
    }

    /// Every elementary contact of the moving part at `pose` with every fixed piece, in the order
    /// pieces, then fixed-face/moving-vertex, moving-face/fixed-vertex and edge/edge pairs.
    /// More than [`super::MAX_CONTACTS`] entries is an overflow for the caller to count.
    pub fn classify(&mut self, pose: &Pose) -> &[Contact] {
        let delta = self.delta;
        let moving = &self.scene.moving.shape;
        self.contacts.clear();
        self.moving_world.clear();
        self.moving_world
            .extend(moving.vertices.iter().map(|v| pose * v));
        let bounds = Aabb::from_points(&self.moving_world);
        for (pi, piece) in self.scene.pieces.iter().enumerate() {
            if !bounds.overlaps(&piece.aabb, delta) {
                continue;
            }
            let fixed = &piece.world;
            for (fi, face) in fixed.faces.iter().enumerate() {
                for (vi, v) in self.moving_world.iter().enumerate() {
                    let gap = face.plane_distance(v);
                    if gap.abs() <= delta && face.covers(v, delta) {
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::FixedFaceMovingVertex, pi, fi, vi),
                            point: *v,
                            normal: face.normal,
                            gap,
                        });
                    }
                }
            }
            self.fixed_local.clear();
            self.fixed_local.extend(
                fixed
                    .vertices
                    .iter()
                    .map(|u| pose.inverse_transform_point(u)),
            );
            for (gi, face) in moving.faces.iter().enumerate() {
                for (ui, u) in self.fixed_local.iter().enumerate() {
                    let gap = face.plane_distance(u);
                    if gap.abs() <= delta && face.covers(u, delta) {
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::MovingFaceFixedVertex, pi, ui, gi),
                            point: fixed.vertices[ui],
                            normal: -(pose.rotation * face.normal),
                            gap,
                        });
                    }
                }
            }
            for (ei, edge) in moving.edges.iter().enumerate() {
                let [a, b] = edge.vertices;
                let (p1, q1) = (self.moving_world[a], self.moving_world[b]);
                for (fj, fedge) in fixed.edges.iter().enumerate() {
                    let [c, d] = fedge.vertices;
                    if let Some((point, normal, gap)) =
                        edge_edge(p1, q1, fixed.vertices[c], fixed.vertices[d], delta)
                    {
                        let outward =
                            fixed.faces[fedge.faces[0]].normal + fixed.faces[fedge.faces[1]].normal;
                        let s = oriented_sign(&normal, &outward, &point, fixed);
                        self.contacts.push(Contact {
                            id: ContactId::new(ContactKind::EdgeEdge, pi, fj, ei),
                            point,
                            normal: normal * s,
                            gap: gap * s,
                        });
                    }
                }
            }
        }
        &self.contacts
    }
}

/// `+1` or `−1`: the sign that turns `normal` away from the fixed piece's interior, judged by the
/// fixed edge's outward direction (the sum of its faces' normals), else by the centroid.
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
    // Closest points of the two lines; inside both segments they are the segments' closest points.
    let r = p1 - p2;
    let (a, b, e) = (d1.dot(&d1), d1.dot(&d2), d2.dot(&d2));
    let (c, f) = (d1.dot(&r), d2.dot(&r));
    let denom = a * e - b * b;
    let s = (b * f - c * e) / denom;
    let t = (a * f - b * c) / denom;
    let interior = |u: f64, len: f64| u * len > delta && (1.0 - u) * len > delta;
    if !interior(s, l1) || !interior(t, l2) {
        return None;
    }
    let (c1, c2) = (p1 + d1 * s, p2 + d2 * t);
    if (c1 - c2).norm() > delta {
        return None;
    }
    Some((
        Pt3::from((c1.coords + c2.coords) / 2.0),
        n,
        n.dot(&(c1 - c2)),
    ))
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
}
