//! From a sampling run to every state's command (docs/design.md §6–§7): regenerate each state's
//! representative samples from their indices, solve their force QPs, solve the transition SOCPs
//! between all states at the source state's representative pose, and route every state to the
//! goal through the transition graph. [`synthesise`] runs the stages, each in its own file:
//! `signatures.rs` (the force QPs and the states' poses), `search.rs` (which transitions are
//! solved, the graph) and `command.rs` (each state's command).

use super::command::{Command, goal_command, route_command};
use super::force::ForceMethod;
use super::graph::{Route, TransitionGraph};
use super::scale::Scale;
use super::search::{
    COMPLETE_GRAPH_NODES, solve_tracking, solve_transitions, transition_graph, transition_rows,
};
use super::signatures::{PoseSource, Signature, Signed, representative_poses, sign_state};
use super::transition::{DEFAULT_MARGIN, MotionConstraints};
use crate::contact::{ContactState, StateId};
use crate::math::Pose;
use crate::sample::CpuSampler;
use crate::task::{Goal, Task};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One state to solve, as the report lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct StateInput {
    /// The report id; ids are `0, 1, …` in order.
    pub id: StateId,
    /// The state's elementary contacts (docs/design.md §4).
    pub state: ContactState,
    /// Samples that ended in the state.
    pub count: u64,
    /// Representative sample indices (ascending).
    pub representatives: Vec<u64>,
}

/// Settings of the solve stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveSettings {
    /// A transition is feasible when its `t*` exceeds this (default [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// The force-QP solver (default: checked NNLS, clarabel as the fallback).
    pub force: ForceMethod,
    /// Graphs of at most this many nodes get every ordered pair's transition solved; larger
    /// ones are searched layer by layer from the goal, which finds the same routes (default
    /// [`COMPLETE_GRAPH_NODES`]).
    pub complete_graph_nodes: usize,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            margin: DEFAULT_MARGIN,
            force: ForceMethod::default(),
            complete_graph_nodes: COMPLETE_GRAPH_NODES,
        }
    }
}

/// One solved state.
#[derive(Clone, Debug)]
pub struct StateSolution {
    /// The report id (the state's index in [`Synthesis::states`]).
    pub id: StateId,
    /// The state's elementary contacts.
    pub state: ContactState,
    /// Samples that ended in the state (0 for a goal no sample reached).
    pub count: u64,
    /// Whether this is the goal state.
    pub goal: bool,
    /// The representatives whose force QP was usable.
    pub signatures: Vec<Signature>,
    /// Representatives that did not regenerate a touch on the CPU (none for CPU sampling).
    pub skipped: usize,
    /// Representatives whose CPU classification differs from the state (none for CPU sampling;
    /// their force QP still uses the state's contacts, evaluated at their pose).
    pub mismatched: usize,
    /// Representatives whose force QP failed (a status, reported).
    pub failed: usize,
    /// The representative pose of the moving part (world), where the state's motion rows are
    /// evaluated (docs/design.md §7).
    pub pose: Pose,
    /// Which sample, or which nominal pose, `pose` is.
    pub pose_source: PoseSource,
    /// What the state's controller does.
    pub command: Command,
    /// The constraints the command satisfies: for `Hold`, the goal's contacts maintained; none
    /// for `Unrecoverable`.
    pub constraints: Option<MotionConstraints>,
    /// Wall time of this state's force QPs (s).
    pub force_s: f64,
    /// Wall time of the motion SOCPs out of this state (s): its transitions, or the goal's
    /// tracking.
    pub transition_s: f64,
}

/// Solver statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolveCounts {
    /// Force QPs answered by the checked NNLS ([`ForceSolver::Nnls`](super::ForceSolver)).
    pub force_nnls: u64,
    /// Force QPs answered by clarabel, whatever its status.
    pub force_clarabel: u64,
    /// Force QPs that ended [`Inaccurate`](super::ForceStatus::Inaccurate): clarabel's
    /// `AlmostSolved`, used.
    pub force_inaccurate: u64,
    /// Force QPs that ended [`Failed`](super::ForceStatus::Failed): no signature.
    pub force_failed: u64,
    /// Motion SOCPs posed (transitions and tracking).
    pub socps: u64,
    /// Of which proven infeasible by the screen, without clarabel.
    pub socp_screened: u64,
    /// Of which answered at the screen's certified nearest point, without clarabel (absent in
    /// reports written before it: 0).
    #[serde(default)]
    pub socp_nearest: u64,
    /// Of which [`Failed`](super::MotionStatus::Failed): clarabel did not solve it, a row was
    /// not finite, or nothing was pushed; treated as infeasible.
    pub socp_failed: u64,
    /// Feasible transitions.
    pub arcs: u64,
}

/// Wall times (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolveTiming {
    /// The force-QP stage, every state in parallel (s).
    pub force_s: f64,
    /// The transition SOCPs and the goal's tracking SOCP (s).
    pub transition_s: f64,
}

/// Everything the solve stage found.
#[derive(Clone, Debug)]
pub struct Synthesis {
    /// By id.
    pub states: Vec<StateSolution>,
    /// Node `i` is state `i`.
    pub graph: TransitionGraph,
    /// Each state's route to the goal, by id ([`TransitionGraph::routes`]): `None` for the goal
    /// and for unrecoverable states.
    pub routes: Vec<Option<Route>>,
    /// How the force QPs and motion SOCPs were solved.
    pub counts: SolveCounts,
    /// Wall time of the force and motion stages.
    pub timing: SolveTiming,
    /// The length scale `L` (`contact.length_scale`) of the scaled spaces the solves used.
    pub scale: Scale,
}

/// Solves every state of a sampling run. `states` are the report's states in id order; the goal
/// is added (with count 0) when absent.
///
/// The stages: `add_goal`; each state's force signatures (`sign_state`) and representative pose
/// (`representative_poses`); the transition SOCPs (`solve_transitions`) and the goal's tracking
/// SOCP (`solve_tracking`); the graph of the feasible ones (`transition_graph`) and its routes;
/// and each state's command (`goal_command`, `route_command`).
pub fn synthesise(
    task: &Task,
    goal: &Goal,
    mut states: Vec<StateInput>,
    settings: &SolveSettings,
) -> Synthesis {
    for (k, s) in states.iter().enumerate() {
        assert_eq!(s.id.index(), k, "state ids must be 0, 1, … in order");
    }
    let goal_index = add_goal(&mut states, goal);
    let scale = Scale::new(task.contact.length_scale);
    let sampler = CpuSampler::new(task);
    let mut counts = SolveCounts::default();

    // Force signatures, one state per job.
    let started = Instant::now();
    let signed: Vec<Signed> = states
        .par_iter()
        .map(|s| sign_state(task, &sampler, s, settings.force, scale))
        .collect();
    let force_s = started.elapsed().as_secs_f64();
    let poses = representative_poses(task, &sampler, &signed);

    // Transitions, the goal's tracking motion.
    let started = Instant::now();
    let (solved, mut transition_s_of) =
        solve_transitions(task, &states, &poses, goal_index, scale, settings);
    let track_started = Instant::now();
    let track = solve_tracking(task, goal, &poses[goal_index].0, scale, settings.margin);
    transition_s_of[goal_index] = track_started.elapsed().as_secs_f64();
    let transition_s = started.elapsed().as_secs_f64();
    counts.count_motions(&solved, track.as_ref());
    let graph = transition_graph(states.len(), goal_index, solved);
    counts.arcs = graph.arcs.len() as u64;
    let routes = graph.routes();
    // Each state's command, with the rows of its route's first arc built again (the graph keeps
    // no rows).
    let commands: Vec<(Command, Option<MotionConstraints>)> = (0..states.len())
        .into_par_iter()
        .map(|i| {
            if i == goal_index {
                goal_command(task, goal, &poses[i].0, track.as_ref())
            } else {
                route_command(&graph, routes[i], |next| {
                    transition_rows(task, &states, &poses, i, next.index())
                })
            }
        })
        .collect();

    let solutions = states
        .into_iter()
        .zip(signed)
        .zip(poses)
        .zip(commands)
        .enumerate()
        .map(
            |(i, (((input, signed), (pose, pose_source)), (command, constraints)))| {
                counts.add_forces(&signed.counts);
                StateSolution {
                    id: input.id,
                    state: input.state,
                    count: input.count,
                    goal: i == goal_index,
                    signatures: signed.signatures,
                    skipped: signed.skipped,
                    mismatched: signed.mismatched,
                    failed: signed.failed,
                    pose,
                    pose_source,
                    command,
                    constraints,
                    force_s: signed.force_s,
                    transition_s: transition_s_of[i],
                }
            },
        )
        .collect();
    Synthesis {
        states: solutions,
        graph,
        routes,
        counts,
        timing: SolveTiming {
            force_s,
            transition_s,
        },
        scale,
    }
}

/// The goal's index in `states`; when no sample reached the goal, it is appended with count 0
/// and no representatives.
fn add_goal(states: &mut Vec<StateInput>, goal: &Goal) -> usize {
    if let Some(g) = states.iter().position(|s| s.state == goal.state) {
        return g;
    }
    states.push(StateInput {
        id: StateId::from_index(states.len()),
        state: goal.state,
        count: 0,
        representatives: Vec::new(),
    });
    states.len() - 1
}

impl Synthesis {
    /// The goal state's id (its index in `states`).
    pub fn goal(&self) -> StateId {
        self.graph.goal
    }
}
