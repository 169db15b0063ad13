//! The library façade: [`sample`], [`build`] and [`simulate`], each one call from a validated
//! [`Task`] to its result, with options that default to what the task file says.
//!
//! Everything the `comply` binary does goes through these functions; the binary only parses
//! flags and prints. Nothing here prints: warnings and notes come back in the results, progress
//! through [`Progress`]. See docs/design.md §13.

use crate::map::{ComplianceMap, MapMeta, MapSettings, build_map, state_clouds};
use crate::merge::{Input, is_complete, merge, missing_ranges};
use crate::report::{Report, state_inputs};
use crate::sample::{Backend, CpuSampler, SampleRange, Sampler, Shard, StateHistogram};
use crate::sim::{Baseline, MapPolicy, Policy, SimReport, TrialResult, run_campaign, run_trial};
use crate::solve::{
    Command, DEFAULT_MARGIN, DotNode, ForceMethod, SolveSettings, StateInput, Synthesis,
    synthesise, to_dot,
};
use crate::task::Task;
use crate::{Error, Result, gpu};
use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A progress callback: `(what, done, total)` — e.g. `("sampling (cpu)", 262144, 1000000)` —
/// called from the calling thread as work advances. The default reports nothing.
#[derive(Clone, Default)]
pub struct Progress(Option<Arc<ProgressFn>>);

/// What a [`Progress`] calls: `(what, done, total)`.
type ProgressFn = dyn Fn(&str, u64, u64) + Send + Sync;

impl Progress {
    /// Calls `f(what, done, total)` as work advances.
    pub fn new(f: impl Fn(&str, u64, u64) + Send + Sync + 'static) -> Self {
        Progress(Some(Arc::new(f)))
    }

    fn report(&self, what: &str, done: u64, total: u64) {
        if let Some(f) = &self.0 {
            f(what, done, total);
        }
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Progress(callback)"
        } else {
            "Progress(none)"
        })
    }
}

/// How to sample (every field defaults to the task file's value or the whole run).
#[derive(Clone, Debug, Default)]
pub struct SampleOptions {
    /// Number of samples (default: the task's `sampling.samples`).
    pub samples: Option<u64>,
    /// Seed of the counter-based generator (default: the task's `sampling.seed`).
    pub seed: Option<u32>,
    /// Where sampling runs (default: [`Backend::Auto`]).
    pub backend: Backend,
    /// The part of the run to sample (default: [`Shard::WHOLE`]).
    pub shard: Shard,
    /// Progress of the sampling (default: none).
    pub progress: Progress,
}

impl SampleOptions {
    /// `task` with these options' samples and seed, borrowed when they change nothing.
    fn apply<'t>(&self, task: &'t Task) -> Cow<'t, Task> {
        with_run(
            task,
            self.samples.unwrap_or(task.sampling.samples),
            self.seed.unwrap_or(task.sampling.seed),
        )
    }
}

/// `task` set to sample `samples` under `seed`.
fn with_run(task: &Task, samples: u64, seed: u32) -> Cow<'_, Task> {
    if task.sampling.samples == samples && task.sampling.seed == seed {
        return Cow::Borrowed(task);
    }
    let mut t = task.clone();
    t.sampling.samples = samples;
    t.sampling.seed = seed;
    Cow::Owned(t)
}

/// A sampling run: its report (the keys up to `form`) and histogram.
#[derive(Clone, Debug)]
pub struct Sampled {
    /// The report as `comply sample --report` writes it.
    pub report: Report,
    /// Every distinct state with its count and smallest representative indices.
    pub histogram: StateHistogram,
    /// What the user should know but that changes no result (a backend fallback), one sentence
    /// each.
    pub notes: Vec<String>,
    /// What may be wrong (a shard in which nothing touched), one sentence each.
    pub warnings: Vec<String>,
}

/// Samples the task: per sample the start pose and direction, the sweep to the first touch and
/// the contact state there, aggregated into a histogram (docs/design.md §5).
///
/// A whole run in which no sample touched anything is refused, naming the task key to change;
/// in a shard it is a warning, since other shards may touch.
///
/// ```
/// use comply::{Backend, SampleOptions, Task};
/// let task = Task::load("tasks/block_tracking.toml")?;
/// let options = SampleOptions { samples: Some(10_000), backend: Backend::Cpu, ..Default::default() };
/// let run = comply::sample(&task, &options)?;
/// assert_eq!(run.report.samples, 10_000);
/// assert!(run.histogram.states.len() > 1);
/// # Ok::<(), comply::Error>(())
/// ```
pub fn sample(task: &Task, options: &SampleOptions) -> Result<Sampled> {
    let task = options.apply(task);
    let mut notes = Vec::new();
    let mut run = with_backend(&task, options.backend, &mut notes, |sampler| {
        sample_with(sampler, &task, options.shard, &options.progress)
    })?;
    run.notes.splice(0..0, notes);
    Ok(run)
}

/// [`sample`] on a sampler the caller made (and keeps, e.g. to reuse a GPU pipeline across
/// runs) for `task`: shard `shard` of the task's `sampling.samples` under its `sampling.seed`.
///
/// ```
/// use comply::sample::{CpuSampler, Shard};
/// let task = comply::Task::load("tasks/cube_on_plane.toml")?;
/// let run = comply::sample_with(&CpuSampler::new(&task), &task, Shard::WHOLE, &Default::default())?;
/// assert_eq!(run.report.backend, "cpu");
/// # Ok::<(), comply::Error>(())
/// ```
pub fn sample_with(
    sampler: &dyn Sampler,
    task: &Task,
    shard: Shard,
    progress: &Progress,
) -> Result<Sampled> {
    let range = shard
        .range(task.sampling.samples)
        .map_err(|e| Error::bad_input(format!("shard {e}")))?;
    let (report, histogram) = sample_on(sampler, task, shard, range, progress)?;
    let mut warnings = Vec::new();
    for (key, why) in no_touch(task, &report)
        .into_iter()
        .chain(overflowed(task, &report))
    {
        if shard.is_whole() {
            return Err(task.error_at(key, why).into());
        }
        warnings.push(format!("shard {shard}: {why}"));
    }
    Ok(Sampled {
        report,
        histogram,
        notes: Vec::new(),
        warnings,
    })
}

/// Samples `range` (shard `shard` of the task's run) on `sampler`.
fn sample_on(
    sampler: &dyn Sampler,
    task: &Task,
    shard: Shard,
    range: SampleRange,
    progress: &Progress,
) -> Result<(Report, StateHistogram)> {
    let backend = sampler.backend();
    let what = format!(
        "sampling ({})",
        if backend == "cpu" { "cpu" } else { "gpu" }
    );
    let started = Instant::now();
    let histogram =
        sampler.histogram(range, &mut |done| progress.report(&what, done, range.len()))?;
    let elapsed = started.elapsed().as_secs_f64();
    let report = Report::from_shard(
        task,
        &histogram,
        shard,
        range,
        backend,
        sampler.threads(),
        elapsed,
    );
    Ok((report, histogram))
}

/// Runs `work` on the backend `backend` asks for. `Auto` takes a hardware GPU when one opens
/// and takes the task, else the CPU, saying why in `notes`.
fn with_backend<T>(
    task: &Task,
    backend: Backend,
    notes: &mut Vec<String>,
    work: impl Fn(&dyn Sampler) -> Result<T>,
) -> Result<T> {
    let on_gpu = |choice| -> Result<T> {
        let device = gpu::acquire(choice)?;
        let sampler = gpu::GpuSampler::new(&device.device, &device.queue, task)?;
        work(&sampler)
    };
    match backend {
        Backend::Cpu => work(&CpuSampler::new(task)),
        Backend::Gpu => on_gpu(gpu::AdapterChoice::Any),
        Backend::Auto => match on_gpu(gpu::AdapterChoice::Hardware) {
            Err(Error::Gpu(gpu::GpuError::NoAdapter(_))) => {
                notes.push("backend auto: no hardware GPU found; sampling on the CPU".into());
                work(&CpuSampler::new(task))
            }
            Err(Error::Gpu(gpu::GpuError::Unsupported(why))) => {
                notes.push(format!("backend auto: {why}; sampling on the CPU"));
                work(&CpuSampler::new(task))
            }
            other => other,
        },
    }
}

/// The sample ranges a partial report lacks, as a message lists them: `500…999, 2000…2499`.
fn missing_text(report: &Report) -> String {
    let ranges: Vec<String> = missing_ranges(report)
        .iter()
        .map(|[a, b]| format!("{a}…{}", b - 1))
        .collect();
    ranges.join(", ")
}

/// The task key to blame and the sentence, when no sample of `r` touched anything.
fn no_touch(task: &Task, r: &Report) -> Option<(&'static str, String)> {
    if r.touched() > 0 {
        return None;
    }
    let n = r.samples;
    Some(if r.missed == n {
        (
            "motion.travel",
            format!(
                "every one of the {n} samples missed: the moving part touches nothing within the travel of {} m along the approach (lengthen `motion.travel`, or check `motion.direction` and the poses)",
                crate::task::show_number(task.motion.travel)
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

/// The most overflows a run may have: 1 % of its touching samples.
const MAX_OVERFLOW_FRACTION: f64 = 0.01;

/// The key to blame and the sentence when more than 1 % of the touching samples of `r`
/// overflowed: they are in no state, so a map from the rest would silently miss them.
fn overflowed(task: &Task, r: &Report) -> Option<(&'static str, String)> {
    let touched = r.touched();
    if touched == 0 || (r.overflow as f64) <= MAX_OVERFLOW_FRACTION * touched as f64 {
        return None;
    }
    Some((
        "contact.tolerance",
        format!(
            "{} of the {touched} touching samples ({:.1} %) had more than {} principal contacts, which no contact state holds (more than 1 % may not): lower `contact.tolerance` (now {} m), or simplify the parts (each facet of a faceted round surface is a face of its own)",
            r.overflow,
            100.0 * r.overflow as f64 / touched as f64,
            crate::contact::MAX_CONTACTS,
            crate::task::show_number(task.contact.tolerance)
        ),
    ))
}

/// How to build a map (every field defaults to the task file's value).
#[derive(Clone, Debug)]
pub struct BuildOptions {
    /// How to sample; its shard must be the whole run (a shard's map would be a map of part of
    /// the run: sample the shards, merge their reports, build from the merged report).
    pub sampling: SampleOptions,
    /// Build from the states of this complete sampling report (a `comply-report/2` file, e.g.
    /// merged shards) instead of sampling; its samples and seed are the run's, so `sampling`'s
    /// must be left unset. The map is the one a single run gives, byte for byte.
    pub from_report: Option<PathBuf>,
    /// Side of the map's cells in scaled wrench units `[f; m/L]` (N) (default: the task's
    /// `uncertainty.force`, doubled until the map fits its budget of 2²² cell listings).
    pub cell: Option<f64>,
    /// A transition is feasible when its SOCP margin exceeds this (m/s for a unit scaled twist)
    /// (default: [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// The force-QP solver (default: [`ForceMethod::CheckedNnls`], clarabel where a check fails).
    pub force_solver: ForceMethod,
    /// Closed-loop rollouts per state and candidate action (docs/design.md §7); 0 plans by the
    /// first-order transition graph alone (default: the task's `build.rollouts`, itself 0 by
    /// default).
    pub rollouts: Option<usize>,
    /// The most model states the rollouts explore (default: the task's `build.rollout_states`,
    /// itself [`crate::task::DEFAULT_ROLLOUT_STATES`] by default).
    pub rollout_states: Option<usize>,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            sampling: SampleOptions::default(),
            from_report: None,
            cell: None,
            margin: DEFAULT_MARGIN,
            force_solver: ForceMethod::CheckedNnls,
            rollouts: None,
            rollout_states: None,
        }
    }
}

/// A built map with what it was built from.
#[derive(Clone, Debug)]
pub struct Built {
    /// The compliance map.
    pub map: ComplianceMap,
    /// The report with every state's signature, command and the map's summary (`comply build
    /// --report`).
    pub report: Report,
    /// The solve stage's result: states, force signatures, the transition graph and commands.
    pub synthesis: Synthesis,
    /// Notes (a coarsened cell, a backend fallback), one sentence each.
    pub notes: Vec<String>,
    /// Warnings (states with no feasible path to the goal), one sentence each.
    pub warnings: Vec<String>,
}

impl Built {
    /// The transition graph as Graphviz DOT, titled with the task's name.
    pub fn dot(&self) -> String {
        let nodes: Vec<DotNode> = self
            .report
            .states
            .iter()
            .map(|s| DotNode {
                id: s.id,
                form: s.form.clone(),
                contacts: s.contacts.iter().map(|c| c.to_string()).collect(),
                count: s.count,
            })
            .collect();
        to_dot(
            &self.synthesis.graph,
            &self.synthesis.routes,
            &nodes,
            &self.report.task,
        )
    }
}

/// Samples the task, solves every state's force signature and corrective motion, and builds
/// the compliance map (docs/design.md §5–§8). The task needs a `[goal]`.
///
/// A goal that no sample reached and no sampled state can reach is refused at `goal.contacts`;
/// states that cannot reach a reachable goal are a warning.
///
/// ```
/// use comply::{Backend, BuildOptions, SampleOptions, Task};
/// let task = Task::load("tasks/block_tracking.toml")?;
/// let sampling = SampleOptions { samples: Some(20_000), backend: Backend::Cpu, ..Default::default() };
/// let built = comply::build(&task, &BuildOptions { sampling, ..Default::default() })?;
/// let hit = built.map.query(&[0.0, 0.0, 9.32, 0.0, 0.126, 0.0]).expect("a line contact");
/// assert!(hit.twist.is_some());
/// # Ok::<(), comply::Error>(())
/// ```
pub fn build(task: &Task, options: &BuildOptions) -> Result<Built> {
    check_build_options(task, options)?;
    match &options.from_report {
        Some(path) => {
            let (task, report, inputs) = states_of_report(task, path)?;
            solve_and_map(&task, report, inputs, options, Vec::new())
        }
        None => build_from(task, sample(task, &options.sampling)?, options),
    }
}

/// The solve stage and the map from a sampling run of `task` (the whole run; [`sample`] with
/// the same samples and seed, on any backend), as [`build`] does after sampling.
pub fn build_from(task: &Task, sampled: Sampled, options: &BuildOptions) -> Result<Built> {
    check_build_options(task, options)?;
    let r = &sampled.report;
    if r.samples != r.total_samples {
        return Err(Error::bad_input(format!(
            "the sampling run holds {} of its {} samples: a map needs the whole run",
            r.samples, r.total_samples
        )));
    }
    let task = with_run(task, r.total_samples, r.seed);
    let inputs = state_inputs(&task, &sampled.histogram);
    let mut built = solve_and_map(&task, sampled.report, inputs, options, sampled.notes)?;
    built.warnings.splice(0..0, sampled.warnings);
    Ok(built)
}

fn check_build_options(task: &Task, options: &BuildOptions) -> Result<()> {
    if task.goal.is_none() {
        return Err(Error::bad_input(format!(
            "{}: building a map needs a [goal] table (the goal's `contacts`, optionally `track`); this task has none",
            task.file.display()
        )));
    }
    let s = &options.sampling;
    if options.from_report.is_some() && (s.samples.is_some() || s.seed.is_some()) {
        return Err(Error::bad_input(
            "the samples and the seed cannot be set when building from a report: the report's run fixes them",
        ));
    }
    if !s.shard.is_whole() {
        return Err(Error::bad_input(format!(
            "shard {}: a shard holds part of the run and has no map of its own: sample every shard, merge their reports, and build from the merged report",
            s.shard
        )));
    }
    if let Some(c) = options.cell
        && !(c > 0.0 && c.is_finite())
    {
        return Err(Error::bad_input(format!(
            "a map cell of {c}: the cell size must be a positive number (scaled N)"
        )));
    }
    if options.cell.is_none() && task.uncertainty.force <= 0.0 {
        return Err(task
            .error_at(
                "uncertainty.force",
                "it is 0, so the map's cell size has no default: give the cell size".into(),
            )
            .into());
    }
    if let Some(k) = options.rollouts
        && k > crate::task::MAX_ROLLOUTS
    {
        return Err(Error::bad_input(format!(
            "{k} rollouts per state and action: at most {} may be asked for",
            crate::task::MAX_ROLLOUTS
        )));
    }
    if let Some(n) = options.rollout_states
        && !(1..=crate::task::MAX_ROLLOUT_STATES).contains(&n)
    {
        return Err(Error::bad_input(format!(
            "{n} rollout states: the rollouts explore 1 to {} states",
            crate::task::MAX_ROLLOUT_STATES
        )));
    }
    if !(options.margin >= 0.0 && options.margin.is_finite()) {
        return Err(Error::bad_input(format!(
            "a transition margin of {}: the margin must be a number ≥ 0",
            options.margin
        )));
    }
    Ok(())
}

/// The task set to the run of the complete sampling report at `path`, the report's sampling
/// keys and its states as solve inputs. The report must be a whole run (every shard merged) of
/// this task — the same fingerprint — and its contacts must name the task's features.
fn states_of_report(
    task: &Task,
    path: &std::path::Path,
) -> Result<(Task, Report, Vec<StateInput>)> {
    let name = path.display().to_string();
    let given = Report::read(path)?;
    if given.task_fingerprint != task.fingerprint {
        return Err(Error::bad_input(format!(
            "`{name}` is not a run of `{}`: it was sampled from another task file or other meshes (task fingerprint {}, the task's is {}); sample this task, or give its own report",
            task.file.display(),
            if given.task_fingerprint.is_empty() {
                "none"
            } else {
                &given.task_fingerprint
            },
            task.fingerprint
        )));
    }
    // Merging the one report checks it as merge checks shards, and keeps only its sampling keys.
    let report = merge(&[Input {
        name: name.clone(),
        report: given,
    }])?;
    if !is_complete(&report) {
        return Err(Error::bad_input(format!(
            "`{name}` holds {} of the run's {} samples (missing {}): merge every shard's report first (`comply merge`, or `merge_reports`)",
            report.samples,
            report.total_samples,
            missing_text(&report)
        )));
    }
    let task = with_run(task, report.total_samples, report.seed).into_owned();
    if let Some((key, why)) = no_touch(&task, &report).or_else(|| overflowed(&task, &report)) {
        return Err(task.error_at(key, why).into());
    }
    let inputs = report
        .states
        .iter()
        .map(|s| {
            s.to_input(&task.scene)
                .map_err(|e| Error::bad_input(format!("`{name}`: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((task, report, inputs))
}

/// The solve stage, the reachability check and the map.
fn solve_and_map(
    task: &Task,
    mut report: Report,
    inputs: Vec<StateInput>,
    options: &BuildOptions,
    mut notes: Vec<String>,
) -> Result<Built> {
    let goal = task.goal.as_ref().ok_or_else(|| {
        Error::bad_input(format!(
            "{}: building a map needs a [goal] table; this task has none",
            task.file.display()
        ))
    })?;
    let settings = SolveSettings {
        margin: options.margin,
        force: options.force_solver,
        ..SolveSettings::default()
    };
    let mut synthesis = synthesise(task, goal, inputs, &settings);
    let per_action = options.rollouts.unwrap_or(task.build.rollouts);
    let max_states = options.rollout_states.unwrap_or(task.build.rollout_states);
    let cell = options.cell.unwrap_or(task.uncertainty.force);
    let map_settings = MapSettings {
        // The default cell coarsens to fit; a cell the caller chose is kept or refused.
        coarsen: options.cell.is_none(),
        ..MapSettings::new(cell, options.margin)
    };
    let map_of = |synthesis: &Synthesis, discovered: &[crate::sim::Discovered]| {
        build_map(
            MapMeta::of(task, report.samples),
            // Wrench cones: as points with rollouts, tested at query time without (docs/design.md §8).
            state_clouds(task, synthesis, discovered, per_action > 0),
            &map_settings,
        )
        .map_err(|e| Error::bad_input(e.to_string()))
    };
    let mut rollouts = None;
    let mut discovered = Vec::new();
    if per_action > 0 {
        // Each round's map identifies the wrenches and answers the rollouts' `plan` action;
        // the map is built again with the commands and states they found.
        let explore = crate::sim::RolloutSettings::new(task, per_action, max_states);
        let planned = crate::sim::plan_by_rollouts(task, &mut synthesis, &explore, &|s, d| {
            map_of(s, d).map(|(m, _)| m)
        })?;
        discovered = planned.discovered;
        rollouts = Some((planned.summary, planned.per_state));
    }
    let mut warnings = Vec::new();
    if let Some(w) = check_reachable(task, &synthesis)? {
        warnings.push(w);
    }
    let started = Instant::now();
    let (map, overlap) = map_of(&synthesis, &discovered)?;
    if map.body().cell != cell {
        notes.push(format!(
            "cells of {cell} scaled N (uncertainty.force) would list more than {} (cell, wrench) pairs; the map uses cells of {} (choose the cell size to change it)",
            map_settings.max_listings,
            map.body().cell
        ));
    }
    report.add_build(&synthesis, &map, overlap, started.elapsed().as_secs_f64());
    if let Some((summary, states)) = rollouts {
        report.timing.rollout_s = Some(summary.seconds);
        for (r, s) in report.states.iter_mut().zip(states) {
            r.rollouts = s;
        }
        report.rollouts = Some(summary);
    }
    Ok(Built {
        map,
        report,
        synthesis,
        notes,
        warnings,
    })
}

/// A goal that no sample reached and no sampled state can reach is the task's to fix: the map
/// would steer nowhere. States that cannot reach a reachable goal give the warning returned.
fn check_reachable(task: &Task, synthesis: &Synthesis) -> Result<Option<String>> {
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
        return Ok(None);
    }
    if goal.count == 0 && lost.len() == sampled.len() {
        return Err(task
            .error_at(
                "goal.contacts",
                format!(
                    "no sample reached the goal and none of the {} sampled states has a feasible motion toward it, so the map would steer nowhere; name a goal state the approach can reach (sampling lists the states it reaches)",
                    sampled.len()
                ),
            )
            .into());
    }
    let samples: u64 = lost.iter().map(|s| s.count).sum();
    let touched: u64 = sampled.iter().map(|s| s.count).sum::<u64>() + goal.count;
    Ok(Some(format!(
        "{} of the {} sampled states ({samples} of {touched} touching samples) have no feasible path to the goal (`goal.contacts`): the map answers `unrecoverable` there (their ids are the report's `unrecoverable`)",
        lost.len(),
        sampled.len() + usize::from(goal.count > 0),
    )))
}

/// Shard reports of one run combined: the report of that run, or of the part the shards hold.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The merged report; for every shard of a run, the report one run gives (but `backend`,
    /// `threads` and `timing`).
    pub report: Report,
    /// Whether the shards cover the whole run.
    pub complete: bool,
    /// What a partial merge lacks, or that no sample of the shards touched, one sentence each.
    pub warnings: Vec<String>,
}

/// Combines the shard reports `inputs` of one run (docs/design.md §5, see [`crate::merge`] for
/// what is checked). A complete run in which no sample touched anything is refused.
pub fn merge_reports(inputs: &[Input]) -> Result<Merged> {
    let report = merge(inputs)?;
    let complete = is_complete(&report);
    let mut warnings = Vec::new();
    if report.touched() == 0 {
        let why = format!(
            "no sample touched anything: {} of the {} samples missed and {} overlapped a fixed part at the start (check the task's `moving.pose`, `motion.direction` and `motion.travel`)",
            report.missed, report.samples, report.start_overlap
        );
        if complete {
            return Err(Error::bad_input(format!("the merged run: {why}")));
        }
        warnings.push(format!("the merged shards: {why}"));
    }
    if !complete {
        warnings.push(format!(
            "the merged report holds {} of the run's {} samples; missing: {}",
            report.samples,
            report.total_samples,
            missing_text(&report)
        ));
    }
    Ok(Merged {
        report,
        complete,
        warnings,
    })
}

/// How to run a closed-loop campaign.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Number of trials (default: 100).
    pub trials: u64,
    /// Seed of the trials' starts and sensor noise (default: the task's `sampling.seed` + 1, so
    /// trials do not replay the map's own samples).
    pub seed: Option<u32>,
    /// The controller a campaign without a map runs (default: [`Baseline::Push`]); ignored when
    /// a map is given.
    pub baseline: Baseline,
    /// The Coulomb friction coefficient the trials run at, in place of the task's
    /// `contact.friction` (default: the task's): a map built at one μ checked at another.
    pub friction: Option<f64>,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            trials: 100,
            seed: None,
            baseline: Baseline::Push,
            friction: None,
        }
    }
}

impl SimOptions {
    fn seed_for(&self, task: &Task) -> u32 {
        self.seed.unwrap_or(task.sampling.seed.wrapping_add(1))
    }

    /// The task the trials run: `task` itself, or a copy at [`SimOptions::friction`], which
    /// must be finite and in `[0, MAX_FRICTION]`. The copy keeps the task's fingerprint: the
    /// friction the trials meet is the world's, not the map's.
    fn task_for<'t>(&self, task: &'t Task) -> Result<std::borrow::Cow<'t, Task>> {
        let Some(mu) = self.friction else {
            return Ok(std::borrow::Cow::Borrowed(task));
        };
        if !crate::task::friction_in_range(mu) {
            return Err(Error::bad_input(format!(
                "the friction coefficient must be a number in [0, {}], got {mu}",
                crate::task::MAX_FRICTION
            )));
        }
        let mut t = task.clone();
        t.contact.friction = mu;
        Ok(std::borrow::Cow::Owned(t))
    }
}

/// The controller a campaign runs: the map's policy, or with no map the baseline. A map must
/// have been built from this task (the same fingerprint).
fn policy(task: &Task, map: Option<&ComplianceMap>, baseline: Baseline) -> Result<Box<dyn Policy>> {
    if task.goal.is_none() {
        return Err(Error::bad_input(format!(
            "{}: simulating needs a [goal] table",
            task.file.display()
        )));
    }
    let Some(map) = map else {
        return Ok(baseline.policy(task));
    };
    let meta = &map.body().meta;
    if meta.task_fingerprint != task.fingerprint {
        return Err(Error::bad_input(format!(
            "the map was built for another task (`{}`, fingerprint {}), not for `{}` (fingerprint {}): its states and commands do not fit this task's parts; build a map of this task",
            meta.task,
            meta.task_fingerprint,
            task.file.display(),
            task.fingerprint
        )));
    }
    Ok(Box::new(MapPolicy::new(map.clone(), task)))
}

/// Runs the task in closed loop (docs/design.md §9): `options.trials` trials, each from its own
/// deterministic start, under the map's policy, or the baseline when `map` is `None`. The
/// report's `map` is `"map"` or `"none"`; the caller may name the file instead.
///
/// ```
/// use comply::{Backend, BuildOptions, SampleOptions, SimOptions, Task};
/// let task = Task::load("tasks/block_tracking.toml")?;
/// let sampling = SampleOptions { samples: Some(20_000), backend: Backend::Cpu, ..Default::default() };
/// let built = comply::build(&task, &BuildOptions { sampling, ..Default::default() })?;
/// let sim = comply::simulate(&task, Some(&built.map), &SimOptions { trials: 4, ..Default::default() })?;
/// assert_eq!(sim.trials, 4);
/// # Ok::<(), comply::Error>(())
/// ```
pub fn simulate(
    task: &Task,
    map: Option<&ComplianceMap>,
    options: &SimOptions,
) -> Result<SimReport> {
    let task = &*options.task_for(task)?;
    let policy = policy(task, map, options.baseline)?;
    let name = if map.is_some() { "map" } else { "none" };
    let mut report = run_campaign(
        task,
        policy.as_ref(),
        name,
        options.seed_for(task),
        options.trials,
    );
    report.controller = match map {
        Some(_) => "map".to_string(),
        None => options.baseline.name().to_string(),
    };
    Ok(report)
}

/// Trial `trial` of the campaign [`simulate`] runs with the same options, with its trace: one
/// row per control period (pose, sensed wrench, state, command).
pub fn simulate_trial(
    task: &Task,
    map: Option<&ComplianceMap>,
    options: &SimOptions,
    trial: u64,
) -> Result<TrialResult> {
    let task = &*options.task_for(task)?;
    let policy = policy(task, map, options.baseline)?;
    Ok(run_trial(
        task,
        policy.as_ref(),
        options.seed_for(task),
        trial,
        true,
    ))
}
