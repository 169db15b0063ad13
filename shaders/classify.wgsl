// Classification of the touch pose into elementary contacts by the rules of docs/design.md §4.
// Twin of src/contact/classify.rs; contact ids are packed as in src/contact/id.rs:
// kind (2 bits) | fixed piece (6) | fixed feature (12) | moving feature (12), with the kinds
// (KIND_*) and the fields' shifts (ID_*_SHIFT) from the prelude, as are MAX_CONTACTS,
// PARALLEL_EDGES and the outcome codes (OUTCOME_*, src/gpu/each.rs).

// The contacts found so far; more than MAX_CONTACTS is an overflow (counted, not kept).
var<private> ids: array<u32, MAX_CONTACTS>;
var<private> n_contacts: u32;

fn push_contact(kind: u32, piece: u32, fixed: u32, moving: u32) {
    if n_contacts < MAX_CONTACTS {
        ids[n_contacts] = (kind << ID_KIND_SHIFT) | (piece << ID_PIECE_SHIFT)
            | (fixed << ID_FIXED_SHIFT) | (moving << ID_MOVING_SHIFT);
    }
    n_contacts++;
}

fn interior(u: f32, len: f32, delta: f32) -> bool {
    return u * len > delta && (1.0 - u) * len > delta;
}

// The EE rule for segments p1q1 (moving) and p2q2 (fixed).
fn edge_edge(p1: vec3<f32>, q1: vec3<f32>, p2: vec3<f32>, q2: vec3<f32>, delta: f32) -> bool {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let l1 = length(d1);
    let l2 = length(d2);
    let n = cross(d1, d2);
    let len_n = length(n);
    if len_n <= PARALLEL_EDGES * l1 * l2 {
        return false;
    }
    // Closest points of the two lines from cross products: stable in f32 for nearly parallel
    // edges, where a·e − b² cancels as sin².
    let w = p2 - p1;
    let nn = len_n * len_n;
    let s = dot(cross(w, d2), n) / nn;
    let t = dot(cross(w, d1), n) / nn;
    if !interior(s, l1, delta) || !interior(t, l2, delta) {
        return false;
    }
    return abs(dot(w, n)) / len_n <= delta;
}

// Every elementary contact of the moving part (placed by `place_moving`, world bounds `lo..hi`,
// rotation `inv` from world to local) with piece `pi`: the same tests, in the same frames up to
// rounding, as the CPU twin.
fn classify_piece(pi: u32, lo: vec3<f32>, hi: vec3<f32>, inv: mat3x3<f32>) {
    let delta = params.delta;
    let m = params.moving;
    let poly = pieces[pi].poly;
    let center = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    for (var fi = 0u; fi < poly.face_count; fi++) {
        let face = faces[poly.face_start + fi];
        // A plane farther than δ from every point of the moving bounds touches no vertex.
        if abs(dot(face.plane.xyz, center) - face.plane.w) > dot(abs(face.plane.xyz), half) + delta {
            continue;
        }
        // The plane in the moving part's local frame: gap = n_l·v − (offset − n·p).
        let local_normal = face.plane.xyz * mrot;
        let local_offset = face.plane.w - dot(face.plane.xyz, mpos);
        for (var vi = 0u; vi < m.vertex_count; vi++) {
            let gap = dot(local_normal, moving_local_vertex(vi)) - local_offset;
            if abs(gap) <= delta && covers(face, moving_vertex(vi), delta) {
                push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, fi, vi);
            }
        }
    }
    // Culling as in the CPU twin: a vertex touching a face lies within 2δ of the face's part's
    // bounds; segments within δ have bounds within δ.
    let reach = 2.0 * delta;
    for (var ui = 0u; ui < poly.vertex_count; ui++) {
        let world = points[poly.vertex_start + ui].xyz;
        if any(world < lo - reach) || any(world > hi + reach) {
            continue;
        }
        let u = inv * (world - mpos);
        for (var gi = 0u; gi < m.face_count; gi++) {
            let face = moving_face(gi);
            let gap = dot(face.plane.xyz, u) - face.plane.w;
            if abs(gap) <= delta && moving_face_covers(gi, u, delta) {
                push_contact(KIND_MOVING_FACE_FIXED_VERTEX, pi, ui, gi);
            }
        }
    }
    // The fixed edges near the moving bounds as bits (see `pieces_near`), then their contacts
    // with every moving edge.
    for (var f0 = 0u; f0 < poly.edge_count; f0 += 32u) {
        var near = 0u;
        for (var k = 0u; k < min(32u, poly.edge_count - f0); k++) {
            let fe = edges[poly.edge_start + f0 + k];
            let p2 = points[fe.a].xyz;
            let q2 = points[fe.b].xyz;
            let far = any(max(p2, q2) + delta < lo) || any(min(p2, q2) - delta > hi);
            near |= select(1u << k, 0u, far);
        }
        while near != 0u {
            let fj = f0 + firstTrailingBit(near);
            near &= near - 1u;
            let fe = edges[poly.edge_start + fj];
            let p2 = points[fe.a].xyz;
            let q2 = points[fe.b].xyz;
            let lo2 = min(p2, q2) - delta;
            let hi2 = max(p2, q2) + delta;
            for (var ei = 0u; ei < m.edge_count; ei++) {
                let me = moving_edge(ei);
                let p1 = moving_vertex(me.x);
                let q1 = moving_vertex(me.y);
                if any(max(p1, q1) < lo2) || any(min(p1, q1) > hi2) {
                    continue;
                }
                if edge_edge(p1, q1, p2, q2, delta) {
                    push_contact(KIND_EDGE_EDGE, pi, fj, ei);
                }
            }
        }
    }
}

// Every elementary contact of the moving part with every piece whose bounds it reaches.
fn classify() {
    n_contacts = 0u;
    let b = moving_bounds();
    let inv = transpose(mrot);
    for (var p0 = 0u; p0 < params.piece_count; p0 += 32u) {
        // 2δ: a corner within δ of two face planes is up to √2 δ from the other part's bounds.
        var near = pieces_near(p0, b[0], b[1], 2.0 * params.delta);
        while near != 0u {
            let pi = p0 + firstTrailingBit(near);
            near &= near - 1u;
            classify_piece(pi, b[0], b[1], inv);
        }
    }
}

// Sorts the kept ids ascending: the canonical order of a state.
fn sort_contacts() {
    let n = min(n_contacts, MAX_CONTACTS);
    for (var i = 1u; i < n; i++) {
        let x = ids[i];
        var j = i;
        while j > 0u && ids[j - 1u] > x {
            ids[j] = ids[j - 1u];
            j--;
        }
        ids[j] = x;
    }
}

// Sample `index` from scratch: draw, sweep, classify. With OUTCOME_STATE the sorted state is in
// `ids[0..n_contacts]`; `touch_s` holds the sweep distance.
var<private> touch_s: f32;

fn sample_outcome(index: vec2<u32>) -> u32 {
    let start = draw_sample(index);
    place_moving(start.rotation, start.position);
    let s = sweep(start.direction, params.uncertainty.w);
    touch_s = s;
    if s == OVERLAP_AT_START {
        return OUTCOME_START_OVERLAP;
    }
    if s == NO_HIT {
        return OUTCOME_MISSED;
    }
    translate_moving(start.direction * s);
    classify();
    if n_contacts > MAX_CONTACTS {
        return OUTCOME_OVERFLOW;
    }
    sort_contacts();
    return OUTCOME_STATE;
}
