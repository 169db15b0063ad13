//! One simulated trial of the task under a controller (docs/design.md §9): each control period the
//! sensed wrench is the settled contact wrench plus sensor noise; in contact the policy (the
//! compliance map, or the nominal baseline) gives the corrective twist, plus force regulation
//! along the nominal approach; the commanded pose advances by the twist and the part settles.

use super::controller::{ControlLaw, Controller};
use super::monitor::{GoalMonitor, GoalTest, GoalView};
use super::physics::{ContactModel, Settled, SimError, StepLimit, Stiffness, settle};
use crate::contact::{Classifier, ContactState, StateId, reduce_contacts};
use crate::math::{Pose, Twist, Vec3, Wrench};
use crate::random::{ball6, words};
use crate::sample::draw_sample;
use crate::task::{GoalCondition, Task};
use nalgebra::{Translation3, UnitQuaternion, Vector6};

/// What a policy answers for a sensed wrench in contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Answer {
    /// Command this motion: a twist, and what the policy expects to sense under it.
    Move(MotionCommand),
    /// The wrench belongs to a state with no feasible path to the goal.
    Unrecoverable,
}

/// A commanded motion in contact: what a [`Policy`] answers (not the nominal approach,
/// [`crate::task::Approach`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionCommand {
    /// `[v; ω]` with `‖S v‖ = 1` (S = diag(1, 1, 1, L, L, L)); zero holds still.
    pub twist: Twist,
    /// The contact wrench `[f; m]` the policy expects in this state at the applied force (a map's
    /// nearest signature); the controller servoes the sensed wrench toward it, scaled to `f_ref`.
    /// `None`: only the push-back along the approach is regulated.
    pub expect: Option<Wrench>,
    /// The state the policy recognised (an id of the policy's own numbering: a map's report id);
    /// `None` when it names none.
    pub state: Option<StateId>,
    /// For a transition, the state it leads to (same numbering); `None` otherwise. The controller
    /// keeps the twist a little longer (`2δ / speed`) when it first recognises this state.
    pub next: Option<StateId>,
}

impl MotionCommand {
    /// A command of `twist` alone (`[v; ω]`, world axes, about the reference point): no expected
    /// wrench, so only the push-back is regulated, and no states.
    pub fn twist(twist: Twist) -> Self {
        MotionCommand {
            twist,
            expect: None,
            state: None,
            next: None,
        }
    }
}

/// What the controller knows each control period besides the sensed wrench: the time and the
/// robot's own (measured) pose of the moving part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Time since the trial began (s).
    pub t: f64,
    /// The moving part's pose: the reference point's position and the rotation, world frame.
    pub pose: Pose,
    /// When the press first brought the push-back along `−d₀` to `0.8 f_ref` (s), and the pose
    /// then: where a search begins.
    pub pressed: Option<(f64, Pose)>,
}

/// The controller's look-up: sensed wrench `[f; m]` (N, N·m, about the reference point, world
/// axes) to an answer; `None` for a wrench it does not know.
pub trait Policy: Sync {
    /// The answer for `sensed` when the part is where `seen` says, or `None` when the policy
    /// does not know it (before tracking the trial then fails with [`Failure::UnknownWrench`]).
    /// Asked only in contact, after the press has brought the push-back along `−d₀` to
    /// `0.8 f_ref` (docs/design.md §9).
    fn answer(&self, sensed: &Wrench, seen: &Observation) -> Option<Answer>;

    /// Whether the first press also waits (up to 8 s) for the sensed moment to settle near zero
    /// before asking: a map's signatures are wrenches under a push with no moment. A search that
    /// needs no signature starts at once.
    fn waits_for_moment(&self) -> bool {
        true
    }

    /// Whether, once the press has first reached `0.8 f_ref`, the policy is asked whatever the
    /// push-back (a search that turns a part wedged in a hole upright must keep turning it while
    /// the walls take some of the push); otherwise a push-back below `0.8 f_ref` only presses.
    fn asked_below_ramp(&self) -> bool {
        false
    }
}

/// The baseline without a map: the nominal motion — `goal.track` once in contact when there is
/// one, else keep approaching — with the same force regulation.
pub struct Nominal {
    /// The twist answered for every wrench: `[u; 0]`, `u` unit (so `‖S v‖ = 1`).
    pub twist: Twist,
}

impl Nominal {
    /// The baseline of `task`: `u = goal.track` when the task has one, else the approach `d₀`
    /// (`motion.direction`).
    pub fn of(task: &Task) -> Self {
        let u = task
            .goal
            .as_ref()
            .and_then(|g| g.track)
            .unwrap_or(task.motion.direction);
        Nominal {
            twist: Vector6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0),
        }
    }
}

impl Policy for Nominal {
    fn answer(&self, _: &Wrench, _: &Observation) -> Option<Answer> {
        Some(Answer::Move(MotionCommand::twist(self.twist)))
    }
}

/// Why a trial failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Failure {
    /// The step limit `⌈sim.time_limit / sim.period⌉` passed with no outcome.
    Timeout,
    /// The sensed force `‖f_s‖` exceeded `sim.max_force` (N), the controller's spring carrying
    /// at least half of it.
    OverForce,
    /// Contact lost while tracking the goal before sliding past the goal face's edge.
    LostContact,
    /// The part slid off the goal face's edge not holding the goal, or first held the goal only
    /// once past the face's edge.
    LeftGoal,
    /// The policy answered [`Answer::Unrecoverable`]: a state with no path to the goal.
    Unrecoverable,
    /// The policy knew no answer for the sensed wrench, and there was no last command to keep
    /// (once tracking, an unknown wrench keeps the last one).
    UnknownWrench,
    /// The contact QP failed, the part was held (no settle without penetration) in ten of
    /// twenty periods, or the sensed force passed `sim.max_force` at a settle that did not
    /// balance the spring (a held part, or a spring carrying less than half the limit).
    Physics,
    /// The time limit passed with the part jammed ([`jammed`]): it had not moved for the last
    /// [`jam_time`] while the contacts pushed back at the regulated force and friction carried
    /// part of it (Whitney's jamming or wedging, docs/design.md §15). Counted apart from
    /// [`Failure::Timeout`], which it would otherwise be.
    Jammed,
}

impl Failure {
    /// Every reason, in the order reports list them.
    pub const ALL: [Failure; 8] = [
        Failure::Timeout,
        Failure::OverForce,
        Failure::LostContact,
        Failure::LeftGoal,
        Failure::Unrecoverable,
        Failure::UnknownWrench,
        Failure::Physics,
        Failure::Jammed,
    ];

    /// The reason's key in `comply-sim/1` (`failures`, `failed_trials`): `timeout`,
    /// `over_force`, `lost_contact`, `left_goal`, `unrecoverable`, `unknown_wrench`, `physics`,
    /// `jammed`.
    pub fn key(&self) -> &'static str {
        match self {
            Failure::Timeout => "timeout",
            Failure::OverForce => "over_force",
            Failure::LostContact => "lost_contact",
            Failure::LeftGoal => "left_goal",
            Failure::Unrecoverable => "unrecoverable",
            Failure::UnknownWrench => "unknown_wrench",
            Failure::Physics => "physics",
            Failure::Jammed => "jammed",
        }
    }
}

/// One control period of a trial, for `--trace`.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// Time (s).
    pub t: f64,
    /// The actual pose's position: the reference point in the world (m).
    pub position: Vec3,
    /// The actual pose's rotation as a rotation vector, axis · angle (rad, world axes).
    pub rotation: Vec3,
    /// The sensed wrench `[f; m]` (N, N·m; world axes, about the reference point): the settled
    /// contact wrench of the previous period plus sensor noise.
    pub sensed: Wrench,
    /// The contact state at the actual pose.
    pub state: ContactState,
    /// The commanded twist `[v; ω]` (m/s, rad/s; servo correction included); zero in a row whose
    /// check ended the trial (every outcome but `physics`, which fails after the command).
    pub command: Twist,
    /// The state the policy recognised this period ([`MotionCommand::state`]: a map's report
    /// id); `None` when it named none (free space, the press, a baseline).
    pub recognised: Option<StateId>,
}

/// What one trial gave ([`run_trial`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialResult {
    /// `Ok(())` on success (docs/design.md §9 `sim.goal`), else why it failed.
    pub outcome: Result<(), Failure>,
    /// When the goal state was first reached (s).
    pub time_to_goal: Option<f64>,
    /// The largest sensed force magnitude (N).
    pub peak_force: f64,
    /// One row per control period when recorded (`record`), else empty.
    pub trace: Vec<TraceRow>,
    /// Control periods spent tracking with the whole part over the goal face.
    pub tracking_periods: u64,
    /// How many of the `tracking_periods` held the goal state.
    pub goal_periods: u64,
}

/// A trial whose part is held (no linearisation settles it without penetrating, [`Settled::held`])
/// in this many of the last [`HELD_WINDOW`] periods ends as [`Failure::Physics`]: the contact
/// model cannot move it. (A part held every other period still creeps, while the commanded pose
/// runs ahead and winds up the spring: a peg that slid down a wall so, held, hit the floor with
/// the wound-up 52 N and failed `over_force`.)
const HELD_PERIODS: u32 = 10;

/// The periods over which [`HELD_PERIODS`] are counted.
const HELD_WINDOW: u32 = 20;

/// Draw numbers of the sensor noise at step k: `SENSOR_DRAWS + 2k` and the next.
const SENSOR_DRAWS: u32 = 16;

/// Runs trial `trial` (its start drawn from the task's uncertainty under `seed`); records a trace
/// when `record` is set.
pub fn run_trial(
    task: &Task,
    policy: &dyn Policy,
    seed: u32,
    trial: u64,
    record: bool,
) -> TrialResult {
    let mut stepper = Stepper::new(task);
    let mut run = Trial::start(task, seed, trial);
    while !stepper.period(&mut run, policy, record) {}
    run.result
}

/// Everything a trial carries from one control period to the next: its pose, its settled
/// contacts, the controller's phase and memory, and what it has measured so far. A trial can be
/// copied at any period and resumed from there under another policy or another sensor-noise
/// stream ([`Trial::resumed`]): the rollouts of docs/design.md §7 do so.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The sensor noise's stream: draws `words(noise.0, noise.1, SENSOR_DRAWS + 2k …)`.
    noise: (u32, u64),
    /// Periods run so far; period k runs at `t = k · sim.period`.
    step: u32,
    commanded: Pose,
    settled: Settled,
    /// The contact state at the actual pose when the last period began ([`ContactState::EMPTY`]
    /// before the first).
    contact: ContactState,
    controller: Controller,
    monitor: GoalMonitor,
    /// Bit k: whether the part was held k periods ago.
    held: u32,
    /// When the part last moved more than δ from where it then was, and that pose: it has
    /// been still since ([`jammed`]).
    still_since: (f64, Pose),
    result: TrialResult,
}

impl Trial {
    /// Trial `trial` of a campaign under `seed`: its start and approach drawn from the task's
    /// uncertainty, its sensor noise from the same stream.
    pub fn start(task: &Task, seed: u32, trial: u64) -> Self {
        let draw = draw_sample(task, seed, trial);
        Trial {
            noise: (seed, trial),
            step: 0,
            commanded: draw.start,
            settled: Settled {
                pose: draw.start,
                displacement: Vector6::zeros(),
                contacts: Vec::new(),
                friction: Vec::new(),
                wrench: Vector6::zeros(),
                penetration: 0.0,
                iterations: 0,
                held: false,
            },
            contact: ContactState::EMPTY,
            controller: Controller::new(draw.direction),
            monitor: GoalMonitor::default(),
            held: 0,
            still_since: (0.0, draw.start),
            result: TrialResult {
                outcome: Err(Failure::Timeout),
                time_to_goal: None,
                peak_force: 0.0,
                trace: Vec::new(),
                tracking_periods: 0,
                goal_periods: 0,
            },
        }
    }

    /// This trial as it stands, to be continued with the sensor noise of stream `noise` (a
    /// `(seed, trial)` pair no campaign uses): same pose, contacts, phase and memory, an empty
    /// trace.
    pub fn resumed(&self, noise: (u32, u64)) -> Self {
        let mut t = self.clone();
        t.noise = noise;
        t.result.trace.clear();
        t
    }

    /// The contact state at the actual pose when the last period began.
    pub fn contact(&self) -> ContactState {
        self.contact
    }

    /// Periods run so far.
    pub fn periods(&self) -> u32 {
        self.step
    }

    /// The actual pose of the moving part (world).
    pub fn pose(&self) -> Pose {
        self.settled.pose
    }

    /// The settled contact wrench on the part `[f; m]` (N, N·m, world axes, about the reference
    /// point), without sensor noise: what the next period senses, plus noise.
    pub fn contact_wrench(&self) -> Wrench {
        self.settled.wrench
    }

    /// The friction forces' total magnitude on the part at the settled pose (N): zero without
    /// friction.
    pub fn friction_force(&self) -> f64 {
        self.settled.friction.iter().map(|f| f.norm()).sum()
    }

    /// What the trial has given so far; its outcome is final once a period reported the end.
    pub fn result(&self) -> &TrialResult {
        &self.result
    }
}

/// What stays fixed over a trial's periods: the task's constants, the controller's gains, and
/// the classifier's scratch space. One per thread; any number of [`Trial`]s of its task may be
/// stepped with it.
pub struct Stepper<'t> {
    task: &'t Task,
    classifier: Classifier<'t>,
    stiffness: Stiffness,
    contact_model: ContactModel,
    law: ControlLaw,
    goal: Option<GoalTest>,
    /// The last period is `steps` (the time limit); `u32::MAX` for a rollout's own horizon.
    steps: u32,
}

impl<'t> Stepper<'t> {
    /// The stepper of `task`, ending trials at `sim.time_limit`.
    pub fn new(task: &'t Task) -> Self {
        let sim = &task.sim;
        let delta = task.contact.tolerance;
        Stepper {
            task,
            classifier: Classifier::new(&task.scene, delta),
            stiffness: Stiffness(Vector6::from_row_slice(&sim.stiffness)),
            contact_model: ContactModel::of(delta, task.contact.friction),
            law: ControlLaw::of(task),
            goal: GoalTest::of(task),
            steps: (sim.time_limit / sim.period).ceil() as u32,
        }
    }

    /// The task its trials run.
    pub fn task(&self) -> &'t Task {
        self.task
    }

    /// The same stepper with no time limit: the caller decides when a trial has run long enough.
    pub fn unlimited(mut self) -> Self {
        self.steps = u32::MAX;
        self
    }

    /// Runs one control period of `run` under `policy` (recording its trace row when `record`):
    /// sense, check the outcome, command, settle. Returns whether the trial has ended (its
    /// outcome is then in [`Trial::result`]); a trial past the time limit has ended in
    /// [`Failure::Timeout`] (or [`Failure::Jammed`]).
    pub fn period(&mut self, run: &mut Trial, policy: &dyn Policy, record: bool) -> bool {
        if run.step > self.steps {
            self.time_up(run);
            return true;
        }
        let task = self.task;
        let sim = &task.sim;
        let delta = task.contact.tolerance;
        let t = run.step as f64 * sim.period;
        let sensed = run.settled.wrench + self.noise(run);
        run.step += 1;
        let force = sensed.fixed_rows::<3>(0).norm();
        run.result.peak_force = run.result.peak_force.max(force);
        let touching = self.classifier.classify(&run.settled.pose);
        let state = reduce_contacts(&task.scene, delta, touching).unwrap_or(ContactState::EMPTY);
        run.contact = state;
        let in_goal = self
            .goal
            .as_ref()
            .is_some_and(|g| g.holds(&task.scene, touching, &run.settled));
        if in_goal && run.result.time_to_goal.is_none() {
            run.result.time_to_goal = Some(t);
        }
        let finish = |outcome, run: &mut Trial| {
            if record {
                let pose = &run.settled.pose;
                let zero = Vector6::zeros();
                run.result
                    .trace
                    .push(row(t, pose, sensed, state, zero, None));
            }
            run.result.outcome = outcome;
            true
        };
        if force > sim.max_force {
            let reason = if run.settled.held || !self.spring_carries(&run.settled, sim.max_force) {
                Failure::Physics
            } else {
                Failure::OverForce
            };
            return finish(Err(reason), run);
        }
        if in_goal && sim.goal == GoalCondition::Insert {
            return finish(Ok(()), run);
        }
        let s = self.law.sensing(t, sensed);
        let pressed = !s.free && self.law.pressed_home(&s);
        let view = GoalView::at(task, &run.settled.pose, in_goal, pressed);
        let tracking = run.monitor.observe(&view);
        run.result.tracking_periods = run.monitor.tracking_periods;
        run.result.goal_periods = run.monitor.goal_periods;
        if s.free && tracking {
            return finish(run.monitor.released(&view), run);
        }
        let pose = run.settled.pose;
        let phase = run.controller.phase(&self.law, &s, &pose, tracking, policy);
        let (mut v, recognised) = match run.controller.command(phase, &self.law, &s, &pose, policy)
        {
            Ok(command) => command,
            Err(failure) => return finish(Err(failure), run),
        };
        if !v.iter().all(|x| x.is_finite()) {
            v = Vector6::zeros();
        }
        if record {
            run.result
                .trace
                .push(row(t, &pose, sensed, state, v, recognised));
        }
        self.advance(run, &v, t)
    }

    /// Whether the spring of the stiffness controller carries at least half of `limit` (N) at
    /// `settled`: its force `‖K_t δp‖`. A settled part's contact wrench balances the spring,
    /// `Σ λᵢ hᵢ = K Δ`, so a sensed force over the limit that the spring does not carry is no
    /// force the part felt but a contact set the settle could not balance — contacts pushing
    /// hard against each other whose normals, evaluated again at the settled pose, no longer
    /// cancel (a round peg wedged at a tray's rim sensed 514 N one period after 8 N, its spring
    /// at a few newtons): a failure of the physics, like a held part's best balance.
    fn spring_carries(&self, settled: &Settled, limit: f64) -> bool {
        let spring = self.stiffness.0.component_mul(&settled.displacement);
        spring.fixed_rows::<3>(0).norm() >= 0.5 * limit
    }

    /// The sensor noise of `run`'s coming period: `[e_f; L e_m]`, `e` drawn in the ball of
    /// radius `uncertainty.force` from draws `SENSOR_DRAWS + 2k` and the next (k the period).
    fn noise(&self, run: &Trial) -> Wrench {
        let (seed, trial) = run.noise;
        let step = run.step;
        let e = ball6(
            words(seed, trial, SENSOR_DRAWS + 2 * step),
            words(seed, trial, SENSOR_DRAWS + 2 * step + 1),
            self.task.uncertainty.force,
        );
        let l = self.task.contact.length_scale;
        Vector6::new(e[0], e[1], e[2], e[3] * l, e[4] * l, e[5] * l)
    }

    /// The end of a trial past the time limit: a timeout, or [`Failure::Jammed`] when the part
    /// has been jammed for the last [`jam_time`].
    fn time_up(&self, run: &mut Trial) {
        let (since, anchor) = run.still_since;
        let t = run.step as f64 * self.task.sim.period;
        if run.result.outcome == Err(Failure::Timeout)
            && t - since >= jam_time(self.task)
            && jammed(
                self.task,
                &anchor,
                &run.settled.pose,
                &run.settled.wrench,
                run.friction_force(),
            )
        {
            run.result.outcome = Err(Failure::Jammed);
        }
    }

    /// Advances `run`'s commanded pose by twist `v` for one period and settles the part within
    /// the step limit (docs/design.md §9); a settle error, or a part held in [`HELD_PERIODS`] of
    /// the last [`HELD_WINDOW`] periods, ends the trial in [`Failure::Physics`]. `t`: the
    /// period's time (s). Returns whether the trial has ended.
    fn advance(&self, run: &mut Trial, v: &Twist, t: f64) -> bool {
        let task = self.task;
        let (delta, l) = (task.contact.tolerance, task.contact.length_scale);
        let period = task.sim.period;
        let before = run.commanded;
        run.commanded = advance(&run.commanded, v, period);
        let limit = StepLimit::of_command(&before, &run.commanded, delta, l);
        let next = settle(
            &task.scene,
            &run.commanded,
            &run.settled.pose,
            &self.stiffness,
            &self.contact_model,
            limit,
        );
        run.held = ((run.held << 1) | u32::from(next.as_ref().is_ok_and(|s| s.held)))
            & ((1 << HELD_WINDOW) - 1);
        let held = run.held;
        match next.and_then(|s| {
            if held.count_ones() >= HELD_PERIODS {
                Err(SimError::NotSettled(s.penetration, s.iterations))
            } else {
                Ok(s)
            }
        }) {
            Ok(s) => {
                let (_, anchor) = run.still_since;
                if moved(&anchor, &s.pose, l) > delta {
                    run.still_since = (t + period, s.pose);
                }
                run.settled = s;
                false
            }
            Err(_) => {
                run.result.outcome = Err(Failure::Physics);
                true
            }
        }
    }
}

/// How far a part moved from `from` to `to` (m): its reference point's displacement plus its
/// rotation's at `length` (the task's L) from it.
fn moved(from: &Pose, to: &Pose, length: f64) -> f64 {
    let d = super::displacement(from, to);
    d.fixed_rows::<3>(0).norm() + d.fixed_rows::<3>(3).norm() * length
}

/// How long a part must stay still to be [`jammed`]: the time a point at L takes to move 2L at
/// `sim.speed`, at least 1 s (the rollouts' horizon, docs/design.md §7).
pub fn jam_time(task: &Task) -> f64 {
    (2.0 * task.contact.length_scale / task.sim.speed).max(1.0)
}

/// Whether a part that went from `from` to `to` (having stayed still for [`jam_time`]) jammed,
/// in Whitney's sense (docs/design.md §15): it moved less than δ, a point at L from its
/// reference point included, while the contact wrench `contact` pushed back at least half the
/// regulated `f_ref` along the approach and friction carried at least a tenth of `f_ref`
/// (`friction`, N, the friction forces' total magnitude). The controller pressed and friction
/// held: without friction a part that does not move is blocked, or stuck, not jammed.
pub fn jammed(task: &Task, from: &Pose, to: &Pose, contact: &Wrench, friction: f64) -> bool {
    let f_ref = task.sim.f_ref;
    let push = -task.motion.direction.dot(&contact.fixed_rows::<3>(0));
    moved(from, to, task.contact.length_scale) < task.contact.tolerance
        && push >= 0.5 * f_ref
        && friction >= 0.1 * f_ref
}

fn row(
    t: f64,
    pose: &Pose,
    sensed: Wrench,
    state: ContactState,
    command: Twist,
    recognised: Option<StateId>,
) -> TraceRow {
    TraceRow {
        t,
        position: pose.translation.vector,
        rotation: pose.rotation.scaled_axis(),
        sensed,
        state,
        command,
        recognised,
    }
}

/// The commanded pose moved by twist `v` for `dt` seconds: `p += v dt`, `R = exp(ω dt) R`.
fn advance(pose: &Pose, v: &Twist, dt: f64) -> Pose {
    let dp = Vec3::new(v[0], v[1], v[2]) * dt;
    let dr = Vec3::new(v[3], v[4], v[5]) * dt;
    Pose::from_parts(
        Translation3::from(pose.translation.vector + dp),
        UnitQuaternion::from_scaled_axis(dr) * pose.rotation,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_force_over_the_limit_that_the_spring_does_not_carry_is_physics() {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        let task = crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/peg_in_hole.toml"
        )))
        .unwrap();
        let mut stepper = Stepper::new(&task);
        let (limit, k) = (task.sim.max_force, task.sim.stiffness[0]);
        // A contact wrench of 1.5 times the limit, with the spring displaced by `dx` (m).
        let mut outcome = |dx: f64| {
            let mut run = Trial::start(&task, 101, 0);
            run.settled.wrench = Vector6::new(1.5 * limit, 0.0, 0.0, 0.0, 0.0, 0.0);
            run.settled.displacement = Vector6::new(dx, 0.0, 0.0, 0.0, 0.0, 0.0);
            assert!(stepper.period(&mut run, &Nominal::of(&task), false));
            run.result.outcome
        };
        assert_eq!(outcome(2.0 / k), Err(Failure::Physics), "a spring at 2 N");
        assert_eq!(outcome(1.5 * limit / k), Err(Failure::OverForce));
    }
}
