//! `comply sample TASK [--samples N] [--seed S] [--backend auto|gpu|cpu] [--shard k/K]
//! [--report R.json]`

use super::{BackendArg, bad_flag, progress::Bars};
use comply::report::Report;
use comply::sample::Shard;
use comply::{SampleOptions, Task};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The options `sample` and `build` share: how many samples, which seed, where they run.
#[derive(clap::Args)]
pub struct SamplingArgs {
    /// Number of samples [default: the task's `sampling.samples`].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub samples: Option<u64>,
    /// Seed of the counter-based generator [default: the task's `sampling.seed`].
    #[arg(long)]
    pub seed: Option<u32>,
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
}

impl SamplingArgs {
    /// The library's sampling options for these flags, shard `shard`, with a progress bar.
    pub fn options(&self, shard: Shard, bars: &Bars) -> SampleOptions {
        SampleOptions {
            samples: self.samples,
            seed: self.seed,
            backend: self.backend.into(),
            shard,
            progress: bars.progress(),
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
    let task = super::load_task(&args.task)?;
    let shard = parse_shard(args.shard.as_deref(), &task, &args.sampling)?;
    sample_and_report(&task, &args.sampling, shard, args.report.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// `--shard k/K` (none: the whole run), refused as bad input when malformed or when it has
/// more shards than the run has samples.
pub fn parse_shard(
    text: Option<&str>,
    task: &Task,
    sampling: &SamplingArgs,
) -> anyhow::Result<Shard> {
    let Some(text) = text else {
        return Ok(Shard::WHOLE);
    };
    let shard = Shard::parse(text).map_err(|e| bad_flag(format!("--shard {e}")))?;
    let samples = sampling.samples.unwrap_or(task.sampling.samples);
    shard
        .range(samples)
        .map_err(|e| bad_flag(format!("--shard {e}")))?;
    Ok(shard)
}

/// A library error with the flag that chose the backend, when the GPU it asked for failed.
pub fn name_backend(e: comply::Error, backend: BackendArg) -> anyhow::Error {
    match (&e, backend) {
        (comply::Error::Gpu(_), BackendArg::Gpu) => anyhow::Error::new(e).context("--backend gpu"),
        _ => e.into(),
    }
}

/// What `comply sample` does once the task is loaded: sample shard `shard`, print the summary
/// and write the report to `report` (checked writable first). `comply build --shard` runs it
/// too.
pub fn sample_and_report(
    task: &Task,
    sampling: &SamplingArgs,
    shard: Shard,
    report: Option<&Path>,
) -> anyhow::Result<()> {
    if let Some(out) = report {
        super::check_distinct(&[("the task file", &task.file)], &[("--report", out)])?;
        super::check_writable(out)?;
    }
    let bars = Bars::new();
    let run = comply::sample(task, &sampling.options(shard, &bars))
        .map_err(|e| name_backend(e, sampling.backend))?;
    drop(bars);
    super::note(&run.notes);
    super::warn(&run.warnings);
    print_summary(task, &run.report, shard);
    if let Some(out) = report {
        super::write_json(out, &run.report)?;
        say!("report: {}", out.display());
    }
    Ok(())
}

fn print_summary(task: &Task, r: &Report, shard: Shard) {
    print_header(task, r, shard);
    say!(
        "{:>4} {:<11} {:>10} {:>9}  {:<14} contacts",
        "id",
        "key",
        "count",
        "fraction",
        "form"
    );
    const SHOWN: usize = 20;
    for s in r.states.iter().take(SHOWN) {
        let contacts: Vec<String> = s.contacts.iter().map(|c| c.to_string()).collect();
        say!(
            "{:>4} {:<11} {:>10} {:>9.6}  {:<14} {}{}",
            s.id,
            s.key,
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
