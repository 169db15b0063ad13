//! Reading back the GPU state table (layout in shaders/aggregate.wgsl) into a histogram.

use super::error::GpuError;
use crate::contact::{ContactId, ContactState, MAX_CONTACTS};
use crate::sample::{StateHistogram, StateStats};

/// Slots of the state table (default): distinct states one batch may reach, with room for
/// linear probing.
pub const TABLE_CAPACITY: u32 = 1 << 15;

/// The header's counters, then `capacity` slots of `SLOT_WORDS + keep` words (WGSL names alike,
/// from [`super::shaders::prelude`]).
///
/// The header's length in words, the unused ones zero.
pub const HEADER_WORDS: usize = 8;
/// Samples whose sweep touched nothing.
pub const HEADER_MISSED: usize = 0;
/// Samples that overlap a piece at the start pose.
pub const HEADER_START_OVERLAP: usize = 1;
/// Samples with more than `MAX_CONTACTS` principal contacts.
pub const HEADER_OVERFLOW: usize = 2;
/// Samples whose state found no free slot.
pub const HEADER_TABLE_FULL: usize = 3;

/// A slot: the state's two hashes (h1 = 0: free), its count, its length and sorted ids, then
/// `keep` complemented representatives from `SLOT_WORDS` on.
///
/// The first hash, claimed by compare-exchange; 0 marks a free slot.
pub const SLOT_H1: usize = 0;
/// The second hash, confirmed by compare-exchange after h1.
pub const SLOT_H2: usize = 1;
/// Samples in the state.
pub const SLOT_COUNT: usize = 2;
/// Elementary contacts in the state.
pub const SLOT_LENGTH: usize = 3;
/// The first of the `MAX_CONTACTS` words of sorted contact ids.
pub const SLOT_IDS: usize = 4;
/// Words of a slot before its representatives: `SLOT_WORDS + keep` per slot.
pub const SLOT_WORDS: usize = SLOT_IDS + MAX_CONTACTS;

/// The constants of the state hash (WGSL `HASH_*`).
pub mod hash {
    /// The multiplier of `mix`'s first round.
    pub const MIX_MUL_1: u32 = 0x9e37_79b1;
    /// The xor-shift of `mix`'s first round.
    pub const MIX_SHIFT_1: u32 = 15;
    /// The multiplier of `mix`'s second round.
    pub const MIX_MUL_2: u32 = 0x85eb_ca77;
    /// The xor-shift of `mix`'s second round.
    pub const MIX_SHIFT_2: u32 = 13;
    /// h1's seed, mixed with the state's length first.
    pub const SEED_1: u32 = 0x243f_6a88;
    /// h2's seed, mixed with the state's length first.
    pub const SEED_2: u32 = 0x85a3_08d3;
    /// Xored into h2 before each id, so that h2 is not h1 from another seed alone.
    pub const SALT_2: u32 = 0x1319_8a2e;
}

fn mix(h: u32, w: u32) -> u32 {
    let mut x = (h ^ w).wrapping_mul(hash::MIX_MUL_1);
    x ^= x >> hash::MIX_SHIFT_1;
    x = x.wrapping_mul(hash::MIX_MUL_2);
    x ^= x >> hash::MIX_SHIFT_2;
    x
}

/// The two 32-bit hashes of a state's sorted ids, neither 0: twin of `state_hashes` in
/// shaders/aggregate.wgsl.
pub fn state_hash(ids: &[u32]) -> [u32; 2] {
    let n = ids.len() as u32;
    let (mut h1, mut h2) = (mix(hash::SEED_1, n), mix(hash::SEED_2, n));
    for &id in ids {
        h1 = mix(h1, id);
        h2 = mix(h2 ^ hash::SALT_2, id);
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
    if words[HEADER_TABLE_FULL] > 0 {
        return Err(GpuError::TableFull { capacity });
    }
    let mut h = StateHistogram::new(keep);
    h.missed = words[HEADER_MISSED] as u64;
    h.start_overlap = words[HEADER_START_OVERLAP] as u64;
    h.overflow = words[HEADER_OVERFLOW] as u64;
    h.samples = h.missed + h.start_overlap + h.overflow;
    let slot_words = SLOT_WORDS + keep;
    for slot in words[HEADER_WORDS..].chunks_exact(slot_words) {
        if slot[SLOT_H1] == 0 {
            continue;
        }
        let n = slot[SLOT_LENGTH] as usize;
        let ids = &slot[SLOT_IDS..SLOT_IDS + n.min(MAX_CONTACTS)];
        if n > MAX_CONTACTS || state_hash(ids) != [slot[SLOT_H1], slot[SLOT_H2]] {
            return Err(GpuError::HashCollision);
        }
        let ids = ids.iter().map(|&w| ContactId(w));
        #[allow(
            clippy::expect_used,
            reason = "n ≤ MAX_CONTACTS is checked just above, so the state cannot fill"
        )]
        let state = ContactState::from_ids(ids).expect("at most MAX_CONTACTS");
        let count = slot[SLOT_COUNT] as u64;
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
