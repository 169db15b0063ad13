/// Why the GPU path could not run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no wgpu adapter found{0} (for a software one install Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter(&'static str),
    #[error("the GPU device could not be opened: {0}")]
    Device(String),
    #[error("the GPU path does not support this task: {0}")]
    Unsupported(String),
    #[error(
        "the GPU state table ({capacity} slots) is full: a batch reached more distinct states than it holds; use a smaller batch or sample on the CPU"
    )]
    TableFull { capacity: u32 },
    #[error(
        "a GPU state-table slot's key does not match its hashes (a hash collision or a torn write); sample on the CPU instead"
    )]
    HashCollision,
    #[error("GPU error: {0}")]
    Wgpu(String),
}
