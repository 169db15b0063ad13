//! What both mesh targets do with a mesh that reads: hull it, and when that works, build the
//! collision shape the sweep uses — the task loader's path after the reader.

use comply::geometry::mesh::{TriangleMesh, convex_hull};
use comply::geometry::{ConvexMesh, Primitive};

pub fn exercise(mesh: TriangleMesh) {
    assert!(mesh.volume() > 0.0, "a mesh that reads encloses a volume");
    if let Ok(hull) = convex_hull(&mesh.vertices) {
        assert!(hull.vertices.len() >= 4 && hull.faces.len() >= 4);
        assert!(hull.volume() > 0.0);
        let _ = Primitive::Convex(ConvexMesh::of(&hull)).collision_shape();
    }
}
