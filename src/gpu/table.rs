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
const COLLISION: usize = 4;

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
    if words[COLLISION] > 0 {
        return Err(GpuError::HashCollision);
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
        let n = slot[3].wrapping_sub(1) as usize;
        if n > MAX_CONTACTS {
            return Err(GpuError::Wgpu(format!(
                "a state-table slot holds {n} contacts"
            )));
        }
        let ids = slot[4..4 + n].iter().map(|&w| ContactId(w.wrapping_sub(1)));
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
