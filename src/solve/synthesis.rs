//! From a sampling run to every state's command (docs/design.md §6–§7): regenerate each state's
//! representative samples from their indices, solve their force QPs, solve the transition SOCPs
//! between all states at the source state's representative pose, and route every state to the
//! goal through the transition graph.

use super::force::{ForceMethod, ForceSolution, ForceSolver, ForceStatus, solve_force};
use super::graph::{Arc, Route, TransitionGraph};
use super::scale::Scale;
use super::transition::{
    DEFAULT_MARGIN, MotionConstraints, MotionSolution, MotionStatus, solve_motion,
};
use crate::contact::{ContactState, StateId, evaluate};
use crate::math::{Pose, Pt3, Twist, Vec3};
use crate::sample::{CpuSampler, SweepOutcome, draw_sample, sensor_error};
use crate::task::{Goal, Task};
use nalgebra::Vector6;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One state to solve, as the report lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct StateInput {
    /// The report id; ids are `0, 1, …` in order.
    pub id: StateId,
    pub state: ContactState,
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

/// What a state's controller does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Move toward state `next` (a report id) with `velocity` (`[v; ω]`, `‖S v‖ = 1`).
    Transition {
        next: StateId,
        velocity: [f64; 6],
        margin: f64,
    },
    /// The goal state, tracking `goal.track` while holding the goal's contacts; `margin` is `uᵀv`.
    Track { velocity: [f64; 6], margin: f64 },
    /// The goal state with no tracking direction, or one that cannot be tracked there: hold
    /// still (zero twist).
    Hold,
    /// No feasible path to the goal.
    Unrecoverable,
}

impl Command {
    /// The commanded twist: zero for `Hold`, none for `Unrecoverable`.
    pub fn velocity(&self) -> Option<Twist> {
        match self {
            Command::Transition { velocity, .. } | Command::Track { velocity, .. } => {
                Some(Twist::from(*velocity))
            }
            Command::Hold => Some(Twist::zeros()),
            Command::Unrecoverable => None,
        }
    }

    pub fn margin(&self) -> Option<f64> {
        match self {
            Command::Transition { margin, .. } | Command::Track { margin, .. } => Some(*margin),
            _ => None,
        }
    }

    pub fn next(&self) -> Option<StateId> {
        match self {
            Command::Transition { next, .. } => Some(*next),
            _ => None,
        }
    }

    /// `transition`, `track`, `hold` or `unrecoverable`.
    pub fn kind(&self) -> &'static str {
        match self {
            Command::Transition { .. } => "transition",
            Command::Track { .. } => "track",
            Command::Hold => "hold",
            Command::Unrecoverable => "unrecoverable",
        }
    }
}

/// Where a state's representative pose (the pose its `h` vectors are evaluated at) came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PoseSource {
    /// The touch pose of this representative sample (the smallest index that regenerates into
    /// the state).
    Representative(u64),
    /// No sample reached the state (a goal with count 0): the touch pose of the nominal approach
    /// (nominal start pose along `motion.direction`).
    NominalTouch,
    /// Not even the nominal approach touches: the nominal start pose.
    Nominal,
}

/// One representative sample's force signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    pub index: u64,
    /// The force QP at the sample's touch pose, scaled space.
    pub force: ForceSolution,
    /// The sample's sensor error `e` (scaled, from `sensor_error`).
    pub sensor: Vector6<f64>,
}

impl Signature {
    /// The sensed wrench `ŵ_s = ŵ_c + e`, scaled.
    pub fn sensed(&self) -> Vector6<f64> {
        self.force.wrench + self.sensor
    }
}

/// One solved state.
#[derive(Clone, Debug)]
pub struct StateSolution {
    pub id: StateId,
    pub state: ContactState,
    pub count: u64,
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
    pub pose: Pose,
    pub pose_source: PoseSource,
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
    pub force_nnls: u64,
    pub force_clarabel: u64,
    pub force_inaccurate: u64,
    pub force_failed: u64,
    /// Motion SOCPs posed (transitions and tracking).
    pub socps: u64,
    /// Of which proven infeasible by the screen, without clarabel.
    pub socp_screened: u64,
    pub socp_failed: u64,
    /// Feasible transitions.
    pub arcs: u64,
}

/// Wall times (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolveTiming {
    pub force_s: f64,
    pub transition_s: f64,
}

/// Everything the solve stage found.
#[derive(Clone, Debug)]
pub struct Synthesis {
    /// By id.
    pub states: Vec<StateSolution>,
    /// Node `i` is state `i`.
    pub graph: TransitionGraph,
    pub routes: Vec<Option<Route>>,
    pub counts: SolveCounts,
    pub timing: SolveTiming,
    pub scale: Scale,
}

/// The scaled applied wrench `ŵ_e = [f_a d; 0]` for commanded direction `d`.
pub fn applied_wrench(task: &Task, direction: &Vec3) -> Vector6<f64> {
    let f = direction * task.contact.applied_force;
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

/// The force QP of one representative sample; `None` when it does not regenerate a touch.
/// `Some((pose, matches, signature))`.
fn signature(
    task: &Task,
    sampler: &CpuSampler,
    classifier: &mut crate::contact::Classifier,
    state: &ContactState,
    index: u64,
    method: ForceMethod,
    scale: Scale,
) -> Option<(Pose, bool, Signature)> {
    let draw = draw_sample(task, task.sampling.seed, index);
    let pose = sampler.touch_pose(&draw).ok()?;
    let matches = ContactState::from_ids(classifier.classify(&pose).iter().map(|c| c.id))
        .is_some_and(|s| s == *state);
    let reference = Pt3::from(pose.translation.vector);
    let columns: Vec<Vector6<f64>> = state
        .ids()
        .map(|id| scale.wrench(&evaluate(&task.scene, id, &pose).h(&reference)))
        .collect();
    let force = solve_force(&columns, &applied_wrench(task, &draw.direction), method);
    Some((
        pose,
        matches,
        Signature {
            index,
            force,
            sensor: sensor_error(task, index),
        },
    ))
}

/// The touch pose of the nominal approach, or the nominal pose.
fn nominal_pose(task: &Task, sampler: &CpuSampler) -> (Pose, PoseSource) {
    let start = task.scene.moving.pose;
    let draw = crate::sample::SampleDraw {
        start,
        direction: task.motion.direction,
    };
    match sampler.touch_pose(&draw) {
        Ok(p) => (p, PoseSource::NominalTouch),
        Err(SweepOutcome::Touch { .. }) => unreachable!("touch_pose returns touches as Ok"),
        Err(_) => (start, PoseSource::Nominal),
    }
}

/// Graphs of at most this many nodes get every ordered pair's transition solved by default (a
/// complete picture for the DOT graph, 4032 SOCPs at most); larger ones are searched layer by
/// layer from the goal.
pub const COMPLETE_GRAPH_NODES: usize = 64;

/// `(from, to, solution, constraints)` of solved transitions, `from` and `to` positions in the
/// state list (equal to the states' ids).
type Solved = Vec<(usize, usize, MotionSolution, MotionConstraints)>;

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
            let out = targets
                .iter()
                .filter(|&&j| j != i)
                .map(|&j| {
                    let c = MotionConstraints::transition(
                        &task.scene,
                        &poses[i].0,
                        &states[i].state,
                        &states[j].state,
                    );
                    (i, j, solve_motion(&c, scale, settings.margin), c)
                })
                .collect();
            (i, out, t.elapsed().as_secs_f64())
        })
        .collect();
    let mut secs = vec![0.0; states.len()];
    let mut solved = Vec::new();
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
    let mut solved = Vec::new();
    let mut secs = vec![0.0; n];
    while !layer.is_empty() && !unplaced.is_empty() {
        let (s, t) = solve_from(task, states, poses, &unplaced, &layer, scale, settings);
        for (a, b) in secs.iter_mut().zip(t) {
            *a += b;
        }
        let mut reached = vec![false; n];
        for (i, _, sol, _) in &s {
            reached[*i] |= sol.is_feasible();
        }
        layer = unplaced.iter().copied().filter(|&i| reached[i]).collect();
        unplaced.retain(|&i| !reached[i]);
        solved.extend(s);
    }
    (solved, secs)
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

    let solutions = states
        .into_iter()
        .zip(signed)
        .zip(poses)
        .enumerate()
        .map(|(i, ((input, signed), (pose, pose_source)))| {
            counts.add_forces(&signed.counts);
            let (command, constraints) = if i == goal_index {
                goal_command(task, goal, &pose, track.as_ref())
            } else {
                route_command(&graph, routes[i])
            };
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
        })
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

/// What [`sign_state`] found for one state.
struct Signed {
    /// The usable force signatures, by representative.
    signatures: Vec<Signature>,
    skipped: usize,
    mismatched: usize,
    failed: usize,
    /// The touch pose the state's motions are solved at, and the representative it is of.
    pose: Option<(Pose, u64)>,
    force_s: f64,
    /// The force-QP counts (`force_*`) of this state.
    counts: SolveCounts,
}

/// One state's force signatures: the force QP of each representative that regenerates a touch,
/// and the state's pose — the touch pose of the first representative whose CPU classification
/// is the state, else of the first that touches at all (none when no representative touches).
fn sign_state(
    task: &Task,
    sampler: &CpuSampler,
    input: &StateInput,
    method: ForceMethod,
    scale: Scale,
) -> Signed {
    let t = Instant::now();
    let mut classifier = sampler.classifier();
    let mut out = Signed {
        signatures: Vec::with_capacity(input.representatives.len()),
        skipped: 0,
        mismatched: 0,
        failed: 0,
        pose: None,
        force_s: 0.0,
        counts: SolveCounts::default(),
    };
    let mut fallback_pose = None;
    for &index in &input.representatives {
        let Some((pose, matches, sig)) = signature(
            task,
            sampler,
            &mut classifier,
            &input.state,
            index,
            method,
            scale,
        ) else {
            out.skipped += 1;
            continue;
        };
        if matches {
            out.pose = out.pose.or(Some((pose, index)));
        } else {
            out.mismatched += 1;
            fallback_pose = fallback_pose.or(Some((pose, index)));
        }
        out.counts.count_force(&sig.force);
        if sig.force.status.is_usable() {
            out.signatures.push(sig);
        } else {
            out.failed += 1;
        }
    }
    out.pose = out.pose.or(fallback_pose);
    out.force_s = t.elapsed().as_secs_f64();
    out
}

/// Each state's representative pose, where its `h` vectors are evaluated: the pose
/// [`sign_state`] found, else (no representative touched) the nominal approach's.
fn representative_poses(
    task: &Task,
    sampler: &CpuSampler,
    signed: &[Signed],
) -> Vec<(Pose, PoseSource)> {
    let nominal = nominal_pose(task, sampler);
    signed
        .iter()
        .map(|s| match s.pose {
            Some((p, i)) => (p, PoseSource::Representative(i)),
            None => nominal,
        })
        .collect()
}

/// The transition SOCPs, with each source's wall time (indexed by node): every ordered pair's
/// out of the states other than the goal for graphs of at most
/// `settings.complete_graph_nodes` nodes, else the arcs a shortest route can use ([`layered`]).
fn solve_transitions(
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
fn solve_tracking(
    task: &Task,
    goal: &Goal,
    pose: &Pose,
    scale: Scale,
    margin: f64,
) -> Option<(MotionSolution, MotionConstraints)> {
    goal.track.map(|u| {
        let c = MotionConstraints::tracking(&task.scene, pose, &goal.state, &u);
        (solve_motion(&c, scale, margin), c)
    })
}

/// The graph of the feasible transitions in `solved`: node `i` is state `i`.
fn transition_graph(nodes: usize, goal: usize, solved: Solved) -> TransitionGraph {
    let arcs = solved
        .into_iter()
        .filter(|(_, _, s, _)| s.is_feasible())
        .map(|(from, to, s, constraints)| Arc {
            from: StateId::from_index(from),
            to: StateId::from_index(to),
            margin: s.margin,
            twist: s.twist,
            constraints,
        })
        .collect();
    TransitionGraph {
        nodes,
        goal: StateId::from_index(goal),
        arcs,
    }
}

/// The goal's command and the constraints it satisfies: track when the tracking SOCP is
/// feasible, else hold, whose constraints are the goal's contacts, maintained (for a joint
/// resolution with overlapping states).
fn goal_command(
    task: &Task,
    goal: &Goal,
    pose: &Pose,
    track: Option<&(MotionSolution, MotionConstraints)>,
) -> (Command, Option<MotionConstraints>) {
    match track {
        Some((s, c)) if s.is_feasible() => (
            Command::Track {
                velocity: s.twist.into(),
                margin: s.margin,
            },
            Some(c.clone()),
        ),
        _ => (
            Command::Hold,
            Some(MotionConstraints::holding(&task.scene, pose, &goal.state)),
        ),
    }
}

/// Another state's command and the constraints it satisfies: the first arc of its route to the
/// goal, or unrecoverable without a route.
fn route_command(
    graph: &TransitionGraph,
    route: Option<Route>,
) -> (Command, Option<MotionConstraints>) {
    match route {
        Some(r) => {
            let arc = &graph.arcs[r.arc];
            (
                Command::Transition {
                    next: r.next,
                    velocity: arc.twist.into(),
                    margin: arc.margin,
                },
                Some(arc.constraints.clone()),
            )
        }
        None => (Command::Unrecoverable, None),
    }
}

impl SolveCounts {
    /// Counts one force QP: by solver, and whether it was inaccurate or failed.
    fn count_force(&mut self, force: &ForceSolution) {
        match force.status {
            ForceStatus::Failed(_) => self.force_failed += 1,
            ForceStatus::Inaccurate => self.force_inaccurate += 1,
            ForceStatus::Solved => {}
        }
        match force.solver {
            ForceSolver::Nnls => self.force_nnls += 1,
            ForceSolver::Clarabel => self.force_clarabel += 1,
        }
    }

    /// Adds the force-QP counts of `other`.
    fn add_forces(&mut self, other: &SolveCounts) {
        self.force_nnls += other.force_nnls;
        self.force_clarabel += other.force_clarabel;
        self.force_inaccurate += other.force_inaccurate;
        self.force_failed += other.force_failed;
    }

    /// Counts the motion SOCPs: the transitions and the goal's tracking, those the screen
    /// decided and those that failed.
    fn count_motions(
        &mut self,
        solved: &Solved,
        track: Option<&(MotionSolution, MotionConstraints)>,
    ) {
        self.socps = solved.len() as u64 + u64::from(track.is_some());
        self.socp_screened = solved.iter().filter(|s| s.2.screened).count() as u64;
        self.socp_failed = solved
            .iter()
            .map(|s| &s.2)
            .chain(track.map(|t| &t.0))
            .filter(|s| matches!(s.status, MotionStatus::Failed(_)))
            .count() as u64;
    }
}

impl Synthesis {
    /// The goal state's id (its index in `states`).
    pub fn goal(&self) -> StateId {
        self.graph.goal
    }
}
