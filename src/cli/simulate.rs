//! `comply simulate TASK (--map M.cmap | --no-map | --baseline push|spiral|tilt) [--trials N]
//! [--seed S] [--friction MU] [--trial K] [--trace T.csv] [--plot P.svg] [--animate A.gif] [--report R.json]`

use super::bad_flag;
use comply::sim::{Baseline, SimReport, TrialResult};
use comply::{Map, SimOptions, Task};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct SimulateArgs {
    /// The task file (TOML); its `[sim]` table sets the controller.
    task: PathBuf,
    /// The compliance map to run (from `comply build`).
    #[arg(long, required_unless_present_any = ["no_map", "baseline"], conflicts_with_all = ["no_map", "baseline"])]
    map: Option<PathBuf>,
    /// Run the `push` baseline instead (the same as `--baseline push`).
    #[arg(long, conflicts_with = "baseline")]
    no_map: bool,
    /// Run a baseline instead of a map, on the same seeds:
    #[arg(long, value_enum)]
    baseline: Option<BaselineArg>,
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    trials: u64,
    /// Seed of the trials' starts and sensor noise [default: the task's `sampling.seed` + 1].
    #[arg(long)]
    seed: Option<u32>,
    /// Run the trials at this Coulomb friction coefficient instead of the task's
    /// `contact.friction` (a map built at one μ checked at others) [0 … 10].
    #[arg(long, value_parser = friction, allow_hyphen_values = true)]
    friction: Option<f64>,
    /// The trial `--trace`, `--plot` and `--animate` show (the report's `failed_trials` lists failed ones).
    #[arg(long, default_value_t = 0)]
    trial: u64,
    /// Write the chosen trial's time series (CSV).
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Draw the chosen trial's wrench against time (`.svg` or `.png`).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Animate the chosen trial's motion (`.gif` or `.svg`): the parts every few control
    /// periods, the contacts highlighted, the sensed force as an arrow.
    #[arg(long)]
    animate: Option<PathBuf>,
    /// Write the campaign's JSON report (`comply-sim/1`).
    #[arg(long)]
    report: Option<PathBuf>,
}

/// `--friction`: a finite coefficient in `[0, MAX_FRICTION]`.
fn friction(text: &str) -> Result<f64, String> {
    let max = comply::task::MAX_FRICTION;
    match text.parse::<f64>() {
        Ok(mu) if comply::task::friction_in_range(mu) => Ok(mu),
        Ok(mu) => Err(format!("a friction coefficient is in [0, {max}], got {mu}")),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

/// `--baseline`: what an industrial cell would run instead of a map.
#[derive(Clone, Copy, clap::ValueEnum)]
enum BaselineArg {
    /// The nominal motion (`goal.track` in contact, else keep approaching) with the force
    /// regulation.
    Push,
    /// Press at `sim.f_ref`, search along an Archimedean spiral (`sim.spiral_pitch`,
    /// `sim.spiral_speed`), push home after a drop of `sim.drop`.
    Spiral,
    /// Press, tilt by `sim.tilt_angle` toward the hole's nominal axis, slide until the leading
    /// edge catches (a drop of `sim.drop`), turn upright while pushing.
    Tilt,
}

pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    if args.trial >= args.trials {
        return Err(bad_flag(format!(
            "--trial {} is not one of the campaign's trials 0…{} (give --trials {} or more to run it)",
            args.trial,
            args.trials.saturating_sub(1),
            args.trial.saturating_add(1)
        )));
    }
    let task = super::load_task(&args.task)?;
    if task.goal.is_none() {
        return Err(bad_flag(format!(
            "{}: `simulate` needs a [goal] table",
            args.task.display()
        )));
    }
    let inputs: Vec<(&str, &std::path::Path)> = std::iter::once(("the task file", &*args.task))
        .chain(args.map.as_deref().map(|m| ("--map", m)))
        .collect();
    let outputs: Vec<(&str, &std::path::Path)> = [
        ("--trace", args.trace.as_deref()),
        ("--plot", args.plot.as_deref()),
        ("--animate", args.animate.as_deref()),
        ("--report", args.report.as_deref()),
    ]
    .into_iter()
    .filter_map(|(what, p)| Some((what, p?)))
    .collect();
    super::check_distinct(&inputs, &outputs)?;
    for out in [&args.trace, &args.plot, &args.animate, &args.report]
        .into_iter()
        .flatten()
    {
        super::check_writable(out)?;
    }
    if let Some(p) = &args.plot {
        super::plot::check_extension(p)?;
    }
    let animation = args
        .animate
        .as_deref()
        .map(comply::picture::check_animation_extension)
        .transpose()?;
    let map = args.map.as_ref().map(Map::read).transpose()?;
    let options = SimOptions {
        trials: args.trials,
        seed: args.seed,
        friction: args.friction,
        baseline: match args.baseline {
            Some(BaselineArg::Spiral) => Baseline::Spiral,
            Some(BaselineArg::Tilt) => Baseline::Tilt,
            Some(BaselineArg::Push) | None => Baseline::Push,
        },
    };
    let map_name = args
        .map
        .as_ref()
        .map_or("none".to_string(), |p| p.display().to_string());
    let started = Instant::now();
    let mut report =
        comply::simulate(&task, map.as_ref(), &options).map_err(|e| match &args.map {
            Some(p) => anyhow::Error::new(e).context(format!("`{}`", p.display())),
            None => e.into(),
        })?;
    report.map = map_name;
    let wall = started.elapsed().as_secs_f64();
    print_summary(&report, wall);
    // The trace, the plot and the report are written all or none.
    let mut files: Vec<(&std::path::Path, Vec<u8>)> = Vec::new();
    if args.trace.is_some() || args.plot.is_some() || args.animate.is_some() {
        let trial = comply::simulate_trial(&task, map.as_ref(), &options, args.trial)?;
        if let Some(path) = &args.trace {
            files.push((path, trace_csv(&task, &trial).into_bytes()));
        }
        if let Some(path) = &args.plot {
            files.push((
                path,
                super::plot::wrench_plot(path, &trial, args.trial, &task)?,
            ));
        }
        if let (Some(path), Some(format)) = (&args.animate, animation) {
            files.push((
                path,
                comply::picture::trial_animation(&task, &trial, args.trial, format)?,
            ));
        }
    }
    if let Some(path) = &args.report {
        let json = serde_json::to_vec_pretty(&report)
            .map_err(|e| comply::Error::Internal(format!("serialising the report: {e}")))?;
        files.push((path, json));
    }
    let borrowed: Vec<(&std::path::Path, &[u8])> =
        files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    comply::output::write_all_atomic(&borrowed).map_err(comply::Error::from)?;
    for (what, path) in [
        ("trace", &args.trace),
        ("plot", &args.plot),
        ("animation", &args.animate),
        ("report", &args.report),
    ] {
        if let Some(path) = path {
            say!("{what}: {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(r: &SimReport, wall: f64) {
    let controller = if r.controller == "map" {
        format!("map {}", r.map)
    } else {
        format!("baseline {}", r.controller)
    };
    let friction = if r.friction > 0.0 {
        format!(", friction μ = {}", r.friction)
    } else {
        String::new()
    };
    say!(
        "{}: {} trials with {controller}, seed {}{friction}: {} succeeded ({:.1} %)",
        r.task,
        r.trials,
        r.seed,
        r.successes,
        100.0 * r.success_rate
    );
    let failed: Vec<String> = r
        .failures
        .iter()
        .filter(|(_, n)| **n > 0)
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    if !failed.is_empty() {
        say!("failures: {}", failed.join(", "));
        let first: Vec<String> = r
            .failed_trials
            .iter()
            .map(|(k, t)| format!("{k} {}", t[0]))
            .collect();
        say!(
            "first failed trials: {} (`--trial K --trace T.csv` replays one)",
            first.join(", ")
        );
    }
    let q = |x: Option<f64>| x.map_or("–".to_string(), |t| format!("{t:.2} s"));
    let held = r
        .goal_held_fraction
        .map_or("–".to_string(), |f| format!("{:.1} %", 100.0 * f));
    say!(
        "time to goal: median {}, p95 {}; goal held {held} of the tracking over the goal face; peak force {:.1} N; {:.1} s wall",
        q(r.time_to_goal_s.median),
        q(r.time_to_goal_s.p95),
        r.peak_force,
        wall
    );
}

/// One row per control period: time, pose, sensed wrench, contact state, commanded twist, and
/// the state the policy recognised (a map's report id; empty when it named none).
fn trace_csv(task: &Task, trial: &TrialResult) -> String {
    let mut out =
        String::from("t,px,py,pz,rx,ry,rz,fx,fy,fz,mx,my,mz,state,vx,vy,vz,wx,wy,wz,recognised\n");
    for r in &trial.trace {
        let state: Vec<String> = r
            .state
            .ids()
            .map(|id| comply::contact::ContactLabel::of(&task.scene, id).to_string())
            .collect();
        let nums = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.6e}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        out.push_str(&format!(
            "{:.4},{},{},{},\"{}\",{},{}\n",
            r.t,
            nums(r.position.as_slice()),
            nums(r.rotation.as_slice()),
            nums(r.sensed.as_slice()),
            state.join("; "),
            nums(r.command.as_slice()),
            r.recognised
                .map_or(String::new(), |s| s.index().to_string()),
        ));
    }
    out
}
