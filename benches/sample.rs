//! Samples per second of the CPU path on each shipped task.

use comply::sample::{CpuSampler, SampleRange};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;

fn cpu_sampling(c: &mut Criterion) {
    let mut group = c.benchmark_group("sample_cpu");
    group.sample_size(10);
    const N: u64 = 20_000;
    group.throughput(Throughput::Elements(N));
    for name in [
        "block_tracking",
        "cube_on_plane",
        "box_in_corner",
        "peg_in_hole",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tasks/{name}.toml"));
        let task = comply::task::load(&path).expect("shipped tasks are valid");
        let sampler = CpuSampler::new(&task);
        group.bench_function(name, |b| {
            b.iter(|| sampler.run(SampleRange::first(N), N, |_| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, cpu_sampling);
criterion_main!(benches);
