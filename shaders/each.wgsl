// Per-sample outcomes, for checking the GPU against the CPU sample by sample (tests only: the
// output is O(samples)). Per sample EACH_WORDS words: outcome, contact count, the sweep distance
// (f32 bits), then MAX_CONTACTS sorted ids; the offsets (EACH_*) are the prelude's, read back by
// src/gpu/each.rs.

@group(0) @binding(BINDING_OUTPUT) var<storage, read_write> each: array<u32>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * params.row;
    if i >= params.count {
        return;
    }
    let outcome = sample_outcome(sample_index(i));
    let base = i * EACH_WORDS;
    each[base + EACH_OUTCOME] = outcome;
    each[base + EACH_COUNT] = n_contacts;
    each[base + EACH_S] = bitcast<u32>(touch_s);
    for (var k = 0u; k < MAX_CONTACTS; k++) {
        each[base + EACH_IDS + k] = select(0u, ids[k], outcome == OUTCOME_STATE && k < n_contacts);
    }
}
