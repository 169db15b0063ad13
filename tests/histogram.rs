//! The histogram is a function of the sample indices alone: not of thread count or batch size.

use comply::sample::{CpuSampler, SampleRange, StateHistogram};
use std::path::Path;

fn run(
    task: &comply::task::Task,
    threads: usize,
    batch: u64,
    range: SampleRange,
) -> StateHistogram {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| CpuSampler::new(task).run(range, batch, |_| {}))
}

#[test]
fn one_and_two_threads_and_two_batch_sizes_give_the_same_histogram() {
    // box_in_corner has hundreds of states, overflows and a long tail: a demanding case.
    for name in ["box_in_corner", "block_tracking"] {
        let path = format!("{}/tasks/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let task = comply::task::load(Path::new(&path)).unwrap();
        let range = SampleRange::first(30_000);
        let reference = run(&task, 1, 1 << 18, range);
        assert_eq!(reference.samples, 30_000);
        assert!(
            reference.states.len() > 5,
            "{name}: too few states to be a test"
        );
        assert_eq!(
            run(&task, 2, 1 << 18, range),
            reference,
            "{name}: 2 threads"
        );
        assert_eq!(run(&task, 2, 777, range), reference, "{name}: batch 777");
        assert_eq!(
            run(&task, 1, 4096, range),
            reference,
            "{name}: 1 thread, batch 4096"
        );
    }
}

#[test]
fn merged_ranges_equal_one_run() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/peg_in_hole.toml");
    let task = comply::task::load(Path::new(path)).unwrap();
    let whole = run(&task, 2, 1 << 18, SampleRange::first(20_000));
    let mut parts = run(&task, 2, 1 << 18, SampleRange::new(13_000, 20_000));
    parts.merge(run(&task, 1, 1 << 18, SampleRange::new(0, 13_000)));
    assert_eq!(parts, whole);
    for stats in whole.states.values() {
        assert!(stats.representatives.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(
            stats.representatives.len() as u64,
            stats.count.min(task.sampling.keep as u64)
        );
    }
}
