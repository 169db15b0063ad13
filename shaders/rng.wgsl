// Counter-based randomness. Twin of src/random.rs (`pcg4d`, `words`, `unit`, `unit_open`):
// every output word is bit-identical to the Rust one.

// pcg4d (Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020); u32 arithmetic wraps.
fn pcg4d(input: vec4<u32>) -> vec4<u32> {
    var v = input * 1664525u + 1013904223u;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v = v ^ (v >> vec4<u32>(16u));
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
    return f32(x >> 8u) * (1.0 / 16777216.0);
}

// Uniform in (0, 1].
fn unit_open(x: u32) -> f32 {
    return f32((x >> 8u) + 1u) * (1.0 / 16777216.0);
}
