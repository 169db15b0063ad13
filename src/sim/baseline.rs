//! The strategies a cell would run instead of a map, as simulator baselines on the same seeds
//! (docs/design.md §9): `push`, the nominal motion ([`Nominal`]), and the two searches
//! force-controlled cells ship: `spiral` ([`SpiralSearch`]) and `tilt` ([`TiltInsertion`]).

use super::trial::{Answer, MotionCommand, Nominal, Observation, Policy};
use crate::math::{Pose, Vec3, Wrench};
use crate::sample::{SatSweeper, SweepOutcome};
use crate::task::{SpiralSettings, Task};
use nalgebra::Vector6;

/// A baseline controller, by the name `simulate --baseline` takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Baseline {
    /// The nominal motion, `goal.track` once in contact when there is one, else keep
    /// approaching, with the force regulation ([`Nominal`]).
    #[default]
    Push,
    /// Press, search along an Archimedean spiral across the approach, push home once the part
    /// drops ([`SpiralSearch`]).
    Spiral,
    /// Press, tilt the part so its edge toward the hole leads, slide until that edge catches,
    /// then turn upright while pushing ([`TiltInsertion`]).
    Tilt,
}

impl Baseline {
    /// `push`, `spiral` or `tilt`: the name reports and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Push => "push",
            Baseline::Spiral => "spiral",
            Baseline::Tilt => "tilt",
        }
    }

    /// The baseline named `name`.
    pub fn parse(name: &str) -> Option<Baseline> {
        [Baseline::Push, Baseline::Spiral, Baseline::Tilt]
            .into_iter()
            .find(|b| b.name() == name)
    }

    /// This baseline for `task`, its parameters from the task's `[sim]` table.
    pub fn policy(self, task: &Task) -> Box<dyn Policy> {
        match self {
            Baseline::Push => Box::new(Nominal::of(task)),
            Baseline::Spiral => Box::new(SpiralSearch::of(task)),
            Baseline::Tilt => Box::new(TiltInsertion::of(task)),
        }
    }
}

/// Orthonormal axes `e₁, e₂` of the plane across the unit approach `d₀`, `e₂ = d₀ × e₁`.
fn across(d0: &Vec3) -> (Vec3, Vec3) {
    let seed = if d0.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let e1 = (seed - d0 * d0.dot(&seed)).normalize();
    (e1, d0.cross(&e1))
}

/// Tilt insertion, the other search force-controlled cells ship for a chamfer-less hole whose
/// clearance is below the position error: from where the press first reached the regulated
/// force, with `e` the unit direction across the approach `d₀` from there toward the hole's
/// nominal axis (the moving part's nominal position; `e₁` when it is already on the axis) and the
/// tilt axis `a = e × d₀` (turning about it lowers the part's side toward the hole):
///
/// 1. **tilt**: turn about `a` at `speed / L` until the part is tilted by `θ` (`sim.tilt_angle`),
///    so that its edge toward the hole leads, over the hole;
/// 2. **slide** along `e` at `speed` while pressing, so that the part's trailing side comes off
///    the rim and its leading edge catches in the hole; the part has *caught* once it has sunk
///    along `d₀` more than `drop` (`sim.drop`) beyond what the tilt itself lowers its reference
///    point (`r_e sin φ`, `r_e` the part's extent toward `e` from the reference point, `φ` the
///    tilt so far); a slide longer than the offset plus `4 · uncertainty.position` without a catch
///    stops (and the trial times out);
/// 3. **upright**: turn back about `−a` until the tilt about `a` from the nominal orientation is
///    gone, pressing, then no twist: the force regulation pushes it home at `f_ref`.
///
/// A press that is already deeper than the surface beside the hole (by `drop`) skips to 3.
///
/// The phase follows from the observation (the pose against the press pose), so the policy holds
/// no state between periods. The force regulation presses along `d₀` throughout.
pub struct TiltInsertion {
    d0: Vec3,
    e1: Vec3,
    /// The moving part's nominal pose (world): its reference point on the hole's axis, its
    /// rotation upright.
    nominal: Pose,
    /// The moving part's vertices relative to its reference point, in its frame.
    vertices: Vec<Vec3>,
    tilt: f64,
    drop: f64,
    /// How far the slide may go beyond the offset from the axis (m).
    reach: f64,
    /// `L`: a unit twist `[0; a / L]` has `‖S v‖ = 1`.
    length: f64,
    /// How far along `d₀` from its nominal pose the part first touches the surface beside the
    /// hole (m; the nominal pose shifted by the part's width along `e₁`, swept along `d₀`;
    /// infinite when that sweep touches nothing): a press deeper than this by `drop` is already
    /// in the hole, and only turns upright.
    surface: f64,
}

impl TiltInsertion {
    /// The tilt insertion of `task`: `sim.tilt_angle` and `sim.drop` toward the nominal axis of
    /// `motion.direction` through the moving part's nominal pose.
    pub fn of(task: &Task) -> Self {
        let d0 = task.motion.direction;
        let (e1, _) = across(&d0);
        let nominal = task.scene.moving.pose;
        let width = {
            let along = task
                .scene
                .moving
                .shape
                .vertices
                .iter()
                .map(|v| e1.dot(&(nominal.rotation * v.coords)));
            along.clone().fold(f64::NEG_INFINITY, f64::max) - along.fold(f64::INFINITY, f64::min)
        };
        let beside = Pose::from_parts(
            (nominal.translation.vector + e1 * width).into(),
            nominal.rotation,
        );
        let surface = match SatSweeper::new(&task.scene, task.motion.travel).sweep(&beside, &d0) {
            SweepOutcome::Touch { s, .. } => s,
            SweepOutcome::Missed | SweepOutcome::StartOverlap => f64::INFINITY,
        };
        TiltInsertion {
            d0,
            e1,
            nominal: task.scene.moving.pose,
            vertices: task
                .scene
                .moving
                .shape
                .vertices
                .iter()
                .map(|v| v.coords)
                .collect(),
            tilt: task.sim.tilt_angle,
            drop: task.sim.spiral.drop,
            reach: 4.0 * task.uncertainty.position,
            length: task.contact.length_scale,
            surface,
        }
    }

    fn turn(&self, axis: &Vec3) -> Answer {
        let w = axis / self.length;
        Answer::Move(MotionCommand::twist(Vector6::new(
            0.0, 0.0, 0.0, w.x, w.y, w.z,
        )))
    }
}

impl Policy for TiltInsertion {
    fn answer(&self, _: &Wrench, seen: &Observation) -> Option<Answer> {
        let hold = Answer::Move(MotionCommand::twist(Vector6::zeros()));
        let Some((_, start)) = seen.pressed else {
            return Some(hold);
        };
        let p0 = start.translation.vector;
        let across_d0 = |v: Vec3| v - self.d0 * self.d0.dot(&v);
        let toward = across_d0(self.nominal.translation.vector - p0);
        let offset = toward.norm();
        let e = if offset > 1e-9 {
            toward / offset
        } else {
            self.e1
        };
        let a = e.cross(&self.d0);
        let p = seen.pose.translation.vector;
        let phi = (seen.pose.rotation * start.rotation.inverse())
            .scaled_axis()
            .dot(&a);
        let extent = self
            .vertices
            .iter()
            .map(|v| e.dot(&(start.rotation * v)))
            .fold(0.0, f64::max);
        let sunk = self.d0.dot(&(p - p0)) - extent * phi.max(0.0).sin();
        let inside =
            self.d0.dot(&(p0 - self.nominal.translation.vector)) > self.surface + self.drop;
        if sunk > self.drop || inside {
            // Caught: back to the nominal orientation while the servo presses, then home at f_ref.
            let tilted = (seen.pose.rotation * self.nominal.rotation.inverse())
                .scaled_axis()
                .dot(&a);
            return Some(if tilted > 1e-3 { self.turn(&-a) } else { hold });
        }
        if phi < self.tilt {
            return Some(self.turn(&a));
        }
        if e.dot(&(p - p0)) > offset + self.reach {
            return Some(hold);
        }
        Some(Answer::Move(MotionCommand::twist(Vector6::new(
            e.x, e.y, e.z, 0.0, 0.0, 0.0,
        ))))
    }

    fn waits_for_moment(&self) -> bool {
        false
    }

    fn asked_below_ramp(&self) -> bool {
        true
    }
}

/// Spiral search: from where the press first reached the regulated force, the commanded motion
/// follows the Archimedean spiral `r = p θ / 2π` in the plane across the approach `d₀` at the
/// speed `v_s` along it (while the force regulation keeps pressing along `d₀`), until the part
/// has sunk `drop` along `d₀` below that start; then it stops its own motion and the force
/// regulation pushes it home at `f_ref` along `d₀`, bringing the lateral force and the moments
/// to zero. The spiral's angle at time τ
/// into the search solves the arc length `s(θ) = (p / 4π) (θ √(1 + θ²) + asinh θ) = v_s τ`.
pub struct SpiralSearch {
    d0: Vec3,
    /// Orthonormal axes of the plane across `d₀`.
    e1: Vec3,
    e2: Vec3,
    spiral: SpiralSettings,
    /// `sim.speed`, which the trial multiplies a twist by.
    speed: f64,
}

impl SpiralSearch {
    /// The search of `task`: `sim.spiral_pitch`, `sim.spiral_speed`, `sim.drop` across
    /// `motion.direction`.
    pub fn of(task: &Task) -> Self {
        let d0 = task.motion.direction;
        let (e1, e2) = across(&d0);
        SpiralSearch {
            d0,
            e1,
            e2,
            spiral: task.sim.spiral,
            speed: task.sim.speed,
        }
    }

    /// The spiral's angle (rad) after a length `s` (m) along it.
    fn angle_at(&self, s: f64) -> f64 {
        let a = self.spiral.pitch / (2.0 * std::f64::consts::PI);
        let length = |t: f64| 0.5 * a * (t * (1.0 + t * t).sqrt() + t.asinh());
        // s(θ) grows like a θ²/2 for large θ: start there, then Newton on ds/dθ = a √(1 + θ²).
        let mut theta = (2.0 * s / a).sqrt();
        for _ in 0..8 {
            theta -= (length(theta) - s) / (a * (1.0 + theta * theta).sqrt());
            theta = theta.max(0.0);
        }
        theta
    }
}

impl Policy for SpiralSearch {
    fn answer(&self, _: &Wrench, seen: &Observation) -> Option<Answer> {
        let Some((t0, start)) = seen.pressed else {
            return Some(Answer::Move(MotionCommand::twist(Vector6::zeros())));
        };
        let sunk = (seen.pose.translation.vector - start.translation.vector).dot(&self.d0);
        if sunk > self.spiral.drop {
            // Home at the regulated force: no twist of its own, so the servo presses along d₀
            // at f_ref (and brings the lateral force and moments to zero). A twist along d₀
            // would settle at f_ref + speed / k_f against the floor: 30 N for a 10 N press.
            return Some(Answer::Move(MotionCommand::twist(Vector6::zeros())));
        }
        let theta = self.angle_at(self.spiral.speed * (seen.t - t0));
        // d/dθ of θ (cos θ e₁ + sin θ e₂), normalised: the spiral's direction of travel.
        let (sin, cos) = theta.sin_cos();
        let tangent = (self.e1 * (cos - theta * sin) + self.e2 * (sin + theta * cos)).normalize();
        let v = tangent * (self.spiral.speed / self.speed);
        Some(Answer::Move(MotionCommand::twist(Vector6::new(
            v.x, v.y, v.z, 0.0, 0.0, 0.0,
        ))))
    }

    fn waits_for_moment(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spiral_angle_inverts_its_arc_length() {
        let task = crate::task::Task::from_toml(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tasks/peg_in_hole.toml"
            ))
            .unwrap(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/tasks"),
        )
        .unwrap();
        let s = SpiralSearch::of(&task);
        let a = s.spiral.pitch / (2.0 * std::f64::consts::PI);
        for theta in [0.0, 0.3, 1.0, 7.0, 60.0] {
            let length = 0.5 * a * (theta * (1.0f64 + theta * theta).sqrt() + theta.asinh());
            assert!((s.angle_at(length) - theta).abs() < 1e-9, "{theta}");
        }
        // The spiral's plane is across the approach.
        assert!((s.e1.dot(&s.d0)).abs() < 1e-12 && (s.e2.norm() - 1.0).abs() < 1e-12);
    }
}
