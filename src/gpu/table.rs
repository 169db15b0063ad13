//! Reading back the GPU state table (layout in shaders/aggregate.wgsl) into a histogram.

use super::error::GpuError;
use crate::contact::{ContactId, ContactState, MAX_CONTACTS};
use crate::sample::{StateHistogram, StateStats};

/// Slots of the state table (default): distinct states one batch may reach, with room for
/// linear probing.
pub const TABLE_CAPACITY: u32 = 1 << 15;
pub const HEADER_WORDS: usize = 8;
pub const SLOT_WORDS: usize = 20;

const MISSED: usize = 0;
const START_OVERLAP: usize = 1;
const OVERFLOW: usize = 2;
const TABLE_FULL: usize = 3;

fn mix(h: u32, w: u32) -> u32 {
    let mut x = (h ^ w).wrapping_mul(0x9e37_79b1);
    x ^= x >> 15;
    x = x.wrapping_mul(0x85eb_ca77);
    x ^= x >> 13;
    x
}

/// The two 32-bit hashes of a state's sorted ids, neither 0: twin of `state_hashes` in
/// shaders/aggregate.wgsl.
pub fn state_hash(ids: &[u32]) -> [u32; 2] {
    let n = ids.len() as u32;
    let (mut h1, mut h2) = (mix(0x243f_6a88, n), mix(0x85a3_08d3, n));
    for &id in ids {
        h1 = mix(h1, id);
        h2 = mix(h2 ^ 0x1319_8a2e, id);
    }
    [h1.max(1), h2.max(1)]
}

/// Words of a table with `capacity` slots keeping `keep` representatives each.
pub fn table_words(capacity: u32, keep: usize) -> usize {
    HEADER_WORDS + capacity as usize * (SLOT_WORDS + keep)
}

/// The histogram of one batch of `count` samples starting at index `base`.
pub fn read_table(
    words: &[u32],
    capacity: u32,
    keep: usize,
    base: u64,
    count: u64,
) -> Result<StateHistogram, GpuError> {
    if words[TABLE_FULL] > 0 {
        return Err(GpuError::TableFull { capacity });
    }
    let mut h = StateHistogram::new(keep);
    h.missed = words[MISSED] as u64;
    h.start_overlap = words[START_OVERLAP] as u64;
    h.overflow = words[OVERFLOW] as u64;
    h.samples = h.missed + h.start_overlap + h.overflow;
    let slot_words = SLOT_WORDS + keep;
    for slot in words[HEADER_WORDS..].chunks_exact(slot_words) {
        if slot[0] == 0 {
            continue;
        }
        let n = slot[3] as usize;
        if n > MAX_CONTACTS || state_hash(&slot[4..4 + n]) != [slot[0], slot[1]] {
            return Err(GpuError::HashCollision);
        }
        let ids = slot[4..4 + n].iter().map(|&w| ContactId(w));
        let state = ContactState::from_ids(ids).expect("at most MAX_CONTACTS");
        let count = slot[2] as u64;
        let mut representatives: Vec<u64> = slot[SLOT_WORDS..]
            .iter()
            .filter(|&&w| w != 0)
            .map(|&w| base + (!w) as u64)
            .collect();
        representatives.sort_unstable();
        h.samples += count;
        h.states.insert(
            state,
            StateStats {
                count,
                representatives,
            },
        );
    }
    if h.samples != count {
        return Err(GpuError::Wgpu(format!(
            "the GPU accounted for {} of {count} samples in a batch",
            h.samples
        )));
    }
    Ok(h)
}
