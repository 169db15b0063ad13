//! The parts of a task, placed: the moving part in its local frame with its nominal pose, and
//! every convex piece of every fixed part in world coordinates.

use super::aabb::Aabb;
use super::mesh::TriangleMesh;
use super::polyhedron::{Feature, FeatureKind, Polyhedron};
use crate::math::{Pose, Pt3, Vec3, to_parry};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, Shape, TriMesh};

/// The shape a polyhedron was made from, for the sweep's collision shapes.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A box with these full side lengths (m), centred on the local origin.
    Box([f64; 3]),
    /// A convex polyhedron (a mesh's hull or a piece of its decomposition), in the local frame.
    Convex(ConvexMesh),
    /// A fixed part's closed mesh used as it is, non-convex or not (docs/design.md §3): its
    /// triangles in the local frame, swept against as parry's `TriMesh`.
    Surface(TriangleMesh),
}

/// A convex polyhedron as the sweep's collision shape takes it: the vertices and the faces fanned
/// into outward triangles, in the part's local frame (m).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexMesh {
    /// The polyhedron's corners (m), numbered as in its [`Polyhedron::vertices`].
    pub vertices: Vec<Pt3>,
    /// Each face fanned from its first corner, `[v₀, v_j, v_{j+1}]`: indices into `vertices`,
    /// counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl ConvexMesh {
    /// The collision mesh of `p`, in `p`'s frame.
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
                ConvexPolyhedron::from_convex_mesh(parry_points(&m.vertices), &m.triangles)
                    .map(|c| Box::new(c) as Box<dyn Shape>)
            }
            Primitive::Surface(m) => TriMesh::new(parry_points(&m.vertices), m.triangles.clone())
                .ok()
                .map(|t| Box::new(t) as Box<dyn Shape>),
        }
    }

    /// Whether the shape is a fixed mesh's own surface, whose faces are planar regions of its
    /// triangles ([`Face::cells`](super::Face::cells)) rather than convex polygons.
    pub fn is_surface(&self) -> bool {
        matches!(self, Primitive::Surface(_))
    }

    /// Whether the shape is a box (the GPU path projects boxes in closed form).
    pub fn is_box(&self) -> bool {
        matches!(self, Primitive::Box(_))
    }
}

fn parry_points(points: &[Pt3]) -> Vec<parry3d_f64::math::Vector> {
    points.iter().map(|p| to_parry::vector(&p.coords)).collect()
}

/// The part the robot holds. Its local origin is the reference point of twists and wrenches.
#[derive(Clone, Debug)]
pub struct MovingPart {
    /// The part's name in the task: the `part` of its feature labels `part:feature`.
    pub name: String,
    /// What its shape was made from (a box or a mesh's hull), for the sweep's collision shape.
    pub primitive: Primitive,
    /// The part in its local frame.
    pub shape: Polyhedron,
    /// The nominal start pose (local frame in world).
    pub pose: Pose,
    /// Where the local origin lies in the frame the shape was given in (m): zero, unless
    /// `[moving] reference` moved the reference point off the mesh's or box's own origin. Poses
    /// written in the task (`pose`, `goal.pose`) place that frame; the scene's poses place this
    /// one: `written * translation(reference)`.
    pub reference: Vec3,
}

/// One piece of a fixed part: convex, or a whole mesh's own surface ([`Primitive::Surface`]).
#[derive(Clone, Debug)]
pub struct FixedPiece {
    /// `part` or `part.piece`: the prefix of this piece's labels.
    pub label: String,
    /// What the piece was made from, in its local frame, for the sweep's collision shape.
    pub primitive: Primitive,
    /// The piece's local frame in the world.
    pub pose: Pose,
    /// The piece in world coordinates.
    pub world: Polyhedron,
    /// The bounds of `world` (m, world axes), for the classifier's and the sweep's culls.
    pub aabb: Aabb,
    /// By face of `world`: whether it lies inside the fixed solid ([`mark_hidden_faces`]).
    pub hidden: Vec<bool>,
}

impl FixedPiece {
    /// The piece `local` (in its own frame, made from `primitive`) placed at `pose`: its world
    /// polyhedron and bounds computed once.
    pub fn new(label: String, primitive: Primitive, local: &Polyhedron, pose: Pose) -> Self {
        let world = local.transformed(&pose);
        // A surface's corners need not bound it (a hole's floor has none): its cells do.
        let cells = world.faces.iter().flat_map(|f| f.cells.iter().flatten());
        let aabb = Aabb::from_points(world.vertices.iter().chain(cells));
        FixedPiece {
            label,
            primitive,
            pose,
            hidden: vec![false; world.faces.len()],
            world,
            aabb,
        }
    }
}

/// How far (m) two coincident faces may be apart and still hide each other.
const HIDDEN_SLACK: f64 = 1e-9;

/// Marks each piece's faces that lie inside the fixed solid: another piece has a face on the same
/// plane, facing the other way, whose polygon covers it. The walls of a hole built from boxes
/// stand on its floor: their bottom faces lie on the floor's top face, and a peg seated on the
/// floor at a wall's foot was pushed down by the wall's bottom face as hard as the floor pushed
/// it up. The simulator does not constrain hidden faces (docs/design.md §9); the classifier
/// still names them in states (§4).
pub fn mark_hidden_faces(pieces: &mut [FixedPiece]) {
    let hidden: Vec<Vec<bool>> = pieces
        .iter()
        .enumerate()
        .map(|(i, own)| {
            own.world
                .faces
                .iter()
                .map(|f| {
                    // A surface's region is not bounded by its corners: it is never taken as
                    // hidden (a mesh given as one surface has no inner faces to hide).
                    f.cells.is_empty()
                        && pieces.iter().enumerate().any(|(j, other)| {
                            j != i
                                && other.aabb.overlaps(&own.aabb, HIDDEN_SLACK)
                                && other.world.faces.iter().any(|g| {
                                    g.normal.dot(&f.normal) < -1.0 + 1e-9
                                        && (g.offset + f.offset).abs() <= HIDDEN_SLACK
                                        && f.vertices.iter().all(|&v| {
                                            g.covers(&own.world.vertices[v], HIDDEN_SLACK)
                                        })
                                })
                        })
                })
                .collect()
        })
        .collect();
    for (piece, h) in pieces.iter_mut().zip(hidden) {
        piece.hidden = h;
    }
}

/// The placed parts of a task: the moving part and every convex piece of the fixed parts, built
/// and checked once when the task is loaded. A [`Side`] or a contact id indexes into it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The part the robot holds.
    pub moving: MovingPart,
    /// The convex pieces of the fixed parts, in the task's order of parts and, within a part, of
    /// its pieces; at most [`Scene::MAX_PIECES`].
    pub pieces: Vec<FixedPiece>,
}

/// Which part a feature belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// The moving part, [`Scene::moving`].
    Moving,
    /// A fixed piece, by its index in [`Scene::pieces`].
    Fixed(usize),
}

/// A feature label `part:feature` resolved against a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResolvedFeature {
    /// The part, or fixed piece, that the label's `part` names.
    pub side: Side,
    /// The feature that the label's `feature` names, in that side's polyhedron.
    pub feature: Feature,
}

/// Why a `part:feature` label names no feature of the scene ([`Scene::resolve`]).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelError {
    /// The label (held here) has no `:`.
    #[error("`{0}` is not of the form `part:feature`")]
    Malformed(String),
    /// The text before the last `:` is neither the moving part's name nor a fixed piece's label.
    #[error("`{label}` names no part (parts: {parts})")]
    NoPart {
        /// The label as given.
        label: String,
        /// The scene's part and piece names, comma-separated, for the message.
        parts: String,
    },
    /// The part exists but has no feature of that label.
    #[error("`{label}` names no feature of `{part}` (e.g. {examples})")]
    NoFeature {
        /// The label as given.
        label: String,
        /// The part or piece it names.
        part: String,
        /// A face, an edge and a vertex label of that part, for the message.
        examples: String,
    },
}

impl Scene {
    /// At most this many fixed pieces (6 bits of a contact id).
    pub const MAX_PIECES: usize = 1 << 6;

    /// The polyhedron of `side`: the moving part's in its local frame, a fixed piece's in world
    /// coordinates. Panics for a piece index beyond [`Scene::pieces`].
    pub fn polyhedron(&self, side: Side) -> &Polyhedron {
        match side {
            Side::Moving => &self.moving.shape,
            Side::Fixed(i) => &self.pieces[i].world,
        }
    }

    /// The canonical id of the principal contact between feature `fixed` of piece `piece` and
    /// the moving part's feature `moving`, each lifted first to the curved surface or edge
    /// chain it is part of ([`Polyhedron::lift`]); `None` for a pair of features that makes no
    /// principal contact (a vertex or an edge against a vertex or an edge, but two edges).
    pub fn contact(
        &self,
        piece: usize,
        fixed: Feature,
        moving: Feature,
    ) -> Option<crate::contact::ContactId> {
        use crate::contact::{ContactId, PrincipalKind};
        let (fixed_poly, moving_poly) = (&self.pieces[piece].world, &self.moving.shape);
        let (f, m) = (fixed_poly.lift(fixed), moving_poly.lift(moving));
        let kind = PrincipalKind::of(f.kind, m.kind)?;
        let primitive = |poly: &Polyhedron, x: Feature| {
            x.kind != FeatureKind::Curved
                && !(x.kind == FeatureKind::Edge && x.index >= poly.edges.len())
        };
        Some(if primitive(fixed_poly, f) && primitive(moving_poly, m) {
            ContactId::principal(kind, piece, f.index, m.index)
        } else {
            ContactId::lifted(piece, f, m)
        })
    }

    /// Contact `id` with both features lifted ([`Scene::contact`]): itself on parts without
    /// curved features.
    pub fn lift_contact(&self, id: crate::contact::ContactId) -> crate::contact::ContactId {
        let piece = id.piece();
        if self.moving.shape.curved.is_empty() && self.pieces[piece].world.curved.is_empty() {
            return id;
        }
        self.contact(piece, id.fixed_feature(), id.moving_feature())
            .unwrap_or(id)
    }

    /// Finds every part's curved surfaces and edge chains at crease angle `crease` (rad).
    pub fn find_curved(&mut self, crease: f64) -> Result<(), super::GeometryError> {
        self.moving.shape.find_curved(crease)?;
        for piece in &mut self.pieces {
            piece.world.find_curved(crease)?;
        }
        Ok(())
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
                poly.face_labels.first(),
                poly.edge_labels.first(),
                poly.vertex_labels.first(),
            ]
            .into_iter()
            .flatten()
            .map(|l| format!("`{part}:{l}`"))
            .collect::<Vec<_>>()
            .join(", "),
        })?;
        Ok(ResolvedFeature { side, feature })
    }
}
