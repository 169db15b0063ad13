// The sweep to the first touch: the exact time of impact of the translating convex moving part
// against each convex fixed piece (and each triangle of a fixed surface), by the
// separating-axis theorem in interval form. Each
// candidate axis is one feature-pair family — a moving face's normal (fixed vertex vs moving
// face), a fixed face's normal (moving vertex vs fixed face), the cross product of an edge
// direction of each (edge vs edge). Along the sweep x(s) = x0 + s·d the projections on an axis
// overlap for s in one interval; the parts overlap exactly where every interval does, so the
// first touch is the latest interval start. The CPU twin is src/sample/sweep.rs (parry's time of
// impact): the two are cross-checked sample by sample in tests/gpu/parity.rs.

// The moving part's pose: rotation and reference point. Its vertices (in its local frame: read
// from `points`, or computed for a box, see `moving_local_vertex`) are placed on the fly, so
// no per-invocation array is indexed. Every invocation reads the same addresses, which a GPU
// serves as broadcasts; llvmpipe still reads them one lane at a time (BENCHMARKS.md).
var<private> mrot: mat3x3<f32>;
var<private> mpos: vec3<f32>;

const NO_HIT: f32 = 3.0e38;
const OVERLAP_AT_START: f32 = -1.0;

fn place_moving(rotation: mat3x3<f32>, position: vec3<f32>) {
    mrot = rotation;
    mpos = position;
}

fn translate_moving(shift: vec3<f32>) {
    mpos += shift;
}

fn moving_vertex(i: u32) -> vec3<f32> {
    return mrot * moving_local_vertex(i) + mpos;
}

// The moving part's extent along a world axis: its local vertices on the axis turned into the
// local frame (`axis * mrot` is Rᵀ·axis), shifted by the reference point.
fn project_moving(axis: vec3<f32>) -> vec2<f32> {
    let local = axis * mrot;
    if params.moving_center.w > 0.0 {
        // A box: its local bounding box is the box itself.
        let c = dot(local, params.moving_center.xyz) + dot(axis, mpos);
        let r = dot(abs(local), params.moving_half.xyz);
        return vec2<f32>(c - r, c + r);
    }
    var r = vec2<f32>(3.0e38, -3.0e38);
    for (var i = 0u; i < params.moving.vertex_count; i++) {
        let p = dot(local, points[params.moving.vertex_start + i].xyz);
        r = vec2<f32>(min(r.x, p), max(r.y, p));
    }
    return r + dot(axis, mpos);
}

fn project_piece(piece: Piece, axis: vec3<f32>) -> vec2<f32> {
    if piece.half_axes[0].w > 0.0 {
        // A box: centre ± the sum of its half axes' projections.
        let c = dot(axis, 0.5 * (piece.aabb_min.xyz + piece.aabb_max.xyz));
        let r = abs(dot(axis, piece.half_axes[0].xyz)) + abs(dot(axis, piece.half_axes[1].xyz)) + abs(dot(axis, piece.half_axes[2].xyz));
        return vec2<f32>(c - r, c + r);
    }
    let poly = piece.poly;
    var r = vec2<f32>(3.0e38, -3.0e38);
    for (var i = 0u; i < poly.vertex_count; i++) {
        let p = dot(axis, points[poly.vertex_start + i].xyz);
        r = vec2<f32>(min(r.x, p), max(r.y, p));
    }
    return r;
}

// Narrows `iv`, the interval of s where the sweep may overlap, by one unit axis along which the
// moving part spans `a` and the piece `b` at s = 0; false when the projections never overlap,
// or overlap only after `limit` (the travel, or an earlier touch: no later axis brings the
// interval back, so the rest of the axes are skipped).
fn clip(a: vec2<f32>, b: vec2<f32>, ad: f32, iv: ptr<function, vec2<f32>>, limit: f32) -> bool {
    if abs(ad) < 1e-9 {
        return a.x <= b.y && a.y >= b.x && (*iv).x <= limit;
    }
    var t0 = (b.x - a.y) / ad;
    var t1 = (b.y - a.x) / ad;
    if t0 > t1 {
        let t = t0;
        t0 = t1;
        t1 = t;
    }
    (*iv).x = max((*iv).x, t0);
    (*iv).y = min((*iv).y, t1);
    return (*iv).x <= (*iv).y && (*iv).x <= limit;
}

// The unit cross product of the moving part's edge direction `i` (world) with `e2`, w = 1; w = 0
// when they are nearly parallel and make no axis.
fn edge_axis(i: u32, e2: vec3<f32>) -> vec4<f32> {
    let c = cross(mrot * moving_direction(i), e2);
    let len = length(c);
    return select(vec4<f32>(0.0), vec4<f32>(c / len, 1.0), len > 1e-6);
}

// The first touch s in [0, limit] of the moving part swept along unit d against `poly`;
// NO_HIT when it touches nothing before `limit` (the travel or an earlier touch),
// OVERLAP_AT_START when they overlap at s = 0.
fn sweep_piece(piece: Piece, d: vec3<f32>, limit: f32) -> f32 {
    let poly = piece.poly;
    var iv = vec2<f32>(-3.0e38, 3.0e38);
    let m = params.moving;
    // Along its own face normals a polyhedron spans [support, offset]: one projection per axis.
    for (var i = 0u; i < m.face_count; i++) {
        let face = moving_face(i);
        let axis = mrot * face.plane.xyz;
        let a = vec2<f32>(face.support, face.plane.w) + dot(axis, mpos);
        if !clip(a, project_piece(piece, axis), dot(axis, d), &iv, limit) {
            return NO_HIT;
        }
    }
    for (var j = 0u; j < poly.face_count; j++) {
        let face = faces[poly.face_start + j];
        let b = vec2<f32>(face.support, face.plane.w);
        if !clip(project_moving(face.plane.xyz), b, dot(face.plane.xyz, d), &iv, limit) {
            return NO_HIT;
        }
    }
    // The piece's directions outside: each is read once, the moving part's are computed.
    for (var j = 0u; j < poly.dir_count; j++) {
        let e2 = points[poly.dir_start + j].xyz;
        for (var i = 0u; i < m.dir_count; i++) {
            let axis = edge_axis(i, e2);
            if axis.w > 0.0 && !clip(project_moving(axis.xyz), project_piece(piece, axis.xyz), dot(axis.xyz, d), &iv, limit) {
                return NO_HIT;
            }
        }
    }
    if iv.y < 0.0 || iv.x > limit {
        return NO_HIT;
    }
    if iv.x <= 0.0 {
        return OVERLAP_AT_START;
    }
    return iv.x;
}

fn project_triangle(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, axis: vec3<f32>) -> vec2<f32> {
    let p = vec3<f32>(dot(axis, a), dot(axis, b), dot(axis, c));
    return vec2<f32>(min(p.x, min(p.y, p.z)), max(p.x, max(p.y, p.z)));
}

// As `sweep_piece` for one triangle (a, b, c) of a fixed surface, a convex set with no volume:
// the axes are the moving part's face normals, the triangle's normal, and the cross products of
// the moving part's edge directions with the triangle's sides.
fn sweep_triangle(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>, limit: f32) -> f32 {
    var iv = vec2<f32>(-3.0e38, 3.0e38);
    let m = params.moving;
    for (var i = 0u; i < m.face_count; i++) {
        let face = moving_face(i);
        let axis = mrot * face.plane.xyz;
        let am = vec2<f32>(face.support, face.plane.w) + dot(axis, mpos);
        if !clip(am, project_triangle(a, b, c, axis), dot(axis, d), &iv, limit) {
            return NO_HIT;
        }
    }
    let n = normalize(cross(b - a, c - a));
    if !clip(project_moving(n), vec2<f32>(dot(n, a)), dot(n, d), &iv, limit) {
        return NO_HIT;
    }
    for (var k = 0u; k < 3u; k++) {
        let e2 = normalize(select(select(a - c, c - b, k == 1u), b - a, k == 0u));
        for (var i = 0u; i < m.dir_count; i++) {
            let axis = edge_axis(i, e2);
            if axis.w > 0.0 && !clip(project_moving(axis.xyz), project_triangle(a, b, c, axis.xyz), dot(axis.xyz, d), &iv, limit) {
                return NO_HIT;
            }
        }
    }
    if iv.y < 0.0 || iv.x > limit {
        return NO_HIT;
    }
    if iv.x <= 0.0 {
        return OVERLAP_AT_START;
    }
    return iv.x;
}

// When the moving part's start bounds `lo..hi`, swept along d, first meet the box `blo..bhi`;
// 3e38 when they do not before `limit`.
fn entry(lo: vec3<f32>, hi: vec3<f32>, blo: vec3<f32>, bhi: vec3<f32>, d: vec3<f32>, limit: f32) -> f32 {
    var iv = vec2<f32>(-3.0e38, 3.0e38);
    for (var k = 0u; k < 3u; k++) {
        if !clip(vec2<f32>(lo[k] - 1e-6, hi[k] + 1e-6), vec2<f32>(blo[k], bhi[k]), d[k], &iv, limit) {
            return 3.0e38;
        }
    }
    return select(3.0e38, iv.x, iv.y >= 0.0);
}

// The first touch against a fixed surface before `limit`: the earliest over its triangles whose
// bounds the moving part's start bounds `lo..hi`, swept, meet before the earliest touch so far
// (the CPU twin, src/sample/sat.rs, walks a hierarchy of the same triangles).
fn sweep_surface(piece: Piece, d: vec3<f32>, limit: f32, lo: vec3<f32>, hi: vec3<f32>) -> f32 {
    var best = NO_HIT;
    for (var t = 0u; t < piece.tri_count; t++) {
        let k = piece.tri_start + 3u * t;
        let a = points[k].xyz;
        let b = points[k + 1u].xyz;
        let c = points[k + 2u].xyz;
        let bound = min(limit, best);
        if entry(lo, hi, min(a, min(b, c)), max(a, max(b, c)), d, bound) > bound {
            continue;
        }
        let s = sweep_triangle(a, b, c, d, bound);
        if s == OVERLAP_AT_START {
            return OVERLAP_AT_START;
        }
        best = min(best, s);
    }
    return best;
}

// World bounds of the moving part: its local bounding box turned by the rotation (exact for a
// box, conservative otherwise).
fn moving_bounds() -> array<vec3<f32>, 2> {
    let c = mrot * params.moving_center.xyz + mpos;
    let a = mrot;
    let h = abs(a[0]) * params.moving_half.x + abs(a[1]) * params.moving_half.y + abs(a[2]) * params.moving_half.z;
    return array<vec3<f32>, 2>(c - h, c + h);
}

fn boxes_overlap(lo: vec3<f32>, hi: vec3<f32>, piece: Piece, margin: f32) -> bool {
    return all(lo - margin <= piece.aabb_max.xyz) && all(piece.aabb_min.xyz - margin <= hi);
}

// Bit k set: piece p0 + k (k < 32) has bounds within `margin` of `lo..hi`.
//
// The loops over pieces, and over a piece's edges in classify.wgsl, visit the set bits of such a
// mask: they run as many times as the invocation with the most near pieces needs. A loop over
// every piece that skips the far ones runs, on SIMD hardware (llvmpipe included), through every
// piece that any invocation of the group needs, the others masked off. The set bits come in
// ascending order, so each invocation sees the same pieces in the same order as before.
fn pieces_near(p0: u32, lo: vec3<f32>, hi: vec3<f32>, margin: f32) -> u32 {
    var near = 0u;
    for (var k = 0u; k < min(32u, params.piece_count - p0); k++) {
        near |= select(0u, 1u << k, boxes_overlap(lo, hi, pieces[p0 + k], margin));
    }
    return near;
}

// The earliest touch over all pieces whose bounds the swept bounds reach.
fn sweep(d: vec3<f32>, travel: f32) -> f32 {
    let b = moving_bounds();
    let lo = min(b[0], b[0] + d * travel);
    let hi = max(b[1], b[1] + d * travel);
    var best = NO_HIT;
    for (var p0 = 0u; p0 < params.piece_count; p0 += 32u) {
        var near = pieces_near(p0, lo, hi, 1e-6);
        while near != 0u {
            let p = p0 + firstTrailingBit(near);
            near &= near - 1u;
            let limit = min(travel, best);
            var s: f32;
            if pieces[p].tri_count > 0u {
                s = sweep_surface(pieces[p], d, limit, b[0], b[1]);
            } else {
                s = sweep_piece(pieces[p], d, limit);
            }
            if s == OVERLAP_AT_START {
                return OVERLAP_AT_START;
            }
            best = min(best, s);
        }
    }
    return best;
}
