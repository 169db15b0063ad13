//! A sample's outcome on the GPU, and the per-sample output of shaders/each.wgsl read back.
//! The codes and word offsets here are the shaders' (see [`super::shaders::prelude`]).

use crate::contact::{ContactId, ContactState, MAX_CONTACTS};

/// `sample_outcome` in shaders/classify.wgsl: the sorted state is in `ids`.
pub const OUTCOME_STATE: u32 = 0;
/// The sweep touched nothing within the travel.
pub const OUTCOME_MISSED: u32 = 1;
/// The moving part overlaps a piece at the start pose.
pub const OUTCOME_START_OVERLAP: u32 = 2;
/// More than `MAX_CONTACTS` principal contacts.
pub const OUTCOME_OVERFLOW: u32 = 3;

/// Per sample of shaders/each.wgsl, in u32 words: the outcome, the contact count, the sweep
/// distance (f32 bits), then `MAX_CONTACTS` sorted ids (zero past the count).
///
/// The outcome code's word (`OUTCOME_*`).
pub const EACH_OUTCOME: usize = 0;
/// The word of the number of principal contacts found (more than `MAX_CONTACTS` on overflow).
pub const EACH_COUNT: usize = 1;
/// The word of the sweep distance to the touch (m, f32 bits).
pub const EACH_S: usize = 2;
/// The first of the `MAX_CONTACTS` words of sorted contact ids.
pub const EACH_IDS: usize = 3;
/// Words per sample.
pub const EACH_WORDS: usize = EACH_IDS + MAX_CONTACTS;

/// One sample's outcome on the GPU (the per-sample check pipeline).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GpuOutcome {
    /// The sweep touched, in a state of at most `MAX_CONTACTS` principal contacts.
    State {
        /// The touch's contact state.
        state: ContactState,
        /// The sweep distance to the touch along the drawn direction (m, f32).
        s: f32,
    },
    /// The sweep touched nothing within the travel.
    Missed,
    /// The moving part overlaps a piece at the start pose.
    StartOverlap,
    /// The sweep touched, with more than `MAX_CONTACTS` principal contacts.
    Overflow {
        /// The principal contacts found.
        contacts: u32,
        /// The sweep distance to the touch along the drawn direction (m, f32).
        s: f32,
    },
}

/// The first `count` samples' outcomes in `words`, `EACH_WORDS` each.
pub fn read_outcomes(words: &[u32], count: usize) -> Vec<GpuOutcome> {
    words
        .chunks_exact(EACH_WORDS)
        .take(count)
        .map(|w| {
            let s = f32::from_bits(w[EACH_S]);
            match w[EACH_OUTCOME] {
                OUTCOME_STATE => {
                    let n = (w[EACH_COUNT] as usize).min(MAX_CONTACTS);
                    let ids = w[EACH_IDS..EACH_IDS + n].iter().map(|&i| ContactId(i));
                    #[allow(clippy::expect_used, reason = "the shader writes at most MAX_CONTACTS ids and the count is clamped to it, so the state cannot fill")]
                    let state = ContactState::from_ids(ids).expect("at most MAX_CONTACTS");
                    GpuOutcome::State { state, s }
                }
                OUTCOME_MISSED => GpuOutcome::Missed,
                OUTCOME_START_OVERLAP => GpuOutcome::StartOverlap,
                _ => GpuOutcome::Overflow {
                    contacts: w[EACH_COUNT],
                    s,
                },
            }
        })
        .collect()
}
