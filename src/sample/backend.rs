//! The sampling backends behind one trait, and the choice between them.

use super::{SampleRange, StateHistogram};
use crate::contact::ContactState;
use crate::math::Pose;

/// Where sampling runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// A hardware GPU when one is present and takes the task, else the CPU (default).
    #[default]
    Auto,
    /// Any wgpu adapter, software ones (lavapipe) included; an error when there is none.
    Gpu,
    /// The rayon CPU path, the reference.
    Cpu,
}

/// What became of one sample: the same type whichever backend computed it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SampleOutcome {
    /// The moving part touched: its touch pose (world frame) and contact state; `state` is
    /// `None` for an overflow (more contacts than a state holds).
    Touch {
        /// The moving part's pose at the first touch.
        pose: Pose,
        /// The contact state there, `None` for an overflow.
        state: Option<ContactState>,
    },
    /// Nothing touched within `motion.travel`.
    Missed,
    /// The part overlapped a fixed part at its start pose.
    StartOverlap,
}

/// A sampling backend: the rayon CPU path ([`super::CpuSampler`]) or the wgpu path
/// ([`crate::gpu::GpuSampler`]). Both give the same histogram for the same task, seed and range
/// (counter-based randomness, docs/design.md §5), whatever the thread count or batch size.
pub trait Sampler {
    /// The backend as reports name it: `cpu`, or `gpu:<adapter> (<type>)`.
    fn backend(&self) -> String;

    /// Worker threads of a CPU backend; `None` for a GPU.
    fn threads(&self) -> Option<usize>;

    /// Samples `range` into a histogram, calling `progress(done)` as batches finish (`done`
    /// counts from the range's start). Memory stays constant in the range's length.
    fn histogram(
        &self,
        range: SampleRange,
        progress: &mut dyn FnMut(u64),
    ) -> crate::Result<StateHistogram>;

    /// Every sample's outcome in `range`, in index order: for checks between backends.
    fn outcomes(&self, range: SampleRange) -> crate::Result<Vec<SampleOutcome>>;
}
