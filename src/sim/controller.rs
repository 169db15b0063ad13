//! The controller of a trial (docs/design.md §9, "Controller"): each control period it is in one
//! [`Phase`], decided from what it senses and remembers, and commands a twist — the policy's
//! motion at `sim.speed` plus a servo of the sensed wrench toward the one it expects.
//!
//! Wrenches are `[f; m]` (N, N·m, world axes, about the moving part's reference point), the
//! contact wrench on the part (docs/design.md §2); twists `[v; ω]` (m/s, rad/s, world axes).

use super::trial::{Answer, Failure, MotionCommand, Observation, Policy};
use crate::contact::StateId;
use crate::math::{Pose, Twist, Vec3, Wrench};
use crate::task::Task;
use nalgebra::Vector6;

/// In contact, the policy is asked once the push-back along the approach reaches this fraction
/// of `f_ref`; below it the controller only presses (force regulation).
pub const RAMP: f64 = 0.8;

/// The longest the first press waits at the regulated push-back for the moment to settle (s).
pub const PRESS_SETTLE: f64 = 8.0;

/// What the controller does in one control period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Free space, the goal not yet held: move along the trial's drawn approach at `sim.speed`,
    /// no servo.
    Approach,
    /// In contact, the push-back below `RAMP · f_ref` — or, before the policy's first answer, the
    /// moment not yet settled near zero (at most [`PRESS_SETTLE`] after the press first reached
    /// the ramp): no twist; the wrench is servoed toward the push `[−f_ref d₀; 0]` under which a
    /// map's signatures were computed. The policy is not asked.
    Press,
    /// The policy is asked and its motion followed; a wrench it does not know fails the trial
    /// ([`Failure::UnknownWrench`]), an unrecoverable state fails it too.
    Follow,
    /// The goal has been held at the regulated force (a tracking goal): as [`Phase::Follow`], but
    /// where the push-back is low or the policy does not know the wrench (sliding over the goal
    /// face's edge makes contacts no approach makes) the last command is kept.
    Track,
}

/// What the controller senses in one period, as the phases read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensing {
    /// Time since the trial began (s).
    pub t: f64,
    /// The sensed wrench `[f; m]`: the settled contact wrench plus sensor noise.
    pub wrench: Wrench,
    /// Whether the scaled sensed wrench `[f; m / L]` is within the sensor ball `ε` (N): no
    /// contact the sensor can tell.
    pub free: bool,
    /// The push-back along `−d₀`, `−d₀·f` (N): what the regulation brings to `f_ref`.
    pub push_back: f64,
    /// The sensed moment's magnitude over L, `‖m‖ / L` (N).
    pub moment: f64,
}

/// The control law's constants: the servo gains, the push the regulation holds without a
/// signature, the speed and the thresholds of the phases. Fixed over a task's trials.
#[derive(Clone, Copy, Debug)]
pub struct ControlLaw {
    /// Per-axis servo gain `G` (m/s per N on the force rows, rad/s per N·m on the moment rows).
    gain: Vector6<f64>,
    /// Without a signature the regulation's target is the applied force of docs/design.md §6: a
    /// push of `f_ref` along `d₀` with no moment, the contact wrench balancing it `[−f_ref d₀; 0]`.
    push: Wrench,
    /// The nominal approach `d₀` (unit, world).
    d0: Vec3,
    /// The regulated push-back `sim.f_ref` (N).
    f_ref: f64,
    /// `sim.speed`: the speed a unit twist (`‖S v‖ = 1`) is commanded at (m/s).
    speed: f64,
    /// The sensor ball's radius `uncertainty.force` (N, scaled).
    epsilon: f64,
    /// The task's length scale L (m).
    length: f64,
    /// How long a transition's twist is kept once its next state is recognised (s): long enough
    /// for a point at L from the reference point to move 2δ under a unit twist.
    dwell: f64,
}

impl ControlLaw {
    /// The control law of `task`'s `[sim]` table. The gains are `G = k_f` on the force rows and
    /// `k_f k̄_t / k_r,i` on each moment row (`k̄_t` the mean translational stiffness, zero where
    /// a rotational stiffness is zero), so that every axis converges at the rate the force does
    /// (`k_f k̄_t` per second).
    pub fn of(task: &Task) -> Self {
        let sim = &task.sim;
        let k = &sim.stiffness;
        let kt = (k[0] + k[1] + k[2]) / 3.0;
        let gain = Vector6::from_fn(|i, _| {
            if i < 3 {
                sim.k_f
            } else if k[i] > 0.0 {
                sim.k_f * kt / k[i]
            } else {
                0.0
            }
        });
        let d0 = task.motion.direction;
        ControlLaw {
            gain,
            push: Vector6::new(
                -sim.f_ref * d0.x,
                -sim.f_ref * d0.y,
                -sim.f_ref * d0.z,
                0.0,
                0.0,
                0.0,
            ),
            d0,
            f_ref: sim.f_ref,
            speed: sim.speed,
            epsilon: task.uncertainty.force,
            length: task.contact.length_scale,
            dwell: 2.0 * task.contact.tolerance / sim.speed,
        }
    }

    /// What a period senses at time `t` (s) with sensed wrench `wrench`.
    pub fn sensing(&self, t: f64, wrench: Wrench) -> Sensing {
        let l = self.length;
        let scaled = Vector6::new(
            wrench[0],
            wrench[1],
            wrench[2],
            wrench[3] / l,
            wrench[4] / l,
            wrench[5] / l,
        );
        Sensing {
            t,
            wrench,
            free: scaled.norm() <= self.epsilon.max(1e-12),
            push_back: -self.d0.dot(&wrench.fixed_rows::<3>(0)),
            moment: (wrench.fixed_rows::<3>(3) / l).norm(),
        }
    }

    /// Whether the push-back has reached the ramp, `RAMP · f_ref`.
    pub fn pressed_home(&self, s: &Sensing) -> bool {
        s.push_back >= RAMP * self.f_ref
    }

    /// The servo's correction `−G ∘ (target − sensed)`: pressing into a contact (moving the
    /// commanded pose against the contact force on the part) raises that force.
    fn servo(&self, target: &Wrench, sensed: &Wrench) -> Twist {
        -(target - sensed).component_mul(&self.gain)
    }

    /// The commanded twist for `m` at sensed wrench `sensed`: `speed · m.twist` plus the servo
    /// toward `m.expect` scaled to the push-back `f_ref` — its moment rows zeroed, the moments
    /// being the twist's to change (in line contact the sensed moment peaks at the flat pose, so a
    /// moment servo either holds the part flat at the edge of the state or tips it) — or toward
    /// the push `[−f_ref d₀; 0]` where there is no expected wrench (or it has no push-back).
    pub fn twist(&self, m: &MotionCommand, sensed: &Wrench) -> Twist {
        let target = m
            .expect
            .and_then(|w| self.at_push_back(&w))
            .unwrap_or(self.push);
        let mut c = self.servo(&target, sensed);
        if m.expect.is_some() {
            c.fixed_rows_mut::<3>(3).fill(0.0);
        }
        m.twist * self.speed + c
    }

    /// `w` scaled so that its push-back along `−d₀` is `f_ref`; `None` when it has none to scale.
    fn at_push_back(&self, w: &Wrench) -> Option<Wrench> {
        let f_n = -self.d0.dot(&w.fixed_rows::<3>(0));
        (f_n > 1e-9).then(|| w * (self.f_ref / f_n))
    }
}

/// The controller's memory over a trial: the drawn approach, the press, the last command and a
/// transition's dwell. A plain value, copied with its trial ([`super::Trial::resumed`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    /// The approach drawn for this trial (unit, world): the free-space motion.
    approach: Vec3,
    /// When the push-back first reached `RAMP · f_ref` (s), and the pose then: where a search
    /// begins ([`Observation::pressed`]).
    pressed: Option<(f64, Pose)>,
    /// The policy's last [`Answer::Move`].
    last: Option<MotionCommand>,
    /// A transition's command kept until the time given (s) after its next state was recognised.
    dwell: Option<(MotionCommand, f64)>,
    /// The last state a transition arrived at: each arrival dwells once.
    arrived: Option<StateId>,
}

impl Controller {
    /// A controller that has not touched anything, approaching along `approach` (unit, world).
    pub fn new(approach: Vec3) -> Self {
        Controller {
            approach,
            pressed: None,
            last: None,
            dwell: None,
            arrived: None,
        }
    }

    /// When the press first reached the ramp, and the pose then.
    pub fn pressed(&self) -> Option<(f64, Pose)> {
        self.pressed
    }

    /// This period's phase, noting when the press first reaches the ramp (at the measured pose
    /// `pose`). `tracking`: the goal monitor's verdict that the goal has been held at the
    /// regulated force. A free part that is tracking is the monitor's to judge, not the
    /// controller's: this answers [`Phase::Approach`] for it.
    pub fn phase(
        &mut self,
        law: &ControlLaw,
        s: &Sensing,
        pose: &Pose,
        tracking: bool,
        policy: &dyn Policy,
    ) -> Phase {
        if s.free {
            return Phase::Approach;
        }
        if law.pressed_home(s) && self.pressed.is_none() {
            self.pressed = Some((s.t, *pose));
        }
        if tracking {
            Phase::Track
        } else if self.pressing(law, s, policy) {
            Phase::Press
        } else {
            Phase::Follow
        }
    }

    /// Whether only the press acts this period, before tracking: the push-back is [`low`], or —
    /// before the policy's first answer — the moment is above twice the sensor ball for less
    /// than [`PRESS_SETTLE`] since the press (a map's signatures are wrenches under a push with
    /// no moment; a peg straddling a hole's rim cannot zero its moment, hence the bound).
    ///
    /// [`low`]: Controller::low
    fn pressing(&self, law: &ControlLaw, s: &Sensing, policy: &dyn Policy) -> bool {
        let unsettled = policy.waits_for_moment()
            && s.moment > 2.0 * law.epsilon
            && self.last.is_none()
            && self.pressed.is_none_or(|(t0, _)| s.t - t0 < PRESS_SETTLE);
        self.low(law, s, policy) || unsettled
    }

    /// Whether the push-back is below the ramp, unless the policy is asked below it once the
    /// press has reached it (a search turning a wedged part upright while the walls take some of
    /// the push).
    fn low(&self, law: &ControlLaw, s: &Sensing, policy: &dyn Policy) -> bool {
        !(law.pressed_home(s) || (self.pressed.is_some() && policy.asked_below_ramp()))
    }

    /// The twist commanded in `phase` (from [`Controller::phase`] this period) at the measured
    /// pose `pose`, and the state the policy recognised; or the failure the phase ends in.
    pub fn command(
        &mut self,
        phase: Phase,
        law: &ControlLaw,
        s: &Sensing,
        pose: &Pose,
        policy: &dyn Policy,
    ) -> Result<(Twist, Option<StateId>), Failure> {
        let answer = match phase {
            Phase::Approach => {
                let a = self.approach;
                return Ok((Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0) * law.speed, None));
            }
            Phase::Press => Some(Answer::Move(MotionCommand::twist(Vector6::zeros()))),
            Phase::Track if self.low(law, s, policy) => self.last.map(Answer::Move),
            Phase::Follow | Phase::Track => self.ask(phase, s, pose, policy, law.dwell),
        };
        match answer {
            None => Err(Failure::UnknownWrench),
            Some(Answer::Unrecoverable) => Err(Failure::Unrecoverable),
            Some(Answer::Move(m)) => Ok((law.twist(&m, &s.wrench), m.state)),
        }
    }

    /// The policy's answer in [`Phase::Follow`] or [`Phase::Track`], remembered, with a
    /// transition's dwell applied: a transition is recognised as done when the wrench says the
    /// part is in the next state, which is at the boundary of the contacts it loses, so its twist
    /// is kept `dwell` seconds longer, until the part has cleared them by about δ — once per state
    /// arrived at, since the wrench of a part at that boundary can flicker between the two
    /// states' regions.
    fn ask(
        &mut self,
        phase: Phase,
        s: &Sensing,
        pose: &Pose,
        policy: &dyn Policy,
        dwell: f64,
    ) -> Option<Answer> {
        let seen = Observation {
            t: s.t,
            pose: *pose,
            pressed: self.pressed,
        };
        let asked = match policy.answer(&s.wrench, &seen) {
            None if phase == Phase::Track => self.last.map(Answer::Move),
            other => other,
        };
        if let Some(Answer::Move(m)) = asked {
            if let Some(p) = self.last
                && p.next.is_some()
                && p.next == m.state
                && self.arrived != m.state
            {
                self.dwell = Some((p, s.t + dwell));
                self.arrived = m.state;
            }
            self.last = Some(m);
        }
        match (asked, self.dwell) {
            (Some(Answer::Move(m)), Some((p, until))) if s.t < until => {
                Some(Answer::Move(MotionCommand {
                    twist: p.twist,
                    ..m
                }))
            }
            _ => asked,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    fn task() -> Task {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/peg_in_hole.toml"
        )))
        .unwrap()
    }

    /// A policy that answers from a script and counts the times it was asked.
    struct Scripted {
        answer: Option<Answer>,
        waits: bool,
        below_ramp: bool,
        asked: Mutex<u32>,
    }

    impl Scripted {
        fn new(answer: Option<Answer>) -> Self {
            Scripted {
                answer,
                waits: true,
                below_ramp: false,
                asked: Mutex::new(0),
            }
        }

        fn asked(&self) -> u32 {
            *self.asked.lock().unwrap()
        }
    }

    impl Policy for Scripted {
        fn answer(&self, _: &Wrench, _: &Observation) -> Option<Answer> {
            *self.asked.lock().unwrap() += 1;
            self.answer
        }
        fn waits_for_moment(&self) -> bool {
            self.waits
        }
        fn asked_below_ramp(&self) -> bool {
            self.below_ramp
        }
    }

    /// The contact wrench of a push-back `f` (N) along `−d₀ = +z` with moment `m` (N·m) about x.
    fn pushed(f: f64, m: f64) -> Wrench {
        Vector6::new(0.0, 0.0, f, m, 0.0, 0.0)
    }

    fn slide(x: f64, state: Option<StateId>, next: Option<StateId>) -> MotionCommand {
        MotionCommand {
            twist: Vector6::new(x, 0.0, 0.0, 0.0, 0.0, 0.0),
            expect: None,
            state,
            next,
        }
    }

    #[test]
    fn approach_moves_along_the_drawn_direction_at_speed_without_asking() {
        let task = task();
        let law = ControlLaw::of(&task);
        let policy = Scripted::new(None);
        let approach = Vec3::new(0.0, 0.6, -0.8);
        let mut c = Controller::new(approach);
        let s = law.sensing(0.0, Vector6::zeros());
        assert!(s.free);
        let phase = c.phase(&law, &s, &Pose::identity(), false, &policy);
        assert_eq!(phase, Phase::Approach);
        let (v, state) = c
            .command(phase, &law, &s, &Pose::identity(), &policy)
            .unwrap();
        let speed = task.sim.speed;
        assert_eq!(v, Vector6::new(0.0, 0.6, -0.8, 0.0, 0.0, 0.0) * speed);
        assert_eq!((state, policy.asked()), (None, 0));
    }

    #[test]
    fn press_servoes_toward_the_push_and_moves_along_the_approach_when_short_of_it() {
        let task = task();
        let law = ControlLaw::of(&task);
        let policy = Scripted::new(None);
        let mut c = Controller::new(task.motion.direction);
        let f_ref = task.sim.f_ref;
        let s = law.sensing(1.0, pushed(0.5 * f_ref, 0.0));
        let phase = c.phase(&law, &s, &Pose::identity(), false, &policy);
        assert_eq!(phase, Phase::Press);
        assert_eq!(c.pressed(), None, "the ramp was not reached");
        let (v, _) = c
            .command(phase, &law, &s, &Pose::identity(), &policy)
            .unwrap();
        // Half the push missing: move down (along d₀ = −z) at k_f · f_ref / 2, nothing else.
        let expected = -task.sim.k_f * 0.5 * f_ref;
        assert!((v[2] - expected).abs() < 1e-12, "{v:?}");
        assert!(v.iter().enumerate().all(|(i, x)| i == 2 || *x == 0.0));
        assert_eq!(policy.asked(), 0, "the press does not ask");
    }

    #[test]
    fn press_waits_for_the_moment_to_settle_at_most_press_settle() {
        let task = task();
        let law = ControlLaw::of(&task);
        let f_ref = task.sim.f_ref;
        let l = task.contact.length_scale;
        let wound = 3.0 * task.uncertainty.force * l;
        let policy = Scripted::new(None);
        let mut c = Controller::new(task.motion.direction);
        let pose = Pose::identity();
        let at = |t: f64, m: f64| law.sensing(t, pushed(f_ref, m));
        assert_eq!(
            c.phase(&law, &at(2.0, wound), &pose, false, &policy),
            Phase::Press
        );
        assert_eq!(c.pressed().map(|(t, _)| t), Some(2.0));
        let waited = 2.0 + PRESS_SETTLE;
        assert_eq!(
            c.phase(&law, &at(waited - 0.01, wound), &pose, false, &policy),
            Phase::Press
        );
        assert_eq!(
            c.phase(&law, &at(waited, wound), &pose, false, &policy),
            Phase::Follow
        );
        // A settled moment follows at once; a policy that needs no signature never waits.
        let mut c = Controller::new(task.motion.direction);
        assert_eq!(
            c.phase(&law, &at(2.0, 0.0), &pose, false, &policy),
            Phase::Follow
        );
        let search = Scripted {
            waits: false,
            ..Scripted::new(None)
        };
        let mut c = Controller::new(task.motion.direction);
        assert_eq!(
            c.phase(&law, &at(2.0, wound), &pose, false, &search),
            Phase::Follow
        );
    }

    #[test]
    fn a_policy_asked_below_the_ramp_is_asked_once_pressed() {
        let task = task();
        let law = ControlLaw::of(&task);
        let f_ref = task.sim.f_ref;
        let tilt = Scripted {
            below_ramp: true,
            waits: false,
            ..Scripted::new(None)
        };
        let mut c = Controller::new(task.motion.direction);
        let pose = Pose::identity();
        let low = law.sensing(1.0, pushed(0.3 * f_ref, 0.0));
        assert_eq!(
            c.phase(&law, &low, &pose, false, &tilt),
            Phase::Press,
            "not yet pressed"
        );
        let home = law.sensing(2.0, pushed(f_ref, 0.0));
        assert_eq!(c.phase(&law, &home, &pose, false, &tilt), Phase::Follow);
        let low = law.sensing(3.0, pushed(0.3 * f_ref, 0.0));
        assert_eq!(c.phase(&law, &low, &pose, false, &tilt), Phase::Follow);
        let plain = Scripted::new(None);
        assert_eq!(c.phase(&law, &low, &pose, false, &plain), Phase::Press);
    }

    #[test]
    fn follow_fails_on_an_unknown_wrench_and_an_unrecoverable_state() {
        let task = task();
        let law = ControlLaw::of(&task);
        let s = law.sensing(1.0, pushed(task.sim.f_ref, 0.0));
        let pose = Pose::identity();
        for (answer, failure) in [
            (None, Failure::UnknownWrench),
            (Some(Answer::Unrecoverable), Failure::Unrecoverable),
        ] {
            let policy = Scripted::new(answer);
            let mut c = Controller::new(task.motion.direction);
            let phase = c.phase(&law, &s, &pose, false, &policy);
            assert_eq!(phase, Phase::Follow);
            assert_eq!(c.command(phase, &law, &s, &pose, &policy), Err(failure));
            assert_eq!(policy.asked(), 1);
        }
    }

    #[test]
    fn follow_commands_the_twist_at_speed_and_servoes_only_the_force_to_a_signature() {
        let task = task();
        let law = ControlLaw::of(&task);
        let f_ref = task.sim.f_ref;
        let l = task.contact.length_scale;
        // The expected signature at half the push-back, with a moment: scaled to f_ref.
        let expect = Vector6::new(1.0, 0.0, 0.5 * f_ref, 0.0, 0.2 * l, 0.0);
        let m = MotionCommand {
            expect: Some(expect),
            ..slide(1.0, Some(StateId(3)), None)
        };
        let policy = Scripted::new(Some(Answer::Move(m)));
        let sensed = pushed(f_ref, 0.1 * l);
        let s = law.sensing(1.0, sensed);
        let mut c = Controller::new(task.motion.direction);
        let pose = Pose::identity();
        let phase = c.phase(&law, &s, &pose, false, &policy);
        let (v, state) = c.command(phase, &law, &s, &pose, &policy).unwrap();
        let k_f = task.sim.k_f;
        // Force rows: toward (2, 0, f_ref); moment rows: the twist's alone.
        let expected = Vector6::new(task.sim.speed - 2.0 * k_f, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!((v - expected).norm() < 1e-12, "{v:?} against {expected:?}");
        assert_eq!(state, Some(StateId(3)));
        // Without a signature the whole wrench is servoed toward the push, moments included.
        let bare = Scripted::new(Some(Answer::Move(slide(0.0, None, None))));
        let mut c = Controller::new(task.motion.direction);
        let (v, _) = c.command(Phase::Follow, &law, &s, &pose, &bare).unwrap();
        let turn = law.gain[3] * 0.1 * l;
        assert!(turn > 0.0 && (v[3] - turn).abs() < 1e-12, "{v:?}");
        assert!(v.fixed_rows::<3>(0).norm() < 1e-12, "{v:?}");
    }

    #[test]
    fn a_transition_keeps_its_twist_for_the_dwell_once_per_arrival() {
        let task = task();
        let law = ControlLaw::of(&task);
        let f_ref = task.sim.f_ref;
        let pose = Pose::identity();
        let dwell = 2.0 * task.contact.tolerance / task.sim.speed;
        let mut c = Controller::new(task.motion.direction);
        let leave = Scripted::new(Some(Answer::Move(slide(
            1.0,
            Some(StateId(1)),
            Some(StateId(2)),
        ))));
        let arrive = Scripted::new(Some(Answer::Move(slide(-1.0, Some(StateId(2)), None))));
        let at = |t: f64| law.sensing(t, pushed(f_ref, 0.0));
        let run = |c: &mut Controller, t: f64, p: &Scripted| {
            c.command(Phase::Follow, &law, &at(t), &pose, p).unwrap().0[0]
        };
        let speed = task.sim.speed;
        assert_eq!(run(&mut c, 1.0, &leave), speed);
        // Arrived at state 2: the leaving twist is kept for the dwell, then state 2's own.
        assert_eq!(run(&mut c, 1.01, &arrive), speed);
        assert_eq!(run(&mut c, 1.01 + 0.99 * dwell, &arrive), speed);
        assert_eq!(run(&mut c, 1.01 + dwell, &arrive), -speed);
        // The wrench flickers back to state 1 and again to 2: no second dwell.
        assert_eq!(run(&mut c, 2.0, &leave), speed);
        assert_eq!(run(&mut c, 2.001, &arrive), -speed);
    }

    #[test]
    fn tracking_keeps_the_last_command_where_the_push_back_is_low_or_the_wrench_unknown() {
        let task = task();
        let law = ControlLaw::of(&task);
        let f_ref = task.sim.f_ref;
        let pose = Pose::identity();
        let known = Scripted::new(Some(Answer::Move(slide(1.0, Some(StateId(0)), None))));
        let unknown = Scripted::new(None);
        let mut c = Controller::new(task.motion.direction);
        let home = law.sensing(1.0, pushed(f_ref, 0.0));
        let phase = c.phase(&law, &home, &pose, true, &known);
        assert_eq!(phase, Phase::Track);
        let (first, _) = c.command(phase, &law, &home, &pose, &known).unwrap();
        let (kept, state) = c
            .command(Phase::Track, &law, &home, &pose, &unknown)
            .unwrap();
        assert_eq!((kept, state), (first, Some(StateId(0))));
        let low = law.sensing(2.0, pushed(0.3 * f_ref, 0.0));
        assert_eq!(c.phase(&law, &low, &pose, true, &unknown), Phase::Track);
        let (v, _) = c
            .command(Phase::Track, &law, &low, &pose, &unknown)
            .unwrap();
        assert_eq!(v[0], first[0], "the slide goes on");
        assert_eq!(unknown.asked(), 1, "a low push-back is not asked");
        // Following, the same unknown wrench fails.
        let mut c = Controller::new(task.motion.direction);
        assert_eq!(
            c.command(Phase::Follow, &law, &home, &pose, &unknown),
            Err(Failure::UnknownWrench)
        );
    }
}
