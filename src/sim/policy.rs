//! The compliance map as the simulator's policy.

use super::trial::{Answer, MotionCommand, Observation, Policy};
use crate::map::{ComplianceMap, Hit};
use crate::math::{Vec3, Wrench};
use crate::solve::Command;
use crate::task::Task;
use nalgebra::Vector6;

/// A map queried with the sensed wrench: the nearest entry's twist, `Unrecoverable` for a state
/// with no path to the goal, nothing for a wrench no entry's neighbourhood reaches.
///
/// The map's signatures are the contact wrenches at the applied force `f_a` along the approach
/// `d₀`, and they scale with it (the force QP is homogeneous); each state's push-back along `−d₀`
/// is at most `f_a` (all of it when the contacts balance the push, less when a moment is left
/// unbalanced). A sensed wrench `w` with push-back `f_n = −d₀·f > 0` is therefore compared along
/// its ray: the map is asked about `α w` for push-backs `α f_n = f_a (0.7 + 0.03 k)`,
/// `k = 0 … 10` (the private `RAY_LOW = 0.7` and `RAY_STEPS = 10`): the nearest point within its
/// state's reach on the ray wins; with none, the state whose wrench cone holds the wrench at the
/// applied push-back `f_a`; with none, the nearest point outside every reach (docs/design.md §8,
/// §9). With `f_n ≤ 0` the map is asked about `w` itself.
pub struct MapPolicy {
    map: ComplianceMap,
    /// Whether any state's command came from the rollouts.
    rollouts: bool,
    approach: Vec3,
    applied: f64,
}

impl MapPolicy {
    /// The map as `task`'s controller: its approach `d₀` and applied force `f_a` set the ray.
    pub fn new(map: ComplianceMap, task: &Task) -> Self {
        MapPolicy {
            rollouts: map
                .body()
                .states
                .iter()
                .any(|s| matches!(s.command, Command::Rollout { .. })),
            map,
            approach: task.motion.direction,
            applied: task.contact.applied_force,
        }
    }
}

/// The smallest push-back, as a fraction of the applied force, a signature of the shipped tasks
/// has (a vertex contact at a box corner: `1 / (1 + r²/L²)` ≈ 0.8).
const RAY_LOW: f64 = 0.7;
/// Ray steps: 0.03 `f_a` apart, well within a sensor radius for the shipped tasks.
const RAY_STEPS: usize = 10;

impl MapPolicy {
    /// What a map with rollout commands answers for a wrench it does not know: comply — no
    /// twist, the regulation bringing the push-back along `−d₀` to `f_ref` and every other force
    /// and moment toward zero. A part pressed sideways against a hole's wall, or tilted and
    /// wedged between two, is pushed by its contacts out of the wrench that wound it up, most
    /// often into one the map knows (docs/design.md §9).
    pub const COMPLY: MotionCommand = MotionCommand {
        twist: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        expect: None,
        state: None,
        next: None,
    };

    /// The map's hit for `sensed` (N, N·m, world axes, about the reference point) along its
    /// ray, as [`Policy::answer`] looks it up; `None` for a wrench the map does not know.
    pub fn identify(&self, sensed: &Wrench) -> Option<Hit> {
        let f_n = -self.approach.dot(&sensed.fixed_rows::<3>(0));
        if f_n <= 0.0 {
            return self.map.query(sensed);
        }
        let scale = self.map.scale();
        let ray = |k: usize| {
            let push = self.applied * (RAY_LOW + (1.0 - RAY_LOW) * k as f64 / RAY_STEPS as f64);
            scale.wrench(&(sensed * (push / f_n)))
        };
        let nearest = |a: &Hit, b: &Hit| a.distance.total_cmp(&b.distance);
        (0..=RAY_STEPS)
            .filter_map(|k| self.map.point_hit_scaled(&ray(k)))
            .min_by(nearest)
            .or_else(|| self.map.cone_hit_scaled(&ray(RAY_STEPS)))
            .or_else(|| {
                (0..=RAY_STEPS)
                    .filter_map(|k| self.map.nearest_hit_scaled(&ray(k)))
                    .min_by(nearest)
            })
    }

    /// The map.
    pub fn map(&self) -> &ComplianceMap {
        &self.map
    }
}

impl Policy for MapPolicy {
    /// A map of the transition graph's commands waits for the moment to settle (its signatures
    /// are no-moment wrenches); one with rollout commands does not, as its rollouts did not.
    fn waits_for_moment(&self) -> bool {
        !self.rollouts
    }

    fn answer(&self, sensed: &Wrench, _: &Observation) -> Option<Answer> {
        let Some(hit) = self.identify(sensed) else {
            return self.rollouts.then_some(Answer::Move(Self::COMPLY));
        };
        // A state given an action by the rollouts (docs/design.md §7) is known by the state most
        // like the wrench, whatever resolved an ambiguity: the rollouts chose its action for
        // what the controller identifies, and measured it with the regulation alone (push-back
        // to f_ref, every other force and moment toward zero), with no signature to servo to.
        if let Command::Rollout { velocity, .. } = &self.map.state(hit.nearest).command {
            return Some(Answer::Move(MotionCommand {
                twist: (*velocity).into(),
                expect: None,
                state: Some(hit.nearest),
                next: None,
            }));
        }
        Some(match hit.twist {
            Some(twist) => Answer::Move(MotionCommand {
                twist,
                expect: Some(hit.signature),
                state: Some(hit.state),
                next: self.map.state(hit.state).command.next(),
            }),
            None => Answer::Unrecoverable,
        })
    }
}
