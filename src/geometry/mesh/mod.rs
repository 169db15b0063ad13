//! Triangle meshes read from STL and OBJ files (docs/design.md §3): repaired as CAD exports need
//! ([`Repair`]: near-duplicate vertices welded, T-junctions split, degenerate triangles dropped),
//! checked to be closed, oriented manifolds enclosing a volume, then turned into labelled convex
//! polyhedra — a convex hull with coplanar triangles merged into planar faces ([`convex_hull`]),
//! or for a non-convex fixed part, convex pieces from parry's VHACD ([`decompose`]).

mod decompose;
mod hull;
mod read;
mod repair;
mod surface;

pub use decompose::{Decomposition, decompose};
pub use hull::{CONVEX_TOLERANCE, FLATNESS, convex_hull};
pub use read::{MeshFormat, read_mesh, read_obj, read_stl};
pub use repair::{REPAIR_TOLERANCE, Repair};
pub use surface::surface;

use crate::math::{Pt3, Vec3};
use std::collections::HashMap;

/// The largest coordinate a mesh may have, in its file's units: far beyond any part, and far
/// from where volumes (coordinates cubed) overflow.
pub const MAX_COORDINATE: f64 = 1e9;

/// Why a mesh cannot be used. Coordinates in messages are in the file's own units.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    /// The bytes do not parse as the format.
    #[error("it is not a readable {format} file: {why}")]
    Unreadable {
        /// `STL` or `OBJ`.
        format: &'static str,
        /// The reader's complaint: stl_io's or tobj's, or comply's check of the STL's size.
        why: String,
    },
    /// No triangle is left: the file has none, or each repeats a vertex once equal points are
    /// welded (or, in a repair, is degenerate).
    #[error("it holds no triangles")]
    Empty,
    /// Triangle `triangle` names point `vertex`, past the `points` there are (a library caller's
    /// mesh; the readers check their files' indices).
    #[error("triangle {triangle} names vertex {vertex}, but there are only {points} vertices")]
    BadIndex {
        /// The triangle's position.
        triangle: usize,
        /// The index it names.
        vertex: usize,
        /// How many points there are.
        points: usize,
    },
    /// Point `.0` (its position among the points read) has a NaN or infinite coordinate.
    #[error("vertex {0} has a coordinate that is not a finite number")]
    NonFinite(usize),
    /// Point `.0` has a coordinate beyond ±[`MAX_COORDINATE`].
    #[error("vertex {0} has a coordinate beyond ±{max:e} (in the file's units)", max = MAX_COORDINATE)]
    TooFar(usize),
    /// The edge between the two points borders only one triangle: the surface has a hole.
    #[error("it is not closed: the edge from {} to {} borders only one triangle", point(.0), point(.1))]
    NotClosed([f64; 3], [f64; 3]),
    /// The edge between the two points borders `.2` triangles, more than two.
    #[error("it is not a manifold: the edge from {} to {} borders {} triangles", point(.0), point(.1), .2)]
    NotManifold([f64; 3], [f64; 3], usize),
    /// Two triangles run the edge between the two points in the same direction: some triangle
    /// is wound against its neighbours.
    #[error("it is not consistently oriented: two triangles run the edge from {} to {} the same way", point(.0), point(.1))]
    NotOriented([f64; 3], [f64; 3]),
    /// The volume is NaN or at most `1e-12 e³` (`e` the largest bounding-box side), or a hull
    /// is asked of fewer than 4 points.
    #[error("it encloses no volume (its points lie in a plane or on a line)")]
    ZeroVolume,
    /// parry's hull of the points fails, or its merged faces make no polyhedron (a merged face
    /// that is not one simple polygon, or a [`GeometryError`](crate::geometry::GeometryError));
    /// the reason.
    #[error("its convex hull cannot be made into a polyhedron: {0}")]
    Hull(String),
    /// The convex decomposition fails: VHACD yields no piece with a volume or more pieces than
    /// are left, or parry refuses the mesh for measuring the overshoot; the whole message.
    #[error("{0}")]
    Decomposition(String),
}

fn point(p: &[f64; 3]) -> String {
    format!("({}, {}, {})", p[0], p[1], p[2])
}

/// Refuses a triangle naming a point that does not exist, and a non-finite coordinate or one
/// beyond ±[`MAX_COORDINATE`], naming the point.
fn check_coordinates(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> Result<(), MeshError> {
    if let Some((t, &v)) = triangles
        .iter()
        .enumerate()
        .find_map(|(t, tri)| tri.iter().find(|&&v| v >= points.len()).map(|v| (t, v)))
    {
        return Err(MeshError::BadIndex {
            triangle: t,
            vertex: v,
            points: points.len(),
        });
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(MeshError::NonFinite(i));
    }
    if let Some(i) = points
        .iter()
        .position(|p| p.iter().any(|c| c.abs() > MAX_COORDINATE))
    {
        return Err(MeshError::TooFar(i));
    }
    Ok(())
}

/// The points that `triangles` use, exactly equal ones welded (`+ 0.0` turns −0 into +0), in
/// order of first use, and the triangles as indices into them (some may now repeat a vertex).
fn weld_exactly(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> (Vec<Pt3>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertices: Vec<Pt3> = Vec::new();
    let mut remap = vec![u32::MAX; points.len()];
    let mut tris = Vec::with_capacity(triangles.len());
    for t in triangles {
        let mut w = [0u32; 3];
        for (k, &v) in t.iter().enumerate() {
            if remap[v] == u32::MAX {
                let p = points[v].map(|c| c + 0.0);
                remap[v] = *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                    vertices.push(Pt3::new(p[0], p[1], p[2]));
                    (vertices.len() - 1) as u32
                });
            }
            w[k] = remap[v];
        }
        tris.push(w);
    }
    (vertices, tris)
}

fn repeats_a_vertex(t: [u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[2] == t[0]
}

/// A closed, consistently oriented triangle mesh (outward normals) enclosing a positive volume.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    /// Distinct vertices (exactly equal coordinates welded; in a [repaired](TriangleMesh::repaired)
    /// mesh, those within its tolerance too), in order of first use.
    pub vertices: Vec<Pt3>,
    /// Counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Welds exactly equal vertices, drops triangles that repeat a vertex, and checks that the
    /// result is a closed, consistently oriented manifold with a positive volume; a mesh whose
    /// triangles all face inward is turned outward. Nothing else is repaired: for meshes as CAD
    /// exporters write them (near-duplicate vertices, T-junctions, slivers) use
    /// [`TriangleMesh::repaired`].
    pub fn new(points: Vec<[f64; 3]>, triangles: Vec<[usize; 3]>) -> Result<Self, MeshError> {
        check_coordinates(&points, &triangles)?;
        let (vertices, mut tris) = weld_exactly(&points, &triangles);
        tris.retain(|&t| !repeats_a_vertex(t));
        TriangleMesh::closed(vertices, tris)
    }

    /// The mesh of `vertices` and `triangles` (indices into them, none repeating a vertex), if
    /// it is a closed, consistently oriented manifold with a positive volume; turned outward.
    fn closed(vertices: Vec<Pt3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        let mut mesh = TriangleMesh {
            vertices,
            triangles,
        };
        mesh.check_manifold()?;
        let volume = mesh.volume();
        let extent = mesh.extent();
        if volume.abs().is_nan() || volume.abs() <= 1e-12 * extent.powi(3) {
            return Err(MeshError::ZeroVolume);
        }
        if volume < 0.0 {
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
        }
        Ok(mesh)
    }

    /// Every edge is run once in each direction: by exactly two triangles, oppositely.
    fn check_manifold(&self) -> Result<(), MeshError> {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        let mut undirected: Vec<(u32, u32)> = directed
            .keys()
            .map(|&(a, b)| (a.min(b), a.max(b)))
            .collect();
        undirected.sort_unstable();
        undirected.dedup();
        let at = |v: u32| {
            let p = self.vertices[v as usize];
            [p.x, p.y, p.z]
        };
        for (a, b) in undirected {
            let f = directed.get(&(a, b)).copied().unwrap_or(0);
            let g = directed.get(&(b, a)).copied().unwrap_or(0);
            match (f, g) {
                (1, 1) => {}
                _ if f + g == 1 => return Err(MeshError::NotClosed(at(a), at(b))),
                _ if f + g > 2 => return Err(MeshError::NotManifold(at(a), at(b), f + g)),
                _ => return Err(MeshError::NotOriented(at(a), at(b))),
            }
        }
        Ok(())
    }

    /// The enclosed volume (divergence theorem; positive for outward triangles).
    pub fn volume(&self) -> f64 {
        let origin = self.vertices[0].coords;
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| self.vertices[v as usize].coords - origin);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// The largest extent of the mesh's bounding box along an axis.
    pub fn extent(&self) -> f64 {
        let (lo, hi) = self.vertices.iter().fold(
            (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
        );
        (hi - lo).max()
    }

    /// The same mesh with every coordinate divided by `divisor` (1000 for a file in mm): a
    /// division, not a multiplication by 0.001, so that `15 mm` is exactly the metre value `0.015`.
    pub fn scaled_down(&self, divisor: f64) -> Self {
        TriangleMesh {
            vertices: self
                .vertices
                .iter()
                .map(|p| Pt3::from(p.coords / divisor))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube's 8 corners and 12 outward triangles.
    pub(crate) fn cube() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let p = (0..8)
            .map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (p, t)
    }

    #[test]
    fn a_cube_is_a_closed_manifold_of_volume_one() {
        let (p, t) = cube();
        let m = TriangleMesh::new(p, t).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_inward_cube_is_turned_outward() {
        let (p, mut t) = cube();
        for x in &mut t {
            x.swap(0, 1);
        }
        let m = TriangleMesh::new(p, t).unwrap();
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn open_non_manifold_flipped_and_flat_meshes_are_refused() {
        let (p, t) = cube();
        let open = TriangleMesh::new(p.clone(), t[1..].to_vec());
        assert!(matches!(open, Err(MeshError::NotClosed(..))), "{open:?}");
        let mut three = t.clone();
        three.push([0, 2, 7]);
        three.push([0, 7, 2]);
        three.push([0, 3, 2]);
        let nm = TriangleMesh::new(p.clone(), three);
        assert!(matches!(nm, Err(MeshError::NotManifold(..))), "{nm:?}");
        let mut flipped = t.clone();
        flipped[0].swap(0, 1);
        flipped[1].swap(0, 1);
        let f = TriangleMesh::new(p.clone(), flipped);
        assert!(
            matches!(
                f,
                Err(MeshError::NotOriented(..)) | Err(MeshError::NotClosed(..))
            ),
            "{f:?}"
        );
        // A triangle, both sides: closed and oriented, but flat.
        let tri = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        let flat = TriangleMesh::new(tri, vec![[0, 1, 2], [0, 2, 1]]);
        assert_eq!(flat, Err(MeshError::ZeroVolume));
        let mut far = p.clone();
        far[5][2] = -2e9;
        assert_eq!(TriangleMesh::new(far, t.clone()), Err(MeshError::TooFar(5)));
        let mut nan = p;
        nan[3][1] = f64::NAN;
        assert_eq!(TriangleMesh::new(nan, t), Err(MeshError::NonFinite(3)));
    }

    #[test]
    fn duplicate_vertices_and_signed_zeros_are_welded() {
        let (mut p, mut t) = cube();
        // A second copy of vertex 0 written as −0.
        p.push([-0.0, 0.0, -0.0]);
        t[0][0] = 8;
        let m = TriangleMesh::new(p, t).unwrap();
        assert_eq!(m.vertices.len(), 8);
    }

    #[test]
    fn millimetres_become_exact_metres() {
        let (p, t) = cube();
        let p = p.into_iter().map(|v| v.map(|c| c * 15.0)).collect();
        let m = TriangleMesh::new(p, t).unwrap().scaled_down(1000.0);
        assert!(m.vertices.iter().any(|v| v.x == 0.015));
    }

    #[test]
    fn a_triangle_naming_a_point_that_does_not_exist_is_an_error_not_a_panic() {
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let bad = vec![[0, 1, 2], [0, 2, 7]];
        let want = || MeshError::BadIndex {
            triangle: 1,
            vertex: 7,
            points: 3,
        };
        assert_eq!(TriangleMesh::new(points.clone(), bad.clone()), Err(want()));
        assert_eq!(TriangleMesh::repaired(points, bad).map(|_| ()), Err(want()));
    }
}
