//! Convex decomposition of a non-convex fixed part with parry's VHACD (voxel-based approximate
//! convex decomposition), each part's hull computed from the mesh's own triangles clipped to it.

use super::{MeshError, TriangleMesh, convex_hull};
use crate::geometry::Polyhedron;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};

/// Voxels along the mesh's longest side (parry's default).
const RESOLUTION: u32 = 64;
/// The largest concavity a piece may keep, as a fraction of the mesh's size (parry's default).
const CONCAVITY: f64 = 0.01;

/// Points per side of the grid laid over each face triangle to measure the overshoot.
const SURFACE_SAMPLES: usize = 16;

/// Points on a polyhedron's surface: a triangular grid of `n` steps over each face's fan
/// triangles, corners included.
fn surface_points(p: &Polyhedron, n: usize) -> Vec<crate::math::Pt3> {
    let mut out = Vec::new();
    for f in &p.faces {
        let a = p.vertices[f.vertices[0]];
        for k in 1..f.vertices.len() - 1 {
            let (b, c) = (p.vertices[f.vertices[k]], p.vertices[f.vertices[k + 1]]);
            for i in 0..=n {
                for j in 0..=n - i {
                    let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                    out.push(a + (b - a) * u + (c - a) * v);
                }
            }
        }
    }
    out
}

/// Convex pieces approximating a mesh.
#[derive(Clone, Debug)]
pub struct Decomposition {
    /// Ordered by their lowest vertex (lexicographically by x, y, z), then by volume.
    pub pieces: Vec<Polyhedron>,
    /// The mesh's enclosed volume.
    pub mesh_volume: f64,
    /// The sum of the pieces' volumes (overlaps counted twice).
    pub pieces_volume: f64,
    /// How far the pieces reach outside the mesh (m), measured at points sampled over their faces
    /// (a lower bound, within about 1/16 of a face's size): where VHACD's voxels let a piece
    /// overfill a concavity, as a chamfer in an inside corner.
    pub overshoot: f64,
}

impl Decomposition {
    /// `(Σ piece volumes − mesh volume) / mesh volume`: positive where the pieces overfill the
    /// mesh's concavities or overlap each other, negative where they leave parts of it out.
    pub fn volume_error(&self) -> f64 {
        (self.pieces_volume - self.mesh_volume) / self.mesh_volume
    }
}

/// Decomposes `mesh` into at most `max_pieces` convex pieces.
pub fn decompose(mesh: &TriangleMesh, max_pieces: usize) -> Result<Decomposition, MeshError> {
    let points: Vec<PVec> = mesh
        .vertices
        .iter()
        .map(|p| PVec::new(p.x, p.y, p.z))
        .collect();
    let params = VHACDParameters {
        resolution: RESOLUTION,
        concavity: CONCAVITY,
        max_convex_hulls: max_pieces.max(1) as u32,
        ..Default::default()
    };
    let vhacd = VHACD::decompose(&params, &points, &mesh.triangles, true);
    let mut pieces = Vec::new();
    for (hull_points, _) in vhacd.compute_exact_convex_hulls(&points, &mesh.triangles) {
        let p: Vec<_> = hull_points
            .iter()
            .map(|v| crate::math::Pt3::new(v.x, v.y, v.z))
            .collect();
        match convex_hull(&p) {
            Ok(h) => pieces.push(h),
            // A sliver of no volume adds nothing to the part; its absence shows in the volume
            // error.
            Err(MeshError::ZeroVolume) => {}
            // The mesh was closed and oriented; a piece VHACD made from it that is no convex
            // polyhedron is the decomposition's failure, and the message must say so.
            Err(e) => {
                return Err(MeshError::Decomposition(format!(
                    "comply's convex decomposition (VHACD) of this closed mesh made a piece it cannot use ({e}); the mesh itself passed its checks: split the part into convex pieces by hand (`pieces = [...]`), or report this mesh to comply"
                )));
            }
        }
    }
    if pieces.is_empty() {
        return Err(MeshError::Decomposition(
            "the convex decomposition (VHACD) produced no piece with a volume".into(),
        ));
    }
    if pieces.len() > max_pieces {
        return Err(MeshError::Decomposition(format!(
            "the convex decomposition (VHACD) needs {} pieces; at most {max_pieces} are left",
            pieces.len()
        )));
    }
    let lowest = |p: &Polyhedron| {
        let v = p.vertices[0];
        [v.x, v.y, v.z]
    };
    pieces.sort_by(|a, b| {
        let (la, lb) = (lowest(a), lowest(b));
        la[0]
            .total_cmp(&lb[0])
            .then(la[1].total_cmp(&lb[1]))
            .then(la[2].total_cmp(&lb[2]))
            .then(a.volume().total_cmp(&b.volume()))
    });
    let pieces_volume = pieces.iter().map(Polyhedron::volume).sum();
    let solid = TriMesh::with_flags(points, mesh.triangles.clone(), TriMeshFlags::ORIENTED)
        .map_err(|e| {
            MeshError::Decomposition(format!(
                "comply cannot measure its convex decomposition against the mesh (parry refuses the closed mesh: {e:?}); split the part into convex pieces by hand (`pieces = [...]`), or report this mesh to comply"
            ))
        })?;
    let outside = |x: PVec| {
        let proj = solid.project_local_point(x, false);
        if proj.is_inside {
            0.0
        } else {
            (x - proj.point).length()
        }
    };
    let overshoot = pieces
        .iter()
        .flat_map(|p| surface_points(p, SURFACE_SAMPLES))
        .map(|v| outside(PVec::new(v.x, v.y, v.z)))
        .fold(0.0, f64::max);
    Ok(Decomposition {
        pieces,
        mesh_volume: mesh.volume(),
        pieces_volume,
        overshoot,
    })
}
