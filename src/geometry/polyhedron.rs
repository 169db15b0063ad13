//! A convex polyhedron with vertices, edges and faces, each with a stable label.

use crate::math::{Pose, Pt3, Vec3};
use std::collections::HashMap;

/// An edge: two vertex indices and the two faces that meet there.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    /// Its end points, indices into [`Polyhedron::vertices`], the lower first.
    pub vertices: [usize; 2],
    /// The two faces that meet at it, indices into [`Polyhedron::faces`], the lower first; their
    /// outward normals bound the edge's normal cone.
    pub faces: [usize; 2],
}

/// A planar convex face.
///
/// `vertices` run counter-clockwise seen from outside. Points `x` on the plane satisfy
/// `normal · x = offset`; `normal` is the outward unit normal. `side_normals[j]` is the in-plane
/// outward unit normal of the side from `vertices[j]` to `vertices[j + 1]`, and
/// `side_offsets[j] = side_normals[j] · vertices[j]`, so a point is over the face when
/// `side_normals[j] · x ≤ side_offsets[j]` for every `j`.
#[derive(Clone, Debug, PartialEq)]
pub struct Face {
    /// Its corners, indices into [`Polyhedron::vertices`], counter-clockwise seen from outside.
    pub vertices: Vec<usize>,
    /// The outward unit normal, in the polyhedron's frame.
    pub normal: Vec3,
    /// The plane's offset (m): `normal · x` for every point `x` of the plane.
    pub offset: f64,
    /// Per side `j` (from `vertices[j]` to `vertices[j + 1]`, cyclically): the unit normal in the
    /// face's plane pointing out of the polygon.
    pub side_normals: Vec<Vec3>,
    /// Per side `j`: `side_normals[j] · vertices[j]` (m).
    pub side_offsets: Vec<f64>,
    /// For a face of a fixed surface ([`mesh::surface`](super::mesh::surface)): the planar region's triangles,
    /// in the same frame as the vertices. Such a region may be non-convex and have holes (a
    /// tray's top around a hole's mouth), so its corners in `vertices` do not bound it, and its
    /// `side_normals` and `side_offsets` are empty. Empty for a convex polygon face.
    pub cells: Vec<[Pt3; 3]>,
}

impl Face {
    /// Signed distance (m) of `x` to the face's plane, positive outside.
    pub fn plane_distance(&self, x: &Pt3) -> f64 {
        self.normal.dot(&x.coords) - self.offset
    }

    /// Whether the projection of `x` on the plane lies inside the face polygon grown by `grow` (m).
    /// A convex polygon is grown by moving each side out by `grow`; a surface's region is grown
    /// by `grow` in the plane exactly (within `grow` of one of its triangles), so that a long,
    /// thin triangle of its triangulation does not reach across the region's boundary.
    pub fn covers(&self, x: &Pt3, grow: f64) -> bool {
        if self.cells.is_empty() {
            return self
                .side_normals
                .iter()
                .zip(&self.side_offsets)
                .all(|(m, c)| m.dot(&x.coords) - c <= grow);
        }
        let p = x - self.normal * self.plane_distance(x);
        self.cells
            .iter()
            .any(|cell| in_plane_distance_squared(&p, cell, &self.normal) <= grow * grow)
    }
}

impl Face {
    /// How far (m) the projection of `x` on the plane lies outside the face: for a convex
    /// polygon the largest of its sides' signed distances (negative inside), for a surface's
    /// region the in-plane distance to its nearest cell (zero inside). `covers(x, g)` holds
    /// exactly when this is at most `g`.
    pub fn outside(&self, x: &Pt3) -> f64 {
        if self.cells.is_empty() {
            return self
                .side_normals
                .iter()
                .zip(&self.side_offsets)
                .map(|(m, c)| m.dot(&x.coords) - c)
                .fold(f64::NEG_INFINITY, f64::max);
        }
        let p = x - self.normal * self.plane_distance(x);
        self.cells
            .iter()
            .map(|cell| in_plane_distance_squared(&p, cell, &self.normal))
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }
}

/// The squared distance (m²) from `p` (on the triangle's plane, whose unit normal is `n`) to
/// triangle `t`: zero inside it, else to its nearest side.
fn in_plane_distance_squared(p: &Pt3, t: &[Pt3; 3], n: &Vec3) -> f64 {
    let inside = (0..3).all(|k| {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        (b - a).cross(&(p - a)).dot(n) >= 0.0
    });
    if inside {
        return 0.0;
    }
    (0..3)
        .map(|k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let ab = b - a;
            let u = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (p - (a + ab * u)).norm_squared()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The kind of a polyhedron's feature, ordered by dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FeatureKind {
    /// A corner (dimension 0), numbered in [`Polyhedron::vertices`].
    Vertex,
    /// An edge (dimension 1), numbered in [`Polyhedron::edges`].
    Edge,
    /// A planar face (dimension 2), numbered in [`Polyhedron::faces`].
    Face,
    /// A curved surface (dimension 2): facets meeting below the crease angle, numbered in
    /// [`Curved::surfaces`](super::Curved::surfaces) of [`Polyhedron::curved`].
    Curved,
}

/// A feature of one polyhedron: its kind and its index among the features of that kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Feature {
    /// Vertex, edge or face: which of the polyhedron's lists `index` numbers.
    pub kind: FeatureKind,
    /// The position in [`Polyhedron::vertices`], [`Polyhedron::edges`] or
    /// [`Polyhedron::faces`], as `kind` says; the matching `*_labels` list has its label there.
    pub index: usize,
}

/// Why vertices and face loops make no closed convex polyhedron ([`Polyhedron::from_faces`]).
/// Vertex and face numbers are positions in the input lists.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GeometryError {
    /// The enclosed volume is NaN or at most `1e-12 s³` (`s` the largest absolute coordinate):
    /// the vertices are (nearly) flat.
    #[error("the shape has zero volume")]
    ZeroVolume,
    /// Face loop `.0` has fewer than 3 vertices, names a vertex that does not exist, or has
    /// (nearly) zero area or a zero-length side (relative to `s`, as for `ZeroVolume`).
    #[error("face {0} is degenerate (fewer than 3 distinct vertices or zero area)")]
    DegenerateFace(usize),
    /// A vertex lies outside a face's plane: the shape is not convex, or a loop runs clockwise.
    #[error("the shape is not convex: vertex {vertex} lies {distance:.3e} m outside face {face}")]
    NotConvex {
        /// The vertex outside the plane.
        vertex: usize,
        /// The face whose plane it is outside.
        face: usize,
        /// How far outside (m), more than the flatness tolerance: `1e-9 s` for
        /// [`Polyhedron::from_faces`], the `flatness` given to [`Polyhedron::from_faces_within`].
        distance: f64,
    },
    /// The edge between vertices `.0` (lower first) borders `.1` faces, not two: the loops do
    /// not close one surface.
    #[error("the shape is not a closed manifold: edge {0:?} is shared by {1} faces")]
    NotManifold([usize; 2], usize),
    /// `.0` vertices, edges or faces — more than [`Polyhedron::MAX_FEATURES`] of one kind, the
    /// most a contact id numbers.
    #[error("the shape has {0} features of one kind; at most {max} are supported", max = Polyhedron::MAX_FEATURES)]
    TooManyFeatures(usize),
}

/// A convex polyhedron in some frame, with labelled features (docs/design.md §3).
#[derive(Clone, Debug, PartialEq)]
pub struct Polyhedron {
    /// The corners (m): in the part's local frame for a shape or the moving part, in world
    /// coordinates for a placed fixed piece ([`FixedPiece::world`](super::FixedPiece::world)).
    pub vertices: Vec<Pt3>,
    /// The edges, sorted by their vertex pair; each borders exactly two faces.
    pub edges: Vec<Edge>,
    /// The faces, in the order of the loops they were built from.
    pub faces: Vec<Face>,
    /// Each vertex's label, indexed like `vertices`: `+x-y-z` on a box, `v<i>` on a mesh.
    pub vertex_labels: Vec<String>,
    /// Each edge's label, indexed like `edges`: `-y+z` on a box, `e<i>` on a mesh.
    pub edge_labels: Vec<String>,
    /// Each face's label, indexed like `faces`: `+z` on a box, `f<i>` on a mesh.
    pub face_labels: Vec<String>,
    /// Its curved surfaces and edge chains ([`Polyhedron::find_curved`]); none until then.
    pub curved: super::Curved,
}

impl Polyhedron {
    /// Features of one kind are numbered in 10 bits in a contact id (`contact::ContactId`,
    /// whose 12-bit feature fields keep two bits for a principal contact's dimension).
    pub const MAX_FEATURES: usize = 1 << crate::contact::ELEMENT_BITS;

    /// Builds a polyhedron from vertices and counter-clockwise (seen from outside) face loops,
    /// deriving edges, normals and planes, and checking that it is a closed convex solid.
    /// `edge_label` names the edge between two vertex indices.
    pub fn from_faces(
        vertices: Vec<Pt3>,
        loops: Vec<Vec<usize>>,
        vertex_labels: Vec<String>,
        face_labels: Vec<String>,
        edge_label: impl Fn([usize; 2]) -> String,
    ) -> Result<Self, GeometryError> {
        let scale = coordinate_scale(&vertices);
        Self::from_faces_within(
            vertices,
            loops,
            vertex_labels,
            face_labels,
            edge_label,
            1e-9 * scale,
        )
    }

    /// As [`Polyhedron::from_faces`], with vertices allowed up to `flatness` (m) outside a face's
    /// plane: for faces merged from nearly coplanar mesh triangles.
    pub fn from_faces_within(
        vertices: Vec<Pt3>,
        loops: Vec<Vec<usize>>,
        vertex_labels: Vec<String>,
        face_labels: Vec<String>,
        edge_label: impl Fn([usize; 2]) -> String,
        flatness: f64,
    ) -> Result<Self, GeometryError> {
        let scale = coordinate_scale(&vertices);
        let faces = loops
            .into_iter()
            .enumerate()
            .map(|(i, l)| make_face(&vertices, l, scale).ok_or(GeometryError::DegenerateFace(i)))
            .collect::<Result<Vec<_>, _>>()?;

        let mut edge_faces: HashMap<[usize; 2], Vec<usize>> = HashMap::new();
        for (fi, f) in faces.iter().enumerate() {
            for j in 0..f.vertices.len() {
                let (a, b) = (f.vertices[j], f.vertices[(j + 1) % f.vertices.len()]);
                edge_faces.entry([a.min(b), a.max(b)]).or_default().push(fi);
            }
        }
        let mut edges: Vec<Edge> = edge_faces
            .into_iter()
            .map(|(v, fs)| match fs[..] {
                [f0, f1] => Ok(Edge {
                    vertices: v,
                    faces: [f0, f1],
                }),
                _ => Err(GeometryError::NotManifold(v, fs.len())),
            })
            .collect::<Result<_, _>>()?;
        edges.sort_by_key(|e| e.vertices);

        for (fi, f) in faces.iter().enumerate() {
            for (vi, v) in vertices.iter().enumerate() {
                let d = f.plane_distance(v);
                if d > flatness {
                    return Err(GeometryError::NotConvex {
                        vertex: vi,
                        face: fi,
                        distance: d,
                    });
                }
            }
        }
        let volume = enclosed_volume(&vertices, &faces);
        if volume.is_nan() || volume <= 1e-12 * scale.powi(3) {
            return Err(GeometryError::ZeroVolume);
        }
        let most = vertices.len().max(edges.len()).max(faces.len());
        if most > Self::MAX_FEATURES {
            return Err(GeometryError::TooManyFeatures(most));
        }
        let edge_labels = edges.iter().map(|e| edge_label(e.vertices)).collect();
        Ok(Polyhedron {
            vertices,
            edges,
            faces,
            vertex_labels,
            edge_labels,
            face_labels,
            curved: super::Curved::default(),
        })
    }

    /// The same polyhedron with every vertex, normal and plane moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> Polyhedron {
        let vertices: Vec<Pt3> = self.vertices.iter().map(|v| pose * v).collect();
        let faces = self
            .faces
            .iter()
            .map(|f| {
                let normal = pose.rotation * f.normal;
                let side_normals: Vec<Vec3> =
                    f.side_normals.iter().map(|m| pose.rotation * m).collect();
                let side_offsets = side_normals
                    .iter()
                    .zip(&f.vertices)
                    .map(|(m, &v)| m.dot(&vertices[v].coords))
                    .collect();
                let cells: Vec<[Pt3; 3]> = f.cells.iter().map(|c| c.map(|p| pose * p)).collect();
                let on_plane = f
                    .vertices
                    .first()
                    .map(|&v| vertices[v])
                    .or_else(|| cells.first().map(|c| c[0]))
                    .unwrap_or_else(|| pose * Pt3::from(f.normal * f.offset));
                Face {
                    vertices: f.vertices.clone(),
                    normal,
                    offset: normal.dot(&on_plane.coords),
                    side_normals,
                    side_offsets,
                    cells,
                }
            })
            .collect();
        Polyhedron {
            vertices,
            faces,
            ..self.clone()
        }
    }

    /// The label of `feature` within this polyhedron, without the part's name (`+z`; the full
    /// `part:+z` is [`Scene::label`](super::Scene::label)): a curved surface `c<i>`, an edge
    /// chain `e<n>` numbered after the edges. Panics if the index is out of range.
    pub fn label(&self, feature: Feature) -> std::borrow::Cow<'_, str> {
        let n = self.edges.len();
        match feature.kind {
            FeatureKind::Vertex => self.vertex_labels[feature.index].as_str().into(),
            FeatureKind::Edge if feature.index >= n => {
                assert!(
                    feature.index - n < self.curved.chains.len(),
                    "no such chain"
                );
                format!("e{}", feature.index).into()
            }
            FeatureKind::Edge => self.edge_labels[feature.index].as_str().into(),
            FeatureKind::Face => self.face_labels[feature.index].as_str().into(),
            FeatureKind::Curved => {
                assert!(
                    feature.index < self.curved.surfaces.len(),
                    "no such surface"
                );
                format!("c{}", feature.index).into()
            }
        }
    }

    /// The feature with this label, if any: a face, edge or vertex of the polyhedron, a curved
    /// surface `c<i>` or an edge chain.
    pub fn find(&self, label: &str) -> Option<Feature> {
        let find = |labels: &[String], kind| {
            labels
                .iter()
                .position(|l| l == label)
                .map(|index| Feature { kind, index })
        };
        let numbered = |prefix: char| {
            label
                .strip_prefix(prefix)
                .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
                .and_then(|d| d.parse::<usize>().ok())
        };
        let n = self.edges.len();
        find(&self.vertex_labels, FeatureKind::Vertex)
            .or_else(|| find(&self.edge_labels, FeatureKind::Edge))
            .or_else(|| find(&self.face_labels, FeatureKind::Face))
            .or_else(|| {
                numbered('e')
                    .filter(|&i| i >= n && i - n < self.curved.chains.len())
                    .map(|index| Feature {
                        kind: FeatureKind::Edge,
                        index,
                    })
            })
            .or_else(|| {
                numbered('c')
                    .filter(|&i| i < self.curved.surfaces.len())
                    .map(|index| Feature {
                        kind: FeatureKind::Curved,
                        index,
                    })
            })
    }

    /// The vertex indices of a feature, ascending for a chain or a surface: one for a vertex,
    /// two for an edge, the loop of a face, every vertex of a chain's edges or of a surface's
    /// faces.
    pub fn feature_vertices(&self, feature: Feature) -> Vec<usize> {
        let n = self.edges.len();
        let union = |vs: &mut Vec<usize>| {
            vs.sort_unstable();
            vs.dedup();
        };
        match feature.kind {
            FeatureKind::Vertex => vec![feature.index],
            FeatureKind::Edge if feature.index >= n => {
                let mut vs: Vec<usize> = self.curved.chains[feature.index - n]
                    .iter()
                    .flat_map(|&e| self.edges[e].vertices)
                    .collect();
                union(&mut vs);
                vs
            }
            FeatureKind::Edge => self.edges[feature.index].vertices.to_vec(),
            FeatureKind::Face => self.faces[feature.index].vertices.clone(),
            FeatureKind::Curved => {
                let mut vs: Vec<usize> = self.curved.surfaces[feature.index]
                    .iter()
                    .flat_map(|&f| self.faces[f].vertices.iter().copied())
                    .collect();
                union(&mut vs);
                vs
            }
        }
    }

    /// The faces of a feature that is a face or a curved surface (none for others).
    pub fn feature_faces(&self, feature: Feature) -> Vec<usize> {
        match feature.kind {
            FeatureKind::Face => vec![feature.index],
            FeatureKind::Curved => self.curved.surfaces[feature.index].clone(),
            _ => Vec::new(),
        }
    }

    /// Finds the curved surfaces and edge chains at crease angle `crease` (rad; docs/design.md
    /// §3). Fails when the chains, numbered after the edges, would not fit a contact id.
    pub fn find_curved(&mut self, crease: f64) -> Result<(), GeometryError> {
        let curved = super::Curved::find(self, crease);
        let most = (self.edges.len() + curved.chains.len()).max(curved.surfaces.len());
        if most > Self::MAX_FEATURES {
            return Err(GeometryError::TooManyFeatures(most));
        }
        self.curved = curved;
        Ok(())
    }

    /// The feature a person names for primitive `feature` ([`Curved`](super::Curved)): itself,
    /// or the curved surface or edge chain it is part of.
    pub fn lift(&self, feature: Feature) -> Feature {
        if self.curved.is_empty() {
            return feature;
        }
        let c = &self.curved;
        match feature.kind {
            FeatureKind::Vertex => c.vertex_lift[feature.index],
            FeatureKind::Edge if feature.index < self.edges.len() => c.edge_lift[feature.index],
            FeatureKind::Face => c.face_lift[feature.index],
            _ => feature,
        }
    }

    /// The lowest-dimensional feature whose vertices include all of `vertices`, if any.
    pub fn smallest_feature_containing(&self, vertices: &[usize]) -> Option<Feature> {
        let contains = |fv: &[usize]| vertices.iter().all(|v| fv.contains(v));
        if let [v] = vertices {
            return Some(Feature {
                kind: FeatureKind::Vertex,
                index: *v,
            });
        }
        let edge = (0..self.edges.len()).find(|&i| contains(&self.edges[i].vertices));
        if let Some(index) = edge {
            return Some(Feature {
                kind: FeatureKind::Edge,
                index,
            });
        }
        (0..self.faces.len())
            .find(|&i| contains(&self.faces[i].vertices))
            .map(|index| Feature {
                kind: FeatureKind::Face,
                index,
            })
    }

    /// The edge directions up to sign, one unit vector per class of parallel edges (a box has
    /// three), in edge order: the edge–edge axes of the separating-axis sweeps.
    pub fn edge_directions(&self) -> Vec<Vec3> {
        let mut dirs: Vec<Vec3> = Vec::new();
        for e in &self.edges {
            let d = (self.vertices[e.vertices[1]] - self.vertices[e.vertices[0]]).normalize();
            if dirs.iter().all(|u| u.cross(&d).norm() > 1e-9) {
                dirs.push(d);
            }
        }
        dirs
    }

    /// The enclosed volume (m³).
    pub fn volume(&self) -> f64 {
        enclosed_volume(&self.vertices, &self.faces)
    }

    /// The mean of the vertices: a point strictly inside a convex solid.
    pub fn centroid(&self) -> Pt3 {
        let sum: Vec3 = self.vertices.iter().map(|v| v.coords).sum();
        Pt3::from(sum / self.vertices.len() as f64)
    }
}

/// The largest absolute coordinate: the scale of relative tolerances.
fn coordinate_scale(vertices: &[Pt3]) -> f64 {
    vertices
        .iter()
        .map(|v| v.coords.amax())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE)
}

/// The volume enclosed by outward face loops (divergence theorem, faces fanned).
fn enclosed_volume(vertices: &[Pt3], faces: &[Face]) -> f64 {
    faces
        .iter()
        .map(|f| {
            if !f.cells.is_empty() {
                return f
                    .cells
                    .iter()
                    .map(|[a, b, c]| a.coords.dot(&b.coords.cross(&c.coords)) / 6.0)
                    .sum();
            }
            let p0 = vertices[f.vertices[0]].coords;
            (1..f.vertices.len() - 1)
                .map(|j| {
                    let (p1, p2) = (
                        vertices[f.vertices[j]].coords,
                        vertices[f.vertices[j + 1]].coords,
                    );
                    p0.dot(&p1.cross(&p2)) / 6.0
                })
                .sum::<f64>()
        })
        .sum()
}

fn make_face(vertices: &[Pt3], loop_: Vec<usize>, scale: f64) -> Option<Face> {
    let n = loop_.len();
    if n < 3 || loop_.iter().any(|&v| v >= vertices.len()) {
        return None;
    }
    // Newell's method: robust for any planar polygon.
    let mut normal = Vec3::zeros();
    for j in 0..n {
        let (a, b) = (vertices[loop_[j]], vertices[loop_[(j + 1) % n]]);
        normal += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let area2 = normal.norm();
    if area2.is_nan() || area2 <= 1e-12 * scale * scale {
        return None;
    }
    normal /= area2;
    let offset = normal.dot(&vertices[loop_[0]].coords);
    let mut side_normals = Vec::with_capacity(n);
    let mut side_offsets = Vec::with_capacity(n);
    for j in 0..n {
        let (a, b) = (vertices[loop_[j]], vertices[loop_[(j + 1) % n]]);
        let m = (b - a).cross(&normal);
        let len = m.norm();
        if len.is_nan() || len <= 1e-12 * scale {
            return None;
        }
        let m = m / len;
        side_normals.push(m);
        side_offsets.push(m.dot(&a.coords));
    }
    Some(Face {
        vertices: loop_,
        normal,
        offset,
        side_normals,
        side_offsets,
        cells: Vec::new(),
    })
}
