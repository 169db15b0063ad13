//! Parts as convex polyhedra with labelled features (docs/design.md §3).

mod aabb;
mod boxes;
mod curved;
pub mod mesh;
mod polyhedron;
mod scene;

pub use aabb::Aabb;
pub use boxes::box_polyhedron;
pub use curved::{Curved, DEFAULT_CREASE_ANGLE};
pub use polyhedron::{Edge, Face, Feature, FeatureKind, GeometryError, Polyhedron};
pub use scene::{
    ConvexMesh, FixedPiece, LabelError, MovingPart, Primitive, ResolvedFeature, Scene, Side,
    mark_hidden_faces,
};
