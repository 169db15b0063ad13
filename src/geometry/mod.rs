//! Parts as convex polyhedra with labelled features (DESIGN §3).

mod aabb;
mod boxes;
mod polyhedron;
mod scene;

pub use aabb::Aabb;
pub use boxes::box_polyhedron;
pub use polyhedron::{Edge, Face, Feature, FeatureKind, GeometryError, Polyhedron};
pub use scene::{FixedPiece, LabelError, MovingPart, Primitive, ResolvedFeature, Scene, Side};
