//! The GPU sampling path: WGSL compute shaders (`shaders/`) through wgpu, bit-identical
//! randomness, the sweep and classification per invocation, and aggregation into a state table
//! on the GPU, read back as the same [`crate::sample::StateHistogram`] as the CPU path.
//!
//! Device acquisition ([`acquire`]) is separate from the work ([`GpuSampler`] takes `&Device`
//! and `&Queue`), so tests can share one device.

mod backend;
mod device;
mod each;
mod error;
mod layout;
mod sampler;
pub mod shaders;
mod table;

pub use backend::{GPU_BATCH, adapter_label};
pub use device::{AdapterChoice, Gpu, acquire};
pub use each::GpuOutcome;
pub use error::GpuError;
pub use layout::{
    BOX_EDGES, GpuEdge, GpuFace, GpuParams, GpuPiece, GpuPoly, GpuScene, HIDDEN_FACE,
    LLVMPIPE_LOOP_LIMIT, NO_LIFT, RngParams,
};
pub use sampler::{GpuSampler, MAX_GPU_KEEP, RngDraw, rng_words};
pub use table::TABLE_CAPACITY;
