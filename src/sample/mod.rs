//! Monte-Carlo sampling of touch states (docs/design.md §5): per sample, the start pose and commanded
//! direction → the sweep to the first touch → the contact state, aggregated into a histogram.

mod backend;
mod cpu;
mod draw;
mod histogram;
mod sat;
mod shard;
mod sweep;

pub use backend::{Backend, SampleOutcome, Sampler};
pub use cpu::{CPU_BATCH, CpuSampler};
pub use draw::{SampleDraw, draw_sample, sensor_error};
pub use histogram::{StateHistogram, StateStats, merge_smallest, report_order};
pub use sat::SatSweeper;
pub use shard::{Shard, ShardError};
pub use sweep::{SweepOutcome, Sweeper};

/// A contiguous range of sample indices `[start, end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleRange {
    /// The first index.
    pub start: u64,
    /// One past the last index.
    pub end: u64,
}

impl SampleRange {
    /// `[start, end)`. Panics if `end < start`: ranges are computed, never read from input.
    pub fn new(start: u64, end: u64) -> Self {
        assert!(start <= end, "sample range {start}..{end} runs backwards");
        SampleRange { start, end }
    }

    /// The first `n` indices.
    pub fn first(n: u64) -> Self {
        Self::new(0, n)
    }

    /// How many indices.
    pub fn len(&self) -> u64 {
        self.end - self.start
    }

    /// Whether it holds no index.
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }
}
