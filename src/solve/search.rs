//! Which transition SOCPs are solved (docs/design.md §7), at each source state's representative pose:
//! every ordered pair's for small graphs, else layer by layer from the goal — all the arcs a
//! shortest route can use; the goal's tracking SOCP; and the graph of the feasible ones.

use super::graph::{Arc, TransitionGraph};
use super::scale::Scale;
use super::signatures::PoseSource;
use super::synthesis::{SolveCounts, SolveSettings, StateInput};
use super::transition::{MotionConstraints, MotionSolution, MotionStatus, solve_motion};
use crate::contact::StateId;
use crate::math::Pose;
use crate::task::{Goal, Task};
use rayon::prelude::*;
use std::time::Instant;

/// Graphs of at most this many nodes get every ordered pair's transition solved by default (a
/// complete picture for the DOT graph, 4032 SOCPs at most); larger ones are searched layer by
/// layer from the goal.
pub const COMPLETE_GRAPH_NODES: usize = 64;

/// The solved transitions: the feasible ones as `(from, to, solution)`, `from` and `to`
/// positions in the state list (equal to the states' ids), in the order solved; the others only
/// counted. Neither rows nor infeasible solutions are kept: `peg_in_hole` at 2·10⁴ samples poses
/// 961 619 SOCPs, whose rows were 0.95 GB of the build's 1.3 GB peak.
#[derive(Clone, Debug, Default)]
pub(super) struct Solved {
    pub feasible: Vec<(usize, usize, MotionSolution)>,
    /// SOCPs posed.
    pub posed: u64,
    /// Of which proven infeasible by the screen, without clarabel.
    pub screened: u64,
    /// Of which answered at the screen's certified nearest point, without clarabel.
    pub nearest: u64,
    /// Of which failed ([`MotionStatus::Failed`]).
    pub failed: u64,
}

impl Solved {
    fn add(&mut self, i: usize, j: usize, s: MotionSolution) {
        self.posed += 1;
        self.screened += u64::from(s.screened);
        self.nearest += u64::from(s.nearest);
        self.failed += u64::from(matches!(s.status, MotionStatus::Failed(_)));
        if s.is_feasible() {
            self.feasible.push((i, j, s));
        }
    }

    fn extend(&mut self, other: Solved) {
        self.feasible.extend(other.feasible);
        self.posed += other.posed;
        self.screened += other.screened;
        self.nearest += other.nearest;
        self.failed += other.failed;
    }
}

/// The rows of the transition `from → to` at `from`'s representative pose (`to`'s pose for the
/// contacts it acquires): what [`solve_transitions`] solves, and what a route's first arc
/// satisfies.
pub(super) fn transition_rows(
    task: &Task,
    states: &[StateInput],
    poses: &[(Pose, PoseSource)],
    from: usize,
    to: usize,
) -> MotionConstraints {
    MotionConstraints::transition(
        &task.scene,
        task.contact.tolerance,
        &poses[from].0,
        &states[from].state,
        &states[to].state,
        Some(&poses[to].0),
    )
}

/// The transitions from each of `sources` to each of `targets` (itself excluded), in parallel
/// over sources, with each source's wall time (indexed by node).
fn solve_from(
    task: &Task,
    states: &[StateInput],
    poses: &[(Pose, PoseSource)],
    sources: &[usize],
    targets: &[usize],
    scale: Scale,
    settings: &SolveSettings,
) -> (Solved, Vec<f64>) {
    let per_source: Vec<(usize, Solved, f64)> = sources
        .par_iter()
        .map(|&i| {
            let t = Instant::now();
            let mut out = Solved::default();
            for &j in targets.iter().filter(|&&j| j != i) {
                let c = transition_rows(task, states, poses, i, j);
                out.add(i, j, solve_motion(&c, scale, settings.margin));
            }
            (i, out, t.elapsed().as_secs_f64())
        })
        .collect();
    let mut secs = vec![0.0; states.len()];
    let mut solved = Solved::default();
    for (i, out, s) in per_source {
        secs[i] += s;
        solved.extend(out);
    }
    (solved, secs)
}

/// Breadth first from the goal: layer 0 is the goal, layer `h + 1` the states not yet placed
/// with a feasible transition into layer `h`. Every arc a shortest route can use — each state's
/// arcs into the layer just below it — is solved, so the routes are those of the complete
/// graph, at the cost of `Σ_h |unplaced_h| · |layer_h|` SOCPs instead of `n²`.
fn layered(
    task: &Task,
    states: &[StateInput],
    poses: &[(Pose, PoseSource)],
    goal: usize,
    scale: Scale,
    settings: &SolveSettings,
) -> (Solved, Vec<f64>) {
    let n = states.len();
    let mut layer = vec![goal];
    let mut unplaced: Vec<usize> = (0..n).filter(|&i| i != goal).collect();
    let mut solved = Solved::default();
    let mut secs = vec![0.0; n];
    while !layer.is_empty() && !unplaced.is_empty() {
        let (s, t) = solve_from(task, states, poses, &unplaced, &layer, scale, settings);
        for (a, b) in secs.iter_mut().zip(t) {
            *a += b;
        }
        let mut reached = vec![false; n];
        for (i, _, _) in &s.feasible {
            reached[*i] = true;
        }
        layer = unplaced.iter().copied().filter(|&i| reached[i]).collect();
        unplaced.retain(|&i| !reached[i]);
        solved.extend(s);
    }
    (solved, secs)
}

/// The transition SOCPs, with each source's wall time (indexed by node): every ordered pair's
/// out of the states other than the goal for graphs of at most
/// `settings.complete_graph_nodes` nodes, else the arcs a shortest route can use ([`layered`]).
pub(super) fn solve_transitions(
    task: &Task,
    states: &[StateInput],
    poses: &[(Pose, PoseSource)],
    goal: usize,
    scale: Scale,
    settings: &SolveSettings,
) -> (Solved, Vec<f64>) {
    let n = states.len();
    if n <= settings.complete_graph_nodes {
        let sources: Vec<usize> = (0..n).filter(|&i| i != goal).collect();
        let all: Vec<usize> = (0..n).collect();
        solve_from(task, states, poses, &sources, &all, scale, settings)
    } else {
        layered(task, states, poses, goal, scale, settings)
    }
}

/// The goal's tracking SOCP at its representative pose `pose`: a twist along `goal.track` that
/// keeps the goal's contacts; none without a tracking direction.
pub(super) fn solve_tracking(
    task: &Task,
    goal: &Goal,
    pose: &Pose,
    scale: Scale,
    margin: f64,
) -> Option<(MotionSolution, MotionConstraints)> {
    goal.track.map(|u| {
        let c =
            MotionConstraints::tracking(&task.scene, task.contact.tolerance, pose, &goal.state, &u);
        (solve_motion(&c, scale, margin), c)
    })
}

/// The graph of the feasible transitions in `solved`: node `i` is state `i`.
pub(super) fn transition_graph(nodes: usize, goal: usize, solved: Solved) -> TransitionGraph {
    let arcs = solved
        .feasible
        .into_iter()
        .map(|(from, to, s)| Arc {
            from: StateId::from_index(from),
            to: StateId::from_index(to),
            margin: s.margin,
            twist: s.twist,
        })
        .collect();
    TransitionGraph {
        nodes,
        goal: StateId::from_index(goal),
        arcs,
    }
}

impl SolveCounts {
    /// Counts the motion SOCPs: the transitions and the goal's tracking, those the screen
    /// decided and those that failed.
    pub(super) fn count_motions(
        &mut self,
        solved: &Solved,
        track: Option<&(MotionSolution, MotionConstraints)>,
    ) {
        let track = track.map(|t| &t.0);
        self.socps = solved.posed + u64::from(track.is_some());
        self.socp_screened = solved.screened;
        self.socp_nearest = solved.nearest + u64::from(track.is_some_and(|s| s.nearest));
        self.socp_failed = solved.failed
            + u64::from(track.is_some_and(|s| matches!(s.status, MotionStatus::Failed(_))));
    }
}
