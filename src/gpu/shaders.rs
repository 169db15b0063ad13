//! The WGSL sources, one file per stage, composed per pipeline by plain concatenation.

pub const RNG: &str = include_str!("../../shaders/rng.wgsl");
pub const DRAW: &str = include_str!("../../shaders/draw.wgsl");
pub const SCENE: &str = include_str!("../../shaders/scene.wgsl");
pub const SWEEP: &str = include_str!("../../shaders/sweep.wgsl");
pub const CLASSIFY: &str = include_str!("../../shaders/classify.wgsl");
pub const AGGREGATE: &str = include_str!("../../shaders/aggregate.wgsl");
pub const EACH: &str = include_str!("../../shaders/each.wgsl");
pub const RNG_CHECK: &str = include_str!("../../shaders/rng_check.wgsl");

/// Sampling with aggregation into the state table.
pub fn aggregate_source() -> String {
    [RNG, DRAW, SCENE, SWEEP, CLASSIFY, AGGREGATE].concat()
}

/// Sampling with one outcome per sample (checks).
pub fn each_source() -> String {
    [RNG, DRAW, SCENE, SWEEP, CLASSIFY, EACH].concat()
}

/// The generator's raw words (checks).
pub fn rng_check_source() -> String {
    [RNG, RNG_CHECK].concat()
}

/// Every pipeline's source by name: what the naga test validates.
pub fn all() -> [(&'static str, String); 3] {
    [
        ("aggregate", aggregate_source()),
        ("each", each_source()),
        ("rng_check", rng_check_source()),
    ]
}
