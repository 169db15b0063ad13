//! Helpers shared by the mesh tests on the CPU (tests/mesh.rs) and on the GPU
//! (tests/gpu/mesh.rs): the shipped parts, and sample outcomes compared with the box task's.
#![allow(dead_code)]

use crate::common::{borderline, tasks_dir};
use comply::contact::{Classifier, ContactState};
use comply::math::Pose;
use comply::sample::{CpuSampler, SampleOutcome, SampleRange, draw_sample};
use comply::task::Task;
use rayon::prelude::*;

/// A shipped part file's bytes.
pub fn part(file: &str) -> Vec<u8> {
    std::fs::read(tasks_dir().join("parts").join(file)).expect("shipped part")
}

/// What became of a sample, with states as box-task ids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    State(ContactState),
    Overflow,
    Missed,
    StartOverlap,
}

pub fn cpu_outcomes(t: &Task, range: SampleRange) -> Vec<(Outcome, Option<Pose>)> {
    let sampler = CpuSampler::new(t);
    (range.start..range.end)
        .into_par_iter()
        .map_init(
            || sampler.classifier(),
            |c: &mut Classifier, i| match sampler.outcome(i, c) {
                SampleOutcome::Touch {
                    pose,
                    state: Some(s),
                } => (Outcome::State(s), Some(pose)),
                SampleOutcome::Touch { pose, state: None } => (Outcome::Overflow, Some(pose)),
                SampleOutcome::Missed => (Outcome::Missed, None),
                SampleOutcome::StartOverlap => (Outcome::StartOverlap, None),
            },
        )
        .collect()
}

/// Counts the samples where `got` differs from the box task's CPU outcomes, asserting that each
/// is borderline at the box task's touch pose (within `1e-4·δ` of a rule's threshold, or a touch
/// distance that differs).
pub fn disagreements(
    boxes: &Task,
    want: &[(Outcome, Option<Pose>)],
    got: &[(Outcome, Option<f64>)],
    range: SampleRange,
    what: &str,
) -> usize {
    let sampler = CpuSampler::new(boxes);
    let mut n = 0;
    for (k, ((w, pose), (g, s))) in want.iter().zip(got).enumerate() {
        if w == g {
            continue;
        }
        n += 1;
        let index = range.start + k as u64;
        let draw = draw_sample(boxes, boxes.sampling.seed, index);
        let s_box = sampler
            .touch_pose(&draw)
            .ok()
            .map(|p| (p.translation.vector - draw.start.translation.vector).norm());
        let s_gap = match (s_box, s) {
            (Some(a), Some(b)) => (a - b).abs(),
            _ => f64::INFINITY,
        };
        let ok = s_gap > 1e-4 * boxes.contact.tolerance
            || pose.is_some_and(|p| borderline(boxes, &p, 1e-4));
        println!("{what}: sample {index}: box {w:?}, mesh {g:?}");
        assert!(ok, "{what}: sample {index} disagrees and is not borderline");
    }
    n
}
