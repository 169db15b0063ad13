// Classification of the touch pose into principal contacts by the rules of docs/design.md §4.
// Twin of src/contact/classify.rs and src/contact/principal.rs; contact ids are packed as in
// src/contact/id.rs: kind (2 bits) | fixed piece (6) | fixed feature (12) | moving feature (12),
// a feature beside a face carrying its dimension (ELEMENT_EDGE, ELEMENT_FACE) above its index,
// with the kinds (KIND_*) and the fields' shifts (ID_*_SHIFT) from the prelude, as are
// MAX_CONTACTS, MEMBER_FRACTION, PARALLEL_EDGES and the outcome codes (OUTCOME_*,
// src/gpu/each.rs).

// The principal contacts found so far, ascending and distinct; more than MAX_CONTACTS is an
// overflow (counted, not kept).
var<private> ids: array<u32, MAX_CONTACTS>;
var<private> n_contacts: u32;

// Inserts `id` in order, once. A full list only counts a new id: more than MAX_CONTACTS distinct.
fn push_id(id: u32) {
    let n = min(n_contacts, MAX_CONTACTS);
    var at = 0u;
    for (var i = 0u; i < n; i++) {
        if ids[i] == id {
            return;
        }
        if ids[i] < id {
            at = i + 1u;
        }
    }
    if n_contacts < MAX_CONTACTS {
        for (var j = n; j > at; j--) {
            ids[j] = ids[j - 1u];
        }
        ids[at] = id;
    }
    n_contacts++;
}

// The lifted field of feature `field` (dimension · ELEMENT_EDGE + index, as a contact id's) of
// polyhedron `poly`, whose lift table starts at `start`: its curved surface or edge chain, or
// itself (twin of `Polyhedron::lift`).
fn lift_field(start: u32, poly: Poly, field: u32) -> u32 {
    if start == NO_LIFT {
        return field;
    }
    let dim = field / ELEMENT_EDGE;
    let index = field & (ELEMENT_EDGE - 1u);
    if dim == 2u {
        return lifts[start + index];
    }
    if dim == 1u && index < poly.edge_count {
        return lifts[start + poly.face_count + index];
    }
    if dim == 0u {
        return lifts[start + poly.face_count + poly.edge_count + index];
    }
    return field;
}

// Whether face `fi` of the piece whose lift table starts at `start` (`lifts[1 + piece]`) lies
// inside the fixed solid (`FixedPiece::hidden`): it makes no contact and holds no vertices
// (src/contact/principal.rs).
fn face_hidden(start: u32, fi: u32) -> bool {
    return start != NO_LIFT && lifts[start + fi] == HIDDEN_FACE;
}

// Pushes the principal contact with both features lifted (twin of `Scene::lift_contact`): as
// it is when neither changes, else as a KIND_LIFTED id carrying both features' dimensions.
fn push_contact(kind: u32, piece: u32, fixed: u32, moving: u32) {
    var f = fixed;
    var m = moving;
    if kind == KIND_FIXED_FACE_MOVING_VERTEX {
        f = ELEMENT_FACE | fixed;
    } else if kind == KIND_MOVING_FACE_FIXED_VERTEX {
        m = ELEMENT_FACE | moving;
    } else {
        f = ELEMENT_EDGE | fixed;
        m = ELEMENT_EDGE | moving;
    }
    let lf = lift_field(lifts[1u + piece], pieces[piece].poly, f);
    let lm = lift_field(lifts[0], params.moving, m);
    if lf == f && lm == m {
        push_id((kind << ID_KIND_SHIFT) | (piece << ID_PIECE_SHIFT)
            | (fixed << ID_FIXED_SHIFT) | (moving << ID_MOVING_SHIFT));
        return;
    }
    push_id((KIND_LIFTED << ID_KIND_SHIFT) | (piece << ID_PIECE_SHIFT)
        | (lf << ID_FIXED_SHIFT) | (lm << ID_MOVING_SHIFT));
}

const NONE: u32 = 0xffffffffu;

// Whether moving face `g` holds moving vertex `v` (both local): on its plane and over its
// polygon, within `eps` (src/contact/principal.rs).
fn moving_holds(g: u32, v: u32, eps: f32) -> bool {
    let x = moving_local_vertex(v);
    let f = moving_face(g);
    return abs(dot(f.plane.xyz, x) - f.plane.w) <= eps && moving_face_covers(g, x, eps);
}

// Whether fixed face `face` holds the fixed point `x` (world), within `eps`.
fn fixed_holds(face: Face, x: vec3<f32>, eps: f32) -> bool {
    return abs(dot(face.plane.xyz, x) - face.plane.w) <= eps && covers(face, x, eps);
}

// Whether moving vertex `vi` touches fixed face `face` (its plane in the moving frame:
// `local_normal`, `local_offset`): the SV rule.
fn on_fixed_face(face: Face, local_normal: vec3<f32>, local_offset: f32, vi: u32, delta: f32) -> bool {
    let gap = dot(local_normal, moving_local_vertex(vi)) - local_offset;
    return abs(gap) <= delta && covers(face, moving_vertex(vi), delta);
}

// Whether fixed vertex `ui` of `poly` touches moving face `gi`: culled by the moving bounds
// `lo..hi` grown by 2δ, then the SV rule in the moving frame.
fn on_moving_face(poly: Poly, ui: u32, gi: u32, lo: vec3<f32>, hi: vec3<f32>, inv: mat3x3<f32>, delta: f32) -> bool {
    let world = points[poly.vertex_start + ui].xyz;
    let reach = 2.0 * delta;
    if any(world < lo - reach) || any(world > hi + reach) {
        return false;
    }
    let u = inv * (world - mpos);
    let face = moving_face(gi);
    return abs(dot(face.plane.xyz, u) - face.plane.w) <= delta && moving_face_covers(gi, u, delta);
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

// Every principal contact of the moving part (placed by `place_moving`, world bounds `lo..hi`,
// rotation `inv` from world to local) with piece `pi`: the elementary tests, in the same frames
// up to rounding, as the CPU twin, grouped by the rules of src/contact/principal.rs.
fn classify_piece(pi: u32, lo: vec3<f32>, hi: vec3<f32>, inv: mat3x3<f32>) {
    let delta = params.delta;
    let eps = MEMBER_FRACTION * delta;
    let m = params.moving;
    let poly = pieces[pi].poly;
    let piece_lifts = lifts[1u + pi];
    let center = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    for (var fi = 0u; fi < poly.face_count; fi++) {
        let face = faces[poly.face_start + fi];
        // A plane farther than δ from every point of the moving bounds touches no vertex.
        if abs(dot(face.plane.xyz, center) - face.plane.w) > dot(abs(face.plane.xyz), half) + delta {
            continue;
        }
        if face_hidden(piece_lifts, fi) {
            continue;
        }
        // The plane in the moving part's local frame: gap = n_l·v − (offset − n·p).
        let local_normal = face.plane.xyz * mrot;
        let local_offset = face.plane.w - dot(face.plane.xyz, mpos);
        var count = 0u;
        var v0 = 0u;
        var v1 = 0u;
        for (var vi = 0u; vi < m.vertex_count; vi++) {
            if on_fixed_face(face, local_normal, local_offset, vi, delta) {
                v1 = select(v1, vi, count == 1u);
                v0 = select(v0, vi, count == 0u);
                count++;
            }
        }
        if count == 0u {
            continue;
        }
        if count == 1u {
            push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, fi, v0);
            continue;
        }
        if count == 2u {
            var edge = NONE;
            for (var ei = 0u; ei < m.edge_count; ei++) {
                let e = moving_edge(ei);
                if (e.x == v0 && e.y == v1) || (e.x == v1 && e.y == v0) {
                    edge = ei;
                    break;
                }
            }
            if edge != NONE {
                push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, fi, ELEMENT_EDGE | edge);
                continue;
            }
        }
        var held = NONE;
        for (var gi = 0u; gi < m.face_count; gi++) {
            if !moving_holds(gi, v0, eps) || !moving_holds(gi, v1, eps) {
                continue;
            }
            var all = true;
            for (var vi = 0u; vi < m.vertex_count; vi++) {
                if on_fixed_face(face, local_normal, local_offset, vi, delta) && !moving_holds(gi, vi, eps) {
                    all = false;
                    break;
                }
            }
            if all {
                held = gi;
                break;
            }
        }
        if held != NONE {
            push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, fi, ELEMENT_FACE | held);
            continue;
        }
        for (var vi = 0u; vi < m.vertex_count; vi++) {
            if on_fixed_face(face, local_normal, local_offset, vi, delta) {
                push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, fi, vi);
            }
        }
    }
    for (var gi = 0u; gi < m.face_count; gi++) {
        var count = 0u;
        var u0 = 0u;
        var u1 = 0u;
        for (var ui = 0u; ui < poly.vertex_count; ui++) {
            if on_moving_face(poly, ui, gi, lo, hi, inv, delta) {
                u1 = select(u1, ui, count == 1u);
                u0 = select(u0, ui, count == 0u);
                count++;
            }
        }
        if count == 0u {
            continue;
        }
        if count == 1u {
            push_contact(KIND_MOVING_FACE_FIXED_VERTEX, pi, u0, gi);
            continue;
        }
        if count == 2u {
            let a = poly.vertex_start + u0;
            let b = poly.vertex_start + u1;
            var edge = NONE;
            for (var ej = 0u; ej < poly.edge_count; ej++) {
                let e = edges[poly.edge_start + ej];
                if (e.a == a && e.b == b) || (e.a == b && e.b == a) {
                    edge = ej;
                    break;
                }
            }
            if edge != NONE {
                push_contact(KIND_MOVING_FACE_FIXED_VERTEX, pi, ELEMENT_EDGE | edge, gi);
                continue;
            }
        }
        let x0 = points[poly.vertex_start + u0].xyz;
        let x1 = points[poly.vertex_start + u1].xyz;
        var held = NONE;
        for (var fj = 0u; fj < poly.face_count; fj++) {
            let face = faces[poly.face_start + fj];
            if face_hidden(piece_lifts, fj) || !fixed_holds(face, x0, eps) || !fixed_holds(face, x1, eps) {
                continue;
            }
            var all = true;
            for (var ui = 0u; ui < poly.vertex_count; ui++) {
                if on_moving_face(poly, ui, gi, lo, hi, inv, delta)
                    && !fixed_holds(face, points[poly.vertex_start + ui].xyz, eps) {
                    all = false;
                    break;
                }
            }
            if all {
                held = fj;
                break;
            }
        }
        if held != NONE {
            push_contact(KIND_FIXED_FACE_MOVING_VERTEX, pi, held, ELEMENT_FACE | gi);
            continue;
        }
        for (var ui = 0u; ui < poly.vertex_count; ui++) {
            if on_moving_face(poly, ui, gi, lo, hi, inv, delta) {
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

// Every principal contact of the moving part with every piece whose bounds it reaches.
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
    return OUTCOME_STATE;
}
