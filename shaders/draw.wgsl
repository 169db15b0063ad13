// One sample's start pose and commanded direction. Twin of src/random.rs (`ball3`, `cap`,
// `orthonormal_basis`) and src/sample/draw.rs (`draw_sample`), in f32. TAU and the draw numbers
// (DRAW_*, `random::draw`) come from the prelude.

fn ball3(u: vec4<u32>, radius: f32) -> vec3<f32> {
    let a = unit(u.x);
    let z = 1.0 - 2.0 * a;
    let phi = TAU * unit(u.y);
    // 1 − z² = 4a(1 − a): no cancellation near the poles.
    let s = 2.0 * sqrt(a * (1.0 - a));
    let w = unit(u.z);
    let r = radius * select(pow(w, 1.0 / 3.0), 0.0, w == 0.0);
    return vec3<f32>(s * cos(phi), s * sin(phi), z) * r;
}

struct Basis {
    b1: vec3<f32>,
    b2: vec3<f32>,
}

// Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017.
fn orthonormal_basis(n: vec3<f32>) -> Basis {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return Basis(
        vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        vec3<f32>(b, sign + n.y * n.y * a, -n.y),
    );
}

fn cap(u: vec4<u32>, axis: vec3<f32>, half_angle: f32) -> vec3<f32> {
    let h = sin(half_angle / 2.0);
    let x = unit(u.x) * 2.0 * h * h;
    let cos_t = 1.0 - x;
    // From 1 − cos θ = x directly: √(1 − cos²θ) would lose half the digits of a small cap.
    let sin_t = sqrt(x * (2.0 - x));
    let phi = TAU * unit(u.y);
    let basis = orthonormal_basis(axis);
    return basis.b1 * (sin_t * cos(phi)) + basis.b2 * (sin_t * sin(phi)) + axis * cos_t;
}

// The unit quaternion (xyz, w) of a rotation vector.
fn quat_from_rotation_vector(w: vec3<f32>) -> vec4<f32> {
    let angle = length(w);
    if angle < 1e-12 {
        return vec4<f32>(w * 0.5, 1.0);
    }
    return vec4<f32>(w * (sin(angle * 0.5) / angle), cos(angle * 0.5));
}

fn quat_mul(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(
        a.w * b.xyz + b.w * a.xyz + cross(a.xyz, b.xyz),
        a.w * b.w - dot(a.xyz, b.xyz),
    );
}

// Columns of the rotation matrix of a unit quaternion.
fn quat_to_matrix(q: vec4<f32>) -> mat3x3<f32> {
    let x = q.x;
    let y = q.y;
    let z = q.z;
    let w = q.w;
    return mat3x3<f32>(
        vec3<f32>(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)),
        vec3<f32>(2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)),
        vec3<f32>(2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)),
    );
}

struct Start {
    rotation: mat3x3<f32>,
    position: vec3<f32>,
    direction: vec3<f32>,
}

// p = p0 + δp, R = exp(ω)·R0, d on the cap about the approach.
fn draw_sample(index: vec2<u32>) -> Start {
    let seed = params.seed;
    let dp = ball3(words(seed, index, DRAW_POSITION), params.uncertainty.x);
    let omega = ball3(words(seed, index, DRAW_ORIENTATION), params.uncertainty.y);
    let d = cap(words(seed, index, DRAW_DIRECTION), params.direction.xyz, params.uncertainty.z);
    let q = quat_mul(quat_from_rotation_vector(omega), params.nominal_rotation);
    return Start(quat_to_matrix(q), params.nominal_position.xyz + dp, d);
}
