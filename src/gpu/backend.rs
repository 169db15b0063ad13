//! [`GpuSampler`] as a [`Sampler`]: the same histograms and outcomes as the CPU path.

use super::each::GpuOutcome;
use super::sampler::GpuSampler;
use crate::math::Pose;
use crate::sample::{SampleOutcome, SampleRange, Sampler, StateHistogram, draw_sample};
use nalgebra::Translation3;

/// Samples per GPU dispatch.
pub const GPU_BATCH: u64 = 1 << 22;

/// `gpu:<adapter name> (<type>)`, as the report's `backend` says it.
pub fn adapter_label(info: &wgpu::AdapterInfo) -> String {
    format!("gpu:{} ({:?})", info.name, info.device_type)
}

impl Sampler for GpuSampler<'_> {
    fn backend(&self) -> String {
        adapter_label(&self.adapter_info())
    }

    fn threads(&self) -> Option<usize> {
        None
    }

    fn histogram(
        &self,
        range: SampleRange,
        progress: &mut dyn FnMut(u64),
    ) -> crate::Result<StateHistogram> {
        Ok(self.run(range, GPU_BATCH, progress)?)
    }

    /// The GPU's per-sample outcomes; a touch pose is the start pose moved by the GPU's touch
    /// distance `s` (f32) along the drawn direction, in f64 on the host.
    fn outcomes(&self, range: SampleRange) -> crate::Result<Vec<SampleOutcome>> {
        let task = self.task();
        let raw = GpuSampler::outcomes(self, range)?;
        Ok((range.start..)
            .zip(raw)
            .map(|(index, o)| {
                let pose = |s: f32| -> Pose {
                    let draw = draw_sample(task, task.sampling.seed, index);
                    Translation3::from(draw.direction * s as f64) * draw.start
                };
                match o {
                    GpuOutcome::State { state, s } => SampleOutcome::Touch {
                        pose: pose(s),
                        state: Some(state),
                    },
                    GpuOutcome::Overflow { s, .. } => SampleOutcome::Touch {
                        pose: pose(s),
                        state: None,
                    },
                    GpuOutcome::Missed => SampleOutcome::Missed,
                    GpuOutcome::StartOverlap => SampleOutcome::StartOverlap,
                }
            })
            .collect())
    }
}
