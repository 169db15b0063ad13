//! Samples per second of each backend on each shipped task. The GPU group runs on whatever wgpu
//! adapter exists (lavapipe without a GPU) and is skipped, with a message, when there is none.

use comply::gpu::{AdapterChoice, GpuSampler, acquire};
use comply::sample::{CpuSampler, SampleRange};
use comply::task::Task;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;

const TASKS: [&str; 5] = [
    "block_tracking",
    "cube_on_plane",
    "box_in_corner",
    "peg_in_hole",
    "mesh_block_tracking",
];

fn task(name: &str) -> Task {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tasks/{name}.toml"));
    comply::task::load(&path).expect("shipped tasks are valid")
}

fn cpu_sampling(c: &mut Criterion) {
    let mut group = c.benchmark_group("sample_cpu");
    group.sample_size(10);
    const N: u64 = 200_000;
    group.throughput(Throughput::Elements(N));
    for name in TASKS {
        let task = task(name);
        let sampler = CpuSampler::new(&task);
        group.bench_function(name, |b| {
            b.iter(|| sampler.run(SampleRange::first(N), 1 << 18, |_| {}))
        });
    }
    group.finish();
}

fn gpu_sampling(c: &mut Criterion) {
    let gpu = match acquire(AdapterChoice::Any) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("sample_gpu skipped: {e}");
            return;
        }
    };
    eprintln!("sample_gpu on {}", gpu.label());
    let mut group = c.benchmark_group("sample_gpu");
    group.sample_size(10);
    const N: u64 = 1_000_000;
    group.throughput(Throughput::Elements(N));
    for name in TASKS {
        let task = task(name);
        let sampler = GpuSampler::new(&gpu.device, &gpu.queue, &task)
            .expect("the shipped tasks run on the GPU");
        sampler.warm_up().expect("the pipeline compiles");
        group.bench_function(name, |b| {
            b.iter(|| {
                sampler
                    .run(SampleRange::first(N), 1 << 22, |_| {})
                    .expect("sampling runs")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cpu_sampling, gpu_sampling);
criterion_main!(benches);
