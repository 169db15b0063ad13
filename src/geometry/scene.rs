//! The parts of a task, placed: the moving part in its local frame with its nominal pose, and
//! every convex piece of every fixed part in world coordinates.

use super::aabb::Aabb;
use super::polyhedron::{Feature, Polyhedron};
use crate::math::{Pose, Pt3, Vec3, to_parry};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, Shape};

/// The shape a polyhedron was made from, for the sweep's collision shapes.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A box with these full side lengths (m), centred on the local origin.
    Box([f64; 3]),
    /// A convex polyhedron (a mesh's hull or a piece of its decomposition), in the local frame.
    Convex(ConvexMesh),
}

/// A convex polyhedron as the sweep's collision shape takes it: the vertices and the faces fanned
/// into outward triangles, in the part's local frame (m).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexMesh {
    pub vertices: Vec<Pt3>,
    pub triangles: Vec<[u32; 3]>,
}

impl ConvexMesh {
    pub fn of(p: &Polyhedron) -> Self {
        ConvexMesh {
            vertices: p.vertices.clone(),
            triangles: p
                .faces
                .iter()
                .flat_map(|f| {
                    let v = &f.vertices;
                    (1..v.len() - 1).map(move |j| [v[0], v[j], v[j + 1]].map(|i| i as u32))
                })
                .collect(),
        }
    }
}

impl Primitive {
    /// parry's collision shape for the sweep, in the local frame; `None` when parry refuses a
    /// convex mesh (checked when a task is loaded, so the sweep can rely on it).
    pub fn collision_shape(&self) -> Option<Box<dyn Shape>> {
        match self {
            Primitive::Box(size) => Some(Box::new(Cuboid::new(to_parry::vector(
                &(Vec3::from(*size) / 2.0),
            )))),
            Primitive::Convex(m) => {
                let points = m
                    .vertices
                    .iter()
                    .map(|p| to_parry::vector(&p.coords))
                    .collect();
                ConvexPolyhedron::from_convex_mesh(points, &m.triangles)
                    .map(|c| Box::new(c) as Box<dyn Shape>)
            }
        }
    }

    /// Whether the shape is a box (the GPU path projects boxes in closed form).
    pub fn is_box(&self) -> bool {
        matches!(self, Primitive::Box(_))
    }
}

/// The part the robot holds. Its local origin is the reference point of twists and wrenches.
#[derive(Clone, Debug)]
pub struct MovingPart {
    pub name: String,
    pub primitive: Primitive,
    /// The part in its local frame.
    pub shape: Polyhedron,
    /// The nominal start pose (local frame in world).
    pub pose: Pose,
}

/// One convex piece of a fixed part.
#[derive(Clone, Debug)]
pub struct FixedPiece {
    /// `part` or `part.piece`: the prefix of this piece's labels.
    pub label: String,
    pub primitive: Primitive,
    /// The piece's local frame in the world.
    pub pose: Pose,
    /// The piece in world coordinates.
    pub world: Polyhedron,
    pub aabb: Aabb,
}

impl FixedPiece {
    pub fn new(label: String, primitive: Primitive, local: &Polyhedron, pose: Pose) -> Self {
        let world = local.transformed(&pose);
        let aabb = Aabb::from_points(&world.vertices);
        FixedPiece {
            label,
            primitive,
            pose,
            world,
            aabb,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub moving: MovingPart,
    pub pieces: Vec<FixedPiece>,
}

/// Which part a feature belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    Moving,
    /// A fixed piece, by its index in [`Scene::pieces`].
    Fixed(usize),
}

/// A feature label `part:feature` resolved against a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResolvedFeature {
    pub side: Side,
    pub feature: Feature,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelError {
    #[error("`{0}` is not of the form `part:feature`")]
    Malformed(String),
    #[error("`{label}` names no part (parts: {parts})")]
    NoPart { label: String, parts: String },
    #[error("`{label}` names no feature of `{part}` (e.g. {examples})")]
    NoFeature {
        label: String,
        part: String,
        examples: String,
    },
}

impl Scene {
    /// At most this many fixed pieces (6 bits of a contact id).
    pub const MAX_PIECES: usize = 1 << 6;

    pub fn polyhedron(&self, side: Side) -> &Polyhedron {
        match side {
            Side::Moving => &self.moving.shape,
            Side::Fixed(i) => &self.pieces[i].world,
        }
    }

    /// The full label `part:feature` of a feature.
    pub fn label(&self, side: Side, feature: Feature) -> String {
        let part = match side {
            Side::Moving => &self.moving.name,
            Side::Fixed(i) => &self.pieces[i].label,
        };
        format!("{part}:{}", self.polyhedron(side).label(feature))
    }

    /// Resolves `part:feature` (`part.piece:feature` for a piece of a fixed part).
    pub fn resolve(&self, label: &str) -> Result<ResolvedFeature, LabelError> {
        let (part, name) = label
            .trim()
            .rsplit_once(':')
            .ok_or_else(|| LabelError::Malformed(label.to_string()))?;
        let side = if part == self.moving.name {
            Side::Moving
        } else if let Some(i) = self.pieces.iter().position(|p| p.label == part) {
            Side::Fixed(i)
        } else {
            let mut parts = vec![self.moving.name.clone()];
            parts.extend(self.pieces.iter().map(|p| p.label.clone()));
            return Err(LabelError::NoPart {
                label: label.to_string(),
                parts: parts.join(", "),
            });
        };
        let poly = self.polyhedron(side);
        let feature = poly.find(name).ok_or_else(|| LabelError::NoFeature {
            label: label.to_string(),
            part: part.to_string(),
            examples: [
                &poly.face_labels[0],
                &poly.edge_labels[0],
                &poly.vertex_labels[0],
            ]
            .map(|l| format!("`{part}:{l}`"))
            .join(", "),
        })?;
        Ok(ResolvedFeature { side, feature })
    }
}
