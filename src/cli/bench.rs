//! `comply bench [TASK] [--samples N] [--backend auto|gpu|cpu] [--json]`: samples per second of
//! every available backend on the same task and seed, in one run.

use super::{BackendArg, bad_flag};
use comply::gpu::{self, AdapterChoice, GpuSampler};
use comply::sample::{CpuSampler, SampleRange, Sampler, StateHistogram};
use comply::{Error, Task};
use serde::Serialize;
use std::path::PathBuf;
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
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    backend: BackendArg,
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
    /// Between the first two backends: whether they found the same set of states, and at least
    /// how many samples they classified differently (half the L1 distance of their counts).
    same_states: bool,
    samples_differing: u64,
}

/// Half the L1 distance between two histograms' counts (states, misses, start overlaps and
/// overflows): the fewest samples whose outcomes must differ.
fn samples_differing(a: &StateHistogram, b: &StateHistogram) -> u64 {
    let mut l1 = a.missed.abs_diff(b.missed)
        + a.start_overlap.abs_diff(b.start_overlap)
        + a.overflow.abs_diff(b.overflow);
    for (state, s) in &a.states {
        l1 += s.count.abs_diff(b.states.get(state).map_or(0, |t| t.count));
    }
    for (state, t) in &b.states {
        if !a.states.contains_key(state) {
            l1 += t.count;
        }
    }
    l1 / 2
}

/// Samples `range` on `sampler` after a short warm-up (pipelines compiled, caches filled): the
/// histogram and the wall time of the timed run.
fn timed(sampler: &dyn Sampler, range: SampleRange) -> comply::Result<(StateHistogram, f64)> {
    sampler.histogram(SampleRange::first(range.len().min(10_000)), &mut |_| {})?;
    let started = Instant::now();
    let h = sampler.histogram(range, &mut |_| {})?;
    Ok((h, started.elapsed().as_secs_f64()))
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let task: Task = match &args.task {
        Some(p) => super::load_task(p)?,
        None => Task::from_toml(DEFAULT_TASK, "tasks")?,
    };
    let range = SampleRange::first(args.samples);
    let mut results = Vec::new();
    let mut histograms = Vec::new();
    let mut time = |sampler: &dyn Sampler, name: &'static str, adapter: String| {
        let (h, wall) = timed(sampler, range)?;
        results.push(BackendResult {
            backend: name,
            adapter,
            samples_per_s: args.samples as f64 / wall,
            wall_s: wall,
            states: h.states.len(),
        });
        histograms.push(h);
        Ok::<(), Error>(())
    };
    if args.backend != BackendArg::Gpu {
        let adapter = format!("rayon, {} threads", rayon::current_num_threads());
        time(&CpuSampler::new(&task), "cpu", adapter)?;
    }
    if args.backend != BackendArg::Cpu {
        match gpu::acquire(AdapterChoice::Any) {
            Ok(g) => {
                let sampler = GpuSampler::new(&g.device, &g.queue, &task)
                    .map_err(|e| bad_flag(format!("--backend gpu: {e}")))?;
                let adapter = format!("{} ({:?})", g.info.name, g.info.device_type);
                time(&sampler, "gpu", adapter)?;
            }
            Err(e) if args.backend == BackendArg::Gpu => {
                return Err(bad_flag(format!("--backend gpu: {e}")));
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
        same_states: histograms.windows(2).all(|w| {
            w[0].states.len() == w[1].states.len()
                && w[0].states.keys().all(|k| w[1].states.contains_key(k))
        }),
        samples_differing: match histograms.as_slice() {
            [a, b, ..] => samples_differing(a, b),
            _ => 0,
        },
        backends: results,
    };
    if args.json {
        super::answer(&serde_json::to_string_pretty(&report)?)?;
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
            if report.histograms_equal {
                say!("histograms identical");
            } else {
                say!(
                    "{}; at least {} of {} samples classified differently ({:.1e}: contacts within rounding of δ, which the parity tests bound)",
                    if report.same_states {
                        "same states"
                    } else {
                        "state sets differ"
                    },
                    report.samples_differing,
                    report.samples,
                    report.samples_differing as f64 / report.samples.max(1) as f64
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use comply::contact::{ContactId, ContactState};

    fn state(raw: u32) -> ContactState {
        ContactState::from_ids([ContactId(raw)]).unwrap()
    }

    #[test]
    fn one_sample_in_another_state_is_one_sample_differing() {
        let (mut a, mut b) = (StateHistogram::new(4), StateHistogram::new(4));
        for i in 0..10 {
            a.record_state(state(1), i);
            b.record_state(if i == 3 { state(2) } else { state(1) }, i);
        }
        a.record_missed();
        b.record_missed();
        assert_eq!(samples_differing(&a, &b), 1);
        assert_eq!(samples_differing(&b, &a), 1);
        assert_eq!(samples_differing(&a, &a), 0);
    }
}
