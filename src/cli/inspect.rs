//! `comply inspect M.cmap [--json]`: what a map holds — task, seed, samples, entries, states and
//! their commands, ambiguity and its resolutions.

use comply::contact::StateId;
use comply::map::{ComplianceMap, FORMAT_VERSION, MapBody, ResolutionMethod};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct InspectArgs {
    /// The map (`.cmap`).
    map: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct InspectJson<'a> {
    format: &'static str,
    map_format_version: u32,
    task: &'a str,
    seed: u32,
    samples: u64,
    keep: u64,
    built_by: &'a str,
    length_scale: f64,
    sensor_radius: f64,
    cell: f64,
    entries: usize,
    points: usize,
    ambiguous: usize,
    states: Vec<StateJson<'a>>,
    resolutions: Vec<ResolutionJson<'a>>,
}

#[derive(Serialize)]
struct StateJson<'a> {
    id: StateId,
    /// Derived from the contacts: the same in every run of the task.
    key: String,
    count: u64,
    form: &'a str,
    contacts: &'a [String],
    goal: bool,
    command: &'static str,
    next: Option<StateId>,
    margin: Option<f64>,
    velocity: Option<[f64; 6]>,
    reach: f64,
    points: usize,
    /// Cells this state's points reach.
    entries: usize,
}

#[derive(Serialize)]
struct ResolutionJson<'a> {
    states: &'a [StateId],
    method: &'static str,
    state: StateId,
    velocity: Option<[f64; 6]>,
    joint_margin: Option<f64>,
    served: &'a [StateId],
    /// Cells resolved this way.
    entries: usize,
}

fn per_state(body: &MapBody) -> (Vec<usize>, Vec<usize>) {
    let n = body.states.len();
    let mut points = vec![0; n];
    for &s in &body.point_states {
        points[s.index()] += 1;
    }
    let mut entries = vec![0; n];
    let mut seen: Vec<StateId> = Vec::new();
    for c in &body.cells {
        seen.clear();
        seen.extend(
            body.cell_points[c.start as usize..(c.start + c.len) as usize]
                .iter()
                .map(|&p| body.point_states[p as usize]),
        );
        seen.sort_unstable();
        seen.dedup();
        for &s in &seen {
            entries[s.index()] += 1;
        }
    }
    (points, entries)
}

pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let map = ComplianceMap::read(&args.map)?;
    let body = map.body();
    let (points, entries) = per_state(body);
    let mut resolved = vec![0usize; body.resolutions.len()];
    for c in &body.cells {
        if let Some(r) = c.resolution {
            resolved[r as usize] += 1;
        }
    }
    let method = |m: ResolutionMethod| match m {
        ResolutionMethod::Joint => "joint",
        ResolutionMethod::Majority => "majority",
        ResolutionMethod::Simplest => "simplest",
    };
    if args.json {
        let out = InspectJson {
            format: "comply-inspect/1",
            map_format_version: FORMAT_VERSION,
            task: &body.meta.task,
            seed: body.meta.seed,
            samples: body.meta.samples,
            keep: body.meta.keep,
            built_by: &body.meta.built_by,
            length_scale: body.meta.length_scale,
            sensor_radius: body.meta.sensor_radius,
            cell: body.cell,
            entries: map.entries(),
            points: body.points.len(),
            ambiguous: map.ambiguous_entries(),
            states: body
                .states
                .iter()
                .map(|s| StateJson {
                    id: s.id,
                    key: s.key(),
                    count: s.count,
                    form: &s.form,
                    contacts: &s.contacts,
                    goal: s.goal,
                    command: s.command.kind(),
                    next: s.command.next(),
                    margin: s.command.margin(),
                    velocity: s.command.velocity().map(Into::into),
                    reach: s.reach,
                    points: points[s.id.index()],
                    entries: entries[s.id.index()],
                })
                .collect(),
            resolutions: body
                .resolutions
                .iter()
                .zip(&resolved)
                .map(|(r, &n)| ResolutionJson {
                    states: &r.states,
                    method: method(r.method),
                    state: r.state,
                    velocity: r.velocity,
                    joint_margin: r.joint_margin,
                    served: &r.served,
                    entries: n,
                })
                .collect(),
        };
        super::answer(&serde_json::to_string_pretty(&out)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let m = &body.meta;
    say!(
        "{}: compliance map of task `{}` (format version {FORMAT_VERSION}, {})",
        args.map.display(),
        m.task,
        m.built_by
    );
    say!(
        "{} samples, seed {}, {} representatives kept per state; L = {} m, sensor radius {} scaled N",
        m.samples,
        m.seed,
        m.keep,
        m.length_scale,
        m.sensor_radius
    );
    say!(
        "{} entries (cells of {} scaled N) from {} representative wrenches; {} ambiguous",
        map.entries(),
        body.cell,
        body.points.len(),
        map.ambiguous_entries()
    );
    say!(
        "{:>4} {:<11} {:>9}  {:<8} {:<13} {:>5} {:>7} {:>7} {:>8}  contacts",
        "id",
        "key",
        "count",
        "form",
        "command",
        "next",
        "margin",
        "reach",
        "entries"
    );
    for s in &body.states {
        say!(
            "{:>4} {:<11} {:>9}  {:<8} {:<13} {:>5} {:>7} {:>7.4} {:>8}  {}{}",
            s.id,
            s.key(),
            s.count,
            s.form,
            s.command.kind(),
            s.command.next().map_or("-".into(), |n| n.to_string()),
            s.command.margin().map_or("-".into(), |t| format!("{t:.4}")),
            s.reach,
            entries[s.id.index()],
            s.contacts.join(", "),
            if s.goal { "   <- goal" } else { "" }
        );
    }
    for (r, n) in body.resolutions.iter().zip(&resolved) {
        say!(
            "overlap of states {:?}: {} cells, resolved by {}{}",
            r.states,
            n,
            method(r.method),
            match r.method {
                ResolutionMethod::Joint =>
                    format!(" (margin {:.4})", r.joint_margin.unwrap_or(f64::NAN)),
                ResolutionMethod::Majority | ResolutionMethod::Simplest => format!(
                    " — state {}, its twist serving states {:?}; flagged",
                    r.state, r.served
                ),
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}
