//! Flags → validated settings → work. Bad input exits 2, internal failure 1.

/// Prints `text` and a newline as a command's answer (`query --json`): a closed pipe is fine
/// (the reader had enough), any other failure — a full disk behind a redirection — is an error.
pub fn answer(text: &str) -> Result<(), comply::Error> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(comply::output::OutputError {
            path: "standard output".into(),
            error: e,
        }
        .into()),
        _ => Ok(()),
    }
}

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
mod features;
mod inspect;
mod merge;
mod plot;
mod progress;
mod query;
mod report_plot;
mod sample;
mod simulate;
mod success_plot;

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
    /// List every vertex, edge and face of a task's parts by the labels contacts use.
    Features(features::FeaturesArgs),
    /// Run the task in closed loop under a map (or the nominal baseline) and report success.
    Simulate(simulate::SimulateArgs),
    /// Combine shard reports (`sample --shard k/K`) of one run into the report of that run.
    Merge(merge::MergeArgs),
    /// Draw a report: force signatures, samples per state, distinct states against samples, and
    /// the transition graph (with Graphviz).
    Plot(report_plot::PlotArgs),
}

/// Where sampling runs (the flag's values; `comply::Backend` is the library's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// A hardware GPU when present, else the CPU.
    Auto,
    /// Any wgpu adapter, software ones included.
    Gpu,
    /// The rayon CPU path.
    Cpu,
}

impl From<BackendArg> for comply::Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Auto => comply::Backend::Auto,
            BackendArg::Gpu => comply::Backend::Gpu,
            BackendArg::Cpu => comply::Backend::Cpu,
        }
    }
}

/// A flag the user must fix (exit code 2): `--flag value: why`.
pub fn bad_flag(message: impl Into<String>) -> anyhow::Error {
    comply::Error::bad_input(message).into()
}

pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Sample(args) => sample::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Build(args) => build::run(args),
        Command::Query(args) => query::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Features(args) => features::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Plot(args) => report_plot::run(args),
    }
}

/// Loads and validates a task file, printing its notes and warnings (one `note: ` or
/// `warning: ` line each) on stderr.
pub fn load_task(path: &std::path::Path) -> anyhow::Result<comply::Task> {
    let task = comply::Task::load(path)?;
    note(&task.notes);
    warn(&task.warnings);
    Ok(task)
}

/// One `warning: ` line on stderr each.
pub fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// One `note: ` line on stderr each.
pub fn note(notes: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
}

/// 2 when the library says the input is at fault (task files, flags, unwritable outputs,
/// unreadable or damaged maps and reports), 1 for anything else.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let user = e.chain().any(|c| {
        c.downcast_ref::<comply::Error>()
            .is_some_and(|e| e.is_bad_input())
    });
    if user { 2 } else { 1 }
}

/// The error as the one line comply prints: line breaks joined with "; ", and a quoted name
/// (between backticks) longer than [`LONGEST_QUOTE`] characters shown by its two ends, so that a
/// 4 000-character path or key cannot make the line unreadable.
pub fn error_line(e: &anyhow::Error) -> String {
    let text = format!("{e:#}")
        .lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join("; ");
    let mut out = String::with_capacity(text.len());
    for (i, piece) in text.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        let n = piece.chars().count();
        if i % 2 == 1 && n > LONGEST_QUOTE {
            let head: String = piece.chars().take(LONGEST_QUOTE / 2).collect();
            let tail: String = piece.chars().skip(n - LONGEST_QUOTE / 2 + 1).collect();
            out.push_str(&head);
            out.push('…');
            out.push_str(&tail);
        } else {
            out.push_str(piece);
        }
    }
    out
}

/// The longest quoted name an error line shows whole (characters).
const LONGEST_QUOTE: usize = 80;

/// Fails before any work if `path` cannot be written (see `comply::output::check_writable`).
pub fn check_writable(path: &std::path::Path) -> Result<(), comply::Error> {
    Ok(comply::output::check_writable(path)?)
}

/// What a path names, for telling whether two name one file: the canonical path of an existing
/// regular file (links and `..` resolved), or of a new file's folder joined with its name; `None`
/// for a device or FIFO, which several outputs may share.
fn identity(path: &std::path::Path) -> Option<std::path::PathBuf> {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => None,
        Ok(_) => std::fs::canonicalize(path).ok(),
        Err(_) => {
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => std::path::Path::new("."),
            };
            Some(std::fs::canonicalize(dir).ok()?.join(path.file_name()?))
        }
    }
}

/// Refuses, before any work, an output that names an input (`--report` the task file) or
/// another output (`--out` and `--report` one file): one would overwrite the other. Each path
/// comes with the flag or argument that gave it.
pub fn check_distinct(
    inputs: &[(&str, &std::path::Path)],
    outputs: &[(&str, &std::path::Path)],
) -> Result<(), comply::Error> {
    for (k, (flag, out)) in outputs.iter().enumerate() {
        let Some(id) = identity(out) else { continue };
        let clash = inputs
            .iter()
            .map(|(what, p)| (*what, *p, true))
            .chain(outputs[..k].iter().map(|(what, p)| (*what, *p, false)))
            .find(|(_, p, _)| identity(p).as_ref() == Some(&id));
        if let Some((what, _, input)) = clash {
            return Err(comply::Error::bad_input(format!(
                "{flag} `{}` names the same file as {what}{}: give each output its own file",
                out.display(),
                if input {
                    ", which is read"
                } else {
                    ", which is written too"
                }
            )));
        }
    }
    Ok(())
}

/// Writes `value` as pretty JSON to `path` atomically, serialised straight into the file.
pub fn write_json(path: &std::path::Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    let write = |w: &mut dyn std::io::Write| {
        serde_json::to_writer_pretty(w, value).map_err(std::io::Error::other)
    };
    comply::output::write_all_atomic_with(&[(path, comply::output::Content::Writer(&write))])
        .map_err(comply::Error::from)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_quoted_name_is_shown_by_its_ends_and_lines_are_joined() {
        let name = format!("/tmp/{}.json", "n".repeat(300));
        let e = anyhow::anyhow!("cannot write `{name}`: File name too long\nsecond line");
        let line = error_line(&e);
        assert!(!line.contains('\n'), "{line}");
        assert!(
            line.chars().count() < 140,
            "{} characters: {line}",
            line.chars().count()
        );
        assert!(line.starts_with("cannot write `/tmp/nnn"), "{line}");
        assert!(line.contains("nnn…nnn"), "{line}");
        assert!(
            line.ends_with("nnn.json`: File name too long; second line"),
            "{line}"
        );
        let quoted = line.split('`').nth(1).unwrap();
        assert_eq!(quoted.chars().count(), LONGEST_QUOTE);
    }

    #[test]
    fn short_quotes_and_unpaired_backticks_are_kept() {
        let e = anyhow::anyhow!("`a.toml`:3:1: `motion.travel`: must be > 0, got `");
        assert_eq!(
            error_line(&e),
            "`a.toml`:3:1: `motion.travel`: must be > 0, got `"
        );
    }
}
