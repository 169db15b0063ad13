//! `comply bench [TASK] [--samples N] [--backend auto|gpu|cpu] [--json]`: samples per second of
//! every available backend on the same task and seed, in one run.

use super::{Backend, BadInput};
use comply::gpu::{self, AdapterChoice, GpuSampler};
use comply::sample::{CpuSampler, SampleRange, StateHistogram};
use comply::task::{self, Task};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// The task benchmarked when none is given: the paper's block-tracking experiment.
const DEFAULT_TASK: &str = include_str!("../../tasks/block_tracking.toml");

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The task file [default: the shipped block-tracking task].
    task: Option<PathBuf>,
    /// Samples per backend.
    #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(1..))]
    samples: u64,
    /// `auto` times every backend available; `cpu` or `gpu` only that one.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Print JSON (`comply-bench/1`) instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct BackendResult {
    backend: &'static str,
    adapter: String,
    samples_per_s: f64,
    wall_s: f64,
    states: usize,
}

#[derive(Serialize)]
struct BenchReport {
    format: &'static str,
    task: String,
    samples: u64,
    seed: u32,
    backends: Vec<BackendResult>,
    gpu_over_cpu: Option<f64>,
    /// Whether every backend found the same states with the same counts.
    histograms_equal: bool,
}

fn timed(
    f: impl FnOnce() -> anyhow::Result<StateHistogram>,
) -> anyhow::Result<(StateHistogram, f64)> {
    let started = Instant::now();
    let h = f()?;
    Ok((h, started.elapsed().as_secs_f64()))
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let task: Task = match &args.task {
        Some(p) => super::load_task(p)?,
        None => task::parse(Path::new("tasks/block_tracking.toml"), DEFAULT_TASK)?,
    };
    let range = SampleRange::first(args.samples);
    let mut results = Vec::new();
    let mut histograms = Vec::new();
    if args.backend != Backend::Gpu {
        let sampler = CpuSampler::new(&task);
        sampler.run(
            SampleRange::first(args.samples.min(10_000)),
            1 << 18,
            |_| {},
        );
        let (h, wall) = timed(|| Ok(sampler.run(range, 1 << 18, |_| {})))?;
        results.push(BackendResult {
            backend: "cpu",
            adapter: format!("rayon, {} threads", rayon::current_num_threads()),
            samples_per_s: args.samples as f64 / wall,
            wall_s: wall,
            states: h.states.len(),
        });
        histograms.push(h);
    }
    if args.backend != Backend::Cpu {
        match gpu::acquire(AdapterChoice::Any) {
            Ok(g) => {
                let sampler = GpuSampler::new(&g.device, &g.queue, &task)
                    .map_err(|e| BadInput(format!("--backend gpu: {e}")))?;
                sampler.warm_up()?;
                let (h, wall) = timed(|| Ok(sampler.run(range, 1 << 22, |_| {})?))?;
                results.push(BackendResult {
                    backend: "gpu",
                    adapter: format!("{} ({:?})", g.info.name, g.info.device_type),
                    samples_per_s: args.samples as f64 / wall,
                    wall_s: wall,
                    states: h.states.len(),
                });
                histograms.push(h);
            }
            Err(e) if args.backend == Backend::Gpu => {
                return Err(BadInput(format!("--backend gpu: {e}")).into());
            }
            Err(e) => eprintln!("bench: no GPU backend ({e})"),
        }
    }
    let rate = |b: &str| {
        results
            .iter()
            .find(|r| r.backend == b)
            .map(|r| r.samples_per_s)
    };
    let report = BenchReport {
        format: "comply-bench/1",
        task: task.name.clone(),
        samples: args.samples,
        seed: task.sampling.seed,
        gpu_over_cpu: rate("gpu").zip(rate("cpu")).map(|(g, c)| g / c),
        histograms_equal: histograms.windows(2).all(|w| w[0] == w[1]),
        backends: results,
    };
    if args.json {
        say!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        say!(
            "bench {}: {} samples, seed {}",
            report.task,
            report.samples,
            report.seed
        );
        say!(
            "{:<8} {:>14} {:>9} {:>7}  adapter",
            "backend",
            "samples/s",
            "wall s",
            "states"
        );
        for r in &report.backends {
            say!(
                "{:<8} {:>14.0} {:>9.3} {:>7}  {}",
                r.backend,
                r.samples_per_s,
                r.wall_s,
                r.states,
                r.adapter
            );
        }
        if let Some(x) = report.gpu_over_cpu {
            say!("gpu/cpu = {x:.2}");
        }
        if report.backends.len() > 1 {
            say!(
                "histograms {}",
                if report.histograms_equal {
                    "identical"
                } else {
                    "differ (borderline samples; see the parity tests)"
                }
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
