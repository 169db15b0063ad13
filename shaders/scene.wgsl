// The task's parameters and geometry, shared by every sampling stage.
// Twins: `GpuParams`, `GpuPoly`, `GpuPiece`, `GpuFace`, `GpuEdge` in src/gpu/layout.rs; their
// sizes and offsets are checked against naga's layouter in a test.

// A polyhedron's features as ranges of the geometry buffers. Vertex and face indices in edges,
// and side ranges in faces, are absolute.
struct Poly {
    vertex_start: u32,
    vertex_count: u32,
    edge_start: u32,
    edge_count: u32,
    face_start: u32,
    face_count: u32,
    dir_start: u32,
    dir_count: u32,
}

struct Params {
    nominal_position: vec4<f32>,
    // Unit quaternion (xyz, w) of the nominal rotation.
    nominal_rotation: vec4<f32>,
    // Unit approach direction d0 (xyz).
    direction: vec4<f32>,
    // Position radius (m), orientation radius (rad), direction half-angle (rad), travel (m).
    uncertainty: vec4<f32>,
    // The moving part's bounding box in its local frame: centre and half extents (xyz);
    // moving_center.w = 1 when the part is that box.
    moving_center: vec4<f32>,
    moving_half: vec4<f32>,
    seed: u32,
    // The first sample index of this dispatch, as (lo, hi) of a u64.
    base_lo: u32,
    base_hi: u32,
    // Samples in this dispatch.
    count: u32,
    // Contact tolerance δ (m).
    delta: f32,
    piece_count: u32,
    // State-table slots, and representatives kept per slot.
    capacity: u32,
    keep: u32,
    // Invocations per row of the 2-D dispatch.
    row: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // The moving part, in its local frame.
    moving: Poly,
}

// Plane `dot(n, x) = offset` with outward unit normal n, and the face's sides in `points`.
// `support` is the polyhedron's lowest projection on n: the polyhedron spans
// [support, offset] along its own face normal.
struct Face {
    plane: vec4<f32>,
    side_start: u32,
    side_count: u32,
    support: f32,
    _pad0: u32,
}

struct Edge {
    a: u32,
    b: u32,
    f0: u32,
    f1: u32,
}

// A fixed piece in world coordinates with its bounds. A box piece also has its half axes
// (world axes scaled by the half extents, w = 1; w = 0 for other shapes), centred on its bounds.
struct Piece {
    aabb_min: vec4<f32>,
    aabb_max: vec4<f32>,
    half_axes: array<vec4<f32>, 3>,
    poly: Poly,
}

@group(0) @binding(0) var<uniform> params: Params;
// Vertices (xyz), face sides (in-plane outward normal m, offset c) and unique edge directions.
@group(0) @binding(1) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> faces: array<Face>;
@group(0) @binding(3) var<storage, read> edges: array<Edge>;
@group(0) @binding(4) var<storage, read> pieces: array<Piece>;


// The sample index of invocation `i` of this dispatch, as a u64 (lo, hi).
fn sample_index(i: u32) -> vec2<u32> {
    let lo = params.base_lo + i;
    let carry = select(0u, 1u, lo < i);
    return vec2<u32>(lo, params.base_hi + carry);
}

// Whether x lies over the face polygon grown by `grow`.
fn covers(face: Face, x: vec3<f32>, grow: f32) -> bool {
    for (var j = 0u; j < face.side_count; j++) {
        let side = points[face.side_start + j];
        if dot(side.xyz, x) - side.w > grow {
            return false;
        }
    }
    return true;
}
