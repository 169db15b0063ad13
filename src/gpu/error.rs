/// Why the GPU path could not run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter qualifies for the [`AdapterChoice`](crate::gpu::AdapterChoice); the text
    /// narrows the message (`" that is a hardware GPU"`, or empty for any adapter).
    #[error(
        "no wgpu adapter found{0} (for a software one install Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter(&'static str),
    /// The adapter refused the device request; wgpu's message.
    #[error("the GPU device could not be opened: {0}")]
    Device(String),
    /// The task is valid but outside what the GPU path takes (too many moving vertices, too
    /// large a `keep`, too many loop iterations for llvmpipe, too many samples for one
    /// outcome check); why, as a sentence fragment. `--backend auto` falls back to the CPU.
    #[error("the GPU path does not support this task: {0}")]
    Unsupported(String),
    /// A batch reached more distinct states than the state table has free slots for.
    #[error(
        "the GPU state table ({capacity} slots) is full: a batch reached more distinct states than it holds; use a smaller batch or sample on the CPU"
    )]
    TableFull {
        /// Slots of the state table.
        capacity: u32,
    },
    /// A state-table slot read back holds ids whose hashes are not the slot's (two states
    /// whose hashes both collide, or a torn write).
    #[error(
        "a GPU state-table slot's key does not match its hashes (a hash collision or a torn write); sample on the CPU instead"
    )]
    HashCollision,
    /// wgpu failed while running: shader or bind-group validation (prefixed by the pipeline's
    /// label), polling or mapping a buffer, or a batch whose counts do not add up to its
    /// samples.
    #[error("GPU error: {0}")]
    Wgpu(String),
}
