// Aggregation on the GPU: a hash table of contact states in one storage buffer of atomics, so
// that what is read back is O(distinct states). Twin of src/sample/histogram.rs; the host side
// that reads it back is src/gpu/table.rs.
//
// Layout, in u32 words (the offsets are the prelude's, from src/gpu/table.rs): a header of
// HEADER_WORDS counters (HEADER_MISSED, …), then `capacity` slots of SLOT_WORDS + keep words:
//   [SLOT_H1] h1, [SLOT_H2] h2: two 32-bit hashes of the state (0 = free); a slot is claimed by
//       a compare-exchange of h1 and confirmed by one of h2, so two states share a slot only if
//       both hashes collide (about n²/2⁶⁵ for n states);
//   [SLOT_COUNT] count;
//   [SLOT_LENGTH] length, [SLOT_IDS..SLOT_IDS + MAX_CONTACTS] the sorted contact ids, written
//       once by the invocation whose compare-exchange set h2 (the host re-hashes every key and
//       checks it against h1, h2);
//   [SLOT_WORDS..SLOT_WORDS + keep] the `keep` smallest batch-relative sample offsets, stored
//       complemented (!i) so that the zeroed buffer is empty and atomicMax keeps the smallest
//       offsets: a chain of atomicMax keeps them in descending order, so once the last is larger
//       than a sample's, one load rejects it.

@group(0) @binding(BINDING_OUTPUT) var<storage, read_write> table: array<atomic<u32>>;

// The state's hash: twin of `state_hash` in src/gpu/table.rs, its constants (HASH_*) from there.
fn mix(h: u32, w: u32) -> u32 {
    var x = (h ^ w) * HASH_MIX_MUL_1;
    x ^= x >> HASH_MIX_SHIFT_1;
    x *= HASH_MIX_MUL_2;
    x ^= x >> HASH_MIX_SHIFT_2;
    return x;
}

// The two 32-bit hashes (h1, h2), neither 0, of the state in `ids[0..n_contacts]`.
fn state_hashes() -> vec2<u32> {
    let n = n_contacts;
    var h1 = mix(HASH_SEED_1, n);
    var h2 = mix(HASH_SEED_2, n);
    for (var i = 0u; i < n; i++) {
        h1 = mix(h1, ids[i]);
        h2 = mix(h2 ^ HASH_SALT_2, ids[i]);
    }
    return vec2<u32>(select(h1, 1u, h1 == 0u), select(h2, 1u, h2 == 0u));
}

// Compare-exchange that retries spurious failures; returns the value found (expected on success).
// A plain load first: once a slot is claimed, finding it costs no read-modify-write.
fn claim(at: u32, expected: u32, value: u32) -> u32 {
    let seen = atomicLoad(&table[at]);
    if seen != expected {
        return seen;
    }
    var r = atomicCompareExchangeWeak(&table[at], expected, value);
    while !r.exchanged && r.old_value == expected {
        r = atomicCompareExchangeWeak(&table[at], expected, value);
    }
    return r.old_value;
}

fn insert_state(offset: u32) {
    let n = n_contacts;
    let h = state_hashes();
    let h1 = h.x;
    let h2 = h.y;
    let slot_size = SLOT_WORDS + params.keep;
    var slot = h1 % params.capacity;
    for (var probe = 0u; probe < params.capacity; probe++) {
        let base = HEADER_WORDS + slot * slot_size;
        let found1 = claim(base + SLOT_H1, 0u, h1);
        if found1 == 0u || found1 == h1 {
            let found2 = claim(base + SLOT_H2, 0u, h2);
            if found2 == 0u || found2 == h2 {
                if found2 == 0u {
                    atomicStore(&table[base + SLOT_LENGTH], n);
                    for (var i = 0u; i < n; i++) {
                        atomicStore(&table[base + SLOT_IDS + i], ids[i]);
                    }
                }
                atomicAdd(&table[base + SLOT_COUNT], 1u);
                let reps = base + SLOT_WORDS;
                var carry = ~offset;
                if atomicLoad(&table[reps + params.keep - 1u]) < carry {
                    for (var k = 0u; k < params.keep; k++) {
                        let old = atomicMax(&table[reps + k], carry);
                        carry = min(old, carry);
                        if carry == 0u {
                            break;
                        }
                    }
                }
                return;
            }
        }
        slot = (slot + 1u) % params.capacity;
    }
    atomicAdd(&table[HEADER_TABLE_FULL], 1u);
}

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * params.row;
    if i >= params.count {
        return;
    }
    switch sample_outcome(sample_index(i)) {
        case OUTCOME_STATE: {
            insert_state(i);
        }
        case OUTCOME_MISSED: {
            atomicAdd(&table[HEADER_MISSED], 1u);
        }
        case OUTCOME_START_OVERLAP: {
            atomicAdd(&table[HEADER_START_OVERLAP], 1u);
        }
        default: {
            atomicAdd(&table[HEADER_OVERFLOW], 1u);
        }
    }
}
