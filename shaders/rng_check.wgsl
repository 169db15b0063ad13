// The raw words of the counter-based generator, for the bit-for-bit check against src/random.rs.

struct RngParams {
    seed: u32,
    base_lo: u32,
    base_hi: u32,
    count: u32,
    draw: u32,
    row: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(BINDING_RNG_PARAMS) var<uniform> rng: RngParams;
// RNG_CHECK_VEC4S vectors per sample (`RNG_CHECK_WORDS` in src/gpu/sampler.rs).
@group(0) @binding(BINDING_RNG_OUTPUT) var<storage, read_write> out: array<vec4<u32>>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * rng.row;
    if i >= rng.count {
        return;
    }
    let lo = rng.base_lo + i;
    let hi = rng.base_hi + select(0u, 1u, lo < i);
    let w = words(rng.seed, vec2<u32>(lo, hi), rng.draw);
    // The uniforms' bits too: unit() must be exact in f32.
    out[RNG_CHECK_VEC4S * i] = w;
    out[RNG_CHECK_VEC4S * i + 1u] = vec4<u32>(bitcast<u32>(unit(w.x)), bitcast<u32>(unit_open(w.y)), 0u, 0u);
}
