//! `comply build TASK [--samples N] [--seed S] [--backend auto|gpu|cpu] [--out M.cmap]
//! [--report R.json] [--dot G.dot] [--cell C] [--margin T] [--force-solver nnls|clarabel]`,
//! `comply build TASK --from-report R.json [--out …]` and
//! `comply build TASK --shard k/K --report R.json`
//!
//! Sampling (through `sample_histogram`, on the chosen backend) or the states of a complete
//! report (merged shards), the solve stage (force QPs, transition SOCPs, the transition graph),
//! the map, and the outputs. A shard only samples: its map would be a map of part of the run.

use super::bad_flag;
use super::progress::Bars;
use super::sample::{SamplingArgs, name_backend, parse_shard, sample_and_report};
use comply::output::Content;
use comply::report::Report;
use comply::sample::Shard;
use comply::solve::{DEFAULT_MARGIN, ForceMethod};
use comply::{BuildOptions, Task};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The force-QP solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ForceSolverArg {
    /// Lawson–Hanson NNLS, each answer checked by its KKT conditions, clarabel where a check fails.
    Nnls,
    /// clarabel for every QP.
    Clarabel,
}

#[derive(clap::Args)]
pub struct BuildArgs {
    /// The task file (TOML); it needs a `[goal]`.
    task: PathBuf,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Sample only the k-th of K contiguous, equal ranges of the sample indices (k = 0 … K−1)
    /// and write that shard's report (`--report`, required) but no map; `comply merge` combines
    /// the shards and `--from-report` builds the map.
    #[arg(long, value_name = "k/K", allow_hyphen_values = true)]
    shard: Option<String>,
    /// Build from the states of this complete report (`comply sample --report`, or shards
    /// combined by `comply merge`) instead of sampling: its representatives are regenerated from
    /// their indices, so the map is the one a single run gives.
    #[arg(long, value_name = "R.json")]
    from_report: Option<PathBuf>,
    /// Write the map here [default: the task file's name with `.cmap`, in the current folder].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the JSON report here.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the transition graph here (Graphviz DOT).
    #[arg(long)]
    dot: Option<PathBuf>,
    /// Side of the map's cells, scaled wrench units `[f; m/L]` (N) [default: the task's
    /// `uncertainty.force`, doubled until the map fits its budget of 2²² cell listings].
    #[arg(long, allow_hyphen_values = true)]
    cell: Option<f64>,
    /// A transition is feasible when its SOCP margin exceeds this (m/s for a unit scaled twist).
    #[arg(long, default_value_t = DEFAULT_MARGIN, allow_hyphen_values = true)]
    margin: f64,
    #[arg(long, value_enum, default_value_t = ForceSolverArg::Nnls)]
    force_solver: ForceSolverArg,
    /// Closed-loop rollouts per state and candidate action; each state's command is then the
    /// action value iteration finds most likely to reach the goal (0: the first-order plan)
    /// [default: the task's `build.rollouts`, 0 when absent].
    #[arg(long, value_name = "K")]
    rollouts: Option<usize>,
    /// The most model states the rollouts explore, most visited first; a state met but not
    /// explored takes the action of the explored one most like it [default: the task's
    /// `build.rollout_states`, 64 when absent].
    #[arg(long, value_name = "N")]
    rollout_states: Option<usize>,
}

fn default_out(task: &Path) -> PathBuf {
    let stem = task.file_stem().unwrap_or(task.as_os_str());
    PathBuf::from(stem).with_extension("cmap")
}

/// The flags' own checks, before any work: combinations that cannot go together and numbers
/// out of range, named by flag.
fn check_flags(args: &BuildArgs, task: &Task) -> anyhow::Result<()> {
    if args.from_report.is_some() {
        let given = [
            ("--samples", args.sampling.samples.is_some()),
            ("--seed", args.sampling.seed.is_some()),
            ("--shard", args.shard.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            return Err(bad_flag(format!(
                "{flag} cannot be given with --from-report: the report's run fixes the samples and the seed"
            )));
        }
    }
    if let Some(c) = args.cell
        && !(c > 0.0 && c.is_finite())
    {
        return Err(bad_flag(format!(
            "--cell {c}: the cell size must be a positive number"
        )));
    }
    if args.cell.is_none() && task.uncertainty.force <= 0.0 {
        return Err(bad_flag(format!(
            "{}: `uncertainty.force` is 0, so the map's cell size has no default; give --cell",
            args.task.display()
        )));
    }
    if !(args.margin >= 0.0 && args.margin.is_finite()) {
        return Err(bad_flag(format!(
            "--margin {}: the margin must be a number ≥ 0",
            args.margin
        )));
    }
    Ok(())
}

pub fn run(args: BuildArgs) -> anyhow::Result<ExitCode> {
    let task = super::load_task(&args.task)?;
    if task.goal.is_none() {
        return Err(bad_flag(format!(
            "{}: `comply build` needs a [goal] table (the goal's `contacts`, optionally `track`); this task has none",
            args.task.display()
        )));
    }
    check_flags(&args, &task)?;
    let shard = parse_shard(args.shard.as_deref(), &task, &args.sampling)?;
    if !shard.is_whole() {
        return shard_only(&args, &task, shard);
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.task));
    let inputs: Vec<(&str, &Path)> = [("the task file", Some(args.task.as_path()))]
        .into_iter()
        .chain([("--from-report", args.from_report.as_deref())])
        .filter_map(|(what, p)| Some((what, p?)))
        .collect();
    let outputs: Vec<(&str, &Path)> = [
        ("--out", Some(out.as_path())),
        ("--report", args.report.as_deref()),
        ("--dot", args.dot.as_deref()),
    ]
    .into_iter()
    .filter_map(|(what, p)| Some((what, p?)))
    .collect();
    super::check_distinct(&inputs, &outputs)?;
    for path in [Some(&out), args.report.as_ref(), args.dot.as_ref()]
        .into_iter()
        .flatten()
    {
        super::check_writable(path)?;
    }

    let bars = Bars::new();
    let options = BuildOptions {
        sampling: args.sampling.options(Shard::WHOLE, &bars),
        from_report: args.from_report.clone(),
        cell: args.cell,
        margin: args.margin,
        force_solver: match args.force_solver {
            ForceSolverArg::Nnls => ForceMethod::CheckedNnls,
            ForceSolverArg::Clarabel => ForceMethod::Clarabel,
        },
        rollouts: args.rollouts,
        rollout_states: args.rollout_states,
    };
    let started = std::time::Instant::now();
    let built =
        comply::build(&task, &options).map_err(|e| name_backend(e, args.sampling.backend))?;
    let wall = started.elapsed().as_secs_f64();
    drop(bars);
    super::note(&built.notes);
    super::warn(&built.warnings);

    // The map, the report and the graph are written all or none.
    let map_bytes = comply::map::encode(built.map.body());
    // The report (half a gigabyte for peg_in_hole at 10⁵ samples) is serialised straight into
    // its temporary file: in memory first, its growing buffer was the build's peak.
    let write_report = |w: &mut dyn std::io::Write| {
        serde_json::to_writer_pretty(w, &built.report).map_err(std::io::Error::other)
    };
    let dot_text = args.dot.as_ref().map(|_| built.dot());
    let mut files: Vec<(&Path, Content)> = vec![(&out, Content::Bytes(&map_bytes))];
    if let Some(path) = args.report.as_deref() {
        files.push((path, Content::Writer(&write_report)));
    }
    if let (Some(path), Some(text)) = (args.dot.as_deref(), dot_text.as_deref()) {
        files.push((path, Content::Bytes(text.as_bytes())));
    }
    comply::output::write_all_atomic_with(&files).map_err(comply::Error::from)?;
    print_summary(&task, &built.report);
    say!("{}", stage_times(&built.report.timing, wall));
    say!("map: {} ({} bytes)", out.display(), map_bytes.len());
    if let Some(path) = &args.report {
        say!("report: {}", path.display());
    }
    if let Some(path) = &args.dot {
        say!("graph: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The build's wall time by stage, each with its share of the whole build's `wall` (s).
fn stage_times(t: &comply::report::Timing, wall: f64) -> String {
    let share = |s: f64| {
        if wall > 0.0 {
            format!("{s:.3} s ({:.0} %)", 100.0 * s / wall)
        } else {
            format!("{s:.3} s")
        }
    };
    let mut parts = vec![format!("sampling {}", share(t.sample_s))];
    for (name, s) in [
        ("force QPs", t.force_s),
        ("transitions", t.transition_s),
        ("rollouts", t.rollout_s),
        ("map", t.map_s),
    ] {
        if let Some(s) = s {
            parts.push(format!("{name} {}", share(s)));
        }
    }
    let staged = t.sample_s
        + [t.force_s, t.transition_s, t.rollout_s, t.map_s]
            .into_iter()
            .flatten()
            .sum::<f64>();
    // Regenerating representatives, the reachability check, the report: what no stage times.
    parts.push(format!("the rest {}", share((wall - staged).max(0.0))));
    format!("build in {wall:.3} s: {}", parts.join(", "))
}

/// `build --shard k/K --report R.json`: the shard's sampling report, as `sample --shard` writes
/// it, and no map — the map needs every shard's states.
fn shard_only(args: &BuildArgs, task: &Task, shard: Shard) -> anyhow::Result<ExitCode> {
    let refuse = |why: &str| -> anyhow::Result<ExitCode> {
        Err(bad_flag(format!(
            "--shard {shard}: {why}: a shard holds part of the run, so `build --shard` writes only its report; `comply merge` the shards' reports, then `comply build {} --from-report merged.json`",
            args.task.display()
        )))
    };
    let Some(report) = &args.report else {
        return refuse("give --report for the shard's report");
    };
    if args.out.is_some() || args.dot.is_some() {
        return refuse("--out and --dot need the whole run");
    }
    if args.cell.is_some() {
        return refuse("--cell needs the whole run");
    }
    sample_and_report(task, &args.sampling, shard, Some(report))?;
    say!(
        "no map from a shard: `comply merge` every shard's report, then `comply build {} --from-report merged.json`",
        args.task.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn print_summary(task: &Task, r: &Report) {
    super::sample::print_header(task, r, Shard::WHOLE);
    say!(
        "{:>4} {:<11} {:>9}  {:<8} {:<13} {:>5} {:>7}  contacts",
        "id",
        "key",
        "count",
        "form",
        "command",
        "next",
        "margin"
    );
    const SHOWN: usize = 24;
    let line = |s: &comply::report::StateReport| {
        let contacts: Vec<String> = s.contacts.iter().map(|c| c.to_string()).collect();
        say!(
            "{:>4} {:<11} {:>9}  {:<8} {:<13} {:>5} {:>7}  {}{}",
            s.id,
            s.key,
            s.count,
            s.form,
            s.command.as_deref().unwrap_or(""),
            s.next.flatten().map_or("-".into(), |n| n.to_string()),
            s.margin.flatten().map_or("-".into(), |m| format!("{m:.4}")),
            contacts.join(", "),
            if s.goal { "   <- goal" } else { "" }
        );
    };
    for s in r.states.iter().take(SHOWN) {
        line(s);
    }
    if r.states.len() > SHOWN {
        say!(
            "     … {} more states in the report",
            r.states.len() - SHOWN
        );
        if let Some(g) = r.states.iter().skip(SHOWN).find(|s| s.goal) {
            line(g);
        }
    }
    if let Some(u) = r.unrecoverable.as_ref().filter(|u| !u.is_empty()) {
        let shown: Vec<String> = u.iter().take(20).map(|i| i.to_string()).collect();
        say!(
            "{} unrecoverable (no feasible path to the goal): {}{}",
            u.len(),
            shown.join(", "),
            if u.len() > 20 {
                ", … (all in the report)"
            } else {
                ""
            }
        );
    }
    let n = r.states.len().max(1) as f64;
    if let (Some(solver), Some(solve_s)) = (&r.solver, r.timing.solve_s) {
        say!(
            "solved {} states in {:.3} s ({:.2} ms per state): {} force QPs ({} NNLS, {} clarabel, {} failed), {} SOCPs ({} proven infeasible and {} solved without clarabel, {} failed), {} feasible transitions",
            r.states.len(),
            solve_s,
            solve_s / n * 1e3,
            solver.force_nnls + solver.force_clarabel,
            solver.force_nnls,
            solver.force_clarabel,
            solver.force_failed,
            solver.socps,
            solver.socp_screened,
            solver.socp_nearest,
            solver.socp_failed,
            solver.arcs
        );
    }
    if let Some(m) = &r.map {
        say!(
            "map: {} entries (cells of {} scaled N) from {} representative wrenches; {} ambiguous ({} joint, {} majority) in {:.3} s",
            m.entries,
            m.cell,
            m.points,
            m.ambiguous,
            m.joint,
            m.majority,
            r.timing.map_s.unwrap_or(0.0)
        );
    }
    say!(
        "sampled in {:.3} s: {:.0} samples/s",
        r.timing.sample_s,
        r.timing.samples_per_s
    );
}
