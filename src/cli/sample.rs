//! `comply sample TASK [--samples N] [--seed S] [--backend auto|gpu|cpu] [--report R.json]`

use super::{Backend, BadInput, progress};
use anyhow::Context;
use comply::gpu::{self, AdapterChoice, Gpu, GpuError, GpuSampler};
use comply::report::Report;
use comply::sample::{CpuSampler, SampleRange};
use comply::task::{self, Task};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Samples per CPU batch: the memory of a run does not grow past one batch.
const BATCH: u64 = 1 << 18;
/// Samples per GPU dispatch.
const GPU_BATCH: u64 = 1 << 22;

#[derive(clap::Args)]
pub struct SampleArgs {
    /// The task file (TOML).
    task: PathBuf,
    /// Number of samples [default: the task's `sampling.samples`].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    samples: Option<u64>,
    /// Seed of the counter-based generator [default: the task's `sampling.seed`].
    #[arg(long)]
    seed: Option<u32>,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Write the JSON report here.
    #[arg(long)]
    report: Option<PathBuf>,
}

pub fn run(args: SampleArgs) -> anyhow::Result<ExitCode> {
    let mut task = task::load(&args.task)?;
    if let Some(n) = args.samples {
        task.sampling.samples = n;
    }
    if let Some(s) = args.seed {
        task.sampling.seed = s;
    }
    if let Some(path) = &args.report {
        comply::output::check_writable(path)?;
    }

    let (report, _) = sample_histogram(&task, args.backend)?;
    print_summary(&task, &report);
    if let Some(path) = &args.report {
        let json = serde_json::to_vec_pretty(&report).context("serialising the report")?;
        comply::output::write_atomic(path, &json)?;
        println!("report: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Samples the task's `sampling.samples` on the chosen backend, with a progress bar; the report
/// holds the keys up to `form`.
pub fn sample_histogram(
    task: &Task,
    backend: Backend,
) -> anyhow::Result<(Report, comply::sample::StateHistogram)> {
    let user_error = |e: GpuError| -> anyhow::Error {
        match e {
            GpuError::NoAdapter(_) | GpuError::Unsupported(_) | GpuError::TableFull { .. } => {
                BadInput(format!("--backend gpu: {e}")).into()
            }
            other => anyhow::Error::new(other).context("sampling on the GPU"),
        }
    };
    match backend {
        Backend::Cpu => Ok(sample_cpu(task)),
        Backend::Gpu => {
            let gpu = gpu::acquire(AdapterChoice::Any).map_err(user_error)?;
            sample_gpu(task, &gpu).map_err(user_error)
        }
        Backend::Auto => match gpu::acquire(AdapterChoice::Hardware) {
            Err(_) => {
                eprintln!("backend auto: no hardware GPU found; sampling on the CPU");
                Ok(sample_cpu(task))
            }
            Ok(gpu) => match sample_gpu(task, &gpu) {
                Err(GpuError::Unsupported(why)) => {
                    eprintln!("backend auto: {why}; sampling on the CPU");
                    Ok(sample_cpu(task))
                }
                other => other.map_err(user_error),
            },
        },
    }
}

/// Samples the task's `sampling.samples` on `gpu` with a progress bar per batch.
fn sample_gpu(
    task: &Task,
    gpu: &Gpu,
) -> Result<(Report, comply::sample::StateHistogram), GpuError> {
    let n = task.sampling.samples;
    let sampler = GpuSampler::new(&gpu.device, &gpu.queue, task)?;
    let bar = progress::bar(n, "sampling (gpu)");
    let started = Instant::now();
    let histogram = sampler.run(SampleRange::first(n), GPU_BATCH, |done| {
        bar.set_position(done)
    })?;
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let report = Report::from_histogram(task, &histogram, gpu.label(), None, elapsed);
    Ok((report, histogram))
}

/// Samples the task's `sampling.samples` on the CPU with a progress bar.
fn sample_cpu(task: &Task) -> (Report, comply::sample::StateHistogram) {
    let n = task.sampling.samples;
    let bar = progress::bar(n, "sampling (cpu)");
    let started = Instant::now();
    let histogram =
        CpuSampler::new(task).run(SampleRange::first(n), BATCH, |done| bar.set_position(done));
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let threads = rayon::current_num_threads();
    let report = Report::from_histogram(task, &histogram, "cpu".into(), Some(threads), elapsed);
    (report, histogram)
}

fn print_summary(task: &Task, r: &Report) {
    let observed = r.states.iter().filter(|s| s.count > 0).count();
    println!(
        "{}: {} samples, seed {}, backend {}{}",
        task.name,
        r.samples,
        r.seed,
        r.backend,
        r.threads
            .map_or(String::new(), |t| format!(" ({t} threads)"))
    );
    println!(
        "{observed} distinct states; missed {}, start overlap {}, overflow {}",
        r.missed, r.start_overlap, r.overflow
    );
    println!(
        "{:>4} {:>10} {:>9}  {:<14} contacts",
        "id", "count", "fraction", "form"
    );
    const SHOWN: usize = 20;
    for s in r.states.iter().take(SHOWN) {
        let contacts: Vec<String> = s.contacts.iter().map(|c| c.to_string()).collect();
        println!(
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
        println!(
            "     … {} more states in the report",
            r.states.len() - SHOWN
        );
        if let Some(g) = r.states.iter().skip(SHOWN).find(|s| s.goal) {
            println!(
                "{:>4} {:>10} {:>9.6}  {:<14} (goal)",
                g.id, g.count, g.fraction, g.form
            );
        }
    }
    println!(
        "sampled in {:.3} s: {:.0} samples/s",
        r.timing.sample_s, r.timing.samples_per_s
    );
}
