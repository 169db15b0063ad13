//! What both mesh targets do with a mesh that reads: hull it, and when that works, build the
//! collision shape the sweep uses; and find its boundary features as a fixed surface, with its
//! triangle mesh, and the curved surfaces and edge chains of both — the task loader's paths
//! after the reader.

use comply::geometry::mesh::{TriangleMesh, convex_hull, surface};
use comply::geometry::{ConvexMesh, DEFAULT_CREASE_ANGLE, Feature, FeatureKind, Polyhedron, Primitive};

/// Curved features found, every feature lifting to one that exists and lifts to itself.
fn curved(mut p: Polyhedron) {
    if p.find_curved(DEFAULT_CREASE_ANGLE).is_err() {
        return;
    }
    let kinds = [
        (FeatureKind::Face, p.faces.len()),
        (FeatureKind::Edge, p.edges.len()),
        (FeatureKind::Vertex, p.vertices.len()),
    ];
    for (kind, n) in kinds {
        for index in 0..n {
            let l = p.lift(Feature { kind, index });
            assert_eq!(p.lift(l), l, "a lifted feature is its own");
            let _ = p.label(l);
            assert!(!p.feature_vertices(l).is_empty() || kind != FeatureKind::Vertex);
        }
    }
}

pub fn exercise(mesh: TriangleMesh) {
    assert!(mesh.volume() > 0.0, "a mesh that reads encloses a volume");
    if let Ok(hull) = convex_hull(&mesh.vertices) {
        assert!(hull.vertices.len() >= 4 && hull.faces.len() >= 4);
        assert!(hull.volume() > 0.0);
        let _ = Primitive::Convex(ConvexMesh::of(&hull)).collision_shape();
        curved(hull);
    }
    if let Ok(s) = surface(&mesh) {
        let cells: usize = s.faces.iter().map(|f| f.cells.len()).sum();
        assert_eq!(cells, mesh.triangles.len(), "every triangle is in one face");
        for e in &s.edges {
            assert!(e.vertices[0] < s.vertices.len() && e.vertices[1] < s.vertices.len());
            assert!(e.faces[0] < e.faces[1] && e.faces[1] < s.faces.len());
        }
        let _ = Primitive::Surface(mesh).collision_shape();
        curved(s);
    }
}
