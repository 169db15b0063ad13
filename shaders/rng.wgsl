// Counter-based randomness. Twin of src/random.rs (`pcg4d`, `words`, `unit`, `unit_open`):
// every output word is bit-identical to the Rust one. The constants (PCG4D_*, UNIT_*) come from
// the prelude (src/gpu/shaders.rs).

// pcg4d (Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020); u32 arithmetic wraps.
fn pcg4d(input: vec4<u32>) -> vec4<u32> {
    var v = input * PCG4D_MULTIPLIER + PCG4D_INCREMENT;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v = v ^ (v >> vec4<u32>(PCG4D_SHIFT));
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    return v;
}

// Four words for draw `draw` of the sample whose u64 index is (lo, hi).
fn words(seed: u32, index: vec2<u32>, draw: u32) -> vec4<u32> {
    return pcg4d(vec4<u32>(seed, index.x, index.y, draw));
}

// Uniform in [0, 1) from the top 24 bits: exact in f32.
fn unit(x: u32) -> f32 {
    return f32(x >> UNIT_SHIFT) * UNIT_SCALE;
}

// Uniform in (0, 1].
fn unit_open(x: u32) -> f32 {
    return f32((x >> UNIT_SHIFT) + 1u) * UNIT_SCALE;
}
