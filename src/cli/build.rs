//! `comply build TASK [--samples N] [--seed S] [--backend auto|gpu|cpu] [--out M.cmap]
//! [--report R.json] [--dot G.dot] [--cell C] [--margin T] [--force-solver nnls|clarabel]`,
//! `comply build TASK --from-report R.json [--out …]` and
//! `comply build TASK --shard k/K --report R.json`
//!
//! Sampling (through `sample_histogram`, on the chosen backend) or the states of a complete
//! report (merged shards), the solve stage (force QPs, transition SOCPs, the transition graph),
//! the map, and the outputs. A shard only samples: its map would be a map of part of the run.

use super::BadInput;
use super::sample::{
    SamplingArgs, check_touched, parse_shard, sample_and_report, sample_histogram,
};
use anyhow::Context;
use comply::contact::{ContactState, parse_contact_label};
use comply::map::{MapMeta, MapSettings, build_map, state_clouds, write_map};
use comply::merge::{Input, is_complete, merge, missing_ranges};
use comply::report::{Report, state_inputs};
use comply::sample::Shard;
use comply::solve::{
    Command, DEFAULT_MARGIN, DotNode, ForceMethod, SolveSettings, StateInput, Synthesis,
    synthesise, to_dot,
};
use comply::task::Task;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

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
}

fn default_out(task: &Path) -> PathBuf {
    let stem = task.file_stem().unwrap_or(task.as_os_str());
    PathBuf::from(stem).with_extension("cmap")
}

pub fn run(args: BuildArgs) -> anyhow::Result<ExitCode> {
    let mut task = super::load_task(&args.task)?;
    if args.from_report.is_some() {
        let given = [
            ("--samples", args.sampling.samples.is_some()),
            ("--seed", args.sampling.seed.is_some()),
            ("--shard", args.shard.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            return Err(BadInput(format!(
                "{flag} cannot be given with --from-report: the report's run fixes the samples and the seed"
            ))
            .into());
        }
    }
    args.sampling.apply(&mut task);
    let Some(goal) = task.goal.clone() else {
        return Err(BadInput(format!(
            "{}: `comply build` needs a [goal] table (the goal's `contacts`, optionally `track`); this task has none",
            args.task.display()
        ))
        .into());
    };
    if let Some(text) = &args.shard {
        return shard_only(&args, &task, parse_shard(text)?);
    }
    let cell = args.cell.unwrap_or(task.uncertainty.force);
    if !(cell > 0.0 && cell.is_finite()) {
        return Err(BadInput(match args.cell {
            Some(c) => format!("--cell {c}: the cell size must be a positive number"),
            None => format!(
                "{}: `uncertainty.force` is 0, so the map's cell size has no default; give --cell",
                args.task.display()
            ),
        })
        .into());
    }
    if !(args.margin >= 0.0 && args.margin.is_finite()) {
        return Err(BadInput(format!(
            "--margin {}: the margin must be a number ≥ 0",
            args.margin
        ))
        .into());
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.task));
    for path in [Some(&out), args.report.as_ref(), args.dot.as_ref()]
        .into_iter()
        .flatten()
    {
        comply::output::check_writable(path)?;
    }

    let (mut report, inputs) = match &args.from_report {
        Some(path) => from_report(&args.task, &mut task, path)?,
        None => {
            let (report, histogram) = sample_histogram(&task, args.sampling.backend)?;
            check_touched(&args.task, &task, &report, Shard::WHOLE)?;
            let inputs: Vec<StateInput> = state_inputs(&task, &histogram);
            (report, inputs)
        }
    };
    let settings = SolveSettings {
        margin: args.margin,
        force: match args.force_solver {
            ForceSolverArg::Nnls => ForceMethod::CheckedNnls,
            ForceSolverArg::Clarabel => ForceMethod::Clarabel,
        },
        ..SolveSettings::default()
    };
    let synthesis = synthesise(&task, &goal, inputs, &settings);
    check_reachable(&args.task, &synthesis)?;

    let started = Instant::now();
    let map_settings = MapSettings {
        // The default cell coarsens to fit; a cell the user chose is kept or refused.
        coarsen: args.cell.is_none(),
        ..MapSettings::new(cell, args.margin)
    };
    let (map, overlap) = build_map(
        MapMeta::of(&task, report.samples),
        state_clouds(&task, &synthesis),
        &map_settings,
    )
    .map_err(|e| BadInput(e.to_string()))?;
    if map.body().cell != cell {
        eprintln!(
            "note: cells of {cell} scaled N (uncertainty.force) would list more than {} (cell, wrench) pairs; the map uses cells of {} (give --cell to choose)",
            map_settings.max_listings,
            map.body().cell
        );
    }
    let map_s = started.elapsed().as_secs_f64();
    report.add_build(&synthesis, &map, overlap, map_s);

    write_map(&out, &map)?;
    print_summary(&task, &report);
    say!(
        "map: {} ({} bytes)",
        out.display(),
        std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0)
    );
    if let Some(path) = &args.report {
        let json = serde_json::to_vec_pretty(&report).context("serialising the report")?;
        comply::output::write_atomic(path, &json)?;
        say!("report: {}", path.display());
    }
    if let Some(path) = &args.dot {
        let nodes: Vec<DotNode> = report
            .states
            .iter()
            .map(|s| DotNode {
                id: s.id,
                form: s.form.clone(),
                contacts: s.contacts.iter().map(|c| c.to_string()).collect(),
                count: s.count,
            })
            .collect();
        let text = to_dot(&synthesis.graph, &synthesis.routes, &nodes, &task.name);
        comply::output::write_atomic(path, text.as_bytes())?;
        say!("graph: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `build --shard k/K --report R.json`: the shard's sampling report, as `sample --shard` writes
/// it, and no map — the map needs every shard's states.
fn shard_only(args: &BuildArgs, task: &Task, shard: Shard) -> anyhow::Result<ExitCode> {
    let refuse = |why: &str| -> anyhow::Result<ExitCode> {
        Err(BadInput(format!(
            "--shard {shard}: {why}: a shard holds part of the run, so `build --shard` writes only its report; `comply merge` the shards' reports, then `comply build {} --from-report merged.json`",
            args.task.display()
        ))
        .into())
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
    sample_and_report(&args.task, task, args.sampling.backend, shard, Some(report))?;
    say!(
        "no map from a shard: `comply merge` every shard's report, then `comply build {} --from-report merged.json`",
        args.task.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The sampling report at `path` and its states, for a build without sampling: it must be a
/// whole run (every shard merged) of this task — the same fingerprint — and its contacts must
/// name the task's features. Sets the task's samples and seed to the run's.
fn from_report(
    task_path: &Path,
    task: &mut Task,
    path: &Path,
) -> anyhow::Result<(Report, Vec<StateInput>)> {
    let name = path.display().to_string();
    let given = super::read_report(path)?;
    if given.task_fingerprint != task.fingerprint {
        return Err(BadInput(format!(
            "`{name}` is not a run of `{}`: it was sampled from another task file or other meshes (task fingerprint {}, the task's is {}); sample this task, or give its own report",
            task_path.display(),
            if given.task_fingerprint.is_empty() { "none" } else { &given.task_fingerprint },
            task.fingerprint
        ))
        .into());
    }
    // Merging the one report checks it as merge checks shards, and keeps only its sampling keys.
    let report = merge(&[Input {
        name: name.clone(),
        report: given,
    }])?;
    if !is_complete(&report) {
        let missing: Vec<String> = missing_ranges(&report)
            .iter()
            .map(|[a, b]| format!("{a}…{}", b - 1))
            .collect();
        return Err(BadInput(format!(
            "`{name}` holds {} of the run's {} samples (missing {}): `comply merge` every shard's report first",
            report.samples,
            report.total_samples,
            missing.join(", ")
        ))
        .into());
    }
    task.sampling.samples = report.total_samples;
    task.sampling.seed = report.seed;
    check_touched(task_path, task, &report, Shard::WHOLE)?;
    let mut inputs = Vec::with_capacity(report.states.len());
    for s in &report.states {
        let mut ids = Vec::with_capacity(s.contacts.len());
        for c in &s.contacts {
            let text = c.to_string();
            ids.push(parse_contact_label(&task.scene, &text).map_err(|e| {
                BadInput(format!(
                    "`{name}`: state {}'s contact `{text}` is not one of the task's: {e}",
                    s.id
                ))
            })?);
        }
        let state = ContactState::from_ids(ids).ok_or_else(|| {
            BadInput(format!(
                "`{name}`: state {} lists more contacts than a state holds",
                s.id
            ))
        })?;
        inputs.push(StateInput {
            id: s.id,
            state,
            count: s.count,
            representatives: s.representatives.clone(),
        });
    }
    Ok((report, inputs))
}

/// A goal that no sample reached and no sampled state can reach is the task's to fix: the map
/// would steer nowhere. States that cannot reach a reachable goal are a warning.
fn check_reachable(task_path: &Path, synthesis: &Synthesis) -> anyhow::Result<()> {
    let goal = &synthesis.states[synthesis.goal().index()];
    let sampled: Vec<_> = synthesis
        .states
        .iter()
        .filter(|s| s.count > 0 && !s.goal)
        .collect();
    let lost: Vec<_> = sampled
        .iter()
        .filter(|s| s.command == Command::Unrecoverable)
        .collect();
    if lost.is_empty() {
        return Ok(());
    }
    if goal.count == 0 && lost.len() == sampled.len() {
        return Err(comply::task::error_at_key(
            task_path,
            "goal.contacts",
            format!(
                "no sample reached the goal and none of the {} sampled states has a feasible motion toward it, so the map would steer nowhere; name a goal state the approach can reach (`comply sample` lists the states it reaches)",
                sampled.len()
            ),
        )
        .into());
    }
    let samples: u64 = lost.iter().map(|s| s.count).sum();
    let touched: u64 = sampled.iter().map(|s| s.count).sum::<u64>() + goal.count;
    eprintln!(
        "warning: {} of the {} sampled states ({samples} of {touched} touching samples) have no feasible path to the goal (`goal.contacts`): the map answers `unrecoverable` there (their ids are the report's `unrecoverable`)",
        lost.len(),
        sampled.len() + usize::from(goal.count > 0),
    );
    Ok(())
}

fn print_summary(task: &Task, r: &Report) {
    super::sample::print_header(task, r, comply::sample::Shard::WHOLE);
    say!(
        "{:>4} {:>9}  {:<8} {:<13} {:>5} {:>7}  contacts",
        "id",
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
            "{:>4} {:>9}  {:<8} {:<13} {:>5} {:>7}  {}{}",
            s.id,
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
            "solved {} states in {:.3} s ({:.2} ms per state): {} force QPs ({} NNLS, {} clarabel, {} failed), {} SOCPs ({} proven infeasible without clarabel, {} failed), {} feasible transitions",
            r.states.len(),
            solve_s,
            solve_s / n * 1e3,
            solver.force_nnls + solver.force_clarabel,
            solver.force_nnls,
            solver.force_clarabel,
            solver.force_failed,
            solver.socps,
            solver.socp_screened,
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
