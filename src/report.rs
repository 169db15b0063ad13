//! The report (DESIGN §11, `format = "comply-report/1"`).

use crate::contact::{ContactLabel, ContactState, form};
use crate::sample::StateHistogram;
use crate::task::Task;
use serde::{Deserialize, Deserializer, Serialize};

mod build;

pub use build::{MapSummary, WrenchStats};

pub const FORMAT: &str = "comply-report/1";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub format: String,
    pub task: String,
    /// `cpu` or `gpu:<adapter>`.
    pub backend: String,
    /// Worker threads of the CPU backend.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    pub samples: u64,
    pub seed: u32,
    pub missed: u64,
    pub start_overlap: u64,
    pub overflow: u64,
    /// By descending count; the goal state is always listed.
    pub states: Vec<StateReport>,
    pub timing: Timing,
    /// `comply build`: the id of the goal state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<usize>,
    /// `comply build`: ids of the states with no feasible path to the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unrecoverable: Option<Vec<usize>>,
    /// `comply build`: the map's size and ambiguity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSummary>,
    /// `comply build`: the overlap matrix of the states' sensed-wrench regions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap: Option<crate::map::Overlap>,
    /// `comply build`: solver statistics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<crate::solve::SolveCounts>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateReport {
    pub id: usize,
    pub count: u64,
    /// `count / samples`.
    pub fraction: f64,
    pub contacts: Vec<ContactLabel>,
    pub form: String,
    pub goal: bool,
    /// The smallest sample indices that reached the state (at most `sampling.keep`): each can be
    /// regenerated exactly from its index.
    pub representatives: Vec<u64>,
    /// `comply build`: the contact wrench `w_c = W x*` (`[f; m]`, N and N·m, noise-free) over the
    /// representatives.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrench: Option<WrenchStats>,
    /// `comply build`: the next state's id; null in the goal and in unrecoverable states.
    #[serde(
        default,
        deserialize_with = "double_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub next: Option<Option<usize>>,
    /// `comply build`: the margin `t*` of the chosen transition (for the goal, `uᵀv` of the
    /// tracking twist); null when there is none.
    #[serde(
        default,
        deserialize_with = "double_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub margin: Option<Option<f64>>,
    /// `comply build`: the corrective twist `[v; ω]` (m/s, rad/s), `‖S v‖ = 1`; zeros for a goal
    /// that holds still, null for an unrecoverable state.
    #[serde(
        default,
        deserialize_with = "double_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub velocity: Option<Option<[f64; 6]>>,
    /// `comply build`: `transition`, `track`, `hold` or `unrecoverable`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// `comply build`: the mean norm of the unbalanced wrench `w_e + W x*`, scaled (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// `comply build`: wall time of this state's force QPs and outgoing SOCPs (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_s: Option<f64>,
}

/// Tells a present `null` (`Some(None)`) from an absent key (`None`).
fn double_option<'de, T: Deserialize<'de>, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time of sampling (s).
    pub sample_s: f64,
    pub samples_per_s: f64,
    /// `comply build`: wall time of the solve stage — the force QPs and the transition and
    /// tracking SOCPs (s); the map's joint SOCPs count in `map_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_s: Option<f64>,
    /// `comply build`: of which the force QPs (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_s: Option<f64>,
    /// `comply build`: of which the transition and tracking SOCPs (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transition_s: Option<f64>,
    /// `comply build`: building the map, its resolutions included (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_s: Option<f64>,
}

impl Report {
    /// The report of a sampling run; `sample_s` is its wall time (s).
    pub fn from_histogram(
        task: &Task,
        histogram: &StateHistogram,
        backend: String,
        threads: Option<usize>,
        sample_s: f64,
    ) -> Self {
        let goal = task.goal.as_ref().map(|g| g.state);
        let total = histogram.samples.max(1) as f64;
        let entry = |id, state: &ContactState, count, representatives: Vec<u64>| StateReport {
            id,
            count,
            fraction: count as f64 / total,
            contacts: state
                .ids()
                .map(|c| ContactLabel::of(&task.scene, c))
                .collect(),
            form: form(&task.scene, state),
            goal: goal == Some(*state),
            representatives,
            wrench: None,
            next: None,
            margin: None,
            velocity: None,
            command: None,
            residual: None,
            solve_s: None,
        };
        let states: Vec<StateReport> = ordered_states(task, histogram)
            .into_iter()
            .enumerate()
            .map(|(id, (s, count, reps))| entry(id, &s, count, reps))
            .collect();
        Report {
            format: FORMAT.to_string(),
            task: task.name.clone(),
            backend,
            threads,
            samples: histogram.samples,
            seed: task.sampling.seed,
            missed: histogram.missed,
            start_overlap: histogram.start_overlap,
            overflow: histogram.overflow,
            states,
            timing: Timing {
                sample_s,
                samples_per_s: if sample_s > 0.0 {
                    histogram.samples as f64 / sample_s
                } else {
                    0.0
                },
                solve_s: None,
                force_s: None,
                transition_s: None,
                map_s: None,
            },
            goal: None,
            unrecoverable: None,
            map: None,
            overlap: None,
            solver: None,
        }
    }
}

/// The states of a run in report order — by descending count, ties by state, then the goal with
/// count 0 when no sample reached it — with counts and representatives. A state's report id is
/// its position here.
pub fn ordered_states(
    task: &Task,
    histogram: &StateHistogram,
) -> Vec<(ContactState, u64, Vec<u64>)> {
    let mut states: Vec<(ContactState, u64, Vec<u64>)> = histogram
        .sorted()
        .into_iter()
        .map(|(s, st)| (*s, st.count, st.representatives.clone()))
        .collect();
    if let Some(g) = task
        .goal
        .as_ref()
        .map(|g| g.state)
        .filter(|g| !histogram.states.contains_key(g))
    {
        states.push((g, 0, Vec::new()));
    }
    states
}
