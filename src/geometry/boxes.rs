//! Boxes, labelled by the signs of the local coordinates at their extremes (docs/design.md §3):
//! face `+z`, edge `-y+z` (parallel to x at y = −, z = +), vertex `+x-y-z`.

use super::polyhedron::{GeometryError, Polyhedron};
use crate::math::{Pt3, Vec3};

const AXES: [char; 3] = ['x', 'y', 'z'];

fn sign(positive: bool) -> char {
    if positive { '+' } else { '-' }
}

/// Vertex `i` has coordinate `k` at `+half[k]` when bit `k` of `i` is set.
fn vertex_label(i: usize) -> String {
    (0..3)
        .flat_map(|k| [sign(i >> k & 1 == 1), AXES[k]])
        .collect()
}

/// A box of full side lengths `size` (m), centred on the local origin, axes along the local axes.
pub fn box_polyhedron(size: [f64; 3]) -> Result<Polyhedron, GeometryError> {
    let half = Vec3::from(size) / 2.0;
    let vertices: Vec<Pt3> = (0..8)
        .map(|i| {
            Pt3::from(Vec3::from_fn(|k, _| {
                if i >> k & 1 == 1 { half[k] } else { -half[k] }
            }))
        })
        .collect();
    let mut loops = Vec::new();
    let mut face_labels = Vec::new();
    for (k, axis) in AXES.iter().enumerate() {
        for positive in [true, false] {
            let (u, w) = ((k + 1) % 3, (k + 2) % 3);
            let bit = |axis: usize, on: bool| if on { 1 << axis } else { 0 };
            let base = bit(k, positive);
            // Around the face in the (u, w) plane: (−,−), (+,−), (+,+), (−,+) is counter-clockwise
            // about +k because (u, w, k) is right-handed; reverse it for the −k face.
            let mut l: Vec<usize> = [(false, false), (true, false), (true, true), (false, true)]
                .iter()
                .map(|&(a, b)| base | bit(u, a) | bit(w, b))
                .collect();
            if !positive {
                l.reverse();
            }
            loops.push(l);
            face_labels.push(format!("{}{axis}", sign(positive)));
        }
    }
    let edge_label = |[a, b]: [usize; 2]| -> String {
        (0..3)
            .filter(|&k| (a >> k & 1) == (b >> k & 1))
            .flat_map(|k| [sign(a >> k & 1 == 1), AXES[k]])
            .collect()
    };
    Polyhedron::from_faces(
        vertices,
        loops,
        (0..8).map(vertex_label).collect(),
        face_labels,
        edge_label,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Feature, FeatureKind};

    #[test]
    fn a_box_has_8_vertices_12_edges_6_faces_with_outward_normals() {
        let b = box_polyhedron([1.0, 2.0, 3.0]).unwrap();
        assert_eq!((b.vertices.len(), b.edges.len(), b.faces.len()), (8, 12, 6));
        for (f, l) in b.faces.iter().zip(&b.face_labels) {
            let axis = AXES.iter().position(|&c| l.ends_with(c)).unwrap();
            let s = if l.starts_with('+') { 1.0 } else { -1.0 };
            assert!((f.normal[axis] - s).abs() < 1e-12, "{l}: {:?}", f.normal);
        }
    }

    #[test]
    fn labels_follow_the_design() {
        let b = box_polyhedron([1.0, 1.0, 1.0]).unwrap();
        let v = b.find("+x-y-z").unwrap();
        assert_eq!(v.kind, FeatureKind::Vertex);
        assert_eq!(b.vertices[v.index], Pt3::new(0.5, -0.5, -0.5));
        let e = b.find("-y+z").unwrap();
        assert_eq!(e.kind, FeatureKind::Edge);
        for &i in &b.edges[e.index].vertices {
            assert_eq!((b.vertices[i].y, b.vertices[i].z), (-0.5, 0.5));
        }
        let f = b.find("+z").unwrap();
        assert_eq!(
            f,
            Feature {
                kind: FeatureKind::Face,
                index: 4
            }
        );
        assert!(b.find("+q").is_none());
    }

    #[test]
    fn degenerate_sizes_are_rejected() {
        assert_eq!(
            box_polyhedron([1.0, 0.0, 1.0]),
            Err(GeometryError::DegenerateFace(0))
        );
    }
}
