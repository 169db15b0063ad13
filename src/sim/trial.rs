//! One simulated trial of the task under a controller (docs/design.md §9): each control period the
//! sensed wrench is the settled contact wrench plus sensor noise; in contact the policy (the
//! compliance map, or the nominal baseline) gives the corrective twist, plus force regulation
//! along the nominal approach; the commanded pose advances by the twist and the part settles.

use super::physics::{ContactModel, Settled, SimError, StepLimit, Stiffness, settle};
use crate::contact::{
    Classifier, Contact, ContactId, ContactKind, ContactState, StateId, part_of, reduce_contacts,
};
use crate::geometry::{Scene, Side};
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

/// Wrench regulation: a twist correction `−G (w_target − w_sensed)` with `G = k_f` (m/s per N) on
/// the force and `k_f k_t / k_r,i` (rad/s per N·m) on each moment axis, `k_t` the mean
/// translational stiffness, so that every axis converges at the rate the force does
/// (`k_f k_t` per second). Signs (docs/design.md §2): pressing into a contact (moving the commanded
/// pose against the contact force on the part) raises that force.
#[derive(Clone, Copy, Debug)]
struct Servo {
    gain: Vector6<f64>,
}

impl Servo {
    fn new(k_f: f64, stiffness: &[f64; 6]) -> Self {
        let kt = (stiffness[0] + stiffness[1] + stiffness[2]) / 3.0;
        let gain = Vector6::from_fn(|i, _| {
            if i < 3 {
                k_f
            } else if stiffness[i] > 0.0 {
                k_f * kt / stiffness[i]
            } else {
                0.0
            }
        });
        Servo { gain }
    }

    fn toward(&self, target: &Wrench, sensed: &Wrench) -> Twist {
        -(target - sensed).component_mul(&self.gain)
    }
}

/// `w` scaled so that its push-back along `−d₀` is `f_ref`; `None` when it has none to scale.
fn at_push_back(w: &Wrench, d0: &Vec3, f_ref: f64) -> Option<Wrench> {
    let f_n = -d0.dot(&w.fixed_rows::<3>(0));
    (f_n > 1e-9).then(|| w * (f_ref / f_n))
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
    /// The sensed force `‖f_s‖` exceeded `sim.max_force` (N).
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
    /// twenty periods, or a held part's wrench passed `sim.max_force`.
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

/// In contact, the map is consulted once the push-back along the approach reaches this fraction
/// of `f_ref`; below it the controller only presses (force regulation).
const RAMP: f64 = 0.8;

/// The longest the first press waits at the regulated push-back for the moment to settle (s).
const PRESS_SETTLE: f64 = 8.0;

/// A contact carries load when its force exceeds this fraction of `f_ref`: far below what the
/// sensor can resolve, far above the QP's inactive multipliers.
const LOADED: f64 = 1e-2;

/// The goal test of a task's trials (docs/design.md §4, §9): what it needs of the task, fixed
/// over a trial.
#[derive(Clone, Debug)]
struct GoalTest {
    state: ContactState,
    /// A contact carries load above this (N): [`LOADED`] `f_ref`.
    loaded: f64,
    /// [`goal_planes`].
    planes: Vec<(usize, Vec3, f64)>,
    /// δ (m).
    delta: f64,
    /// `sim.goal = "insert"`.
    insert: bool,
}

impl GoalTest {
    /// `task`'s goal test; none for a task without a goal.
    fn of(task: &Task) -> Option<Self> {
        let goal = task.goal.as_ref()?;
        Some(GoalTest {
            state: goal.state,
            loaded: LOADED * task.sim.f_ref,
            planes: goal_planes(task),
            delta: task.contact.tolerance,
            insert: task.sim.goal == GoalCondition::Insert,
        })
    }

    /// Whether the settled part holds the goal: the touching state has every goal contact, or a
    /// larger one on the same fixed feature (the peg's face flat where the goal is one of its edges:
    /// `implies`), and no other contact carries load — on the goal's own fixed features only, when
    /// `insert` (a goal reached once, `sim.goal = "insert"`): a peg seated on a hole's floor is
    /// inserted whether or not a wall also pushes on its side, and the strict test failed 3 of 200
    /// peg_in_hole trials whose peg sat flat on the floor, pressed into a corner by 1 N, for 15 s.
    /// A tracking goal is held only with no other load: it must be slid along, and a side load is a
    /// wall in the way. A face contact is the face within δ at three or more corners, as in the
    /// states the samples give. In a frictionless quasi-static contact a feature within δ that carries
    /// no force is not in contact as far as forces (and the sensor) go: the peg of the block-tracking
    /// task resting on its edge `-x-z`, its far vertices 0.1 mm above the block, is in the line
    /// contact the goal names, although those vertices are within δ of the block.
    ///
    /// A loaded contact with *another piece* on the plane of a goal face, pushing along its normal,
    /// belongs to the same face contact (`planes`, [`goal_planes`]): a fixed part of pieces has seams
    /// there — the walls' bottom edges and corners resting on a hole's floor touch a peg seated on
    /// that floor, and the QP shares the load among every coincident support. (The goal face's own
    /// piece is not excused: another vertex loaded on it is another state, a flat peg where the goal
    /// is its edge.)
    fn holds(&self, scene: &Scene, touching: &[Contact], settled: &Settled) -> bool {
        let goal = &self.state;
        let elsewhere = |c: &Contact| {
            self.insert
                && !goal.ids().any(|g| {
                    g.piece() == c.id.piece()
                        && g.kind() == c.id.kind()
                        && g.fixed_feature() == c.id.fixed_feature()
                })
        };
        let on_goal_plane = |c: &Contact| {
            self.planes.iter().any(|(piece, n, offset)| {
                c.id.piece() != *piece
                    && c.normal.dot(n) > 1.0 - 1e-9
                    && (n.dot(&c.point.coords) - offset).abs() <= self.delta
            })
        };
        let Some(state) = reduce_contacts(scene, self.delta, touching) else {
            return false;
        };
        goal.ids()
            .all(|g| state.ids().any(|t| implies(scene, t, g)))
            && settled.contacts.iter().all(|(c, f)| {
                *f <= self.loaded
                    || goal.ids().any(|g| part_of(scene, c.id, g))
                    || on_goal_plane(c)
                    || elsewhere(c)
            })
    }
}

/// Whether principal contact `t` holds principal contact `g`: the same, or on the same fixed
/// feature of the same piece with `t`'s moving feature containing `g`'s (a face its edges and
/// corners, an edge its ends), or likewise with the fixed and moving sides swapped.
fn implies(scene: &Scene, t: ContactId, g: ContactId) -> bool {
    if t == g {
        return true;
    }
    if t.kind() != g.kind() || t.piece() != g.piece() {
        return false;
    }
    let within = |small: Vec<usize>, large: Vec<usize>| small.iter().all(|v| large.contains(v));
    match t.kind() {
        ContactKind::FixedFaceMovingVertex => {
            let shape = &scene.moving.shape;
            t.fixed_feature() == g.fixed_feature()
                && within(
                    shape.feature_vertices(g.moving_feature()),
                    shape.feature_vertices(t.moving_feature()),
                )
        }
        ContactKind::MovingFaceFixedVertex => {
            let world = &scene.pieces[t.piece()].world;
            t.moving_feature() == g.moving_feature()
                && within(
                    world.feature_vertices(g.fixed_feature()),
                    world.feature_vertices(t.fixed_feature()),
                )
        }
        ContactKind::Lifted => {
            let (shape, world) = (&scene.moving.shape, &scene.pieces[t.piece()].world);
            (t.fixed_feature() == g.fixed_feature()
                && within(
                    shape.feature_vertices(g.moving_feature()),
                    shape.feature_vertices(t.moving_feature()),
                ))
                || (t.moving_feature() == g.moving_feature()
                    && within(
                        world.feature_vertices(g.fixed_feature()),
                        world.feature_vertices(t.fixed_feature()),
                    ))
        }
        ContactKind::EdgeEdge => false,
    }
}

/// The pieces and planes `(piece, n, offset)` (`n·x = offset`, world) of the fixed faces in the
/// goal's face–vertex contacts.
fn goal_planes(task: &Task) -> Vec<(usize, Vec3, f64)> {
    let Some(goal) = &task.goal else {
        return Vec::new();
    };
    goal.ids()
        .filter(|id| id.kind() == ContactKind::FixedFaceMovingVertex)
        .map(|id| {
            let face =
                &task.scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
            (id.piece(), face.normal, face.offset)
        })
        .collect()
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
    /// The approach drawn for this trial (unit, world): the free-space motion.
    approach: Vec3,
    /// Periods run so far; period k runs at `t = k · sim.period`.
    step: u32,
    commanded: Pose,
    settled: Settled,
    /// The contact state at the actual pose when the last period began ([`ContactState::EMPTY`]
    /// before the first).
    contact: ContactState,
    tracking: bool,
    was_tracking: bool,
    never_tracked: bool,
    held_at_edge: bool,
    last: Option<MotionCommand>,
    dwell: Option<(MotionCommand, f64)>,
    arrived: Option<StateId>,
    pressed: Option<(f64, Pose)>,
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
            approach: draw.direction,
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
            tracking: false,
            was_tracking: false,
            never_tracked: false,
            held_at_edge: false,
            last: None,
            dwell: None,
            arrived: None,
            pressed: None,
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
    servo: Servo,
    goal: Option<GoalTest>,
    /// Without a signature to expect, the regulation's target is the applied force of
    /// docs/design.md §6: a push of f_ref along d₀ with no moment, the contact wrench balancing
    /// it `[−f_ref d₀; 0]`.
    push: Wrench,
    /// The last period is `steps` (the time limit); `u32::MAX` for a rollout's own horizon.
    steps: u32,
    /// Long enough for a point at L from the reference point to move 2δ under a unit twist.
    dwell_time: f64,
}

impl<'t> Stepper<'t> {
    /// The stepper of `task`, ending trials at `sim.time_limit`.
    pub fn new(task: &'t Task) -> Self {
        let sim = &task.sim;
        let delta = task.contact.tolerance;
        let d0 = task.motion.direction;
        Stepper {
            task,
            classifier: Classifier::new(&task.scene, delta),
            stiffness: Stiffness(Vector6::from_row_slice(&sim.stiffness)),
            contact_model: ContactModel::of(delta, task.contact.friction),
            servo: Servo::new(sim.k_f, &sim.stiffness),
            goal: GoalTest::of(task),
            push: Vector6::new(
                -sim.f_ref * d0.x,
                -sim.f_ref * d0.y,
                -sim.f_ref * d0.z,
                0.0,
                0.0,
                0.0,
            ),
            steps: (sim.time_limit / sim.period).ceil() as u32,
            dwell_time: 2.0 * delta / sim.speed,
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
    /// [`Failure::Timeout`].
    pub fn period(&mut self, run: &mut Trial, policy: &dyn Policy, record: bool) -> bool {
        if run.step > self.steps {
            let (since, _) = run.still_since;
            let t = run.step as f64 * self.task.sim.period;
            if run.result.outcome == Err(Failure::Timeout)
                && t - since >= jam_time(self.task)
                && jammed(
                    self.task,
                    &run.still_since.1,
                    &run.settled.pose,
                    &run.settled.wrench,
                    run.friction_force(),
                )
            {
                run.result.outcome = Err(Failure::Jammed);
            }
            return true;
        }
        let task = self.task;
        let sim = &task.sim;
        let delta = task.contact.tolerance;
        let d0 = task.motion.direction;
        let l = task.contact.length_scale;
        let t = run.step as f64 * sim.period;
        let (seed, trial) = run.noise;
        let step = run.step;
        run.step += 1;
        let e = ball6(
            words(seed, trial, SENSOR_DRAWS + 2 * step),
            words(seed, trial, SENSOR_DRAWS + 2 * step + 1),
            task.uncertainty.force,
        );
        let noise = Vector6::new(e[0], e[1], e[2], e[3] * l, e[4] * l, e[5] * l);
        let sensed = run.settled.wrench + noise;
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
        let finish = |outcome, trace_command: Twist, run: &mut Trial| {
            if record {
                run.result.trace.push(row(
                    t,
                    &run.settled.pose,
                    sensed,
                    state,
                    trace_command,
                    None,
                ));
            }
            run.result.outcome = outcome;
            true
        };
        if force > sim.max_force {
            // A held part's wrench is the best balance of a spring the contact model could not
            // settle, not a force the part felt: that is a failure of the physics.
            let reason = if run.settled.held {
                Failure::Physics
            } else {
                Failure::OverForce
            };
            return finish(Err(reason), Vector6::zeros(), run);
        }
        if in_goal && sim.goal == GoalCondition::Insert {
            return finish(Ok(()), Vector6::zeros(), run);
        }
        let scaled = Vector6::new(
            sensed[0],
            sensed[1],
            sensed[2],
            sensed[3] / l,
            sensed[4] / l,
            sensed[5] / l,
        );
        let free = scaled.norm() <= task.uncertainty.force.max(1e-12);
        // f_n: the push-back along −d₀, which the regulation brings to f_ref.
        let f_n = -d0.dot(&sensed.fixed_rows::<3>(0));
        // Tracking starts once the goal state is held at the regulated force (a first touch of
        // the goal's features, before the force has built up, does not count).
        run.tracking |= in_goal && !free && f_n >= RAMP * sim.f_ref;
        let tracking = run.tracking;
        // Tracking is along the goal face: it must begin while the whole part is over the face,
        // and the part must hold the goal the last period all the goal's vertices are over it,
        // at least δ from its edges (past that it may tip as it slides off). In between the
        // controller may lose and regain the goal; the periods it holds it are counted.
        let over_face = wholly_over_goal_faces(task, &run.settled.pose);
        if tracking && !run.was_tracking && !over_face {
            run.never_tracked = true;
        }
        run.was_tracking = tracking;
        if tracking && over_face {
            run.result.tracking_periods += 1;
            run.result.goal_periods += u64::from(in_goal);
        }
        let (over, vertices) = goal_vertices_over(task, &run.settled.pose, 0.0);
        // Within δ of the face's edge a goal vertex also touches the side below it.
        let (inside, _) = goal_vertices_over(task, &run.settled.pose, -delta);
        if tracking && inside == vertices {
            run.held_at_edge = in_goal;
        }
        let mut recognised = None;
        let mut v = if free {
            if tracking {
                // A goal of edge contacts only has no face to slide off: losing contact after
                // holding it ends the task.
                let slid_off = vertices == 0 || (over == 0 && run.held_at_edge);
                let outcome =
                    if run.never_tracked || (vertices > 0 && over == 0 && !run.held_at_edge) {
                        Err(Failure::LeftGoal)
                    } else if slid_off {
                        Ok(())
                    } else {
                        Err(Failure::LostContact)
                    };
                return finish(outcome, Vector6::zeros(), run);
            }
            let a = run.approach;
            Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0) * sim.speed
        } else {
            // The map's signatures are contact wrenches under a push with no moment
            // (docs/design.md §6): before the goal is held, the map is consulted once the press
            // has brought the push-back near f_ref and the moment near zero (within twice the
            // sensor ball), or after PRESS_SETTLE seconds at that push-back where the moment
            // cannot be zeroed (a peg straddling a hole's rim).
            if f_n >= RAMP * sim.f_ref && run.pressed.is_none() {
                run.pressed = Some((t, run.settled.pose));
            }
            let unsettled = !tracking
                && policy.waits_for_moment()
                && (sensed.fixed_rows::<3>(3) / l).norm() > 2.0 * task.uncertainty.force
                && run.last.is_none()
                && run.pressed.is_none_or(|(t0, _)| t - t0 < PRESS_SETTLE);
            let low = (f_n < RAMP * sim.f_ref
                && !(run.pressed.is_some() && policy.asked_below_ramp()))
                || unsettled;
            let answer = if low && tracking {
                // Sliding off the goal's face: keep tracking until contact is lost.
                run.last.map(Answer::Move)
            } else if low {
                // Until the regulation has brought the push-back near f_ref, only press.
                Some(Answer::Move(MotionCommand::twist(Vector6::zeros())))
            } else {
                let seen = Observation {
                    t,
                    pose: run.settled.pose,
                    pressed: run.pressed,
                };
                let asked = policy.answer(&sensed, &seen);
                // Sliding off the goal face passes through contacts no approach ever makes (the
                // goal's edge over the block's edge): once the goal has been held, a wrench the
                // map does not know keeps the last command.
                let asked = match asked {
                    None if tracking => run.last.map(Answer::Move),
                    other => other,
                };
                if let Some(Answer::Move(m)) = asked {
                    // A transition is recognised as done when the wrench says the part is in
                    // the next state, which is at the boundary of the contacts it loses: keep
                    // its twist a little longer, until the part has cleared them by about δ.
                    // Once per state arrived at: the wrench of a part at that boundary can
                    // flicker between the two states' regions.
                    if let Some(p) = run.last
                        && p.next.is_some()
                        && p.next == m.state
                        && run.arrived != m.state
                    {
                        run.dwell = Some((p, t + self.dwell_time));
                        run.arrived = m.state;
                    }
                    run.last = Some(m);
                }
                match (asked, run.dwell) {
                    (Some(Answer::Move(m)), Some((p, until))) if t < until => {
                        Some(Answer::Move(MotionCommand {
                            twist: p.twist,
                            ..m
                        }))
                    }
                    _ => asked,
                }
            };
            match answer {
                None => return finish(Err(Failure::UnknownWrench), Vector6::zeros(), run),
                Some(Answer::Unrecoverable) => {
                    return finish(Err(Failure::Unrecoverable), Vector6::zeros(), run);
                }
                Some(Answer::Move(m)) => {
                    recognised = m.state;
                    let target = m
                        .expect
                        .and_then(|w| at_push_back(&w, &d0, sim.f_ref))
                        .unwrap_or(self.push);
                    let mut c = self.servo.toward(&target, &sensed);
                    if m.expect.is_some() {
                        // The moments are left to the map's twist: in line contact the sensed
                        // moment peaks at the flat pose and falls as the part tilts, so a servo
                        // on it either holds the part flat at the edge of the goal or tips it.
                        c.fixed_rows_mut::<3>(3).fill(0.0);
                    }
                    m.twist * sim.speed + c
                }
            }
        };
        if !v.iter().all(|x| x.is_finite()) {
            v = Vector6::zeros();
        }
        if record {
            run.result
                .trace
                .push(row(t, &run.settled.pose, sensed, state, v, recognised));
        }
        let before = run.commanded;
        run.commanded = advance(&run.commanded, &v, sim.period);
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
                    run.still_since = (t + sim.period, s.pose);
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

/// How many of the moving vertices that the goal's fixed-face contacts name (a vertex, an
/// edge's ends, a face's corners) lie over the goal face's polygon grown by `grow` (m; negative
/// shrinks it), and how many there are.
fn goal_vertices_over(task: &Task, pose: &Pose, grow: f64) -> (usize, usize) {
    let Some(goal) = &task.goal else {
        return (0, 0);
    };
    let scene = &task.scene;
    let mut over = 0;
    let mut total = 0;
    for id in goal.ids() {
        if id.kind() != ContactKind::FixedFaceMovingVertex {
            continue;
        }
        let face = &scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
        for v in scene.moving.shape.feature_vertices(id.moving_feature()) {
            total += 1;
            if face.covers(&(pose * scene.moving.shape.vertices[v]), grow) {
                over += 1;
            }
        }
    }
    (over, total)
}

/// Whether every vertex of the moving part projects into the polygon of every face the goal's
/// face–vertex contacts name (true for a goal of edge contacts only).
fn wholly_over_goal_faces(task: &Task, pose: &Pose) -> bool {
    let Some(goal) = &task.goal else { return true };
    let scene = &task.scene;
    goal.ids()
        .filter(|id| id.kind() == ContactKind::FixedFaceMovingVertex)
        .all(|id| {
            let face = &scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
            scene
                .moving
                .shape
                .vertices
                .iter()
                .all(|v| face.covers(&(pose * v), 0.0))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{PrincipalKind, parse_contact_label};

    /// peg_in_hole's peg seated flat on the hole's floor, its +x side at the +x wall (the
    /// reference point 0.5 mm off the axis, 30 mm above the floor), with the floor's contacts
    /// loaded 2.5 N each and the wall's `wall` N each.
    fn seated_against_the_wall(wall: f64) -> (Task, Vec<Contact>, Settled) {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        let task = crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/peg_in_hole.toml"
        )))
        .unwrap();
        let pose = crate::math::pose_from(Vec3::new(0.0005, 0.0, 0.010), Vec3::zeros());
        let mut classifier = Classifier::new(&task.scene, task.contact.tolerance);
        let touching = classifier.classify(&pose).to_vec();
        let floor = task
            .scene
            .pieces
            .iter()
            .position(|p| p.label == "hole.floor");
        let contacts = touching
            .iter()
            .map(|c| {
                let on_floor = Some(c.id.piece()) == floor && c.normal.z > 0.5;
                (*c, if on_floor { 2.5 } else { wall })
            })
            .collect();
        let settled = Settled {
            pose,
            displacement: Vector6::zeros(),
            contacts,
            friction: Vec::new(),
            wrench: Vector6::zeros(),
            penetration: 0.0,
            iterations: 1,
            held: false,
        };
        (task, touching, settled)
    }

    #[test]
    fn a_seated_peg_pushed_on_its_side_is_inserted_but_not_tracking() {
        let holds_with = |wall: f64, insert: bool| {
            let (task, touching, settled) = seated_against_the_wall(wall);
            assert!(
                touching.iter().any(|c| c.normal.x < -0.5),
                "the wall is touched: {touching:?}"
            );
            let test = GoalTest {
                insert,
                ..GoalTest::of(&task).expect("a goal")
            };
            test.holds(&task.scene, &touching, &settled)
        };
        // Unloaded, the wall changes nothing; loaded, it spoils only a goal to be tracked.
        assert!(holds_with(0.0, true) && holds_with(0.0, false));
        assert!(holds_with(1.0, true));
        assert!(!holds_with(1.0, false));
    }

    #[test]
    fn a_face_contact_holds_its_edges_and_corners_and_not_the_other_way() {
        let task = crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/block_tracking.toml"
        )))
        .unwrap();
        let scene = &task.scene;
        let id = |l: &str| parse_contact_label(scene, l).unwrap();
        let (face, edge, corner) = (
            id("block:+z / peg:-z"),
            id("block:+z / peg:-x-z"),
            id("block:+z / peg:-x-y-z"),
        );
        assert_eq!(face.principal_kind(), PrincipalKind::FF);
        assert!(implies(scene, face, edge) && implies(scene, face, corner));
        assert!(implies(scene, edge, corner) && implies(scene, edge, edge));
        assert!(!implies(scene, edge, face) && !implies(scene, corner, edge));
        // Another edge of the same face, or the same edge on another face, is not implied.
        assert!(!implies(scene, edge, id("block:+z / peg:+x-z")));
        assert!(!implies(scene, face, id("block:+x / peg:-x-z")));
    }
}
