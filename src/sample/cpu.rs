//! The rayon CPU sampler: the reference path.

use super::SampleRange;
use super::backend::{SampleOutcome, Sampler};
use super::draw::{SampleDraw, draw_sample};
use super::histogram::StateHistogram;
use super::sat::SatSweeper;
use super::sweep::SweepOutcome;
use crate::contact::{Classifier, reduce_contacts};
use crate::math::Pose;
use crate::task::Task;
use nalgebra::Translation3;
use rayon::prelude::*;

/// Indices one rayon job takes: large enough to amortise its scratch and histogram.
const CHUNK: u64 = 2048;

/// Samples a task on the CPU.
pub struct CpuSampler<'t> {
    task: &'t Task,
    sweeper: SatSweeper,
}

impl<'t> CpuSampler<'t> {
    /// A sampler of `task` (its seed, keep, tolerance and travel); builds the sweep's shapes
    /// once. The sweep is the closed-form separating-axis one ([`SatSweeper`]), the GPU's
    /// algorithm in f64; parry's ([`super::Sweeper`]) is its reference in the tests.
    pub fn new(task: &'t Task) -> Self {
        CpuSampler {
            task,
            sweeper: SatSweeper::new(&task.scene, task.motion.travel),
        }
    }

    /// The touch pose of a drawn sample, if it touches.
    pub fn touch_pose(&self, draw: &SampleDraw) -> Result<Pose, SweepOutcome> {
        match self.sweeper.sweep(&draw.start, &draw.direction) {
            SweepOutcome::Touch { s, .. } => {
                Ok(Translation3::from(draw.direction * s) * draw.start)
            }
            other => Err(other),
        }
    }

    /// Sample `index` from scratch: draw, sweep, classify.
    pub fn outcome(&self, index: u64, classifier: &mut Classifier) -> SampleOutcome {
        let draw = draw_sample(self.task, self.task.sampling.seed, index);
        match self.touch_pose(&draw) {
            Ok(pose) => {
                let contacts = classifier.classify(&pose);
                SampleOutcome::Touch {
                    pose,
                    state: reduce_contacts(&self.task.scene, self.task.contact.tolerance, contacts),
                }
            }
            Err(SweepOutcome::StartOverlap) => SampleOutcome::StartOverlap,
            Err(_) => SampleOutcome::Missed,
        }
    }

    /// A classifier of the task's scene at its tolerance δ (one per thread: it keeps scratch).
    pub fn classifier(&self) -> Classifier<'t> {
        Classifier::new(&self.task.scene, self.task.contact.tolerance)
    }

    fn chunk(&self, range: SampleRange) -> StateHistogram {
        let mut h = StateHistogram::new(self.task.sampling.keep);
        let mut classifier = self.classifier();
        for index in range.start..range.end {
            match self.outcome(index, &mut classifier) {
                SampleOutcome::Touch { state: Some(s), .. } => h.record_state(s, index),
                SampleOutcome::Touch { state: None, .. } => h.record_overflow(),
                SampleOutcome::Missed => h.record_missed(),
                SampleOutcome::StartOverlap => h.record_start_overlap(),
            }
        }
        h
    }

    /// Samples `range` in batches of `batch` indices (memory stays constant in the range's
    /// length), calling `progress(done)` after each batch. Runs on the current rayon pool.
    pub fn run(
        &self,
        range: SampleRange,
        batch: u64,
        mut progress: impl FnMut(u64),
    ) -> StateHistogram {
        let batch = batch.max(1);
        let mut total = StateHistogram::new(self.task.sampling.keep);
        let mut start = range.start;
        while start < range.end {
            let end = range.end.min(start.saturating_add(batch));
            let chunks = (end - start).div_ceil(CHUNK);
            let h = (0..chunks)
                .into_par_iter()
                .map(|c| {
                    let s = start + c * CHUNK;
                    self.chunk(SampleRange::new(s, end.min(s.saturating_add(CHUNK))))
                })
                .reduce(
                    || StateHistogram::new(self.task.sampling.keep),
                    |mut a, b| {
                        a.merge(b);
                        a
                    },
                );
            total.merge(h);
            progress(end - range.start);
            start = end;
        }
        total
    }
}

/// Samples per CPU batch: the memory of a run does not grow past one batch.
pub const CPU_BATCH: u64 = 1 << 18;

impl Sampler for CpuSampler<'_> {
    fn backend(&self) -> String {
        "cpu".to_string()
    }

    fn threads(&self) -> Option<usize> {
        Some(rayon::current_num_threads())
    }

    fn histogram(
        &self,
        range: SampleRange,
        progress: &mut dyn FnMut(u64),
    ) -> crate::Result<StateHistogram> {
        Ok(self.run(range, CPU_BATCH, progress))
    }

    fn outcomes(&self, range: SampleRange) -> crate::Result<Vec<SampleOutcome>> {
        Ok((range.start..range.end)
            .into_par_iter()
            .map_init(|| self.classifier(), |c, i| self.outcome(i, c))
            .collect())
    }
}
