//! The compliance map as the simulator's policy.

use super::trial::{Answer, MotionCommand, Observation, Policy};
use crate::contact::parse_contact_label;
use crate::geometry::Scene;
use crate::map::{ComplianceMap, Hit};
use crate::math::{Pose, Twist, Vec3, Wrench};
use crate::solve::Command;
use crate::task::Task;
use nalgebra::{UnitQuaternion, Vector6};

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
    /// Each map state's depths: the interval of `d₀·p` (the reference point along the approach)
    /// its level contacts allow ([`level_depths`]), widened by [`MapPolicy::depth_margin`]; none
    /// for a state whose contacts do not fix the depth (a peg's side on a wall).
    depths: Vec<Option<(f64, f64)>>,
    /// How a rollout command becomes a twist.
    drive: RolloutDrive,
}

/// How a rollout command (docs/design.md §7) becomes the twist commanded, in the rollouts and in
/// closed loop alike: `level` turns along the sensed moment ([`Leveling`]), any other action
/// moves along its velocity; then a slide into a wall that pushes back is dropped
/// ([`yielding`]), and a turn past the tilt limit ([`tilt_limited`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RolloutDrive {
    /// How `level` turns (its `approach` is `d₀`).
    pub leveling: Leveling,
    /// A sensed force across the approach above this (N), plus what friction can carry,
    /// blocks a slide into it: twice the sensor radius.
    pub yield_above: f64,
    /// The task's Coulomb coefficient μ: the friction the world has, as the task (or
    /// `simulate --friction`) says.
    pub friction: f64,
    /// The moving part's nominal orientation (world), from which the tilt is measured.
    pub nominal: UnitQuaternion<f64>,
}

impl RolloutDrive {
    /// The drive of `task`'s controller.
    pub fn of(task: &Task) -> Self {
        RolloutDrive {
            leveling: Leveling::of(task),
            yield_above: 2.0 * task.uncertainty.force,
            friction: task.contact.friction,
            nominal: task.scene.moving.pose.rotation,
        }
    }

    /// The twist of action `level` (when set) or of `velocity` (`‖S v‖ = 1`), for `sensed`
    /// (N, N·m about the reference point, world axes) with the part at `pose`.
    pub fn twist(&self, level: bool, velocity: &Twist, sensed: &Wrench, pose: &Pose) -> Twist {
        let twist = if level {
            self.leveling.twist(sensed)
        } else {
            *velocity
        };
        let d0 = &self.leveling.approach;
        let twist = yielding(&twist, sensed, d0, self.yield_above, self.friction);
        self.limited(&twist, pose)
    }

    /// `twist` turning the part at `pose` no farther than [`TILT`] from the nominal orientation.
    pub fn limited(&self, twist: &Twist, pose: &Pose) -> Twist {
        tilt_limited(twist, &pose.rotation, &self.nominal, TILT)
    }
}

/// The rollout action that turns along the sensed moment ([`Leveling`]).
pub const LEVEL: &str = "level";

/// How the `level` action turns a part: about the sensed moment across the approach `d₀`, the
/// way the contact forces turn it, by at most half what the controller's spring takes up of
/// that moment in one control period. A frictionless peg on one edge of its bottom face is
/// turned flat by its edge's moment, which the moment regulation follows at `k_f k̄_t / k_r`
/// (0.005 rad/s at 0.1 N·m on peg_in_hole: 4 s for 0.02 rad). A fixed turn of `|ω| L = 1`
/// (0.5 rad/s) turned 0.014 rad a period: a peg seated on a hole's floor, tilted 0.001 rad,
/// rocked from one bottom edge to the other every period, with 0.1 N·m each way, for 10 s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leveling {
    /// `d₀` (unit, world).
    pub approach: Vec3,
    /// `L` (m).
    pub length: f64,
    /// No turn for a scaled moment across `d₀`, `|m⊥| / L`, at or below this (N): twice the
    /// sensor radius.
    pub threshold: f64,
    /// The turn per sensed moment: `|ω| = rate |m⊥|` in twist units (`‖S v‖`, times `sim.speed`
    /// in rad/s), at most `1 / L`; `1 / (2 k_r T speed)`, `k_r` the largest rotational stiffness
    /// and `T` the control period, so that a period's turn is half the spring's take-up
    /// `|m⊥| / k_r`.
    pub rate: f64,
}

impl Leveling {
    /// The leveling of `task`'s controller.
    pub fn of(task: &Task) -> Self {
        let sim = &task.sim;
        let k_r = sim.stiffness[3..].iter().copied().fold(0.0, f64::max);
        Leveling {
            approach: task.motion.direction,
            length: task.contact.length_scale,
            threshold: 2.0 * task.uncertainty.force,
            rate: 1.0 / (2.0 * k_r * sim.period * sim.speed),
        }
    }

    /// The turn for `sensed` (`[f; m]`, N and N·m about the reference point, world axes): along
    /// `m⊥`, the moment across `d₀`; none at or below the threshold.
    pub fn twist(&self, sensed: &Wrench) -> Twist {
        let d0 = &self.approach;
        let m = sensed.fixed_rows::<3>(3).into_owned();
        let across = m - d0 * d0.dot(&m);
        let size = across.norm();
        if size / self.length <= self.threshold {
            return Twist::zeros();
        }
        let w = across / size * (size * self.rate).min(1.0 / self.length);
        Twist::new(0.0, 0.0, 0.0, w.x, w.y, w.z)
    }
}

/// A rollout's slide `twist` less its part into a contact that already pushes back across the
/// approach: where the sensed force across `d₀` exceeds `threshold` (twice the sensor radius)
/// plus what friction `mu` can carry at the sensed push-back (`μ f_n`, `f_n = −d₀·f ≥ 0`), the
/// slide's component against it is dropped, and the force regulation alone acts along it.
/// A slide into a wall is then not a force command of `speed / k_f` (20 N on peg_in_hole)
/// against it: a peg flat on a hole's floor slid into its wall stayed wound up against it, the
/// wall loaded and the goal never held. The friction allowance keeps a slide along a rim going:
/// at μ = 0.3 the rim's friction (up to 3 N against a slide at 10 N push-back) was taken for a
/// wall and the slide toward the hole dropped, and the peg crept across the rim until the time
/// limit.
pub fn yielding(twist: &Twist, sensed: &Wrench, d0: &Vec3, threshold: f64, mu: f64) -> Twist {
    let f = sensed.fixed_rows::<3>(0).into_owned();
    let push_back = (-d0.dot(&f)).max(0.0);
    let across = f - d0 * d0.dot(&f);
    let size = across.norm();
    let mut out = *twist;
    if size > threshold + mu * push_back {
        let n = across / size;
        let v = twist.fixed_rows::<3>(0).into_owned();
        let into = v.dot(&n);
        if into < 0.0 {
            out.fixed_rows_mut::<3>(0).copy_from(&(v - n * into));
        }
    }
    out
}

/// The largest tilt from the nominal orientation for which the map's depths of a state's level
/// contacts ([`MapPolicy::identify_at`]) are trusted (rad):
/// a feature level at the nominal orientation stays within `ρ sin TILT` of its nominal depth
/// relative to the reference point, `ρ` its distance from it. A map's commands never turn the
/// part farther ([`tilt_limited`]).
pub const TILT: f64 = 0.1;

/// `twist` less its turn away from the nominal orientation once the part is tilted `max` (rad)
/// or more from it: where `rotation · nominal⁻¹ = exp(r)` (world axes) has `|r| ≥ max`, the
/// component of `ω` along `r̂` is dropped when positive. A turn held until the state changes —
/// a peg turned inside a hole changes no contact — tipped pegs 0.5 to 1.1 rad over in the hole
/// of peg_in_hole, wedged across it; a search with a tilt turns 0.087 rad (`sim.tilt_angle`).
pub fn tilt_limited(
    twist: &Twist,
    rotation: &UnitQuaternion<f64>,
    nominal: &UnitQuaternion<f64>,
    max: f64,
) -> Twist {
    let r = (rotation * nominal.inverse()).scaled_axis();
    let angle = r.norm();
    let mut out = *twist;
    if angle >= max {
        let n = r / angle;
        let w = twist.fixed_rows::<3>(3).into_owned();
        let away = w.dot(&n);
        if away > 0.0 {
            out.fixed_rows_mut::<3>(3).copy_from(&(w - n * away));
        }
    }
    out
}

/// The depths along the approach `d₀` of the moving part's reference point that the state's
/// contacts (labels as the map writes them) allow at the nominal orientation: each contact
/// between a fixed feature *level* across `d₀` (all its vertices at one depth: a hole's floor,
/// a wall's top, its rim edge or corner) and a moving feature level at the nominal orientation
/// (a peg's bottom face, edge or corner) puts the reference point at the fixed feature's depth
/// less the moving feature's offset from it. `None` when no contact is of that kind (a peg's side
/// against a wall fixes no depth) or a label does not parse.
fn level_depths(
    scene: &Scene,
    d0: &Vec3,
    nominal: &Pose,
    contacts: &[String],
) -> Option<(f64, f64)> {
    const LEVEL: f64 = 1e-9;
    let spread = |xs: &[f64]| -> Option<f64> {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (hi - lo <= LEVEL).then_some((lo + hi) / 2.0)
    };
    let mut out: Option<(f64, f64)> = None;
    for label in contacts {
        let id = parse_contact_label(scene, label).ok()?;
        let world = &scene.pieces.get(id.piece())?.world;
        let fixed: Vec<f64> = world
            .feature_vertices(id.fixed_feature())
            .iter()
            .map(|&v| d0.dot(&world.vertices[v].coords))
            .collect();
        let shape = &scene.moving.shape;
        let moving: Vec<f64> = shape
            .feature_vertices(id.moving_feature())
            .iter()
            .map(|&v| d0.dot(&(nominal.rotation * shape.vertices[v].coords)))
            .collect();
        let (Some(h), Some(o)) = (spread(&fixed), spread(&moving)) else {
            continue;
        };
        let depth = h - o;
        out = Some(out.map_or((depth, depth), |(a, b)| (a.min(depth), b.max(depth))));
    }
    out
}

impl MapPolicy {
    /// The map as `task`'s controller: its approach `d₀` and applied force `f_a` set the ray.
    pub fn new(map: ComplianceMap, task: &Task) -> Self {
        let scene = &task.scene;
        let d0 = task.motion.direction;
        let margin = Self::depth_margin(task);
        let depths = map
            .body()
            .states
            .iter()
            .map(|s| {
                level_depths(scene, &d0, &scene.moving.pose, &s.contacts)
                    .map(|(lo, hi)| (lo - margin, hi + margin))
            })
            .collect();
        MapPolicy {
            depths,
            drive: RolloutDrive::of(task),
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
        self.identify_among(sensed, &|_| true)
    }

    /// How far from its level contacts' depths a state's part may be measured (m): the contact
    /// tolerance, the position uncertainty (where the fixed parts are, relative to the robot),
    /// and what a tilt of 0.1 rad moves the moving part's farthest vertex by.
    pub fn depth_margin(task: &Task) -> f64 {
        let shape = &task.scene.moving.shape;
        let rho = shape
            .vertices
            .iter()
            .map(|v| v.coords.norm())
            .fold(0.0, f64::max);
        task.contact.tolerance + task.uncertainty.position + rho * TILT.sin()
    }

    /// [`MapPolicy::identify`] with the part's measured pose: only states whose level contacts
    /// allow the measured depth along the approach explain the wrench (a peg on a hole's floor
    /// and one on the rim 20 mm above it push back alike, and the wrench alone took one for the
    /// other). Where no such state explains it, the wrench alone decides.
    pub fn identify_at(&self, sensed: &Wrench, pose: &Pose) -> Option<Hit> {
        let depth = self.approach.dot(&pose.translation.vector);
        let admit = |s: crate::contact::StateId| {
            self.depths
                .get(s.index())
                .copied()
                .flatten()
                .is_none_or(|(lo, hi)| lo <= depth && depth <= hi)
        };
        self.identify_among(sensed, &admit)
            .or_else(|| self.identify(sensed))
    }

    fn identify_among(
        &self,
        sensed: &Wrench,
        admit: &dyn Fn(crate::contact::StateId) -> bool,
    ) -> Option<Hit> {
        let f_n = -self.approach.dot(&sensed.fixed_rows::<3>(0));
        let scale = self.map.scale();
        if f_n <= 0.0 {
            let q = scale.wrench(sensed);
            return self
                .map
                .point_hit_scaled_among(&q, admit)
                .or_else(|| self.map.cone_hit_scaled_among(&q, admit))
                .or_else(|| self.map.nearest_hit_scaled_among(&q, admit));
        }
        let ray = |k: usize| {
            let push = self.applied * (RAY_LOW + (1.0 - RAY_LOW) * k as f64 / RAY_STEPS as f64);
            scale.wrench(&(sensed * (push / f_n)))
        };
        let nearest = |a: &Hit, b: &Hit| a.distance.total_cmp(&b.distance);
        (0..=RAY_STEPS)
            .filter_map(|k| self.map.point_hit_scaled_among(&ray(k), admit))
            .min_by(nearest)
            .or_else(|| self.map.cone_hit_scaled_among(&ray(RAY_STEPS), admit))
            .or_else(|| {
                (0..=RAY_STEPS)
                    .filter_map(|k| self.map.nearest_hit_scaled_among(&ray(k), admit))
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

    fn answer(&self, sensed: &Wrench, seen: &Observation) -> Option<Answer> {
        let Some(hit) = self.identify_at(sensed, &seen.pose) else {
            return self.rollouts.then_some(Answer::Move(Self::COMPLY));
        };
        // A state given an action by the rollouts (docs/design.md §7) is known by the state most
        // like the wrench, whatever resolved an ambiguity: the rollouts chose its action for
        // what the controller identifies, and measured it with the regulation alone (push-back
        // to f_ref, every other force and moment toward zero), with no signature to servo to.
        if let Command::Rollout {
            velocity, action, ..
        } = &self.map.state(hit.nearest).command
        {
            let twist = self
                .drive
                .twist(action == LEVEL, &(*velocity).into(), sensed, &seen.pose);
            return Some(Answer::Move(MotionCommand {
                twist,
                expect: None,
                state: Some(hit.nearest),
                next: None,
            }));
        }
        Some(match hit.twist {
            Some(twist) => Answer::Move(MotionCommand {
                twist: self.drive.limited(&twist, &seen.pose),
                expect: Some(hit.signature),
                state: Some(hit.state),
                next: self.map.state(hit.state).command.next(),
            }),
            None => Answer::Unrecoverable,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depths(task: &Task, labels: &[&str]) -> Option<(f64, f64)> {
        let labels: Vec<String> = labels.iter().map(|s| s.to_string()).collect();
        level_depths(
            &task.scene,
            &task.motion.direction,
            &task.scene.moving.pose,
            &labels,
        )
    }

    #[test]
    fn level_contacts_fix_the_depth_and_side_contacts_do_not() {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        let task = Task::load("tasks/peg_in_hole.toml").unwrap();
        // d0 = −z, the peg's reference point 30 mm above its bottom face: on the floor
        // (z = −20 mm) it is at z = 10 mm, depth −10 mm; on a wall's top (z = 0), depth −30 mm.
        let close = |got: Option<(f64, f64)>, want: f64| {
            got.is_some_and(|(lo, hi)| (lo - want).abs() < 1e-9 && (hi - want).abs() < 1e-9)
        };
        assert!(close(depths(&task, &["hole.floor:+z / peg:-z"]), -0.010));
        assert!(close(depths(&task, &["hole.floor:+z / peg:+y-z"]), -0.010));
        assert!(close(
            depths(&task, &["hole.floor:+z / peg:-x-y-z"]),
            -0.010
        ));
        assert!(close(
            depths(&task, &["hole.wall_front:+z / peg:-y-z"]),
            -0.030
        ));
        // The rim's edge across the peg's bottom edge.
        assert!(close(
            depths(&task, &["peg:+x-z x hole.wall_front:+y+z"]),
            -0.030
        ));
        // A side against a wall's inner face, a bottom corner on it: no depth.
        assert_eq!(depths(&task, &["hole.wall_left:+x / peg:-x-z"]), None);
        assert_eq!(depths(&task, &["hole.wall_left:+x / peg:-x-y-z"]), None);
        // Both: the floor's depth.
        assert!(close(
            depths(
                &task,
                &["hole.floor:+z / peg:+y-z", "hole.wall_left:+x / peg:-x-z"]
            ),
            -0.010
        ));
        // The margin: contact tolerance, position uncertainty and a tilt of TILT at the
        // peg's corner (√(10² + 10² + 30²) mm), well under the 20 mm between rim and floor.
        let m = MapPolicy::depth_margin(&task);
        let rho = (0.01f64.powi(2) * 2.0 + 0.03f64.powi(2)).sqrt();
        assert!((m - (0.0002 + 0.001 + rho * TILT.sin())).abs() < 1e-12);
        assert!(2.0 * m < 0.020);
    }
}

#[cfg(test)]
mod yielding_tests {
    use super::*;

    #[test]
    fn a_slide_into_a_wall_that_pushes_back_is_dropped_and_along_it_kept() {
        let d0 = Vec3::new(0.0, 0.0, -1.0);
        let slide = Twist::new(-0.6, 0.8, 0.0, 0.0, 0.0, 0.0);
        // The wall at −x pushes the part along +x with 9 N, the floor along +z with 10 N.
        let wall = Wrench::new(9.0, 0.0, 10.0, 0.0, 0.0, 0.0);
        let got = yielding(&slide, &wall, &d0, 1.0, 0.0);
        assert!((got - Twist::new(0.0, 0.8, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12);
        // Away from the wall, or under the threshold (sensor noise), the slide stands.
        let away = Twist::new(0.6, 0.8, 0.0, 0.0, 0.0, 0.0);
        assert_eq!(yielding(&away, &wall, &d0, 1.0, 0.0), away);
        let noise = Wrench::new(0.9, 0.0, 10.0, 0.0, 0.0, 0.0);
        assert_eq!(yielding(&slide, &noise, &d0, 1.0, 0.0), slide);
        // With friction, a force friction can carry at the push-back (μ f_n = 3 N) is not a
        // wall: the slide stands; beyond it, it yields.
        let rim = Wrench::new(2.5, 0.0, 10.0, 0.0, 0.0, 0.0);
        assert_eq!(yielding(&slide, &rim, &d0, 1.0, 0.3), slide);
        let got = yielding(&slide, &wall, &d0, 1.0, 0.3);
        assert!((got - Twist::new(0.0, 0.8, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12);
    }
}

#[cfg(test)]
mod tilt_tests {
    use super::*;

    #[test]
    fn a_turn_stops_at_the_tilt_limit_and_a_turn_back_does_not() {
        let nominal = UnitQuaternion::identity();
        let turn = Twist::new(0.1, 0.0, 0.0, 0.0, 50.0, 2.0);
        // Within the limit every turn stands.
        let small = UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.05, 0.0));
        assert_eq!(tilt_limited(&turn, &small, &nominal, TILT), turn);
        // At it, the turn about +y (farther) is dropped, the rest kept; about −y (back) kept.
        let tilted = UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.1, 0.0));
        let got = tilt_limited(&turn, &tilted, &nominal, TILT);
        assert!((got - Twist::new(0.1, 0.0, 0.0, 0.0, 0.0, 2.0)).norm() < 1e-9);
        let back = Twist::new(0.0, 0.0, 0.0, 0.0, -50.0, 0.0);
        assert_eq!(tilt_limited(&back, &tilted, &nominal, TILT), back);
        // Measured from the nominal orientation, whatever it is.
        let nominal = UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.0, 1.0));
        let tilted = UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.2, 0.0)) * nominal;
        let got = tilt_limited(&turn, &tilted, &nominal, TILT);
        assert!(got[4].abs() < 1e-9 && (got[5] - 2.0).abs() < 1e-9);
    }
}

#[cfg(test)]
mod leveling_tests {
    use super::*;

    #[test]
    fn a_level_turn_takes_up_half_the_moment_a_period_and_is_capped() {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        let task = Task::load("tasks/peg_in_hole.toml").unwrap();
        let level = Leveling::of(&task);
        let (sim, l) = (&task.sim, task.contact.length_scale);
        // 0.1 N·m about x (across d₀ = −z), with 0.05 N·m about z that it ignores.
        let sensed = Wrench::new(0.0, 0.0, 10.0, 0.1, 0.0, 0.05);
        let w = level.twist(&sensed) * sim.speed;
        let k_r = sim.stiffness[3];
        assert!(
            (w[3] * sim.period - 0.1 / (2.0 * k_r)).abs() < 1e-12,
            "{w:?}"
        );
        assert!(w[4].abs() < 1e-15 && w[5].abs() < 1e-15);
        // A large moment turns at |ω| L = 1 at most.
        let w = level.twist(&(sensed * 100.0));
        assert!((w.fixed_rows::<3>(3).norm() * l - 1.0).abs() < 1e-12);
        // At or below twice the sensor radius (scaled), none.
        let small = Wrench::new(0.0, 0.0, 10.0, 0.9 * level.threshold * l, 0.0, 0.0);
        assert_eq!(level.twist(&small), Twist::zeros());
    }
}
