//! `comply sample TASK [--samples N] [--seed S] [--backend auto|gpu|cpu] [--shard k/K]
//! [--report R.json]`

use super::{Backend, BadInput, progress};
use anyhow::Context;
use comply::gpu::{self, AdapterChoice, Gpu, GpuError, GpuSampler};
use comply::report::Report;
use comply::sample::{CpuSampler, SampleRange, Shard};
use comply::task::{self, Task};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Samples per CPU batch: the memory of a run does not grow past one batch.
const BATCH: u64 = 1 << 18;
/// Samples per GPU dispatch.
const GPU_BATCH: u64 = 1 << 22;

/// The options `sample` and `build` share: how many samples, which seed, where they run.
#[derive(clap::Args)]
pub struct SamplingArgs {
    /// Number of samples [default: the task's `sampling.samples`].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub samples: Option<u64>,
    /// Seed of the counter-based generator [default: the task's `sampling.seed`].
    #[arg(long)]
    pub seed: Option<u32>,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
}

impl SamplingArgs {
    /// The task's `[sampling]` with the given overrides.
    pub fn apply(&self, task: &mut Task) {
        if let Some(n) = self.samples {
            task.sampling.samples = n;
        }
        if let Some(s) = self.seed {
            task.sampling.seed = s;
        }
    }
}

#[derive(clap::Args)]
pub struct SampleArgs {
    /// The task file (TOML).
    task: PathBuf,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Sample only the k-th of K contiguous, equal ranges of the sample indices (k = 0 … K−1),
    /// for `comply merge` to combine.
    #[arg(long, value_name = "k/K", allow_hyphen_values = true)]
    shard: Option<String>,
    /// Write the JSON report here.
    #[arg(long)]
    report: Option<PathBuf>,
}

pub fn run(args: SampleArgs) -> anyhow::Result<ExitCode> {
    let mut task = super::load_task(&args.task)?;
    args.sampling.apply(&mut task);
    let shard = match &args.shard {
        None => Shard::WHOLE,
        Some(text) => parse_shard(text)?,
    };
    sample_and_report(
        &args.task,
        &task,
        args.sampling.backend,
        shard,
        args.report.as_deref(),
    )?;
    Ok(ExitCode::SUCCESS)
}

/// `--shard k/K`, refused as bad input when malformed.
pub fn parse_shard(text: &str) -> Result<Shard, BadInput> {
    Shard::parse(text).map_err(|e| BadInput(format!("--shard {e}")))
}

/// What `comply sample` does once the task is loaded: sample shard `shard` of the task's
/// `sampling.samples`, print the summary and write the report to `report` (checked writable
/// first). `comply build --shard` runs it too.
pub fn sample_and_report(
    path: &Path,
    task: &Task,
    backend: Backend,
    shard: Shard,
    report: Option<&Path>,
) -> anyhow::Result<()> {
    let range = shard
        .range(task.sampling.samples)
        .map_err(|e| BadInput(format!("--shard {e}")))?;
    if let Some(out) = report {
        comply::output::check_writable(out)?;
    }
    let (r, _) = sample_range(task, backend, shard, range)?;
    check_touched(path, task, &r, shard)?;
    print_summary(task, &r, shard);
    if let Some(out) = report {
        let json = serde_json::to_vec_pretty(&r).context("serialising the report")?;
        comply::output::write_atomic(out, &json)?;
        say!("report: {}", out.display());
    }
    Ok(())
}

/// A run in which no sample touched anything is refused: every sample missed (the travel is too
/// short or the approach points away) or started overlapping (the nominal pose is inside a fixed
/// part). Such a report holds no state to build a map from, and the cause is in the task file, so
/// it is bad input naming the key to fix. A shard is only part of a run, so there it is a warning
/// and the report is written; `comply merge` refuses the whole run the same way.
pub fn check_touched(path: &Path, task: &Task, r: &Report, shard: Shard) -> anyhow::Result<()> {
    let Some((key, why)) = no_touch(task, r) else {
        return Ok(());
    };
    if shard.is_whole() {
        return Err(task::error_at_key(path, key, why).into());
    }
    eprintln!("warning: shard {shard}: {why}");
    Ok(())
}

/// The task key to blame and the sentence, when no sample of `r` touched anything.
pub fn no_touch(task: &Task, r: &Report) -> Option<(&'static str, String)> {
    if r.touched() > 0 {
        return None;
    }
    let n = r.samples;
    Some(if r.missed == n {
        (
            "motion.travel",
            format!(
                "every one of the {n} samples missed: the moving part touches nothing within the travel of {} m along the approach (lengthen `motion.travel`, or check `motion.direction` and the poses)",
                task.motion.travel
            ),
        )
    } else if r.start_overlap == n {
        (
            "moving.pose",
            format!(
                "every one of the {n} samples overlaps a fixed part at its start pose: move the moving part's nominal pose clear of the fixed parts"
            ),
        )
    } else {
        (
            "moving.pose",
            format!(
                "no sample touched anything: {} of the {n} missed within the travel of {} m and {} overlapped a fixed part at the start (check `moving.pose`, `motion.direction` and `motion.travel`)",
                r.missed, task.motion.travel, r.start_overlap
            ),
        )
    })
}

/// Samples the task's `sampling.samples` on the chosen backend, with a progress bar; the report
/// holds the keys up to `form`. The entry point `comply build` samples through.
pub fn sample_histogram(
    task: &Task,
    backend: Backend,
) -> anyhow::Result<(Report, comply::sample::StateHistogram)> {
    let all = SampleRange::first(task.sampling.samples);
    sample_range(task, backend, Shard::WHOLE, all)
}

/// Samples `range`, shard `shard` of the task's `sampling.samples`, on the chosen backend.
pub fn sample_range(
    task: &Task,
    backend: Backend,
    shard: Shard,
    range: SampleRange,
) -> anyhow::Result<(Report, comply::sample::StateHistogram)> {
    let user_error = |e: GpuError| -> anyhow::Error {
        match e {
            GpuError::NoAdapter(_) | GpuError::Unsupported(_) | GpuError::TableFull { .. } => {
                BadInput(format!("--backend gpu: {e}")).into()
            }
            other => anyhow::Error::new(other).context("sampling on the GPU"),
        }
    };
    let cpu = || sample_cpu(task, shard, range);
    match backend {
        Backend::Cpu => Ok(cpu()),
        Backend::Gpu => {
            let gpu = gpu::acquire(AdapterChoice::Any).map_err(user_error)?;
            sample_gpu(task, &gpu, shard, range).map_err(user_error)
        }
        Backend::Auto => match gpu::acquire(AdapterChoice::Hardware) {
            Err(_) => {
                eprintln!("backend auto: no hardware GPU found; sampling on the CPU");
                Ok(cpu())
            }
            Ok(gpu) => match sample_gpu(task, &gpu, shard, range) {
                Err(GpuError::Unsupported(why)) => {
                    eprintln!("backend auto: {why}; sampling on the CPU");
                    Ok(cpu())
                }
                other => other.map_err(user_error),
            },
        },
    }
}

/// Samples `range` on `gpu` with a progress bar per batch.
fn sample_gpu(
    task: &Task,
    gpu: &Gpu,
    shard: Shard,
    range: SampleRange,
) -> Result<(Report, comply::sample::StateHistogram), GpuError> {
    let sampler = GpuSampler::new(&gpu.device, &gpu.queue, task)?;
    let bar = progress::bar(range.len(), "sampling (gpu)");
    let started = Instant::now();
    let histogram = sampler.run(range, GPU_BATCH, |done| bar.set_position(done))?;
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let report = Report::from_shard(task, &histogram, shard, range, gpu.label(), None, elapsed);
    Ok((report, histogram))
}

/// Samples `range` on the CPU with a progress bar.
fn sample_cpu(
    task: &Task,
    shard: Shard,
    range: SampleRange,
) -> (Report, comply::sample::StateHistogram) {
    let bar = progress::bar(range.len(), "sampling (cpu)");
    let started = Instant::now();
    let histogram = CpuSampler::new(task).run(range, BATCH, |done| bar.set_position(done));
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let threads = rayon::current_num_threads();
    let backend = "cpu".to_string();
    let report = Report::from_shard(
        task,
        &histogram,
        shard,
        range,
        backend,
        Some(threads),
        elapsed,
    );
    (report, histogram)
}

fn print_summary(task: &Task, r: &Report, shard: Shard) {
    print_header(task, r, shard);
    say!(
        "{:>4} {:>10} {:>9}  {:<14} contacts",
        "id",
        "count",
        "fraction",
        "form"
    );
    const SHOWN: usize = 20;
    for s in r.states.iter().take(SHOWN) {
        let contacts: Vec<String> = s.contacts.iter().map(|c| c.to_string()).collect();
        say!(
            "{:>4} {:>10} {:>9.6}  {:<14} {}{}",
            s.id,
            s.count,
            s.fraction,
            s.form,
            contacts.join(", "),
            if s.goal { "   <- goal" } else { "" }
        );
    }
    if r.states.len() > SHOWN {
        say!(
            "     … {} more states in the report",
            r.states.len() - SHOWN
        );
        if let Some(g) = r.states.iter().skip(SHOWN).find(|s| s.goal) {
            say!(
                "{:>4} {:>10} {:>9.6}  {:<14} (goal)",
                g.id,
                g.count,
                g.fraction,
                g.form
            );
        }
    }
    say!(
        "sampled in {:.3} s: {:.0} samples/s",
        r.timing.sample_s,
        r.timing.samples_per_s
    );
}

/// The first two summary lines of a sampling run — task, samples (and shard), seed, backend;
/// distinct states and the samples that made none — shared by `sample` and `build`.
pub fn print_header(task: &Task, r: &Report, shard: Shard) {
    let observed = r.states.iter().filter(|s| s.count > 0).count();
    let part = match r.ranges[..] {
        [[a, b]] if !shard.is_whole() => format!(
            " (shard {shard}: samples {a}…{} of {})",
            b - 1,
            r.total_samples
        ),
        _ => String::new(),
    };
    say!(
        "{}: {} samples{part}, seed {}, backend {}{}",
        task.name,
        r.samples,
        r.seed,
        r.backend,
        r.threads
            .map_or(String::new(), |t| format!(" ({t} threads)"))
    );
    say!(
        "{observed} distinct states; missed {}, start overlap {}, overflow {}",
        r.missed,
        r.start_overlap,
        r.overflow
    );
}
