//! The GPU path against the CPU path on the shipped tasks: the generator's words bit for bit,
//! every sample's state, the aggregated histogram, its independence of batch and dispatch shape,
//! and a full state table.

use crate::common::borderline;
use comply::contact::{Classifier, ContactLabel, ContactState};
use comply::gpu::{Gpu, GpuOutcome, GpuSampler, rng_words};
use comply::random::{unit, unit_open, words};
use comply::sample::{CpuSampler, SampleOutcome, SampleRange, draw_sample};
use comply::task::Task;
use rayon::prelude::*;
use std::path::Path;

fn task(name: &str) -> Task {
    let path = format!("{}/tasks/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    comply::task::load(Path::new(&path)).unwrap()
}

const TASKS: [&str; 5] = [
    "block_tracking",
    "cube_on_plane",
    "box_in_corner",
    "peg_in_hole",
    "rect_peg_tray",
];

pub fn a_million_draws_from_the_shader_equal_the_rust_draws_bit_for_bit(g: &Gpu) {
    // Across the 2³² boundary of the index, so the carry into the high word is exercised.
    let base = (1u64 << 32) - 400_000;
    let n = 1_000_000u32;
    for (seed, draw) in [(7u32, 0u32), (0xdead_beef, 3)] {
        let got = rng_words(&g.device, &g.queue, seed, base, n, draw).unwrap();
        assert_eq!(got.len(), n as usize);
        for (i, d) in got.iter().enumerate() {
            let want = words(seed, base + i as u64, draw);
            assert_eq!(d.words, want, "sample {}", base + i as u64);
            assert_eq!(d.unit_bits[0], (unit(want[0]) as f32).to_bits());
            assert_eq!(d.unit_bits[1], (unit_open(want[1]) as f32).to_bits());
        }
    }
}

fn labels(task: &Task, s: &ContactState) -> String {
    s.ids()
        .map(|id| ContactLabel::of(&task.scene, id).to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Per-sample comparison on `range`: returns the number of disagreements, each printed, after
/// asserting that every one is borderline.
fn compare_per_sample(g: &Gpu, task: &Task, range: SampleRange) -> usize {
    let gpu = GpuSampler::new(&g.device, &g.queue, task)
        .unwrap()
        .outcomes(range)
        .unwrap();
    let cpu_sampler = CpuSampler::new(task);
    let cpu: Vec<SampleOutcome> = (range.start..range.end)
        .into_par_iter()
        .map_init(
            || cpu_sampler.classifier(),
            |c: &mut Classifier, i| cpu_sampler.outcome(i, c),
        )
        .collect();
    let mut disagreements = 0;
    for (k, (c, gpu)) in cpu.iter().zip(&gpu).enumerate() {
        let index = range.start + k as u64;
        let same = match (c, gpu) {
            (SampleOutcome::Touch { state: Some(a), .. }, GpuOutcome::State { state: b, .. }) => {
                a == b
            }
            (SampleOutcome::Touch { state: None, .. }, GpuOutcome::Overflow { .. }) => true,
            (SampleOutcome::Missed, GpuOutcome::Missed) => true,
            (SampleOutcome::StartOverlap, GpuOutcome::StartOverlap) => true,
            _ => false,
        };
        if same {
            continue;
        }
        disagreements += 1;
        let draw = draw_sample(task, task.sampling.seed, index);
        let cpu_s = cpu_sampler
            .touch_pose(&draw)
            .ok()
            .map(|p| (p.translation.vector - draw.start.translation.vector).norm());
        let describe_cpu = match c {
            SampleOutcome::Touch { state: Some(s), .. } => format!("[{}]", labels(task, s)),
            other => format!("{other:?}"),
        };
        let describe_gpu = match gpu {
            GpuOutcome::State { state, s } => format!("[{}] at s = {s}", labels(task, state)),
            other => format!("{other:?}"),
        };
        println!(
            "{}: sample {index}: cpu {describe_cpu} at s = {cpu_s:?}; gpu {describe_gpu}",
            task.name
        );
        let borderline = match (c, gpu) {
            (SampleOutcome::Touch { pose, .. }, _) => {
                let s_gap = match (cpu_s, gpu) {
                    (Some(a), GpuOutcome::State { s, .. } | GpuOutcome::Overflow { s, .. }) => {
                        (a - *s as f64).abs()
                    }
                    _ => f64::INFINITY,
                };
                s_gap > 1e-4 * task.contact.tolerance || borderline(task, pose, 1e-4)
            }
            _ => false,
        };
        assert!(
            borderline,
            "{}: sample {index} disagrees and is not borderline",
            task.name
        );
    }
    disagreements
}

pub fn every_task_classifies_the_same_states_per_sample_as_the_cpu(g: &Gpu) {
    for name in TASKS {
        let t = task(name);
        let n = 100_000u64;
        let d = compare_per_sample(g, &t, SampleRange::first(n));
        println!("{name}: {d} of {n} samples disagree");
        assert!(
            d as f64 <= 1e-3 * n as f64,
            "{name}: {d} disagreements in {n} samples"
        );
    }
}

pub fn the_gpu_histogram_matches_the_cpu_histogram_for_a_million_samples(g: &Gpu) {
    let t = task("block_tracking");
    let range = SampleRange::first(1_000_000);
    let gpu = GpuSampler::new(&g.device, &g.queue, &t)
        .unwrap()
        .run(range, 1 << 22, |_| {})
        .unwrap();
    let cpu = CpuSampler::new(&t).run(range, 1 << 18, |_| {});
    let mut disagreements = 0;
    for start in (0..range.end).step_by(250_000) {
        disagreements += compare_per_sample(g, &t, SampleRange::new(start, start + 250_000));
    }
    println!("{disagreements} per-sample disagreements in 10⁶");
    let mut states: Vec<_> = cpu.states.keys().collect();
    states.sort();
    let mut gpu_states: Vec<_> = gpu.states.keys().collect();
    gpu_states.sort();
    assert_eq!(states, gpu_states, "the same states");
    for (s, c) in &cpu.states {
        let diff = c.count.abs_diff(gpu.states[s].count);
        assert!(
            diff as usize <= disagreements,
            "count of [{}]: cpu {}, gpu {}",
            labels(&t, s),
            c.count,
            gpu.states[s].count
        );
    }
    assert_eq!(
        (gpu.samples, gpu.missed, gpu.start_overlap),
        (cpu.samples, cpu.missed, cpu.start_overlap)
    );
}

pub fn the_gpu_histogram_does_not_depend_on_batch_size_or_dispatch_shape(g: &Gpu) {
    let t = task("box_in_corner");
    let sampler = GpuSampler::new(&g.device, &g.queue, &t).unwrap();
    let range = SampleRange::new(5, 200_005);
    let one = sampler.run(range, 1 << 22, |_| {}).unwrap();
    assert!(one.states.len() > 100);
    // 4 099 samples: 65 workgroups, the last one partial; 70 000: several rows of a 2-D dispatch
    // would need more, so also a batch above one row of 32 768 workgroups is run.
    for batch in [4_099, 70_000, 2_500_000] {
        assert_eq!(
            sampler.run(range, batch, |_| {}).unwrap(),
            one,
            "batch {batch}"
        );
    }
    let big = SampleRange::first(2_200_000);
    let whole = sampler.run(big, 1 << 22, |_| {}).unwrap();
    let mut parts = sampler
        .run(SampleRange::new(0, 1_000_003), 1 << 22, |_| {})
        .unwrap();
    parts.merge(
        sampler
            .run(SampleRange::new(1_000_003, 2_200_000), 1 << 22, |_| {})
            .unwrap(),
    );
    assert_eq!(parts, whole);
}

pub fn a_full_state_table_is_an_error_not_a_silent_drop(g: &Gpu) {
    let t = task("box_in_corner");
    let sampler = GpuSampler::with_capacity(&g.device, &g.queue, &t, 16).unwrap();
    match sampler.run(SampleRange::first(50_000), 1 << 22, |_| {}) {
        Err(comply::gpu::GpuError::TableFull { capacity: 16 }) => {}
        other => panic!("expected a full table, got {other:?}"),
    }
}
