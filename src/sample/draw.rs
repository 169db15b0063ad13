//! One sample's random draws (docs/design.md §5), regenerable from `(seed, index)` alone.

use crate::math::{Pose, Vec3};
use crate::random::{ball3, ball6, cap, draw, words};
use crate::task::Task;
use nalgebra::{Translation3, UnitQuaternion, Vector6};

/// The uncertain start of sample `index`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleDraw {
    /// Start pose: `p = p₀ + δp`, `R = exp(ω)·R₀`.
    pub start: Pose,
    /// Unit commanded direction, world axes.
    pub direction: Vec3,
}

/// The draws of sample `index` under `seed` (for sampling, `task.sampling.seed`; the simulator
/// draws its trials' starts under its own seed).
pub fn draw_sample(task: &Task, seed: u32, index: u64) -> SampleDraw {
    let u = &task.uncertainty;
    let dp = ball3(words(seed, index, draw::POSITION), u.position);
    let omega = ball3(words(seed, index, draw::ORIENTATION), u.orientation);
    let direction = cap(
        words(seed, index, draw::DIRECTION),
        &task.motion.direction,
        u.velocity,
    );
    let nominal = task.scene.moving.pose;
    let start = Pose::from_parts(
        Translation3::from(nominal.translation.vector + dp),
        UnitQuaternion::from_scaled_axis(omega) * nominal.rotation,
    );
    SampleDraw { start, direction }
}

/// The sensor error `e` of sample `index`: uniform in the 6-ball of radius `uncertainty.force`,
/// scaled space `[f; m/L]`.
pub fn sensor_error(task: &Task, index: u64) -> Vector6<f64> {
    let seed = task.sampling.seed;
    ball6(
        words(seed, index, draw::SENSOR),
        words(seed, index, draw::SENSOR + 1),
        task.uncertainty.force,
    )
}
