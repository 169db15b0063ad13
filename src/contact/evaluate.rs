//! The geometry of one elementary contact at any pose, touching or not.
//!
//! docs/design.md §7 evaluates the `h` vectors of a transition at the source state's representative pose,
//! where the contacts to be acquired do not touch yet: "for not-yet-touching features at their
//! closest points". [`evaluate`] gives a [`Contact`] with the conventions of `classify.rs` (its
//! twin; `tests/evaluate.rs` checks that they agree on every classified contact):
//! - the normal points from the fixed part toward the moving part;
//! - `SV`: the point is the vertex, the normal the face's (outward for a fixed face, inward for a
//!   moving face), the gap the vertex's signed distance to the face's plane — whether or not the
//!   vertex projects inside the face;
//! - `EE`: the point is the midpoint of the closest points of the two *segments* (clamped to the
//!   segments when the lines' closest points fall outside), the normal `±(ê₁ × ê₂)` turned away
//!   from the fixed piece as `classify.rs` turns it (along the fixed edge's bisector where that
//!   turn is ambiguous), the gap measured along it.
//!   For (near-)parallel edges, where `ê₁ × ê₂` vanishes, the normal is the direction from the
//!   fixed closest point to the moving one, or — when they coincide — the fixed edge's outward
//!   direction (the sum of its faces' normals). When the closest points are clamped, the gap
//!   along `±(ê₁ × ê₂)` is not the separation (only `h`, from point and normal, is used).

use super::classify::{Contact, edge_edge_normal};
use super::id::{ContactId, ContactKind};
use crate::geometry::Scene;
use crate::math::{Pose, Pt3};

/// `|ê₁ × ê₂|` below which two edges count as parallel here: the cross product no longer gives
/// a trustworthy direction. (Much smaller than [`super::PARALLEL_EDGES`], which decides whether
/// an `EE` *contact* exists.)
const DEGENERATE_CROSS: f64 = 1e-9;

/// Elementary contact `id` of `scene` with the moving part at `pose`. A principal contact of
/// several points stands as its elementary contacts first ([`super::elementary_of`]).
pub fn evaluate(scene: &Scene, id: ContactId, pose: &Pose) -> Contact {
    debug_assert!(id.is_elementary(), "evaluate takes elementary contacts");
    let moving = &scene.moving.shape;
    let fixed = &scene.pieces[id.piece()].world;
    let (fixed_index, moving_index) = (id.fixed_feature().index, id.moving_feature().index);
    match id.kind() {
        ContactKind::FixedFaceMovingVertex => {
            let face = &fixed.faces[fixed_index];
            let v = pose * moving.vertices[moving_index];
            Contact {
                id,
                point: v,
                normal: face.normal,
                gap: face.plane_distance(&v),
            }
        }
        ContactKind::MovingFaceFixedVertex => {
            let face = &moving.faces[moving_index];
            let u = fixed.vertices[fixed_index];
            Contact {
                id,
                point: u,
                normal: -(pose.rotation * face.normal),
                gap: face.plane_distance(&pose.inverse_transform_point(&u)),
            }
        }
        ContactKind::Lifted => {
            unreachable!("evaluate takes elementary contacts; a lifted one stands as them first")
        }
        ContactKind::EdgeEdge => {
            let [a, b] = moving.edges[moving_index].vertices;
            let fedge = &fixed.edges[fixed_index];
            let [c, d] = fedge.vertices;
            let (p1, q1) = (pose * moving.vertices[a], pose * moving.vertices[b]);
            let (p2, q2) = (fixed.vertices[c], fixed.vertices[d]);
            let (c1, c2) = closest_points(p1, q1, p2, q2);
            let point = Pt3::from((c1.coords + c2.coords) / 2.0);
            let outward = fixed.faces[fedge.faces[0]].normal + fixed.faces[fedge.faces[1]].normal;
            let (d1, d2) = (q1 - p1, q2 - p2);
            let cross = d1.cross(&d2);
            let between = c1 - c2;
            let (normal, gap) = if cross.norm() > DEGENERATE_CROSS * d1.norm() * d2.norm() {
                let raw = cross.normalize();
                let fixed_faces = fedge.faces.map(|f| fixed.faces[f].normal);
                let moving_faces = moving.edges[moving_index]
                    .faces
                    .map(|f| pose.rotation * moving.faces[f].normal);
                edge_edge_normal(
                    &raw,
                    raw.dot(&between),
                    fixed_faces,
                    moving_faces,
                    &point,
                    fixed,
                )
            } else if between.norm() > 1e-12 {
                // From the fixed closest point to the moving one: already oriented.
                (between.normalize(), between.norm())
            } else {
                let n = outward.normalize();
                (n, n.dot(&between))
            };
            Contact {
                id,
                point,
                normal,
                gap,
            }
        }
    }
}

/// The closest points of segments `p1q1` and `p2q2` (Ericson, *Real-Time Collision Detection*,
/// §5.1.9): the lines' closest points, clamped to the segments. Segments have nonzero length
/// (polyhedra are validated at load).
pub(crate) fn closest_points(p1: Pt3, q1: Pt3, p2: Pt3, q2: Pt3) -> (Pt3, Pt3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    // Interior closest points from cross products, exactly as the classifier computes them
    // (stable for nearly parallel edges).
    let cross = d1.cross(&d2);
    let nn = cross.norm_squared();
    if nn > 0.0 {
        let w = p2 - p1;
        let (s, t) = (w.cross(&d2).dot(&cross) / nn, w.cross(&d1).dot(&cross) / nn);
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            return (p1 + d1 * s, p2 + d2 * t);
        }
    }
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (b, c) = (d1.dot(&d2), d1.dot(&r));
    let denom = a * e - b * b;
    let mut s = if denom > 1e-18 * a * e {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_where_the_lines_do() {
        let (c1, c2) = closest_points(
            Pt3::new(-1.0, 0.0, 0.1),
            Pt3::new(1.0, 0.0, 0.1),
            Pt3::new(0.3, -1.0, 0.0),
            Pt3::new(0.3, 1.0, 0.0),
        );
        assert!((c1 - Pt3::new(0.3, 0.0, 0.1)).norm() < 1e-15);
        assert!((c2 - Pt3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn closest_points_beyond_an_end_are_clamped() {
        // The lines meet at x = 2, beyond the first segment's end at x = 1.
        let (c1, c2) = closest_points(
            Pt3::new(-1.0, 0.0, 0.0),
            Pt3::new(1.0, 0.0, 0.0),
            Pt3::new(2.0, -1.0, 0.5),
            Pt3::new(2.0, 1.0, 0.5),
        );
        assert!((c1 - Pt3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
        assert!((c2 - Pt3::new(2.0, 0.0, 0.5)).norm() < 1e-15);
    }

    #[test]
    fn parallel_segments_give_a_point_on_each() {
        let (c1, c2) = closest_points(
            Pt3::new(0.0, 0.0, 1.0),
            Pt3::new(1.0, 0.0, 1.0),
            Pt3::new(0.5, 0.0, 0.0),
            Pt3::new(2.0, 0.0, 0.0),
        );
        assert!(((c1 - c2).norm() - 1.0).abs() < 1e-15);
    }
}
