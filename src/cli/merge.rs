//! `comply merge R1.json R2.json ... --out R.json`: shard reports of one run combined into the
//! report of that run (see `comply::merge` for what is checked).

use comply::merge::Input;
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
    let inputs: Vec<(&str, &std::path::Path)> = args
        .reports
        .iter()
        .map(|p| ("a report to merge", p.as_path()))
        .collect();
    super::check_distinct(&inputs, &[("--out", &args.out)])?;
    super::check_writable(&args.out)?;
    let inputs = args
        .reports
        .iter()
        .map(|p| Input::read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let comply::Merged {
        report: merged,
        complete,
        warnings,
    } = comply::merge_reports(&inputs)?;
    super::warn(&warnings);
    super::write_json(&args.out, &merged)?;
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
