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
}

/// Iterations stop when no value changes by more than this.
const TOLERANCE: f64 = 1e-12;
/// At most this many sweeps (each a pass over every state's actions).
const MAX_SWEEPS: usize = 100_000;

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

/// Value iteration with per-transition discount `discount` in (0, 1] for the choice, then the
/// chosen policy's undiscounted success. Ties go to the lower action index.
pub fn solve(model: &Model, discount: f64) -> Plan {
    let n = model.actions.len();
    let value = iterate(n, |s, v| {
        model.actions[s]
            .iter()
            .map(|a| q(a, v, discount))
            .fold(0.0, f64::max)
    });
    let action: Vec<Option<usize>> = model
        .actions
        .iter()
        .map(|actions| {
            let mut best: Option<(usize, f64)> = None;
            for (k, a) in actions.iter().enumerate() {
                let x = q(a, &value, discount);
                if best.is_none_or(|(_, b)| x > b + 1e-12) {
                    best = Some((k, x));
                }
            }
            best.map(|(k, _)| k)
        })
        .collect();
    let success = iterate(n, |s, v| match action[s] {
        Some(k) => q(&model.actions[s][k], v, 1.0),
        None => 0.0,
    });
    Plan {
        action,
        success,
        value,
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
        };
        let plan = solve(&m, 1.0);
        assert_eq!(plan.action, vec![Some(1)]);
        assert_eq!(plan.success, vec![0.5]);
    }
}
