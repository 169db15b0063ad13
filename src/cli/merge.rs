//! `comply merge R1.json R2.json ... --out R.json`: shard reports of one run combined into the
//! report of that run (see `comply::merge` for what is checked).

use super::BadInput;
use anyhow::Context;
use comply::merge::{Input, is_complete, merge, missing_ranges};
use comply::report::Report;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Shard reports written by `comply sample --shard k/K --report ...` (or earlier merges).
    #[arg(required = true)]
    reports: Vec<PathBuf>,
    /// Where to write the merged report.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: MergeArgs) -> anyhow::Result<ExitCode> {
    comply::output::check_writable(&args.out)?;
    let mut inputs = Vec::with_capacity(args.reports.len());
    for path in &args.reports {
        let name = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| BadInput(format!("cannot read the report `{name}`: {e}")))?;
        let report: Report = serde_json::from_slice(&bytes).map_err(|e| {
            BadInput(format!(
                "`{name}` is not a {} report: {e}",
                comply::report::FORMAT
            ))
        })?;
        inputs.push(Input { name, report });
    }
    let merged = merge(&inputs)?;
    let complete = is_complete(&merged);
    if merged.touched() == 0 {
        let why = format!(
            "no sample touched anything: {} of the {} samples missed and {} overlapped a fixed part at the start (check the task's `moving.pose`, `motion.direction` and `motion.travel`)",
            merged.missed, merged.samples, merged.start_overlap
        );
        if complete {
            return Err(BadInput(format!("the merged run: {why}")).into());
        }
        eprintln!("warning: the merged shards: {why}");
    }
    if !complete {
        let missing: Vec<String> = missing_ranges(&merged)
            .iter()
            .map(|[a, b]| format!("{a}…{}", b - 1))
            .collect();
        eprintln!(
            "warning: the merged report holds {} of the run's {} samples; missing: {}",
            merged.samples,
            merged.total_samples,
            missing.join(", ")
        );
    }
    let json = serde_json::to_vec_pretty(&merged).context("serialising the report")?;
    comply::output::write_atomic(&args.out, &json)?;
    let observed = merged.states.iter().filter(|s| s.count > 0).count();
    say!(
        "{}: merged {} reports: {} of {} samples{}, seed {}, {observed} distinct states; missed {}, start overlap {}, overflow {}",
        merged.task,
        inputs.len(),
        merged.samples,
        merged.total_samples,
        if complete { "" } else { " (partial)" },
        merged.seed,
        merged.missed,
        merged.start_overlap,
        merged.overflow
    );
    say!("report: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
