//! The compliance map as the simulator's policy.

use super::trial::{Answer, MotionCommand, Observation, Policy};
use crate::map::ComplianceMap;
use crate::math::{Vec3, Wrench};
use crate::task::Task;

/// A map queried with the sensed wrench: the nearest entry's twist, `Unrecoverable` for a state
/// with no path to the goal, nothing for a wrench no entry's neighbourhood reaches.
///
/// The map's signatures are the contact wrenches at the applied force `f_a` along the approach
/// `d₀`, and they scale with it (the force QP is homogeneous); each state's push-back along `−d₀`
/// is at most `f_a` (all of it when the contacts balance the push, less when a moment is left
/// unbalanced). A sensed wrench `w` with push-back `f_n = −d₀·f > 0` is therefore compared along
/// its ray: the map is asked about `α w` for push-backs `α f_n = f_a (0.7 + 0.03 k)`,
/// `k = 0 … 10` (the private `RAY_LOW = 0.7` and `RAY_STEPS = 10`), and the best hit wins: one
/// inside a state's reach first, then the nearest (docs/design.md §9). With `f_n ≤ 0` the map is
/// asked about `w` itself.
pub struct MapPolicy {
    map: ComplianceMap,
    approach: Vec3,
    applied: f64,
}

impl MapPolicy {
    /// The map as `task`'s controller: its approach `d₀` and applied force `f_a` set the ray.
    pub fn new(map: ComplianceMap, task: &Task) -> Self {
        MapPolicy {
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

impl Policy for MapPolicy {
    fn answer(&self, sensed: &Wrench, _: &Observation) -> Option<Answer> {
        let f_n = -self.approach.dot(&sensed.fixed_rows::<3>(0));
        let hit = if f_n > 0.0 {
            (0..=RAY_STEPS)
                .filter_map(|k| {
                    let push =
                        self.applied * (RAY_LOW + (1.0 - RAY_LOW) * k as f64 / RAY_STEPS as f64);
                    self.map.query(&(sensed * (push / f_n)))
                })
                .min_by(|a, b| {
                    (!a.inside)
                        .cmp(&!b.inside)
                        .then(a.distance.total_cmp(&b.distance))
                })
        } else {
            self.map.query(sensed)
        }?;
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
