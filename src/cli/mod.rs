//! Flags → validated settings → work. Bad input exits 2, internal failure 1.

/// `println!` that ignores a closed stdout (`comply sample … | head -1`): the summary is a
/// courtesy, and a closed pipe must neither panic nor stop the run before its outputs are written.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod bench;
mod build;
mod inspect;
mod merge;
mod plot;
mod policy;
mod progress;
mod query;
mod report_plot;
mod sample;
mod simulate;

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "comply",
    version,
    about = "Compliance maps for force-controlled robotic assembly"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sample touch states of a task and report their counts.
    Sample(sample::SampleArgs),
    /// Time every available sampling backend on one task and seed.
    Bench(bench::BenchArgs),
    /// Sample, solve every state's force signature and corrective motion, and build the map.
    Build(build::BuildArgs),
    /// Look up the corrective twist for a sensed wrench in a map.
    Query(query::QueryArgs),
    /// Show what a map holds.
    Inspect(inspect::InspectArgs),
    /// Run the task in closed loop under a map (or the nominal baseline) and report success.
    Simulate(simulate::SimulateArgs),
    /// Combine shard reports (`sample --shard k/K`) of one run into the report of that run.
    Merge(merge::MergeArgs),
    /// Draw a report: force signatures, samples per state, distinct states against samples, and
    /// the transition graph (with Graphviz).
    Plot(report_plot::PlotArgs),
}

/// Where sampling runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// A hardware GPU when present, else the CPU.
    Auto,
    /// Any wgpu adapter, software ones included.
    Gpu,
    /// The rayon CPU path.
    Cpu,
}

/// An error that is the user's to fix (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Sample(args) => sample::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Build(args) => build::run(args),
        Command::Query(args) => query::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Plot(args) => report_plot::run(args),
    }
}

/// Loads and validates a task file, printing its warnings (one `warning: ` line each) on stderr.
pub fn load_task(path: &std::path::Path) -> anyhow::Result<comply::task::Task> {
    let task = comply::task::load(path)?;
    for w in &task.warnings {
        eprintln!("warning: {w}");
    }
    Ok(task)
}

/// The report at `path`, refused unless it is `comply-report/1` JSON.
pub fn read_report(path: &std::path::Path) -> Result<comply::report::Report, BadInput> {
    use comply::report::FORMAT;
    let name = path.display();
    let bytes = std::fs::read(path)
        .map_err(|e| BadInput(format!("cannot read the report `{name}`: {e}")))?;
    let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| {
        BadInput(format!(
            "`{name}` is not a {FORMAT} report: it is not JSON ({e})"
        ))
    })?;
    match value.get("format").and_then(|f| f.as_str()) {
        Some(FORMAT) => {}
        Some(other) => {
            return Err(BadInput(format!(
                "`{name}` is a `{other}` file, not a {FORMAT} report (written by `comply sample --report` or `comply build --report`)"
            )));
        }
        None => {
            return Err(BadInput(format!(
                "`{name}` is not a {FORMAT} report: it has no `format` key"
            )));
        }
    }
    serde_json::from_value(value)
        .map_err(|e| BadInput(format!("`{name}` is a damaged {FORMAT} report: {e}")))
}

/// 2 for bad input (task files, flags, unwritable outputs, unreadable or damaged maps, shard
/// reports that do not merge), 1 for anything else.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let user = e.chain().any(|c| {
        c.is::<comply::task::TaskError>()
            || c.is::<comply::output::OutputError>()
            || c.is::<comply::map::MapFileError>()
            || c.is::<comply::merge::MergeError>()
            || c.is::<BadInput>()
    });
    if user { 2 } else { 1 }
}
