//! Closed-loop rollouts (docs/design.md §7): the transitions a first-order motion plan cannot
//! see — a peg pressed onto a hole's rim and slid toward the hole keeps every contact until it
//! drops in — measured by running the simulator's controller.
//!
//! The model's states are what the controller can tell apart: the state the first-order map
//! identifies from the sensed wrench (the one most like it, [`MapPolicy::identify`]), and of it
//! only the fixed features touched ([`ContactState::fixed_features`]). Planning on the true
//! contact state would choose actions for states the controller cannot see; and contact states
//! tell apart every set of vertices within δ of a face, so a slide along a wall's top passes
//! through a new one every few periods and the model would be too sparse to plan in, while what
//! a motion does depends on which surfaces hold the part.
//!
//! Exploration starts from trials drawn as the sampling run draws its samples (sampling's seed,
//! sample indices `0 … starts − 1`), each pressed until the controller would first consult the
//! map: the *root* states, with the trials at that period as their poses. For each state met,
//! each candidate action runs `per_action` rollouts, each from one of the state's poses (in turn)
//! under its own sensor noise, until the part has been in another state for [`PERSIST`]
//! periods (free space does not count), reaches the goal, fails, or runs past the horizon. A state another rollout ends in gets that trial as one of its poses, and is explored
//! next, the most visited first, until `max_states` have been. The counts are an empirical model
//! `P(s′ | s, a)` for [`crate::solve::value`].
//!
//! Deterministic: every rollout's noise stream is fixed by its place in the exploration, and
//! outcomes are merged in that order whatever the thread count.

use super::policy::MapPolicy;
use super::trial::{Answer, Failure, MotionCommand, Observation, Policy, Stepper, Trial};
use crate::contact::ContactState;
use crate::math::Wrench;
use crate::solve::Scale;
use crate::solve::value::Next;
use crate::task::Task;
use nalgebra::Vector6;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// A rollout ends once the part has been in one new contact state for this many consecutive
/// periods (a state seen for one period is often a flicker at a boundary within δ).
pub const PERSIST: u32 = 2;

/// The sensor-noise streams of rollouts are `(sampling.seed ^ NOISE_SEED, k)`, `k` the rollout's
/// place in the exploration: no campaign's stream (a campaign's seed is its own, its index the
/// trial's).
const NOISE_SEED: u32 = 0x6a09_e667;

/// How much to explore.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RolloutSettings {
    /// Rollouts per state and action (`[build] rollouts`).
    pub per_action: usize,
    /// Trials drawn for the root states.
    pub starts: u64,
    /// The most states explored.
    pub max_states: usize,
    /// A rollout still in its state after this long has failed (s).
    pub horizon: f64,
    /// The longest a start may take to reach its first consultation (s).
    pub press_limit: f64,
}

impl RolloutSettings {
    /// `per_action` rollouts per state and action; `32 per_action` starts (at most 256), at
    /// most `max_states` states (at least 1); a horizon of the time a point at L takes to move
    /// 2L at `sim.speed` (at least 1 s), and the first consultation within the task's time
    /// limit.
    pub fn new(task: &Task, per_action: usize, max_states: usize) -> Self {
        let k = per_action.max(1);
        RolloutSettings {
            per_action: k,
            starts: (32 * k as u64).min(256),
            max_states: max_states.max(1),
            horizon: (2.0 * task.contact.length_scale / task.sim.speed).max(1.0),
            press_limit: task.sim.time_limit,
        }
    }
}

/// A candidate action: what the controller is given every period while in the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action {
    /// What it is: `press`, `slide`, `turn`, or `plan` (the first-order map).
    pub name: &'static str,
    /// The command every period; `None`: the answer of the exploration's first-order policy
    /// (the map of the transition graph), whatever it is.
    pub command: Option<MotionCommand>,
}

/// Where a start or a rollout ended.
#[derive(Clone, Debug)]
enum End {
    Goal,
    Failed(Failure),
    /// No outcome within the horizon (or, for a start, the press limit); `jammed` when the
    /// part ended where it started, at the regulated push-back, friction holding it
    /// ([`super::trial::jammed`]).
    Stuck {
        jammed: bool,
    },
    /// In another state, with the trial at its first period there.
    In(ContactState, Box<Trial>),
}

/// What exploration found.
#[derive(Clone, Debug, Default)]
pub struct Exploration {
    /// The states met (sets of fixed features, [`ContactState::fixed_features`]), in the order
    /// first met (starts' first, by start index).
    pub states: Vec<ContactState>,
    /// Each explored state's actions, as the caller gave them; empty for one not explored.
    pub actions: Vec<Vec<Action>>,
    /// Each explored state's outcomes by action: `(where, rollouts)`, `Next::State(i)` indexing
    /// `states`; stuck and failed rollouts are `Next::Fail`.
    pub outcomes: Vec<Vec<Vec<(Next, u32)>>>,
    /// How the starts ended before their first consultation, with counts.
    pub starts: Vec<(Next, u32)>,
    /// Rollouts run (starts not included).
    pub rollouts: u64,
    /// Failed rollouts by reason (`jammed` or `stuck` for the horizon), starts included.
    pub failures: BTreeMap<&'static str, u64>,
    /// Each explored state's rollouts that jammed, by action (as `outcomes`): no progress over
    /// the horizon at the regulated push-back, friction holding the part. They count as
    /// failures in `outcomes`, so the policy avoids the actions that jam.
    pub jammed: Vec<Vec<u32>>,
    /// Each explored state's mean rollout time by action (as `outcomes`, s): until the part
    /// was in the state it went to, the goal, a failure or the horizon.
    pub seconds: Vec<Vec<f64>>,
    /// The true contact states met where the controller was consulted, in the order first met,
    /// with up to [`OBSERVED_PER_STATE`] of their contact wrenches (scaled `[f; m/L]`, no
    /// sensor noise): the states a map can add to identify what the sampler never reached.
    pub observed: Vec<(ContactState, Vec<Vector6<f64>>)>,
}

/// The most contact wrenches kept per observed state.
pub const OBSERVED_PER_STATE: usize = 16;

/// Adds what one start or rollout saw to `observed` (indexed by `at`).
fn record(
    observed: &mut Vec<(ContactState, Vec<Vector6<f64>>)>,
    at: &mut FxHashMap<ContactState, usize>,
    seen: Seen,
) {
    for (s, w) in seen {
        let i = *at.entry(s).or_insert_with(|| {
            observed.push((s, Vec::new()));
            observed.len() - 1
        });
        if observed[i].1.len() < OBSERVED_PER_STATE {
            observed[i].1.push(w);
        }
    }
}

/// A policy of one command in every contact, answered as a map of rollout commands answers it
/// ([`super::policy::RolloutDrive`]).
struct Fixed {
    command: MotionCommand,
    /// Whether the command is `level`'s (its twist follows the sensed moment).
    level: bool,
    drive: super::policy::RolloutDrive,
}

impl Policy for Fixed {
    fn answer(&self, sensed: &Wrench, seen: &Observation) -> Option<Answer> {
        Some(Answer::Move(MotionCommand {
            twist: self
                .drive
                .twist(self.level, &self.command.twist, sensed, &seen.pose),
            ..self.command
        }))
    }
}

/// A policy that knows nothing: the trial ends the first time it would be consulted.
struct Probe;

/// `inner`, with every wrench it is asked about identified by the first-order map as the
/// controller will identify it: the model state of the last one asked is kept in `seen`.
/// A wrench the map does not know is answered as a map of rollout commands answers it,
/// [`MapPolicy::COMPLY`], and leaves the model state as it was.
struct Observing<'a> {
    map: &'a MapPolicy,
    /// The model state of each report state: its set of fixed features.
    keys: &'a [ContactState],
    inner: &'a dyn Policy,
    seen: Mutex<Option<ContactState>>,
}

impl Observing<'_> {
    fn take(&self) -> Option<ContactState> {
        self.seen.lock().ok().and_then(|mut s| s.take())
    }
}

impl Policy for Observing<'_> {
    /// The rollouts' actions need no no-moment signature: the controller is consulted as soon
    /// as the press reaches the regulated push-back, as a map of rollout commands is
    /// ([`MapPolicy::waits_for_moment`]).
    fn waits_for_moment(&self) -> bool {
        false
    }

    fn answer(&self, sensed: &Wrench, seen: &Observation) -> Option<Answer> {
        let Some(hit) = self.map.identify_at(sensed, &seen.pose) else {
            return Some(Answer::Move(MapPolicy::COMPLY));
        };
        if let Ok(mut s) = self.seen.lock() {
            *s = Some(self.keys[hit.nearest.index()]);
        }
        self.inner.answer(sensed, seen)
    }
}

impl Policy for Probe {
    fn answer(&self, _: &Wrench, _: &Observation) -> Option<Answer> {
        None
    }
}

/// What a rollout saw of the true contact states where the controller was consulted: each
/// state once, with its contact wrench then (scaled `[f; m/L]`).
type Seen = Vec<(ContactState, Vector6<f64>)>;

fn see(seen: &mut Seen, run: &Trial, scale: Scale) {
    let c = run.contact();
    if c != ContactState::EMPTY && !seen.iter().any(|(s, _)| *s == c) {
        seen.push((c, scale.wrench(&run.contact_wrench())));
    }
}

/// Runs one period of `run` under `policy`: `Some(Ok(()))` once it holds the goal, `Some(Err)`
/// when it has ended otherwise, `None` while it goes on.
fn period(
    stepper: &mut Stepper,
    run: &mut Trial,
    policy: &dyn Policy,
) -> Option<Result<(), Failure>> {
    let done = stepper.period(run, policy, false);
    if run.result().time_to_goal.is_some() {
        Some(Ok(()))
    } else if done {
        Some(run.result().outcome)
    } else {
        None
    }
}

/// Start `index`, pressed until its first consultation.
fn start(
    task: &Task,
    stepper: &mut Stepper,
    observe: &Observing,
    index: u64,
    limit: u32,
) -> (End, Seen) {
    let scale = Scale::new(task.contact.length_scale);
    let mut seen = Seen::new();
    let noise = (task.sampling.seed ^ NOISE_SEED, index);
    let mut run = Trial::start(task, task.sampling.seed, index).resumed(noise);
    loop {
        let before = run.clone();
        let end = match period(stepper, &mut run, observe) {
            None if run.periods() > limit => End::Stuck { jammed: false },
            None => continue,
            Some(Ok(())) => End::Goal,
            // The probe ends the trial where the controller would first be consulted.
            Some(Err(Failure::UnknownWrench)) => match observe.take() {
                Some(key) => {
                    see(&mut seen, &run, scale);
                    End::In(key, Box::new(before))
                }
                None => End::Failed(Failure::UnknownWrench),
            },
            Some(Err(f)) => End::Failed(f),
        };
        return (end, seen);
    }
}

/// One rollout of `policy` (observed) from `from` (in model state `s0`) under noise stream
/// `noise`, and the control periods it ran.
fn rollout(
    stepper: &mut Stepper,
    from: &Trial,
    s0: ContactState,
    policy: &Observing,
    noise: (u32, u64),
    horizon: u32,
    scale: Scale,
) -> (End, Seen, u32) {
    let mut run = from.resumed(noise);
    let first = run.periods();
    let mut seen = Seen::new();
    let mut candidate: Option<(ContactState, Trial, u32)> = None;
    loop {
        let before = run.clone();
        let ran = |run: &Trial| run.periods() - first;
        match period(stepper, &mut run, policy) {
            Some(Ok(())) => return (End::Goal, seen, ran(&run)),
            Some(Err(f)) => return (End::Failed(f), seen, ran(&run)),
            None => {}
        }
        let Some(s) = policy.take() else {
            // Not consulted this period (free, or pressing): nothing seen.
            if ran(&run) >= horizon {
                return (stuck(stepper, from, &run), seen, ran(&run));
            }
            continue;
        };
        see(&mut seen, &run, scale);
        if s == s0 {
            candidate = None;
        } else {
            match &mut candidate {
                Some((c, _, n)) if *c == s => *n += 1,
                _ => candidate = Some((s, before, 1)),
            }
            if let Some((c, t, n)) = &candidate
                && *n >= PERSIST
            {
                return (End::In(*c, Box::new(t.clone())), seen, ran(t));
            }
        }
        if ran(&run) >= horizon {
            return (stuck(stepper, from, &run), seen, ran(&run));
        }
    }
}

/// A rollout past its horizon from `from`, now `run`: jammed or merely stuck
/// ([`super::trial::jammed`]).
fn stuck(stepper: &Stepper, from: &Trial, run: &Trial) -> End {
    End::Stuck {
        jammed: super::trial::jammed(
            stepper.task(),
            &from.pose(),
            &run.pose(),
            &run.contact_wrench(),
            run.friction_force(),
        ),
    }
}

/// The states met so far, with what exploring them needs.
struct Met {
    index: FxHashMap<ContactState, usize>,
    /// Each state's poses to roll out from: at most `k`, kept until it is explored.
    poses: Vec<Vec<Trial>>,
    /// How many starts and rollouts ended in each state.
    visits: Vec<u64>,
    explored: Vec<bool>,
    /// Where each true contact state seen is in [`Exploration::observed`].
    observed_at: FxHashMap<ContactState, usize>,
    k: usize,
}

impl Met {
    /// Where `end` leads, meeting its state (with its pose, while it needs poses) if new; what
    /// the trial saw on the way is added to `ex.observed`.
    fn place(&mut self, ex: &mut Exploration, end: End, seen: Seen) -> Next {
        record(&mut ex.observed, &mut self.observed_at, seen);
        match end {
            End::Goal => Next::Goal,
            End::Failed(f) => {
                *ex.failures.entry(f.key()).or_default() += 1;
                Next::Fail
            }
            End::Stuck { jammed } => {
                let key = if jammed { "jammed" } else { "stuck" };
                *ex.failures.entry(key).or_default() += 1;
                Next::Fail
            }
            End::In(s, trial) => {
                let i = *self.index.entry(s).or_insert_with(|| {
                    ex.states.push(s);
                    ex.actions.push(Vec::new());
                    ex.outcomes.push(Vec::new());
                    ex.jammed.push(Vec::new());
                    ex.seconds.push(Vec::new());
                    self.poses.push(Vec::new());
                    self.visits.push(0);
                    self.explored.push(false);
                    ex.states.len() - 1
                });
                self.visits[i] += 1;
                if !self.explored[i] && self.poses[i].len() < self.k {
                    self.poses[i].push(*trial);
                }
                Next::State(i)
            }
        }
    }
}

/// Explores `task` from its starts; `actions` gives a state's candidate actions (called once per
/// explored state, in exploration order); `first_order`, the map of the transition graph,
/// identifies the wrenches and answers for the actions without a command of their own; `keys`
/// gives each of its states' model state.
pub fn explore(
    task: &Task,
    settings: &RolloutSettings,
    actions: &(dyn Fn(&ContactState) -> Vec<Action> + Sync),
    first_order: &MapPolicy,
    keys: &[ContactState],
) -> Exploration {
    fn observing<'a>(
        map: &'a MapPolicy,
        keys: &'a [ContactState],
        inner: &'a dyn Policy,
    ) -> Observing<'a> {
        Observing {
            map,
            keys,
            inner,
            seen: Mutex::new(None),
        }
    }
    let period = task.sim.period;
    let horizon = (settings.horizon / period).ceil().max(1.0) as u32;
    let limit = (settings.press_limit / period).ceil().max(1.0) as u32;
    let k = settings.per_action.max(1);
    let mut ex = Exploration::default();
    let mut met = Met {
        index: FxHashMap::default(),
        poses: Vec::new(),
        visits: Vec::new(),
        explored: Vec::new(),
        observed_at: FxHashMap::default(),
        k,
    };
    let scale = Scale::new(task.contact.length_scale);
    let starts: Vec<(End, Seen)> = (0..settings.starts)
        .into_par_iter()
        .map_init(
            || Stepper::new(task).unlimited(),
            |stepper, i| {
                start(
                    task,
                    stepper,
                    &observing(first_order, keys, &Probe),
                    i,
                    limit,
                )
            },
        )
        .collect();
    let mut start_counts: BTreeMap<Next, u32> = BTreeMap::new();
    for (end, seen) in starts {
        let next = met.place(&mut ex, end, seen);
        *start_counts.entry(next).or_default() += 1;
    }
    ex.starts = start_counts.into_iter().collect();

    let mut done = 0;
    let mut stream = settings.starts;
    loop {
        let mut frontier: Vec<usize> = (0..ex.states.len())
            .filter(|&i| !met.explored[i] && !met.poses[i].is_empty())
            .collect();
        frontier.sort_by(|&a, &b| met.visits[b].cmp(&met.visits[a]).then(a.cmp(&b)));
        frontier.truncate(settings.max_states - done);
        if frontier.is_empty() {
            break;
        }
        let mut jobs = Vec::new();
        for &s in &frontier {
            met.explored[s] = true;
            ex.actions[s] = actions(&ex.states[s]);
            ex.outcomes[s] = vec![Vec::new(); ex.actions[s].len()];
            ex.jammed[s] = vec![0; ex.actions[s].len()];
            ex.seconds[s] = vec![0.0; ex.actions[s].len()];
            for a in 0..ex.actions[s].len() {
                for j in 0..k {
                    jobs.push((s, a, j % met.poses[s].len(), stream));
                    stream += 1;
                }
            }
        }
        done += frontier.len();
        let ends: Vec<(End, Seen, u32)> = jobs
            .par_iter()
            .map_init(
                || Stepper::new(task).unlimited(),
                |stepper, &(s, a, j, noise)| {
                    let fixed;
                    let inner: &dyn Policy = match ex.actions[s][a].command {
                        Some(c) => {
                            fixed = Fixed {
                                command: c,
                                level: ex.actions[s][a].name == super::policy::LEVEL,
                                drive: super::policy::RolloutDrive::of(task),
                            };
                            &fixed
                        }
                        None => first_order,
                    };
                    rollout(
                        stepper,
                        &met.poses[s][j],
                        ex.states[s],
                        &observing(first_order, keys, inner),
                        (task.sampling.seed ^ NOISE_SEED, noise),
                        horizon,
                        scale,
                    )
                },
            )
            .collect();
        ex.rollouts += ends.len() as u64;
        let mut counts: BTreeMap<(usize, usize, Next), u32> = BTreeMap::new();
        for (&(s, a, _, _), (end, seen, ran)) in jobs.iter().zip(ends) {
            if matches!(end, End::Stuck { jammed: true }) {
                ex.jammed[s][a] += 1;
            }
            ex.seconds[s][a] += f64::from(ran) * period / k as f64;
            let next = met.place(&mut ex, end, seen);
            *counts.entry((s, a, next)).or_default() += 1;
        }
        for ((s, a, next), n) in counts {
            ex.outcomes[s][a].push((next, n));
        }
        if done >= settings.max_states {
            break;
        }
    }
    ex
}
