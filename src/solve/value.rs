//! The policy that maximises the probability of reaching the goal (docs/design.md §7): value
//! iteration over an empirical model, each state's actions a distribution over where one
//! closed-loop rollout of the action went — another state, the goal, or a failure.
//!
//! Actions are chosen by the discounted value (`Q(s, a) = Σ p(s′) v(s′)`, `v(goal) = 1`,
//! `v(failure) = 0`, `v(s′) = γ V(s′)` for a state): the discount breaks the ties between an
//! action that makes progress and one that loops back with no loss, which the undiscounted
//! reach probability values alike. Each state's `success` is then the undiscounted probability
//! that the chosen policy reaches the goal, the least fixed point of its evaluation (a policy that
//! cycles forever reaches nothing).
//!
//! Of the actions whose value ties the best, a state takes the one with the least expected time
//! to the end: each action's mean rollout time plus the expected time of where it goes, under the
//! same choice (a shortest-path iteration over the tied actions). Few rollouts per action make
//! exact ties common — every action of a peg on a hole's floor reached the goal in 4 of 4 — and
//! the lowest index, an arbitrary slide, won them; two such states flickering in closed loop
//! then slid the peg back and forth.

/// Where one rollout of an action ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Next {
    /// In the goal.
    Goal,
    /// A failure, or no progress within the rollout's horizon.
    Fail,
    /// In state `i` of the model.
    State(usize),
}

/// An empirical model: for each state, its actions, each a list of `(where a rollout ended, how
/// many rollouts ended there)`. An action with no rollouts counts as failing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// By state, by action.
    pub actions: Vec<Vec<Vec<(Next, u32)>>>,
    /// By state, by action: the mean time of its rollouts (s), which breaks ties in value; a
    /// missing entry is 0.
    pub seconds: Vec<Vec<f64>>,
}

impl Model {
    /// The mean rollout time of action `a` of state `s` (s; 0 when not given).
    fn seconds(&self, s: usize, a: usize) -> f64 {
        self.seconds
            .get(s)
            .and_then(|t| t.get(a))
            .copied()
            .unwrap_or(0.0)
    }
}

/// The solved model.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Each state's chosen action (an index into its actions); `None` for a state without any.
    pub action: Vec<Option<usize>>,
    /// The probability that the chosen policy reaches the goal from each state, in [0, 1].
    pub success: Vec<f64>,
    /// The discounted value the choice maximised.
    pub value: Vec<f64>,
    /// The expected time from each state until the chosen policy's rollouts end, at the goal
    /// or in a failure (s): what broke ties in value.
    pub time: Vec<f64>,
}

/// Two values closer than this tie.
pub const TIE: f64 = 1e-9;

/// Iterations stop when no value changes by more than this.
const TOLERANCE: f64 = 1e-12;
/// At most this many sweeps (each a pass over every state's actions).
const MAX_SWEEPS: usize = 100_000;

/// The expected time of one action's outcomes (s): `seconds`, its mean rollout time, plus the
/// expected time `t` of the states its rollouts went to.
pub fn expected_time(outcomes: &[(Next, u32)], t: &[f64], seconds: f64) -> f64 {
    let total: u32 = outcomes.iter().map(|(_, n)| n).sum();
    if total == 0 {
        return seconds;
    }
    seconds
        + outcomes
            .iter()
            .map(|&(next, n)| match next {
                Next::State(j) => t[j] * n as f64,
                Next::Goal | Next::Fail => 0.0,
            })
            .sum::<f64>()
            / total as f64
}

/// The expected value of one action's outcomes under the state values `v` (for `Next::State`,
/// scaled by `discount`).
pub fn q(outcomes: &[(Next, u32)], v: &[f64], discount: f64) -> f64 {
    let total: u32 = outcomes.iter().map(|(_, n)| n).sum();
    if total == 0 {
        return 0.0;
    }
    outcomes
        .iter()
        .map(|&(next, n)| {
            let value = match next {
                Next::Goal => 1.0,
                Next::Fail => 0.0,
                Next::State(j) => discount * v[j],
            };
            value * n as f64
        })
        .sum::<f64>()
        / total as f64
}

/// Gauss–Seidel sweeps of `v(s) ← f(s, v)` from `v = 0` until no value moves by more than
/// [`TOLERANCE`]: from below, the least fixed point.
fn iterate(n: usize, mut f: impl FnMut(usize, &[f64]) -> f64) -> Vec<f64> {
    let mut v = vec![0.0; n];
    for _ in 0..MAX_SWEEPS {
        let mut change = 0.0f64;
        for s in 0..n {
            let new = f(s, &v);
            change = change.max((new - v[s]).abs());
            v[s] = new;
        }
        if change <= TOLERANCE {
            break;
        }
    }
    v
}

/// The most sweeps of the time iteration: a cycle among tied actions has no finite expected
/// time, and its times only grow.
const MAX_TIME_SWEEPS: usize = 10_000;

/// The choice among `candidates` `(action, value, expected time)`: the best value, ties in value
/// (within [`TIE`]) to the least expected time (by more than 10⁻¹² s), then the first; the
/// chosen action and its time. The rule of [`solve`], and of every caller that picks among a
/// state's actions by a plan's values and times.
pub fn choose(candidates: impl IntoIterator<Item = (usize, f64, f64)>) -> Option<(usize, f64)> {
    let all: Vec<(usize, f64, f64)> = candidates.into_iter().collect();
    let best = all.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max);
    let mut chosen: Option<(usize, f64)> = None;
    for &(k, x, t) in &all {
        if x >= best - TIE && chosen.is_none_or(|(_, b)| t < b - 1e-12) {
            chosen = Some((k, t));
        }
    }
    chosen
}

/// Value iteration with per-transition discount `discount` in (0, 1] for the choice, ties in
/// value (within [`TIE`]) to the least expected time and then to the lower action index; then
/// the chosen policy's undiscounted success.
pub fn solve(model: &Model, discount: f64) -> Plan {
    let n = model.actions.len();
    let value = iterate(n, |s, v| {
        model.actions[s]
            .iter()
            .map(|a| q(a, v, discount))
            .fold(0.0, f64::max)
    });
    let qs: Vec<Vec<f64>> = (0..n)
        .map(|s| {
            model.actions[s]
                .iter()
                .map(|a| q(a, &value, discount))
                .collect()
        })
        .collect();
    let quickest = |s: usize, t: &[f64]| -> Option<(usize, f64)> {
        choose(qs[s].iter().enumerate().map(|(k, &x)| {
            (
                k,
                x,
                expected_time(&model.actions[s][k], t, model.seconds(s, k)),
            )
        }))
    };
    let mut time = vec![0.0; n];
    for _ in 0..MAX_TIME_SWEEPS {
        let mut change = 0.0f64;
        for s in 0..n {
            let new = quickest(s, &time).map_or(0.0, |(_, x)| x);
            change = change.max((new - time[s]).abs());
            time[s] = new;
        }
        if change <= TOLERANCE {
            break;
        }
    }
    let action: Vec<Option<usize>> = (0..n).map(|s| quickest(s, &time).map(|(k, _)| k)).collect();
    let success = iterate(n, |s, v| match action[s] {
        Some(k) => q(&model.actions[s][k], v, 1.0),
        None => 0.0,
    });
    Plan {
        action,
        success,
        value,
        time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// State 0: a coin flip into the goal (action 0) or a sure move to state 1 (action 1).
    /// State 1: the goal 9 times in 10, else stays (action 0). State 2: a loop that never
    /// leaves (action 0) or the goal 3 times in 10 (action 1).
    fn model() -> Model {
        Model {
            actions: vec![
                vec![
                    vec![(Next::Goal, 5), (Next::Fail, 5)],
                    vec![(Next::State(1), 4)],
                ],
                vec![vec![(Next::Goal, 9), (Next::State(1), 1)]],
                vec![
                    vec![(Next::State(2), 10)],
                    vec![(Next::Goal, 3), (Next::Fail, 7)],
                ],
                vec![],
            ],
            seconds: Vec::new(),
        }
    }

    #[test]
    fn value_iteration_finds_the_known_optimal_policy() {
        let plan = solve(&model(), 0.99);
        assert_eq!(plan.action, vec![Some(1), Some(0), Some(1), None]);
        // State 1 reaches the goal surely (0.9 per try, retried); state 0 through it.
        assert!((plan.success[1] - 1.0).abs() < 1e-9, "{:?}", plan.success);
        assert!((plan.success[0] - 1.0).abs() < 1e-9);
        // The loop is worth nothing: the 0.3 of the other action wins.
        assert!((plan.success[2] - 0.3).abs() < 1e-12);
        assert_eq!(plan.success[3], 0.0);
        // Discounted: V(1) = 0.9 / (1 − 0.1 γ), V(0) = γ V(1).
        let v1 = 0.9 / (1.0 - 0.099);
        assert!((plan.value[1] - v1).abs() < 1e-9);
        assert!((plan.value[0] - 0.99 * v1).abs() < 1e-9);
    }

    #[test]
    fn an_action_without_rollouts_fails() {
        let m = Model {
            actions: vec![vec![vec![], vec![(Next::Goal, 1), (Next::Fail, 1)]]],
            seconds: Vec::new(),
        };
        let plan = solve(&m, 1.0);
        assert_eq!(plan.action, vec![Some(1)]);
        assert_eq!(plan.success, vec![0.5]);
    }

    #[test]
    fn of_actions_that_reach_the_goal_alike_the_quickest_wins() {
        // State 0: three sure actions — straight to the goal in 3 s; to state 1 in 0.5 s, which
        // reaches the goal in 0.4 s more (but a transition later, so worth less); straight to
        // the goal in 1 s. State 1: one action, the goal in 0.4 s. State 2: a sure slow
        // action and a quick coin flip — success comes first.
        let m = Model {
            actions: vec![
                vec![
                    vec![(Next::Goal, 4)],
                    vec![(Next::State(1), 4)],
                    vec![(Next::Goal, 4)],
                ],
                vec![vec![(Next::Goal, 4)]],
                vec![
                    vec![(Next::Goal, 4)],
                    vec![(Next::Goal, 2), (Next::Fail, 2)],
                ],
            ],
            seconds: vec![vec![3.0, 0.5, 1.0], vec![0.4], vec![5.0, 0.1]],
        };
        let plan = solve(&m, 0.99);
        assert_eq!(plan.action, vec![Some(2), Some(0), Some(0)]);
        assert!((plan.time[0] - 1.0).abs() < 1e-12 && (plan.time[2] - 5.0).abs() < 1e-12);
        // Undiscounted, the route through state 1 ties too, and is quicker still.
        let plan = solve(&m, 1.0);
        assert_eq!(plan.action[0], Some(1));
        assert!((plan.time[0] - 0.9).abs() < 1e-12);
        // Without times, the lowest index.
        let plan = solve(
            &Model {
                seconds: Vec::new(),
                ..m
            },
            0.99,
        );
        assert_eq!(plan.action, vec![Some(0), Some(0), Some(0)]);
    }
}
