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
// [support, offset] along its own face normal. A fixed surface's face (a planar region,
// `cells` > 0) has its triangles' corners in the side range instead, three points each.
struct Face {
    plane: vec4<f32>,
    side_start: u32,
    side_count: u32,
    support: f32,
    cells: u32,
}

struct Edge {
    a: u32,
    b: u32,
    f0: u32,
    f1: u32,
}

// A fixed piece in world coordinates with its bounds. A box piece also has its half axes
// (world axes scaled by the half extents, w = 1; w = 0 for other shapes), centred on its bounds.
// A fixed surface (a non-convex mesh used as it is) has `tri_count` triangles, three corners
// each in `points` from `tri_start` on; the sweep takes it triangle by triangle.
struct Piece {
    aabb_min: vec4<f32>,
    aabb_max: vec4<f32>,
    half_axes: array<vec4<f32>, 3>,
    poly: Poly,
    tri_start: u32,
    tri_count: u32,
    _pad0: u32,
    _pad1: u32,
}

// Bindings (BINDING_*) from the prelude, as `shaders::binding` in src/gpu/shaders.rs.
@group(0) @binding(BINDING_PARAMS) var<uniform> params: Params;
// Vertices (xyz), face sides (in-plane outward normal m, offset c) and unique edge directions.
@group(0) @binding(BINDING_POINTS) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(BINDING_FACES) var<storage, read> faces: array<Face>;
@group(0) @binding(BINDING_EDGES) var<storage, read> edges: array<Edge>;
@group(0) @binding(BINDING_PIECES) var<storage, read> pieces: array<Piece>;
// What each primitive feature lifts to (src/geometry/curved.rs; `GpuScene::lifts`): word 0 the
// moving part's table's start, word 1 + i piece i's, NO_LIFT for a part without curved
// features; a table holds the lifted field of each face, then each edge, then each vertex.
@group(0) @binding(BINDING_LIFTS) var<storage, read> lifts: array<u32>;


// The sample index of invocation `i` of this dispatch, as a u64 (lo, hi).
fn sample_index(i: u32) -> vec2<u32> {
    let lo = params.base_lo + i;
    let carry = select(0u, 1u, lo < i);
    return vec2<u32>(lo, params.base_hi + carry);
}

// Whether the moving part is a box centred on its local origin, numbered as
// src/geometry/boxes.rs numbers it: then its features are computed below from `moving_half`
// instead of read from the buffers (on llvmpipe a buffer read whose index is a loop counter
// costs one scalar load per invocation). The host sets it only after checking that the closed
// forms equal the packed geometry (`GpuScene::moving_box`), so the results are the same.
override MOVING_BOX: bool = false;

// The box's edge `e` joins vertices `(a, b)`: `a` and `b` as 4-bit fields of the prelude's
// BOX_EDGE_A and BOX_EDGE_B (generated from `BOX_EDGES` in src/gpu/layout.rs), edges 0–7 in the
// first word, 8–11 in the second (edges sorted by vertex pair, vertex bits = signs).

fn box_edge(e: u32) -> vec2<u32> {
    let word = select(0u, 1u, e >= 8u);
    let shift = 4u * (e & 7u);
    return vec2<u32>((BOX_EDGE_A[word] >> shift) & 15u, (BOX_EDGE_B[word] >> shift) & 15u);
}

// Moving vertex `i` in the part's local frame.
fn moving_local_vertex(i: u32) -> vec3<f32> {
    if MOVING_BOX {
        let h = params.moving_half.xyz;
        return select(-h, h, vec3<bool>((i & 1u) != 0u, (i & 2u) != 0u, (i & 4u) != 0u));
    }
    return points[params.moving.vertex_start + i].xyz;
}

// The moving part's edge `e` as local vertex indices.
fn moving_edge(e: u32) -> vec2<u32> {
    if MOVING_BOX {
        return box_edge(e);
    }
    let edge = edges[params.moving.edge_start + e];
    return vec2<u32>(edge.a, edge.b) - params.moving.vertex_start;
}

// The moving part's face `f` (local frame); its sides only through `moving_face_covers`. A box's
// faces are +x, −x, +y, −y, +z, −z.
fn moving_face(f: u32) -> Face {
    if MOVING_BOX {
        let k = f >> 1u;
        let h = params.moving_half[k];
        let s = select(1.0, -1.0, (f & 1u) != 0u);
        let n = select(vec3<f32>(0.0), vec3<f32>(s), vec3<u32>(0u, 1u, 2u) == vec3<u32>(k));
        return Face(vec4<f32>(n, h), 0u, 0u, -h, 0u);
    }
    return faces[params.moving.face_start + f];
}

// Whether local point x lies over moving face `f` grown by `grow`. A box face's sides are the
// planes ±x_a = h_a of the two other axes: `abs` is the larger of the two sides' distances,
// exactly, so this is `covers` on the packed sides.
fn moving_face_covers(f: u32, x: vec3<f32>, grow: f32) -> bool {
    if MOVING_BOX {
        let k = f >> 1u;
        let a = (k + 1u) % 3u;
        let b = (k + 2u) % 3u;
        let h = params.moving_half;
        return !(abs(x[a]) - h[a] > grow) && !(abs(x[b]) - h[b] > grow);
    }
    return covers(faces[params.moving.face_start + f], x, grow);
}

// The moving part's unique edge direction `i` (local frame): a box's are x, y, z.
fn moving_direction(i: u32) -> vec3<f32> {
    if MOVING_BOX {
        return select(vec3<f32>(0.0), vec3<f32>(1.0), vec3<u32>(0u, 1u, 2u) == vec3<u32>(i));
    }
    return points[params.moving.dir_start + i].xyz;
}

// The squared distance from p, on the plane of triangle (a, b, c) whose unit normal is n, to
// the triangle: zero inside, else to its nearest side. Twin of `in_plane_distance_squared` in
// src/geometry/polyhedron.rs.
fn triangle_distance_squared(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, n: vec3<f32>) -> f32 {
    if dot(cross(b - a, p - a), n) >= 0.0 && dot(cross(c - b, p - b), n) >= 0.0
        && dot(cross(a - c, p - c), n) >= 0.0 {
        return 0.0;
    }
    var best = 3.0e38;
    for (var k = 0u; k < 3u; k++) {
        let u = select(select(c, b, k == 1u), a, k == 0u);
        let w = select(select(a, c, k == 1u), b, k == 0u);
        let e = w - u;
        let t = clamp(dot(p - u, e) / dot(e, e), 0.0, 1.0);
        let q = p - (u + e * t);
        best = min(best, dot(q, q));
    }
    return best;
}

// Whether x lies over a fixed surface's face grown by `grow`: within `grow`, in the plane, of
// one of its triangles.
fn covers_cells(face: Face, x: vec3<f32>, grow: f32) -> bool {
    let n = face.plane.xyz;
    let p = x - n * (dot(n, x) - face.plane.w);
    for (var c = 0u; c < face.cells; c++) {
        let k = face.side_start + 3u * c;
        if triangle_distance_squared(p, points[k].xyz, points[k + 1u].xyz, points[k + 2u].xyz, n) <= grow * grow {
            return true;
        }
    }
    return false;
}

// Whether x lies over the face polygon grown by `grow`.
fn covers(face: Face, x: vec3<f32>, grow: f32) -> bool {
    if face.cells > 0u {
        return covers_cells(face, x, grow);
    }
    for (var j = 0u; j < face.side_count; j++) {
        let side = points[face.side_start + j];
        if dot(side.xyz, x) - side.w > grow {
            return false;
        }
    }
    return true;
}
