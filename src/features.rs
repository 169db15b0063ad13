//! The boundary features of a task's parts, by the labels that contacts name them with
//! (docs/design.md §3): `comply features TASK`, Python's `task.features()`.
//!
//! A contact state lists principal contacts as `part:feature` pairs — `block:+z / peg:-z`, the
//! peg's bottom face flat on the block's top — and a goal is written in the same labels, so a user writing `[goal] contacts` needs to know
//! which label is where. [`features`] lists every vertex, edge and face of the moving part and
//! of every convex piece of the fixed parts, with where it is.

use crate::geometry::{Feature, FeatureKind, Polyhedron, Primitive, box_polyhedron};
use crate::math::{Pose, Pt3, Vec3};
use crate::task::Task;
use serde::Serialize;

/// One vertex, edge or face of a part, as contacts name it.
///
/// Coordinates are metres. `centroid` and `normal` are in the frame the part's shape is written
/// in: the moving part's local frame (its origin the reference point of twists and wrenches); a
/// fixed part's frame (its `pose`) for a part with a `shape`, hull pieces included; a piece's own
/// frame (the part's `pose` composed with the piece's) for a part listed as `pieces`. The
/// `world_` fields place the same feature in the world at the task's nominal poses (the moving
/// part at `moving.pose`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryFeature {
    /// The full label `part:feature` contacts use, e.g. `hole.floor:+z`.
    pub label: String,
    /// The part or piece: `peg`, `block`, `hole.floor`, `bracket.hull0`.
    pub part: String,
    /// The feature within it: `+z`, `-y+z`, `+x-y-z` on a box; `f3`, `e12`, `v7` on a mesh.
    pub feature: String,
    /// `vertex`, `edge`, `face` or `curved` (a curved surface, `c<i>`; docs/design.md §3). The
    /// facets, edges and vertices that make up a curved surface or an edge chain are not listed.
    pub kind: &'static str,
    /// Whether the part is the moving one (otherwise a fixed piece).
    pub moving: bool,
    /// The mean of the feature's corners (m), in the part's frame: the vertex itself, an edge's
    /// midpoint, the mean of a face's corners; for a face of a fixed surface (a planar region of
    /// a non-convex mesh, which may have few corners or none) the area-weighted centroid of its
    /// triangles.
    pub centroid: [f64; 3],
    /// A face's outward unit normal, in the part's frame; `None` for edges and vertices, whose
    /// normals span a cone.
    pub normal: Option<[f64; 3]>,
    /// The largest distance between two of the feature's corners (m): 0 for a vertex, an edge's
    /// length, a face's diameter (a surface's face: over its triangles' corners).
    pub size: f64,
    /// `centroid` in the world frame at the nominal pose (m).
    pub world_centroid: [f64; 3],
    /// `normal` in the world frame at the nominal pose.
    pub world_normal: Option<[f64; 3]>,
}

/// Every boundary feature of the task's parts: the moving part first, then the fixed pieces in
/// the task's order; within a part its faces, edges, then vertices, each in the order of its
/// polyhedron (box faces `+x, -x, +y, -y, +z, -z`).
///
/// ```
/// let task = comply::Task::load("tasks/block_tracking.toml")?;
/// let features = comply::features(&task);
/// let top = features.iter().find(|f| f.label == "block:+z").expect("the block's top face");
/// assert_eq!(top.normal, Some([0.0, 0.0, 1.0]));
/// # Ok::<(), comply::Error>(())
/// ```
pub fn features(task: &Task) -> Vec<BoundaryFeature> {
    let scene = &task.scene;
    let mut out = Vec::new();
    let moving = &scene.moving;
    list(&mut out, &moving.name, true, &moving.shape, &moving.pose);
    for piece in &scene.pieces {
        let local = local_polyhedron(&piece.primitive, &piece.world, &piece.pose);
        list(&mut out, &piece.label, false, &local, &piece.pose);
    }
    out
}

/// A fixed piece in its own frame: a box rebuilt from its size, a convex mesh's world polyhedron
/// moved back by the pose with the mesh's own corners (exact, not round-tripped through it).
fn local_polyhedron(primitive: &Primitive, world: &Polyhedron, pose: &Pose) -> Polyhedron {
    match primitive {
        // A loaded task's box always makes a polyhedron; were it not to, its world polyhedron
        // moved back serves (exact up to round-off).
        Primitive::Box(size) => {
            box_polyhedron(*size).unwrap_or_else(|_| world.transformed(&pose.inverse()))
        }
        Primitive::Surface(_) => world.transformed(&pose.inverse()),
        Primitive::Convex(mesh) => {
            let mut local = world.transformed(&pose.inverse());
            if mesh.vertices.len() == local.vertices.len() {
                local.vertices.clone_from(&mesh.vertices);
            }
            local
        }
    }
}

/// Appends the features of `shape` (in its part's frame, placed in the world by `pose`).
fn list(out: &mut Vec<BoundaryFeature>, part: &str, moving: bool, shape: &Polyhedron, pose: &Pose) {
    let mut push =
        |kind: FeatureKind, label: &str, points: Vec<Pt3>, centroid: Pt3, normal: Option<Vec3>| {
            let size = points
                .iter()
                .flat_map(|a| points.iter().map(move |b| (a - b).norm()))
                .fold(0.0, f64::max);
            out.push(BoundaryFeature {
                label: format!("{part}:{label}"),
                part: part.to_string(),
                feature: label.to_string(),
                kind: kind_name(kind),
                moving,
                centroid: centroid.coords.into(),
                normal: normal.map(Into::into),
                size,
                world_centroid: (pose * centroid).coords.into(),
                world_normal: normal.map(|n| (pose.rotation * n).into()),
            });
        };
    let corners =
        |list: &[usize]| -> Vec<Pt3> { list.iter().map(|&v| shape.vertices[v]).collect() };
    let own = |kind, index| {
        let f = Feature { kind, index };
        shape.lift(f) == f
    };
    for (i, (face, label)) in shape.faces.iter().zip(&shape.face_labels).enumerate() {
        if !own(FeatureKind::Face, i) {
            continue;
        }
        // A surface's region: its triangles' points and area-weighted centroid (its corners may
        // be few or none, as on a hole's floor).
        let (points, centroid) = if face.cells.is_empty() {
            let points = corners(&face.vertices);
            let c = mean(&points);
            (points, c)
        } else {
            let (mut sum, mut area) = (Vec3::zeros(), 0.0);
            for [a, b, c] in &face.cells {
                let w = (b - a).cross(&(c - a)).norm();
                sum += (a.coords + b.coords + c.coords) * (w / 3.0);
                area += w;
            }
            let mut points: Vec<Pt3> = face.cells.iter().flatten().copied().collect();
            points.sort_by(|a, b| {
                a.coords
                    .as_slice()
                    .partial_cmp(b.coords.as_slice())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            points.dedup();
            (points, Pt3::from(sum / area))
        };
        push(
            FeatureKind::Face,
            label,
            points,
            centroid,
            Some(face.normal),
        );
    }
    for index in 0..shape.curved.surfaces.len() {
        let feature = Feature {
            kind: FeatureKind::Curved,
            index,
        };
        let points = corners(&shape.feature_vertices(feature));
        let c = mean(&points);
        push(FeatureKind::Curved, &shape.label(feature), points, c, None);
    }
    for (i, (edge, label)) in shape.edges.iter().zip(&shape.edge_labels).enumerate() {
        if !own(FeatureKind::Edge, i) {
            continue;
        }
        let points = corners(&edge.vertices);
        let c = mean(&points);
        push(FeatureKind::Edge, label, points, c, None);
    }
    for c in 0..shape.curved.chains.len() {
        let feature = Feature {
            kind: FeatureKind::Edge,
            index: shape.edges.len() + c,
        };
        let points = corners(&shape.feature_vertices(feature));
        let centre = mean(&points);
        push(
            FeatureKind::Edge,
            &shape.label(feature),
            points,
            centre,
            None,
        );
    }
    for (v, label) in shape.vertex_labels.iter().enumerate() {
        if !own(FeatureKind::Vertex, v) {
            continue;
        }
        let points = corners(&[v]);
        push(FeatureKind::Vertex, label, points, shape.vertices[v], None);
    }
}

fn mean(points: &[Pt3]) -> Pt3 {
    Pt3::from(points.iter().map(|p| p.coords).sum::<Vec3>() / points.len() as f64)
}

fn kind_name(kind: FeatureKind) -> &'static str {
    match kind {
        FeatureKind::Vertex => "vertex",
        FeatureKind::Edge => "edge",
        FeatureKind::Face => "face",
        FeatureKind::Curved => "curved",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(name: &str) -> Task {
        Task::load(format!("tasks/{name}.toml")).expect("a shipped task loads")
    }

    #[test]
    fn every_label_resolves_in_the_scene_to_a_feature_of_its_kind() {
        for name in ["block_tracking", "peg_in_hole", "mesh_block_tracking"] {
            let task = task(name);
            let list = features(&task);
            let mut labels: Vec<&str> = list.iter().map(|f| f.label.as_str()).collect();
            labels.sort_unstable();
            labels.dedup();
            assert_eq!(labels.len(), list.len(), "{name}: labels are distinct");
            for f in &list {
                let r = task
                    .scene
                    .resolve(&f.label)
                    .expect("a listed label resolves");
                assert_eq!(kind_name(r.feature.kind), f.kind, "{}", f.label);
                assert_eq!(r.side == crate::geometry::Side::Moving, f.moving);
            }
            let expected: usize = std::iter::once(&task.scene.moving.shape)
                .chain(task.scene.pieces.iter().map(|p| &p.world))
                .map(|p| p.vertices.len() + p.edges.len() + p.faces.len())
                .sum();
            assert_eq!(list.len(), expected, "{name}: every feature is listed");
        }
    }

    #[test]
    fn positions_are_in_the_part_frame_and_in_the_world() {
        let task = task("peg_in_hole");
        let list = features(&task);
        let get = |l: &str| list.iter().find(|f| f.label == l).unwrap();
        // The floor is a 80 × 80 × 10 mm box at z = −25 mm: its top face is 5 mm above its own
        // origin, and at z = −20 mm in the world, facing up.
        let top = get("hole.floor:+z");
        assert_eq!((top.kind, top.moving), ("face", false));
        assert_eq!(top.centroid, [0.0, 0.0, 0.005]);
        assert!((top.world_centroid[2] + 0.020).abs() < 1e-12);
        assert_eq!(top.world_normal, Some([0.0, 0.0, 1.0]));
        assert!(
            (top.size - 0.08 * 2f64.sqrt()).abs() < 1e-12,
            "the diagonal"
        );
        // The peg (20 × 20 × 60 mm at z = 35 mm): a bottom corner and a bottom edge.
        let corner = get("peg:+x-y-z");
        assert_eq!(corner.centroid, [0.01, -0.01, -0.03]);
        assert_eq!((corner.size, corner.normal), (0.0, None));
        assert!((corner.world_centroid[2] - 0.005).abs() < 1e-12);
        let edge = get("peg:-y-z");
        assert_eq!(edge.kind, "edge");
        assert!((edge.size - 0.02).abs() < 1e-12);
        assert_eq!(edge.centroid, [0.0, -0.01, -0.03]);
    }

    #[test]
    fn a_mesh_part_lists_its_hull_labels_with_unit_normals() {
        let task = task("mesh_block_tracking");
        let list = features(&task);
        let faces: Vec<_> = list.iter().filter(|f| f.kind == "face").collect();
        assert!(!faces.is_empty());
        for f in faces {
            let n = Vec3::from(f.normal.unwrap());
            assert!((n.norm() - 1.0).abs() < 1e-9, "{}", f.label);
            let w = Vec3::from(f.world_normal.unwrap());
            assert!((w.norm() - 1.0).abs() < 1e-9, "{}", f.label);
        }
    }
}
