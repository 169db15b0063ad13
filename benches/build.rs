//! End-to-end synthesis time of `block_tracking`: sampling, the solve stage and the map, as
//! `comply build` runs them (without writing files), for 10⁵, 10⁶ and 10⁷ samples. Criterion
//! reports samples/s. The GPU group runs on whatever wgpu adapter exists (lavapipe without a GPU)
//! and is skipped, with a message, when there is none.
//!
//! The 10⁷ case takes several seconds per iteration on two cores; `cargo bench --bench build --
//! 10000000` runs only it.

use comply::gpu::{AdapterChoice, GpuSampler, acquire};
use comply::sample::{CpuSampler, Sampler, Shard};
use comply::{BuildOptions, Task};
use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group,
    criterion_main,
};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const SIZES: [u64; 3] = [100_000, 1_000_000, 10_000_000];

/// block_tracking set to `n` samples.
fn task(n: u64) -> Task {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tasks/block_tracking.toml");
    let mut task = Task::load(path).expect("shipped tasks are valid");
    task.sampling.samples = n;
    task
}

/// `comply build` without writing files, on `sampler` (made for `task`); returns the map's
/// entries.
fn build(sampler: &dyn Sampler, task: &Task) -> usize {
    let sampled = comply::sample_with(sampler, task, Shard::WHOLE, &Default::default())
        .expect("block_tracking samples");
    comply::build_from(task, sampled, &BuildOptions::default())
        .expect("block_tracking builds")
        .map
        .entries()
}

/// Ten samples of one iteration each at about 0.6 µs a sample (flat sampling: linear sampling
/// would run 55 iterations of the 10⁷ case).
fn configure(group: &mut BenchmarkGroup<'_, WallTime>, n: u64) {
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements(n));
    group.measurement_time(Duration::from_secs_f64((n as f64 * 6e-6).max(5.0)));
}

fn cpu_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build_cpu/block_tracking");
    for n in SIZES {
        let task = task(n);
        let sampler = CpuSampler::new(&task);
        configure(&mut group, n);
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| black_box(build(&sampler, &task)))
        });
    }
    group.finish();
}

fn gpu_build(c: &mut Criterion) {
    let gpu = match acquire(AdapterChoice::Any) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("build_gpu skipped: {e}");
            return;
        }
    };
    eprintln!("build_gpu on {}", gpu.label());
    let mut group = c.benchmark_group("build_gpu/block_tracking");
    for n in SIZES {
        let task = task(n);
        let sampler = GpuSampler::new(&gpu.device, &gpu.queue, &task)
            .expect("block_tracking runs on the GPU");
        sampler.warm_up().expect("the pipeline compiles");
        configure(&mut group, n);
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| black_box(build(&sampler, &task)))
        });
    }
    group.finish();
}

criterion_group!(benches, cpu_build, gpu_build);
criterion_main!(benches);
