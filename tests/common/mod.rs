//! Shared builders for the synthesis tests: small tasks written inline, the shipped tasks, and
//! the library pipeline `sample → synthesise → map` that `comply build` runs.
#![allow(dead_code)]

use comply::map::{ComplianceMap, MapMeta, MapSettings, Overlap, build_map, state_clouds};
use comply::report::ordered_states;
use comply::sample::{CpuSampler, SampleRange, StateHistogram};
use comply::solve::{SolveSettings, StateInput, Synthesis, synthesise};
use comply::task::{Task, parse};
use std::path::Path;

/// Cube side (m).
pub const A: f64 = 0.05;
/// Contact tolerance δ (m).
pub const DELTA: f64 = 0.0005;
/// Length scale L (m).
pub const L: f64 = 0.05;

/// A task with a moving cube of side `A` and the fixed parts in `fixed` (TOML `[[fixed]]`
/// tables, headers included), no uncertainty.
pub fn cube_task(fixed: &str) -> Task {
    let text = format!(
        r#"
name = "test"
[moving]
name = "cube"
shape = {{ box = [{A}, {A}, {A}] }}
pose = {{ position = [0.0, 0.0, 0.1] }}
{fixed}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.1
[uncertainty]
position = 0.0
orientation = 0.0
velocity = 0.0
force = 0.0
[contact]
tolerance = {DELTA}
applied_force = 10.0
length_scale = {L}
"#
    );
    parse(Path::new("test.toml"), &text).expect("a valid test task")
}

/// A cube above a 1 m slab whose top face is z = 0.
pub fn cube_on_plane() -> Task {
    cube_task(
        r#"[[fixed]]
name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    )
}

pub fn shipped(name: &str) -> Task {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tasks/{name}.toml"));
    comply::task::load(&path).expect("shipped tasks are valid")
}

/// The report's states of a histogram, as the solve stage takes them.
pub fn inputs(task: &Task, h: &StateHistogram) -> Vec<StateInput> {
    ordered_states(task, h)
        .into_iter()
        .enumerate()
        .map(|(id, (state, count, representatives))| StateInput {
            id,
            state,
            count,
            representatives,
        })
        .collect()
}

/// `comply build`'s pipeline on the CPU for the first `samples` samples.
pub fn build(task: &Task, samples: u64) -> (Synthesis, ComplianceMap, Overlap) {
    let h = CpuSampler::new(task).run(SampleRange::first(samples), 1 << 18, |_| {});
    let goal = task.goal.as_ref().expect("the task has a goal");
    let synthesis = synthesise(task, goal, inputs(task, &h), &SolveSettings::default());
    let (map, overlap) = build_map(
        MapMeta::of(task, samples),
        state_clouds(task, &synthesis),
        &MapSettings::new(task.uncertainty.force, comply::solve::DEFAULT_MARGIN),
    )
    .expect("the map fits its budget");
    (synthesis, map, overlap)
}
