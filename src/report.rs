//! The report (docs/design.md §11, `format = "comply-report/2"`).

use crate::contact::{ContactLabel, ContactState, StateId, form, state_key};
use crate::sample::{SampleRange, Shard, StateHistogram, report_order};
use crate::solve::StateInput;
use crate::task::Task;
use serde::{Deserialize, Deserializer, Serialize};

mod build;
mod read;

pub use build::{MapSummary, RepresentativeWrench, WrenchStats};

/// The `format` value of every report this build writes and reads.
pub const FORMAT: &str = "comply-report/2";

/// A sampling report, the JSON that `comply sample` writes: the run's provenance and counts and
/// every reached contact state in report order. `comply build` adds the optional keys (marked
/// so below): each state's command, and the map's size, ambiguity and overlap.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always [`FORMAT`]; [`Report::from_json`] refuses any other.
    pub format: String,
    /// The task's name.
    pub task: String,
    /// The task's fingerprint (`Task::fingerprint`): shards to merge must share it.
    #[serde(default)]
    pub task_fingerprint: String,
    /// `cpu` or `gpu:<adapter>`; merged shards of several backends list each, joined by ` + `.
    pub backend: String,
    /// Worker threads of the CPU backend.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    /// Samples this report holds.
    pub samples: u64,
    /// Samples of the whole run that this report is (a part of): `samples` unless it is a shard.
    #[serde(default)]
    pub total_samples: u64,
    /// The shards (`k/K`) this report holds when it holds part of a run; empty (left out) for a
    /// whole run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shards: Vec<String>,
    /// The sample-index ranges `[start, end)` this report holds, ascending and coalesced:
    /// `[[0, total_samples]]` for a whole run.
    #[serde(default)]
    pub ranges: Vec<[u64; 2]>,
    /// The seed of the counter-based generator (`sampling.seed`).
    pub seed: u32,
    /// Representatives kept per state (`sampling.keep`).
    #[serde(default)]
    pub keep: usize,
    /// Samples whose sweep touched nothing within `motion.travel`.
    pub missed: u64,
    /// Samples whose start pose already overlapped a fixed part: not swept.
    pub start_overlap: u64,
    /// Samples whose first touch had more than
    /// [`MAX_CONTACTS`](crate::contact::MAX_CONTACTS) principal contacts: counted, in no state.
    pub overflow: u64,
    /// By descending count, ties by the smallest representative; the goal state is always
    /// listed, last when no sample reached it.
    pub states: Vec<StateReport>,
    /// Wall times of the stages.
    pub timing: Timing,
    /// `comply build`: the id of the goal state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<StateId>,
    /// `comply build`: ids of the states with no feasible path to the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unrecoverable: Option<Vec<StateId>>,
    /// `comply build`: the map's size and ambiguity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSummary>,
    /// `comply build`: the overlap of the states' sensed-wrench regions, pair by pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap: Option<crate::map::Overlap>,
    /// `comply build`: solver statistics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<crate::solve::SolveCounts>,
    /// `comply build --rollouts K` (K > 0): what the closed-loop rollouts explored and the
    /// success they predict (docs/design.md §7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rollouts: Option<crate::sim::RolloutSummary>,
}

/// One contact state of a report.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StateReport {
    /// The report id: the state's position in [`Report::states`], from 0. It ranks states by
    /// count, so it changes with the samples; [`StateReport::key`] does not.
    pub id: StateId,
    /// The state's key, derived from its contacts alone ([`state_key`]):
    /// the same in every run of the task. Reports written before keys existed get it on reading.
    #[serde(default)]
    pub key: String,
    /// Samples whose first touch was in this state (0 for a goal no sample reached).
    pub count: u64,
    /// `count / samples`.
    pub fraction: f64,
    /// The principal contacts by feature labels, in canonical (contact id) order.
    pub contacts: Vec<ContactLabel>,
    /// The contact form, e.g. `(S,E)` or `(S,S)+(S,S)`.
    pub form: String,
    /// Whether it is the task's goal state.
    pub goal: bool,
    /// The smallest sample indices that reached the state (at most `sampling.keep`): each can be
    /// regenerated exactly from its index.
    pub representatives: Vec<u64>,
    /// `comply build`: the contact wrench `w_c = W x*` (`[f; m]`, N and N·m, noise-free) over the
    /// representatives.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrench: Option<WrenchStats>,
    /// `comply build`: each representative's contact wrench (the points of the state's region in
    /// the map), by ascending sample index; representatives whose force QP failed are left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub representative_wrenches: Option<Vec<RepresentativeWrench>>,
    /// `comply build`: the next state's id; null in the goal and in unrecoverable states.
    #[serde(
        default,
        deserialize_with = "double_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub next: Option<Option<StateId>>,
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
    /// `comply build`: `transition`, `track`, `hold`, `unrecoverable` or `rollout`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// `comply build`: the mean norm of the unbalanced wrench `w_e + W x*`, scaled (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// `comply build`: wall time of this state's force QPs and outgoing SOCPs (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_s: Option<f64>,
    /// `comply build --rollouts K`, for a state the rollouts explored: its success, best action,
    /// most likely next state and that action's rollout counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rollouts: Option<crate::sim::StateRollouts>,
}

/// Tells a present `null` (`Some(None)`) from an absent key (`None`).
fn double_option<'de, T: Deserialize<'de>, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}

/// Wall times of a run's stages (s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time of sampling (s); for merged shards, the sum of theirs.
    pub sample_s: f64,
    /// Sampling throughput (samples/s): `samples / sample_s`, 0 when `sample_s` is 0.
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
    /// `comply build --rollouts K`: the closed-loop rollouts and value iteration (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rollout_s: Option<f64>,
}

/// A state before it is numbered: what [`Report::assemble`] orders.
#[derive(Clone, Debug, PartialEq)]
pub struct StateEntry {
    /// Samples that reached the state (0 for an unreached goal).
    pub count: u64,
    /// Its principal contacts by feature labels, in canonical order.
    pub contacts: Vec<ContactLabel>,
    /// Its contact form.
    pub form: String,
    /// Whether it is the goal state.
    pub goal: bool,
    /// The smallest sample indices that reached it, ascending (at most `sampling.keep`); the
    /// first breaks ties in count.
    pub representatives: Vec<u64>,
}

impl Report {
    /// The report of a sampling run over `[0, histogram.samples)`; `sample_s` is its wall
    /// time (s).
    pub fn from_histogram(
        task: &Task,
        histogram: &StateHistogram,
        backend: String,
        threads: Option<usize>,
        sample_s: f64,
    ) -> Self {
        let all = SampleRange::first(histogram.samples);
        Self::from_shard(
            task,
            histogram,
            Shard::WHOLE,
            all,
            backend,
            threads,
            sample_s,
        )
    }

    /// The report of shard `shard` of a run of `task.sampling.samples`, whose indices `range`
    /// the histogram holds.
    pub fn from_shard(
        task: &Task,
        histogram: &StateHistogram,
        shard: Shard,
        range: SampleRange,
        backend: String,
        threads: Option<usize>,
        sample_s: f64,
    ) -> Self {
        assert_eq!(
            histogram.samples,
            range.len(),
            "the histogram holds the range"
        );
        let goal = task.goal.as_ref().map(|g| g.state);
        let entry = |state: &ContactState, count, representatives: Vec<u64>| StateEntry {
            count,
            contacts: state
                .ids()
                .map(|c| ContactLabel::of(&task.scene, c))
                .collect(),
            form: form(&task.scene, state),
            goal: goal == Some(*state),
            representatives,
        };
        let mut states: Vec<StateEntry> = histogram
            .sorted()
            .into_iter()
            .map(|(s, st)| entry(s, st.count, st.representatives.clone()))
            .collect();
        if let Some(g) = goal.filter(|g| !histogram.states.contains_key(g)) {
            states.push(entry(&g, 0, Vec::new()));
        }
        let total = if shard.is_whole() {
            histogram.samples
        } else {
            task.sampling.samples
        };
        let mut r = Report {
            format: FORMAT.to_string(),
            task: task.name.clone(),
            task_fingerprint: task.fingerprint.clone(),
            backend,
            threads,
            samples: histogram.samples,
            total_samples: total,
            shards: Vec::new(),
            ranges: Vec::new(),
            seed: task.sampling.seed,
            keep: task.sampling.keep,
            missed: histogram.missed,
            start_overlap: histogram.start_overlap,
            overflow: histogram.overflow,
            timing: Timing {
                sample_s,
                ..Default::default()
            },
            ..Default::default()
        };
        let shards = if shard.is_whole() {
            Vec::new()
        } else {
            vec![shard.to_string()]
        };
        let ranges = if range.is_empty() {
            Vec::new()
        } else {
            vec![[range.start, range.end]]
        };
        r.assemble(shards, ranges, states);
        r
    }

    /// Fills in the shards, ranges, states (numbered in report order) and the rate, from the
    /// header fields already set: the one place a report's states are ordered, for one run and
    /// for merged shards alike. A report holding all of `[0, total_samples)` lists no shards.
    pub fn assemble(
        &mut self,
        mut shards: Vec<String>,
        ranges: Vec<[u64; 2]>,
        mut states: Vec<StateEntry>,
    ) {
        if ranges == [[0, self.total_samples]] {
            shards.clear();
        }
        self.shards = shards;
        self.ranges = ranges;
        // Reached states in report order, then the goal if no sample reached it.
        states.sort_by(|a, b| {
            (b.count > 0).cmp(&(a.count > 0)).then(report_order(
                (a.count, a.representatives.first().copied()),
                (b.count, b.representatives.first().copied()),
            ))
        });
        let total = self.samples.max(1) as f64;
        self.states = states
            .into_iter()
            .enumerate()
            .map(|(id, e)| StateReport {
                id: StateId::from_index(id),
                key: state_key(
                    &e.contacts
                        .iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>(),
                ),
                count: e.count,
                fraction: e.count as f64 / total,
                contacts: e.contacts,
                form: e.form,
                goal: e.goal,
                representatives: e.representatives,
                ..Default::default()
            })
            .collect();
        self.timing.samples_per_s = if self.timing.sample_s > 0.0 {
            self.samples as f64 / self.timing.sample_s
        } else {
            0.0
        };
    }

    /// Samples that touched something: in a state or an overflow.
    pub fn touched(&self) -> u64 {
        self.samples
            .saturating_sub(self.missed)
            .saturating_sub(self.start_overlap)
    }
}

/// The states of a run in report order — by descending count, ties by the smallest
/// representative ([`report_order`]), then the goal with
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

/// [`ordered_states`] as the solve stage takes them: each with its report id.
pub fn state_inputs(task: &Task, histogram: &StateHistogram) -> Vec<StateInput> {
    ordered_states(task, histogram)
        .into_iter()
        .enumerate()
        .map(|(id, (state, count, representatives))| StateInput {
            id: StateId::from_index(id),
            state,
            count,
            representatives,
        })
        .collect()
}
