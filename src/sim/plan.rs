//! Each state's command from closed-loop rollouts (docs/design.md §7): the candidate actions of
//! a state, the exploration ([`super::rollout`]), value iteration over what it found
//! ([`crate::solve::value`]), and the solved states' commands replaced where a rollout action
//! reaches the goal more often than the first-order route.

use super::policy::MapPolicy;
use super::rollout::{Action, Exploration, RolloutSettings, explore};
use super::trial::MotionCommand;
use crate::contact::{ContactState, StateId};
use crate::map::ComplianceMap;
use crate::math::{Twist, Vec3};
use crate::solve::value::{Model, Next, Plan, choose, expected_time, q, solve};
use crate::solve::{Command, Synthesis};
use crate::task::Task;
use nalgebra::Vector6;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

/// The per-transition discount of the choice (docs/design.md §7): of two actions that reach
/// the goal alike, the one with fewer transitions.
pub const DISCOUNT: f64 = 0.99;

/// A state whose best action reaches the goal less often than this stays as the first-order
/// plan left it (unrecoverable when it had no route).
pub const MIN_SUCCESS: f64 = 1e-3;

/// What the rollouts found for one sampled state (the report's `rollouts`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateRollouts {
    /// The probability that the policy reaches the goal from the state, under the model.
    pub success: f64,
    /// The best action of the state's set of fixed features: `press`, `plan` (the first-order
    /// command kept), `slide` or `turn`.
    pub action: String,
    /// Its twist `[v; ω]`, `‖S v‖ = 1` (zero for `press`; for `plan`, the state's first-order
    /// command's).
    pub velocity: [f64; 6],
    /// Where its rollouts most often went: the goal's report id, the most sampled state of the
    /// set of fixed features they went to, or none for a failure or a set no sample reached.
    pub next: Option<StateId>,
    /// The best action's rollouts, and how many reached the goal, failed, or went to another
    /// state.
    pub rollouts: u32,
    /// Of those, the ones that reached the goal.
    pub goal: u32,
    /// Of those, the ones that failed or made no progress within the horizon.
    pub failed: u32,
    /// The actions of the state's set of fixed features that jammed in at least one rollout
    /// (no progress over the horizon at the regulated push-back, docs/design.md §15), which the
    /// policy weighs as failures; empty without friction, as a rule.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub jammed: Vec<JammedAction>,
    /// Whether no rollout met the state's own set of fixed features, and these are the figures
    /// of the explored set that shares the most fixed features with it (`nearest`).
    pub borrowed: bool,
}

/// An action that jammed in a state's rollouts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JammedAction {
    /// Its name (`press`, `plan`, `slide`, `turn`, `level`).
    pub action: String,
    /// Its twist `[v; ω]`, `‖S v‖ = 1` (zero for `press`, `plan` and `level`, whose twists
    /// change with what is sensed).
    pub velocity: [f64; 6],
    /// Its rollouts that jammed.
    pub jammed: u32,
    /// Its rollouts.
    pub rollouts: u32,
}

/// The exploration as a whole (the report's `rollouts`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RolloutSummary {
    /// Rollouts per state and action.
    pub per_action: usize,
    /// Starts drawn (sampling's seed, indices `0 … starts − 1`).
    pub starts: u64,
    /// Rollouts run.
    pub rollouts: u64,
    /// Sets of fixed features met (the model's states).
    pub states: usize,
    /// The most that were to be explored (`build.rollout_states`); 0 in reports written before
    /// it was reported.
    #[serde(default)]
    pub max_states: usize,
    /// Of those, explored.
    pub explored: usize,
    /// Sampled states whose command the rollouts changed.
    pub changed: usize,
    /// States the rollouts met that no sample reached, added to the map ([`Discovered`]).
    pub discovered: usize,
    /// The model's probability that a start reaches the goal under the policy.
    pub predicted_success: f64,
    /// Failed rollouts by reason (`jammed`: no progress within the horizon at the regulated
    /// push-back; `stuck`: no outcome within the horizon otherwise).
    pub failures: BTreeMap<String, u64>,
    /// Wall time (s).
    pub seconds: f64,
}

/// Two unit vectors spanning the plane across the approach `d0` (world): `e1` the world axis
/// least aligned with `d0`, made orthogonal to it, and `e2 = d0 × e1`.
fn across(d0: &Vec3) -> (Vec3, Vec3) {
    let axes = [Vec3::x(), Vec3::y(), Vec3::z()];
    let least = axes
        .iter()
        .min_by(|a, b| a.dot(d0).abs().total_cmp(&b.dot(d0).abs()))
        .copied()
        .unwrap_or_else(Vec3::x);
    let e1 = (least - d0 * least.dot(d0)).normalize();
    (e1, d0.cross(&e1))
}

/// The candidate actions of every state: press; the first-order map's answer (`plan`); slides
/// along the eight directions of the plane across the approach; and turns about its two axes.
/// Every twist has `‖S v‖ = 1`, and expects no signature: the regulation brings the push-back
/// along `−d₀` to `f_ref` and every other force and moment toward zero, so the part complies
/// with what it meets.
fn candidates(task: &Task) -> Vec<Action> {
    let l = task.contact.length_scale;
    let (e1, e2) = across(&task.motion.direction);
    let with = |name, twist: Twist| Action {
        name,
        command: Some(MotionCommand::twist(twist)),
    };
    let mut out = vec![
        with("press", Twist::zeros()),
        Action {
            name: "plan",
            command: None,
        },
    ];
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for (a, b) in [
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 1.0),
        (0.0, -1.0),
        (h, h),
        (h, -h),
        (-h, h),
        (-h, -h),
    ] {
        let v = e1 * a + e2 * b;
        out.push(with("slide", Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0)));
    }
    for axis in [e1, -e1, e2, -e2] {
        let w = axis / l;
        out.push(with("turn", Vector6::new(0.0, 0.0, 0.0, w.x, w.y, w.z)));
    }
    // Turn along the sensed moment across the approach (its twist is the sensor's, each period:
    // `super::policy::Leveling`); the twist written is zero.
    out.push(with(super::policy::LEVEL, Twist::zeros()));
    out
}

/// A contact state the rollouts met where the controller was consulted and no sample reached
/// (a peg at a hole's floor pressed against its wall): the map adds it, with the contact
/// wrenches seen in it (scaled `[f; m/L]`), so that it is identified as itself rather than as the
/// sampled state its wrench is least unlike, and gives it its set's action.
#[derive(Clone, Debug, PartialEq)]
pub struct Discovered {
    /// Its contacts.
    pub state: ContactState,
    /// The contact wrenches seen (at most [`super::rollout::OBSERVED_PER_STATE`]), scaled.
    pub points: Vec<Vector6<f64>>,
    /// Its set of fixed features' best action that has a twist of its own (never `plan`: the
    /// first-order map has no command for it).
    pub command: Command,
}

/// What [`plan_by_rollouts`] gives besides the changed commands.
#[derive(Clone, Debug)]
pub struct Planned {
    /// The exploration as a whole.
    pub summary: RolloutSummary,
    /// Each sampled state's figures, by id; none for a state whose set was not explored and
    /// shares no fixed feature with one that was.
    pub per_state: Vec<Option<StateRollouts>>,
    /// The states the map adds.
    pub discovered: Vec<Discovered>,
}

/// Rounds of exploration: the first identifies wrenches with the map of the transition graph;
/// the second with the map of the first round's commands and discovered states, so that the
/// states no sample reached are planned as what the controller will take them for.
pub const ROUNDS: usize = 2;

/// Builds the map of the commands and discovered states so far.
pub type MapOf<'a, E> = dyn Fn(&Synthesis, &[Discovered]) -> Result<ComplianceMap, E> + 'a;

/// The model state of a map state (report ids first, then the discovered states).
fn keys_of(synthesis: &Synthesis, discovered: &[Discovered]) -> Vec<ContactState> {
    synthesis
        .states
        .iter()
        .map(|s| s.state)
        .chain(discovered.iter().map(|d| d.state))
        .map(|s| s.fixed_features())
        .collect()
}

/// Explores `task` as `settings` say (rollouts per state and action, states) in [`ROUNDS`] rounds, each
/// identifying wrenches with the map `map_of` builds from the commands and discovered states so
/// far (its `plan` action is that map's answer), and gives every sampled state of `synthesis`
/// (not the goal) the best action of its set of fixed features under value iteration, where
/// that action is not `plan` and reaches the goal with probability at least [`MIN_SUCCESS`]; a
/// set the rollouts never met takes the action of the explored set it shares most with
/// (`nearest`). The changed states' constraints are dropped: a rollout command satisfies no
/// first-order rows, so a cell it shares with a state of another command is resolved by the
/// majority.
pub fn plan_by_rollouts<E>(
    task: &Task,
    synthesis: &mut Synthesis,
    settings: &RolloutSettings,
    map_of: &MapOf<'_, E>,
) -> Result<Planned, E> {
    let started = Instant::now();
    let actions = candidates(task);
    let sampled: FxHashMap<ContactState, usize> = synthesis
        .states
        .iter()
        .enumerate()
        .map(|(i, s)| (s.state, i))
        .collect();
    let mut discovered: Vec<Discovered> = Vec::new();
    let mut rollouts = 0;
    let mut last = None;
    for _ in 0..ROUNDS {
        let keys = keys_of(synthesis, &discovered);
        let policy = MapPolicy::new(map_of(synthesis, &discovered)?, task);
        let ex = explore(task, settings, &|_| actions.clone(), &policy, &keys);
        rollouts += ex.rollouts;
        let plan = solve(
            &Model {
                actions: ex.outcomes.clone(),
                seconds: ex.seconds.clone(),
            },
            DISCOUNT,
        );
        let chosen = Chosen::new(&ex, &plan, synthesis);
        // New states, and more wrenches for those met before.
        for (state, points) in &ex.observed {
            if sampled.contains_key(state) {
                continue;
            }
            match discovered.iter_mut().find(|d| d.state == *state) {
                Some(d) => {
                    for p in points {
                        if d.points.len() < super::rollout::OBSERVED_PER_STATE {
                            d.points.push(*p);
                        }
                    }
                }
                None => discovered.push(Discovered {
                    state: *state,
                    points: points.clone(),
                    command: Command::Unrecoverable,
                }),
            }
        }
        for d in &mut discovered {
            if let Some((j, _)) = chosen.set_of(&d.state.fixed_features()) {
                if let Some(a) = chosen.best_with_twist(j) {
                    d.command = chosen.command(j, a);
                }
            }
        }
        let mut per_state = vec![None; synthesis.states.len()];
        for (i, solved) in synthesis.states.iter_mut().enumerate() {
            if solved.goal {
                continue;
            }
            let Some((j, borrowed)) = chosen.set_of(&solved.state.fixed_features()) else {
                continue;
            };
            let Some(a) = plan.action[j] else { continue };
            let action = &ex.actions[j][a];
            let outcomes = &ex.outcomes[j][a];
            let count = |f: &dyn Fn(Next) -> bool| -> u32 {
                outcomes.iter().filter(|(n, _)| f(*n)).map(|(_, c)| c).sum()
            };
            let success = plan.success[j];
            let velocity: [f64; 6] = match action.command {
                Some(c) => c.twist.into(),
                None => solved.command.velocity().map_or([0.0; 6], Into::into),
            };
            per_state[i] = Some(StateRollouts {
                success,
                action: action.name.to_string(),
                velocity,
                next: chosen.likely(j, a),
                rollouts: count(&|_| true),
                goal: count(&|n| n == Next::Goal),
                failed: count(&|n| n == Next::Fail),
                jammed: jammed_actions(&ex, j),
                borrowed,
            });
            if success >= MIN_SUCCESS && action.command.is_some() {
                solved.command = chosen.command(j, a);
                solved.constraints = None;
            }
        }
        drop(chosen);
        last = Some((ex, plan, per_state));
    }
    #[allow(clippy::expect_used, reason = "ROUNDS > 0: the loop ran at least once")]
    let (ex, plan, per_state) = last.expect("at least one round");
    let total: u32 = ex.starts.iter().map(|(_, n)| n).sum();
    let reached: f64 = ex
        .starts
        .iter()
        .map(|&(next, n)| {
            n as f64
                * match next {
                    Next::Goal => 1.0,
                    Next::Fail => 0.0,
                    Next::State(j) => plan.success[j],
                }
        })
        .sum();
    let summary = RolloutSummary {
        per_action: settings.per_action,
        starts: settings.starts,
        rollouts,
        states: ex.states.len(),
        max_states: settings.max_states,
        explored: explored(&ex),
        changed: synthesis
            .states
            .iter()
            .filter(|s| matches!(s.command, Command::Rollout { .. }))
            .count(),
        discovered: discovered.len(),
        predicted_success: if total > 0 {
            reached / total as f64
        } else {
            0.0
        },
        failures: ex
            .failures
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
        seconds: started.elapsed().as_secs_f64(),
    };
    Ok(Planned {
        summary,
        per_state,
        discovered,
    })
}

/// The actions of explored set `j` that jammed in some rollout, in the order tried.
fn jammed_actions(ex: &Exploration, j: usize) -> Vec<JammedAction> {
    let Some(jams) = ex.jammed.get(j) else {
        return Vec::new();
    };
    jams.iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(a, n)| JammedAction {
            action: ex.actions[j][a].name.to_string(),
            velocity: ex.actions[j][a]
                .command
                .map_or([0.0; 6], |c| c.twist.into()),
            jammed: *n,
            rollouts: ex.outcomes[j][a].iter().map(|(_, c)| c).sum(),
        })
        .collect()
}

/// One round's choices, looked up by set of fixed features.
struct Chosen<'a> {
    ex: &'a Exploration,
    plan: &'a Plan,
    index: FxHashMap<ContactState, usize>,
    /// Explored sets whose best action reaches the goal at least [`MIN_SUCCESS`].
    useful: Vec<usize>,
    /// Each explored set's most sampled state (its report id), which `next` names.
    named: FxHashMap<usize, StateId>,
    goal: StateId,
}

impl<'a> Chosen<'a> {
    fn new(ex: &'a Exploration, plan: &'a Plan, synthesis: &Synthesis) -> Self {
        let index: FxHashMap<ContactState, usize> =
            ex.states.iter().enumerate().map(|(j, s)| (*s, j)).collect();
        let mut most: FxHashMap<usize, (u64, StateId)> = FxHashMap::default();
        for s in &synthesis.states {
            if let Some(&j) = index.get(&s.state.fixed_features()) {
                let e = most.entry(j).or_insert((s.count, s.id));
                if s.count > e.0 {
                    *e = (s.count, s.id);
                }
            }
        }
        Chosen {
            ex,
            plan,
            useful: (0..ex.states.len())
                .filter(|&j| plan.action[j].is_some() && plan.success[j] >= MIN_SUCCESS)
                .collect(),
            index,
            named: most.into_iter().map(|(j, (_, id))| (j, id)).collect(),
            goal: synthesis.goal(),
        }
    }

    /// The explored set of `features`, or else the [`nearest`] useful one (then `true`).
    fn set_of(&self, features: &ContactState) -> Option<(usize, bool)> {
        match self.index.get(features) {
            Some(&j) if self.plan.action[j].is_some() => Some((j, false)),
            _ => nearest(features, &self.ex.states, &self.useful, &self.plan.success)
                .map(|j| (j, true)),
        }
    }

    /// Set `j`'s best action with a twist of its own (not `plan`), by the discounted value and
    /// the expected time, as [`solve`] chooses ([`choose`]).
    fn best_with_twist(&self, j: usize) -> Option<usize> {
        let candidates = self.ex.actions[j]
            .iter()
            .enumerate()
            .filter(|(_, action)| action.command.is_some())
            .map(|(a, _)| {
                let outcomes = &self.ex.outcomes[j][a];
                let x = q(outcomes, &self.plan.value, DISCOUNT);
                (
                    a,
                    x,
                    expected_time(outcomes, &self.plan.time, self.ex.seconds[j][a]),
                )
            });
        choose(candidates).map(|(a, _)| a)
    }

    /// Where the most rollouts of action `a` of set `j` went, as a report id: the goal, or the
    /// most sampled state of the set they went to; none for a failure or an unsampled set.
    fn likely(&self, j: usize, a: usize) -> Option<StateId> {
        self.ex.outcomes[j][a]
            .iter()
            .max_by(|x, y| x.1.cmp(&y.1).then(y.0.cmp(&x.0)))
            .and_then(|&(n, _)| match n {
                Next::Goal => Some(self.goal),
                Next::Fail => None,
                Next::State(k) => self.named.get(&k).copied(),
            })
    }

    /// The command of action `a` of set `j` (an action with a twist of its own).
    fn command(&self, j: usize, a: usize) -> Command {
        let action = &self.ex.actions[j][a];
        Command::Rollout {
            action: action.name.to_string(),
            velocity: action.command.map_or([0.0; 6], |c| c.twist.into()),
            success: self.plan.success[j],
            next: self.likely(j, a),
        }
    }
}

/// Of the explored sets `useful`, the one sharing the largest fraction of fixed features with
/// `features` (Jaccard index; ties to the higher success, then the first met); none when no
/// set shares any. A contact state the rollouts never met — the map may identify it by its
/// wrench — takes that set's action: most often it adds a coincident face (a wall's bottom
/// resting on the floor) or drops one to the one the part rests on.
pub fn nearest(
    features: &ContactState,
    states: &[ContactState],
    useful: &[usize],
    success: &[f64],
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for &j in useful {
        let shared = features.ids().filter(|&id| states[j].contains(id)).count();
        if shared == 0 {
            continue;
        }
        let union = features.len() + states[j].len() - shared;
        let score = shared as f64 / union as f64;
        let better = match best {
            None => true,
            Some((b, s)) => score > s + 1e-12 || (score > s - 1e-12 && success[j] > success[b]),
        };
        if better {
            best = Some((j, score));
        }
    }
    best.map(|(j, _)| j)
}

fn explored(ex: &Exploration) -> usize {
    ex.actions.iter().filter(|a| !a.is_empty()).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactId, ContactKind};

    fn features(fs: &[usize]) -> ContactState {
        ContactState::from_ids(
            fs.iter()
                .map(|&f| ContactId::new(ContactKind::FixedFaceMovingVertex, 0, f, 0)),
        )
        .unwrap()
    }

    #[test]
    fn an_unexplored_set_takes_the_action_of_the_one_it_shares_most_with() {
        let states = [features(&[1]), features(&[1, 2, 3]), features(&[4])];
        let success = [0.9, 0.5, 1.0];
        let all = [0, 1, 2];
        // {1, 2}: Jaccard 1/2 with {1}, 2/3 with {1, 2, 3}.
        assert_eq!(
            nearest(&features(&[1, 2]), &states, &all, &success),
            Some(1)
        );
        // {1, 5}: 1/2 with {1}, 1/4 with {1, 2, 3}.
        assert_eq!(
            nearest(&features(&[1, 5]), &states, &all, &success),
            Some(0)
        );
        // Nothing shared: none.
        assert_eq!(nearest(&features(&[6]), &states, &all, &success), None);
        // Only the useful sets count.
        assert_eq!(
            nearest(&features(&[1, 2]), &states, &[0, 2], &success),
            Some(0)
        );
    }

    #[test]
    fn the_plane_across_the_approach_is_orthonormal() {
        for d in [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (e1, e2) = across(&d);
            assert!(e1.dot(&d).abs() < 1e-12 && e2.dot(&d).abs() < 1e-12);
            assert!((e1.norm() - 1.0).abs() < 1e-12 && (e2.norm() - 1.0).abs() < 1e-12);
            assert!(e1.dot(&e2).abs() < 1e-12);
        }
    }
}
