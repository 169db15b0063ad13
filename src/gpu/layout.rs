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
///
/// Starts are absolute indices into the buffers of [`GpuScene`], which hold every polyhedron of
/// the task one after the other. Coordinates are in the polyhedron's own frame: the local frame
/// for the moving part, world for a fixed piece. 32 bytes, field for field as in WGSL.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPoly {
    /// Index in `points` of the first vertex (xyz in m, `w = 0`); WGSL `Poly.vertex_start`.
    pub vertex_start: u32,
    /// Vertices, in [`Polyhedron::vertices`] order; WGSL `Poly.vertex_count`.
    pub vertex_count: u32,
    /// Index in `edges` of the first edge; WGSL `Poly.edge_start`.
    pub edge_start: u32,
    /// Edges, in [`Polyhedron::edges`] order (sorted by vertex pair); WGSL `Poly.edge_count`.
    pub edge_count: u32,
    /// Index in `faces` of the first face; WGSL `Poly.face_start`.
    pub face_start: u32,
    /// Faces, in [`Polyhedron::faces`] order; WGSL `Poly.face_count`.
    pub face_count: u32,
    /// Index in `points` of the first unique edge direction (unit, xyz; `w = 0`); WGSL
    /// `Poly.dir_start`.
    pub dir_start: u32,
    /// Edge directions up to sign, one per class of parallel edges (a box has 3): the
    /// edge–edge axes of the sweep; WGSL `Poly.dir_count`.
    pub dir_count: u32,
}

/// Twin of WGSL `Params` in shaders/scene.wgsl, the uniform at binding `PARAMS`: the task's
/// parameters in f32, and the range of samples of one dispatch.
///
/// 176 bytes; `moving` at byte 144. [`GpuSampler`](crate::gpu::GpuSampler) fills it once from
/// the task and rewrites `base_lo`, `base_hi`, `count` and `row` before each dispatch.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// The moving part's nominal start position, its local origin in world coordinates (m,
    /// xyz; `w = 0`); WGSL `Params.nominal_position`.
    pub nominal_position: [f32; 4],
    /// The nominal start rotation, local frame to world, as a unit quaternion `[i, j, k, w]`
    /// (vector part first); WGSL `Params.nominal_rotation`.
    pub nominal_rotation: [f32; 4],
    /// The unit approach direction `d₀` (world axes, xyz; `w = 0`); WGSL `Params.direction`.
    pub direction: [f32; 4],
    /// `[position radius (m), orientation radius (rad), direction-cap half-angle (rad),
    /// travel (m)]`: the task's `uncertainty.position`, `.orientation`, `.velocity` and
    /// `motion.travel`; WGSL `Params.uncertainty`.
    pub uncertainty: [f32; 4],
    /// The centre of the moving part's local bounding box (m, local frame, xyz), and `w = 1`
    /// when the part is a box (`Primitive::Box`) so that its projections are taken in closed
    /// form from that box, `w = 0` to project its vertices; WGSL `Params.moving_center`. Not the
    /// same test as `MOVING_BOX` (see [`GpuScene::moving_box`]).
    pub moving_center: [f32; 4],
    /// The half extents of the moving part's local bounding box (m, xyz; `w = 0`); WGSL
    /// `Params.moving_half`.
    pub moving_half: [f32; 4],
    /// The generator's seed (`task.sampling.seed`): the first word of every `pcg4d` input;
    /// WGSL `Params.seed`.
    pub seed: u32,
    /// The low 32 bits of the dispatch's first sample index; invocation `i` samples index
    /// `base + i` (u64, with carry). WGSL `Params.base_lo`.
    pub base_lo: u32,
    /// The high 32 bits of the dispatch's first sample index; WGSL `Params.base_hi`.
    pub base_hi: u32,
    /// Samples in this dispatch: invocations `i ≥ count` do nothing; WGSL `Params.count`.
    pub count: u32,
    /// The contact tolerance δ (m, `task.contact.tolerance`); WGSL `Params.delta`.
    pub delta: f32,
    /// Fixed pieces, the length of the `pieces` buffer; WGSL `Params.piece_count`.
    pub piece_count: u32,
    /// Slots of the state table (default [`TABLE_CAPACITY`](crate::gpu::TABLE_CAPACITY));
    /// WGSL `Params.capacity`.
    pub capacity: u32,
    /// Representatives kept per state-table slot (`task.sampling.keep`, at most
    /// [`MAX_GPU_KEEP`](crate::gpu::MAX_GPU_KEEP)); WGSL `Params.keep`.
    pub keep: u32,
    /// Invocations per row of the 2-D dispatch (workgroups per row × `WORKGROUP`): invocation
    /// `gid` is `i = gid.x + gid.y · row`; WGSL `Params.row`.
    pub row: u32,
    /// Zero; with `_pad1` and `_pad2` it puts `moving` at byte 144, the 16-byte alignment that
    /// a struct member of a uniform needs. WGSL `Params._pad0`.
    pub _pad0: u32,
    /// Zero (see `_pad0`); WGSL `Params._pad1`.
    pub _pad1: u32,
    /// Zero (see `_pad0`); WGSL `Params._pad2`.
    pub _pad2: u32,
    /// The moving part's ranges in the geometry buffers, in its local frame
    /// ([`GpuScene::moving`]); WGSL `Params.moving`.
    pub moving: GpuPoly,
}

/// Twin of WGSL `Face`: the plane, the sides, and `support`, the polyhedron's lowest projection
/// on the normal (it spans `[support, offset]` along it).
///
/// In the polyhedron's frame (local for the moving part, world for a fixed piece). 32 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuFace {
    /// `[n, offset]`: the outward unit normal `n` (xyz) and the offset (m, w) of the plane
    /// `n · x = offset`; WGSL `Face.plane`.
    pub plane: [f32; 4],
    /// Index in `points` of the face's first side: its in-plane outward unit normal `m` (xyz)
    /// and offset `c` (m, w); a point `x` is over the face when `m · x ≤ c` for every side.
    /// WGSL `Face.side_start`.
    pub side_start: u32,
    /// Sides, one per corner, counter-clockwise seen from outside; WGSL `Face.side_count`.
    pub side_count: u32,
    /// The least `n · v` (m) over the polyhedron's vertices `v`, computed in f64; WGSL
    /// `Face.support`.
    pub support: f32,
    /// Triangles of a fixed surface's face (a planar region, [`Face::cells`]): then its side
    /// range holds their corners instead, three points each (xyz, `w = 0`), `side_count` being
    /// three times this, and a point is over the face when it is within the grown distance of
    /// one of them in the plane. Zero for a convex polygon face. It also makes the size 32
    /// bytes, the stride WGSL gives `array<Face>` (its `vec4` aligns it to 16). WGSL
    /// `Face.cells`.
    ///
    /// [`Face::cells`]: crate::geometry::Face::cells
    pub cells: u32,
}

/// Twin of WGSL `Edge`: absolute vertex and face indices.
///
/// Absolute: the polyhedron's `vertex_start` or `face_start` is already added. 16 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuEdge {
    /// Index in `points` of the lower-numbered end; WGSL `Edge.a`.
    pub a: u32,
    /// Index in `points` of the other end; WGSL `Edge.b`.
    pub b: u32,
    /// Index in `faces` of the lower-numbered face meeting at the edge; WGSL `Edge.f0` (no
    /// shader reads it yet).
    pub f0: u32,
    /// Index in `faces` of the other face meeting at the edge; WGSL `Edge.f1` (no shader reads
    /// it yet).
    pub f1: u32,
}

/// Twin of WGSL `Piece`: bounds, a box's half axes (`w = 1`; all zero for other shapes), and
/// the polyhedron.
///
/// One fixed piece, in world coordinates. 128 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPiece {
    /// The lower corner of the piece's bounds (m, world axes, xyz; `w = 0`); WGSL
    /// `Piece.aabb_min`.
    pub aabb_min: [f32; 4],
    /// The upper corner of the piece's bounds (m, world axes, xyz; `w = 0`); WGSL
    /// `Piece.aabb_max`.
    pub aabb_max: [f32; 4],
    /// For a box: its local axes in world coordinates, each scaled by half the box's size
    /// along it (m, xyz), `w = 1`; the box is centred on its bounds. All zero for a convex
    /// piece, whose projections are taken over its vertices. WGSL `Piece.half_axes`.
    pub half_axes: [[f32; 4]; 3],
    /// The piece's ranges in the geometry buffers (world frame); WGSL `Piece.poly`.
    pub poly: GpuPoly,
    /// For a fixed surface (`Primitive::Surface`): the index in `points` of its first triangle's
    /// first corner, the triangles being its faces' cells one after the other (three points
    /// each). The sweep takes a surface triangle by triangle. WGSL `Piece.tri_start`.
    pub tri_start: u32,
    /// The surface's triangles; zero for a convex piece. WGSL `Piece.tri_count`.
    pub tri_count: u32,
    /// Zero: with `_pad1`, pads the struct to 128 bytes, the stride of `array<Piece>` (16-byte
    /// aligned). WGSL `Piece._pad0`.
    pub _pad0: u32,
    /// Zero (see `_pad0`); WGSL `Piece._pad1`.
    pub _pad1: u32,
}

/// Twin of WGSL `RngParams` (shaders/rng_check.wgsl).
///
/// The uniform at binding `RNG_PARAMS` of the generator check
/// ([`rng_words`](crate::gpu::rng_words)). 32 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RngParams {
    /// The generator's seed, the first word of every `pcg4d` input; WGSL `RngParams.seed`.
    pub seed: u32,
    /// The low 32 bits of the first sample index; invocation `i` draws for index `base + i`
    /// (u64, with carry). WGSL `RngParams.base_lo`.
    pub base_lo: u32,
    /// The high 32 bits of the first sample index; WGSL `RngParams.base_hi`.
    pub base_hi: u32,
    /// Samples to draw for: invocations `i ≥ count` do nothing; WGSL `RngParams.count`.
    pub count: u32,
    /// The draw number, the last word of the `pcg4d` input (`random::draw`); WGSL
    /// `RngParams.draw`.
    pub draw: u32,
    /// Invocations per row of the 2-D dispatch: invocation `gid` is `i = gid.x + gid.y · row`;
    /// WGSL `RngParams.row`.
    pub row: u32,
    /// Zero: with `_pad1`, pads the struct to 32 bytes as in WGSL; WGSL `RngParams._pad0`.
    pub _pad0: u32,
    /// Zero (see `_pad0`); WGSL `RngParams._pad1`.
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
///
/// Every buffer holds the moving part first, then the fixed pieces in `task.scene.pieces` order;
/// per polyhedron, `points` holds its vertices, then each face's sides, then its edge directions.
#[derive(Clone, Debug, Default)]
pub struct GpuScene {
    /// WGSL `points` (binding `POINTS`): vertices (m, `w = 0`), face sides (in-plane outward
    /// unit normal in xyz, offset in m in w) and unique edge directions (unit, `w = 0`), each in
    /// its polyhedron's frame.
    pub points: Vec<[f32; 4]>,
    /// WGSL `faces` (binding `FACES`): every polyhedron's faces.
    pub faces: Vec<GpuFace>,
    /// WGSL `edges` (binding `EDGES`): every polyhedron's edges.
    pub edges: Vec<GpuEdge>,
    /// WGSL `pieces` (binding `PIECES`): one per fixed piece, its index being the piece field of
    /// a contact id.
    pub pieces: Vec<GpuPiece>,
    /// The moving part's ranges (local frame), as `Params.moving` carries them.
    pub moving: GpuPoly,
    /// The centre of the moving part's local bounding box (m, local frame), as
    /// `Params.moving_center.xyz` carries it.
    pub moving_center: [f32; 3],
    /// The half extents of the moving part's local bounding box (m), as `Params.moving_half.xyz`
    /// carries them.
    pub moving_half: [f32; 3],
    /// Whether the shaders may compute the moving part's features in closed form (WGSL
    /// `MOVING_BOX`): it is a box centred on its local origin whose packed vertices, edges, faces,
    /// face sides and edge directions equal those closed forms (see [`BOX_EDGES`]).
    pub moving_box: bool,
    /// The most loop iterations one sample can run in the sweep and classification shaders
    /// (every piece within reach, every gap within δ): see [`LLVMPIPE_LOOP_LIMIT`].
    pub loop_bound: u64,
    /// WGSL `lifts` (binding `LIFTS`): what each primitive feature lifts to
    /// ([`Polyhedron::lift`](crate::geometry::Polyhedron::lift)). Word 0 is the moving part's
    /// table's start, word `1 + i` piece `i`'s, [`NO_LIFT`] for a polyhedron with no curved
    /// features and no hidden face; a table holds the lifted feature field (`dimension << 10 | index`, as a contact
    /// id's) of each face ([`HIDDEN_FACE`] for a hidden one), then each edge, then each
    /// vertex.
    pub lifts: Vec<u32>,
}

/// A `lifts` header word: the polyhedron's features all lift to themselves and none of its
/// faces is hidden.
pub const NO_LIFT: u32 = u32::MAX;

/// A `lifts` table entry for a face inside the fixed solid
/// ([`FixedPiece::hidden`](crate::geometry::FixedPiece::hidden)): it makes no contact.
pub const HIDDEN_FACE: u32 = u32::MAX - 1;

/// Appends `poly`'s lift table to `lifts` (its faces flagged `hidden`, if any) and returns its
/// start, or [`NO_LIFT`].
fn push_lifts(lifts: &mut Vec<u32>, poly: &crate::geometry::Polyhedron, hidden: &[bool]) -> u32 {
    use crate::geometry::{Feature, FeatureKind};
    if poly.curved.is_empty() && !hidden.contains(&true) {
        return NO_LIFT;
    }
    let start = lifts.len() as u32;
    let field = |f: Feature| {
        let dim = match f.kind {
            FeatureKind::Vertex => 0,
            FeatureKind::Edge => 1,
            FeatureKind::Face => 2,
            FeatureKind::Curved => 3,
        };
        dim << crate::contact::ELEMENT_BITS | f.index as u32
    };
    let kinds = [
        (FeatureKind::Face, poly.faces.len()),
        (FeatureKind::Edge, poly.edges.len()),
        (FeatureKind::Vertex, poly.vertices.len()),
    ];
    for (kind, n) in kinds {
        lifts.extend((0..n).map(|index| {
            if kind == FeatureKind::Face && hidden.get(index).copied().unwrap_or(false) {
                HIDDEN_FACE
            } else {
                field(poly.lift(Feature { kind, index }))
            }
        }));
    }
    start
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

/// As [`piece_loop_bound`] for a fixed surface of `t` triangles (its faces' cells): the sweep
/// takes each triangle's bounds, then the axes of the moving part's faces, the triangle's normal
/// and the cross products of the moving part's edge directions with its three sides, projecting
/// the moving part (`V` points) and the triangle (3); the classification's face test runs through
/// a face's cells, `3t` points over all faces, for every moving vertex.
fn surface_loop_bound(m: &GpuPoly, moving_box: bool, p: &GpuPoly, t: u64) -> u64 {
    let (mv, me, mf, md) = [m.vertex_count, m.edge_count, m.face_count, m.dir_count]
        .map(u64::from)
        .into();
    let (pv, pe, pf) = [p.vertex_count, p.edge_count, p.face_count]
        .map(u64::from)
        .into();
    let project_m = if moving_box { 0 } else { mv };
    let sweep = t * (1 + mf * 4 + (1 + project_m) + 3 * md * (1 + project_m + 3));
    let classify = pf + mv * (pf + 3 * t) + pv * (1 + mf + 2 * me) + pe * (2 + me);
    sweep + classify + 6
}

fn v4(v: &Vec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

impl GpuScene {
    /// Packs `task`'s geometry, decides [`GpuScene::moving_box`] and bounds the loop
    /// iterations per sample ([`GpuScene::loop_bound`]). Fails with
    /// [`GpuError::Unsupported`] when the moving part has more than 4096 vertices.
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
        let mut pieces_lifts = Vec::new();
        for piece in &scene.pieces {
            let poly = s.push(&piece.world);
            // A surface's cells follow each other from its first face's sides on (its faces
            // have no sides of their own).
            let (tri_start, tri_count) = if piece.primitive.is_surface() {
                let first = s.faces[poly.face_start as usize].side_start;
                let cells: usize = piece.world.faces.iter().map(|f| f.cells.len()).sum();
                (first, cells as u32)
            } else {
                (0, 0)
            };
            // Boxes are projected in closed form; any other convex shape by its vertices.
            let half_axes = match piece.primitive {
                Primitive::Box(size) => {
                    let r = piece.pose.rotation.to_rotation_matrix();
                    [0, 1, 2].map(|k| v4(&(r.matrix().column(k) * size[k] / 2.0), 1.0))
                }
                Primitive::Convex(_) | Primitive::Surface(_) => [[0.0; 4]; 3],
            };
            s.loop_bound += if tri_count > 0 {
                surface_loop_bound(&s.moving, moving_box, &poly, u64::from(tri_count))
            } else {
                piece_loop_bound(&s.moving, moving_box, &poly, piece.primitive.is_box())
            };
            pieces_lifts.push((&piece.world, &piece.hidden));
            s.pieces.push(GpuPiece {
                aabb_min: v4(&piece.aabb.min.coords, 0.0),
                aabb_max: v4(&piece.aabb.max.coords, 0.0),
                half_axes,
                poly,
                tri_start,
                tri_count,
                ..Default::default()
            });
        }
        s.lifts = vec![NO_LIFT; 1 + scene.pieces.len()];
        s.lifts[0] = push_lifts(&mut s.lifts, &scene.moving.shape, &[]);
        for (i, (poly, hidden)) in pieces_lifts.into_iter().enumerate() {
            s.lifts[1 + i] = push_lifts(&mut s.lifts, poly, hidden);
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
            self.points
                .extend(f.cells.iter().flatten().map(|c| v4(&c.coords, 0.0)));
            self.faces.push(GpuFace {
                plane: v4(&f.normal, f.offset),
                side_start,
                side_count: self.points.len() as u32 - side_start,
                cells: f.cells.len() as u32,
                support: p
                    .vertices
                    .iter()
                    .map(|v| f.normal.dot(&v.coords))
                    .fold(f64::INFINITY, f64::min) as f32,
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
        let dirs = p.edge_directions();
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
