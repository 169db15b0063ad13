//! What each state's controller does: the [`Command`] a solved state carries — for the goal,
//! track or hold; for any other state, the first arc of its route to the goal, or nothing when
//! there is no route.

use super::graph::{Route, TransitionGraph};
use super::transition::{MotionConstraints, MotionSolution};
use crate::contact::StateId;
use crate::math::{Pose, Twist};
use crate::task::{Goal, Task};
use serde::{Deserialize, Serialize};

/// What a state's controller does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Move toward state `next` (a report id) with `velocity` (`[v; ω]`, `‖S v‖ = 1`).
    Transition {
        /// The state the first arc of the route leads to (report id).
        next: StateId,
        /// That arc's twist `[v; ω]` (m/s, rad/s; world axes, about the reference point),
        /// normalised to `‖S v‖ = 1`.
        velocity: [f64; 6],
        /// That arc's SOCP margin `t*` (m/s for a unit `‖S v‖`): the smallest rate at which it
        /// opens a contact it loses or closes one it acquires (docs/design.md §7).
        margin: f64,
    },
    /// The goal state, tracking `goal.track` while holding the goal's contacts; `margin` is `uᵀv`.
    Track {
        /// The tracking SOCP's twist `[v; ω]` (m/s, rad/s; world axes, about the reference
        /// point), `‖S v‖ = 1`, maintaining every goal contact.
        velocity: [f64; 6],
        /// `uᵀv` (m/s for a unit `‖S v‖`), `u = goal.track`: the progress along it.
        margin: f64,
    },
    /// The goal state with no tracking direction, or one that cannot be tracked there: hold
    /// still (zero twist).
    Hold,
    /// No feasible path to the goal.
    Unrecoverable,
    /// The action closed-loop rollouts found best (docs/design.md §7): command `velocity` while
    /// in the state. Appended last, so maps written before it still decode.
    Rollout {
        /// Which candidate action: `press`, `slide` or `turn`.
        action: String,
        /// Its twist `[v; ω]` (m/s, rad/s; world axes, about the reference point), `‖S v‖ = 1`;
        /// zero for `press` (the force regulation alone).
        velocity: [f64; 6],
        /// The probability, under the rollouts' model, that the policy reaches the goal from
        /// this state.
        success: f64,
        /// The state the rollouts of this action most often went to (report id), when it is a
        /// sampled state.
        next: Option<StateId>,
    },
}

impl Command {
    /// The commanded twist: zero for `Hold`, none for `Unrecoverable`.
    pub fn velocity(&self) -> Option<Twist> {
        match self {
            Command::Transition { velocity, .. }
            | Command::Track { velocity, .. }
            | Command::Rollout { velocity, .. } => Some(Twist::from(*velocity)),
            Command::Hold => Some(Twist::zeros()),
            Command::Unrecoverable => None,
        }
    }

    /// The SOCP margin (m/s for a unit `‖S v‖`) of `Transition` and `Track`; none for `Hold`
    /// and `Unrecoverable`.
    pub fn margin(&self) -> Option<f64> {
        match self {
            Command::Transition { margin, .. } | Command::Track { margin, .. } => Some(*margin),
            _ => None,
        }
    }

    /// The state a `Transition` leads to (report id); none for the other commands (a
    /// `Rollout`'s most likely next state is only that: the controller does not dwell on it).
    pub fn next(&self) -> Option<StateId> {
        match self {
            Command::Transition { next, .. } => Some(*next),
            _ => None,
        }
    }

    /// `transition`, `track`, `hold`, `unrecoverable` or `rollout`.
    pub fn kind(&self) -> &'static str {
        match self {
            Command::Transition { .. } => "transition",
            Command::Track { .. } => "track",
            Command::Hold => "hold",
            Command::Unrecoverable => "unrecoverable",
            Command::Rollout { .. } => "rollout",
        }
    }
}

/// The goal's command and the constraints it satisfies: track when the tracking SOCP is
/// feasible, else hold, whose constraints are the goal's contacts, maintained (for a joint
/// resolution with overlapping states).
pub(super) fn goal_command(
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
            Some(MotionConstraints::holding(
                &task.scene,
                task.contact.tolerance,
                pose,
                &goal.state,
            )),
        ),
    }
}

/// Another state's command and the constraints it satisfies (`rows` of the route's first arc,
/// `from → next`): the first arc of its route to the goal, or unrecoverable without a route.
pub(super) fn route_command(
    graph: &TransitionGraph,
    route: Option<Route>,
    rows: impl FnOnce(StateId) -> MotionConstraints,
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
                Some(rows(r.next)),
            )
        }
        None => (Command::Unrecoverable, None),
    }
}
