//! Buffers shared with the shaders: `#[repr(C)]` `Pod` twins of the WGSL structs in
//! `shaders/scene.wgsl` and `shaders/rng_check.wgsl` (checked against naga's layouter in
//! tests/gpu_shaders.rs), and the packing of a task's geometry into them. No `vec3` in buffers:
//! points are `vec4<f32>` with `w` unused or an offset.

use super::error::GpuError;
use crate::geometry::{Polyhedron, Primitive};
use crate::math::Vec3;
use crate::task::Task;
use bytemuck::{Pod, Zeroable};

/// Twin of WGSL `Poly`: a polyhedron's features as ranges of the geometry buffers.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPoly {
    pub vertex_start: u32,
    pub vertex_count: u32,
    pub edge_start: u32,
    pub edge_count: u32,
    pub face_start: u32,
    pub face_count: u32,
    pub dir_start: u32,
    pub dir_count: u32,
}

/// Twin of WGSL `Params` (uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    pub nominal_position: [f32; 4],
    pub nominal_rotation: [f32; 4],
    pub direction: [f32; 4],
    pub uncertainty: [f32; 4],
    pub moving_center: [f32; 4],
    pub moving_half: [f32; 4],
    pub seed: u32,
    pub base_lo: u32,
    pub base_hi: u32,
    pub count: u32,
    pub delta: f32,
    pub piece_count: u32,
    pub capacity: u32,
    pub keep: u32,
    pub row: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    pub moving: GpuPoly,
}

/// Twin of WGSL `Face`: the plane, the sides, and `support`, the polyhedron's lowest projection
/// on the normal (it spans `[support, offset]` along it).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuFace {
    pub plane: [f32; 4],
    pub side_start: u32,
    pub side_count: u32,
    pub support: f32,
    pub _pad0: u32,
}

/// Twin of WGSL `Edge`: absolute vertex and face indices.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuEdge {
    pub a: u32,
    pub b: u32,
    pub f0: u32,
    pub f1: u32,
}

/// Twin of WGSL `Piece`: bounds, a box's half axes (`w = 1`; all zero for other shapes), and
/// the polyhedron.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPiece {
    pub aabb_min: [f32; 4],
    pub aabb_max: [f32; 4],
    pub half_axes: [[f32; 4]; 3],
    pub poly: GpuPoly,
}

/// Twin of WGSL `RngParams` (shaders/rng_check.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RngParams {
    pub seed: u32,
    pub base_lo: u32,
    pub base_hi: u32,
    pub count: u32,
    pub draw: u32,
    pub row: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// The most vertices a moving part may have on the GPU path: the sweep and the classification
/// loop over them per axis and per face.
pub const MAX_MOVING_VERTICES: usize = 4096;

/// Mesa's llvmpipe (lavapipe, and GL on llvmpipe) ends every shader loop once an invocation has
/// run this many loop iterations in all, counted over all its loops together (gallivm's
/// `LP_MAX_TGSI_LOOP_ITERATIONS`): a guard against hangs that silently truncates longer work.
pub const LLVMPIPE_LOOP_LIMIT: u64 = 65_535;

/// A task's geometry packed for the shaders: the moving part in its local frame, the fixed
/// pieces in world coordinates.
#[derive(Clone, Debug, Default)]
pub struct GpuScene {
    pub points: Vec<[f32; 4]>,
    pub faces: Vec<GpuFace>,
    pub edges: Vec<GpuEdge>,
    pub pieces: Vec<GpuPiece>,
    pub moving: GpuPoly,
    /// The moving part's local bounding box: centre and half extents (m), as `Params` carries
    /// them.
    pub moving_center: [f32; 3],
    pub moving_half: [f32; 3],
    /// Whether the shaders may compute the moving part's features in closed form (WGSL
    /// `MOVING_BOX`): it is a box centred on its local origin whose packed vertices, edges, faces,
    /// face sides and edge directions equal those closed forms (see [`BOX_EDGES`]).
    pub moving_box: bool,
    /// The most loop iterations one sample can run in the sweep and classification shaders
    /// (every piece within reach, every gap within δ): see [`LLVMPIPE_LOOP_LIMIT`].
    pub loop_bound: u64,
}

/// A box's edges as local vertex pairs, in the order src/geometry/boxes.rs gives them (vertex
/// bit `k` set = coordinate `k` at `+half[k]`; edges sorted by pair). The shaders' prelude packs
/// it as `BOX_EDGE_A`, `BOX_EDGE_B` (see `shaders::prelude`).
pub const BOX_EDGES: [[u32; 2]; 12] = [
    [0, 1],
    [0, 2],
    [0, 4],
    [1, 3],
    [1, 5],
    [2, 3],
    [2, 6],
    [3, 7],
    [4, 5],
    [4, 6],
    [5, 7],
    [6, 7],
];

/// The worst-case loop iterations of one sample against one piece, loop by loop as in
/// shaders/sweep.wgsl and shaders/classify.wgsl: `V`, `E`, `F`, `D` count vertices, edges,
/// faces and edge directions; projecting a box takes no loop. A face's sides sum to `2E` over
/// a polyhedron. Counted as for a mesh moving part even where a box's features are computed
/// without loops (`MOVING_BOX`): the bound only has to hold.
fn piece_loop_bound(m: &GpuPoly, moving_box: bool, p: &GpuPoly, piece_box: bool) -> u64 {
    let (mv, me, mf, md) = [m.vertex_count, m.edge_count, m.face_count, m.dir_count]
        .map(u64::from)
        .into();
    let (pv, pe, pf, pd) = [p.vertex_count, p.edge_count, p.face_count, p.dir_count]
        .map(u64::from)
        .into();
    let project_m = if moving_box { 0 } else { mv };
    let project_p = if piece_box { 0 } else { pv };
    let sweep =
        mf * (1 + project_p) + pf * (1 + project_m) + pd * (1 + md * (1 + project_m + project_p));
    // The fixed edges: one pass for the near mask, one per near edge over the moving edges.
    let classify = pf + mv * (pf + 2 * pe) + pv * (1 + mf + 2 * me) + pe * (2 + me);
    // Per piece, in the sweep and in the classification: its bit in the near mask, the mask's
    // loop and the loop over 32 pieces at a time.
    sweep + classify + 6
}

fn v4(v: &Vec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

impl GpuScene {
    pub fn new(task: &Task) -> Result<Self, GpuError> {
        let scene = &task.scene;
        let n = scene.moving.shape.vertices.len();
        if n > MAX_MOVING_VERTICES {
            return Err(GpuError::Unsupported(format!(
                "the moving part has {n} vertices; the GPU path takes at most {MAX_MOVING_VERTICES}"
            )));
        }
        let mut s = GpuScene::default();
        s.moving = s.push(&scene.moving.shape);
        let bounds = crate::geometry::Aabb::from_points(&scene.moving.shape.vertices);
        let (center, half) = (
            (bounds.min.coords + bounds.max.coords) / 2.0,
            (bounds.max - bounds.min) / 2.0,
        );
        s.moving_center = [center.x as f32, center.y as f32, center.z as f32];
        s.moving_half = [half.x as f32, half.y as f32, half.z as f32];
        let moving_box = scene.moving.primitive.is_box();
        s.moving_box = moving_box && s.box_closed_forms_hold();
        // Drawing, sorting and aggregating a sample: the contact ids (16) twice, their sort
        // (16·15/2), a few table probes and the `keep` representatives.
        s.loop_bound = 1024 + task.sampling.keep as u64;
        for piece in &scene.pieces {
            let poly = s.push(&piece.world);
            // Boxes are projected in closed form; any other convex shape by its vertices.
            let half_axes = match piece.primitive {
                Primitive::Box(size) => {
                    let r = piece.pose.rotation.to_rotation_matrix();
                    [0, 1, 2].map(|k| v4(&(r.matrix().column(k) * size[k] / 2.0), 1.0))
                }
                Primitive::Convex(_) => [[0.0; 4]; 3],
            };
            s.loop_bound +=
                piece_loop_bound(&s.moving, moving_box, &poly, piece.primitive.is_box());
            s.pieces.push(GpuPiece {
                aabb_min: v4(&piece.aabb.min.coords, 0.0),
                aabb_max: v4(&piece.aabb.max.coords, 0.0),
                half_axes,
                poly,
            });
        }
        Ok(s)
    }

    /// Whether the packed moving part is exactly what shaders/scene.wgsl computes for a box of
    /// half extents `moving_half` about the origin. Compared with `==` on f32, so a zero's sign
    /// may differ: the shaders only multiply and add those components.
    fn box_closed_forms_hold(&self) -> bool {
        let m = self.moving;
        let h = self.moving_half;
        let unit = |k: usize, s: f32| {
            let mut v = [0.0f32; 3];
            v[k] = s;
            v
        };
        let xyz = |p: [f32; 4]| [p[0], p[1], p[2]];
        let counts = (m.vertex_count, m.edge_count, m.face_count, m.dir_count) == (8, 12, 6, 3);
        if !counts || self.moving_center != [0.0; 3] {
            return false;
        }
        let vertices = (0..8usize).all(|i| {
            let v = self.points[m.vertex_start as usize + i];
            (0..3).all(|k| v[k] == if i >> k & 1 == 1 { h[k] } else { -h[k] })
        });
        let edges = BOX_EDGES.iter().enumerate().all(|(e, pair)| {
            let edge = self.edges[m.edge_start as usize + e];
            [edge.a, edge.b] == pair.map(|v| v + m.vertex_start)
        });
        let faces = (0..6usize).all(|f| {
            let face = self.faces[m.face_start as usize + f];
            let (k, s) = (f / 2, if f % 2 == 0 { 1.0 } else { -1.0 });
            let sides: Vec<[f32; 4]> = (0..face.side_count)
                .map(|j| self.points[(face.side_start + j) as usize])
                .collect();
            // The four sides ±x_a = h_a, in any order (`covers` tests them all).
            let want = [(k + 1) % 3, (k + 2) % 3].into_iter().flat_map(|a| {
                [1.0, -1.0].map(|s| {
                    let n = unit(a, s);
                    [n[0], n[1], n[2], h[a]]
                })
            });
            let mut sides_match = sides.len() == 4;
            for w in want {
                sides_match &= sides.contains(&w);
            }
            xyz(face.plane) == unit(k, s)
                && face.plane[3] == h[k]
                && face.support == -h[k]
                && sides_match
        });
        let dirs = (0..3usize).all(|i| xyz(self.points[m.dir_start as usize + i]) == unit(i, 1.0));
        vertices && edges && faces && dirs
    }

    fn push(&mut self, p: &Polyhedron) -> GpuPoly {
        let vertex_start = self.points.len() as u32;
        self.points
            .extend(p.vertices.iter().map(|v| v4(&v.coords, 0.0)));
        let face_start = self.faces.len() as u32;
        for f in &p.faces {
            let side_start = self.points.len() as u32;
            self.points.extend(
                f.side_normals
                    .iter()
                    .zip(&f.side_offsets)
                    .map(|(m, c)| v4(m, *c)),
            );
            self.faces.push(GpuFace {
                plane: v4(&f.normal, f.offset),
                side_start,
                side_count: f.side_normals.len() as u32,
                support: p
                    .vertices
                    .iter()
                    .map(|v| f.normal.dot(&v.coords))
                    .fold(f64::INFINITY, f64::min) as f32,
                ..Default::default()
            });
        }
        let edge_start = self.edges.len() as u32;
        self.edges.extend(p.edges.iter().map(|e| GpuEdge {
            a: vertex_start + e.vertices[0] as u32,
            b: vertex_start + e.vertices[1] as u32,
            f0: face_start + e.faces[0] as u32,
            f1: face_start + e.faces[1] as u32,
        }));
        let dir_start = self.points.len() as u32;
        let dirs = unique_directions(p);
        self.points.extend(dirs.iter().map(|d| v4(d, 0.0)));
        GpuPoly {
            vertex_start,
            vertex_count: p.vertices.len() as u32,
            edge_start,
            edge_count: p.edges.len() as u32,
            face_start,
            face_count: p.faces.len() as u32,
            dir_start,
            dir_count: dirs.len() as u32,
        }
    }
}

/// The polyhedron's edge directions up to sign, one per parallel class (a box has three): the
/// edge–edge axes of the separating-axis sweep.
fn unique_directions(p: &Polyhedron) -> Vec<Vec3> {
    let mut dirs: Vec<Vec3> = Vec::new();
    for e in &p.edges {
        let d = (p.vertices[e.vertices[1]] - p.vertices[e.vertices[0]]).normalize();
        if dirs.iter().all(|u| u.cross(&d).norm() > 1e-9) {
            dirs.push(d);
        }
    }
    dirs
}
