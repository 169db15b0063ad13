//! The strategies a cell would run instead of a map, as simulator baselines on the same seeds
//! (docs/design.md §9): `push`, the nominal motion ([`Nominal`]), and `spiral`, the spiral search
//! force-controlled cells ship ([`SpiralSearch`]).

use super::trial::{Answer, MotionCommand, Nominal, Observation, Policy};
use crate::math::{Vec3, Wrench};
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
}

impl Baseline {
    /// `push` or `spiral`: the name reports and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Push => "push",
            Baseline::Spiral => "spiral",
        }
    }

    /// The baseline named `name`.
    pub fn parse(name: &str) -> Option<Baseline> {
        [Baseline::Push, Baseline::Spiral]
            .into_iter()
            .find(|b| b.name() == name)
    }

    /// This baseline for `task`, its parameters from the task's `[sim]` table.
    pub fn policy(self, task: &Task) -> Box<dyn Policy> {
        match self {
            Baseline::Push => Box::new(Nominal::of(task)),
            Baseline::Spiral => Box::new(SpiralSearch::of(task)),
        }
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
        let seed = if d0.x.abs() < 0.9 {
            Vec3::x()
        } else {
            Vec3::y()
        };
        let e1 = (seed - d0 * d0.dot(&seed)).normalize();
        let e2 = d0.cross(&e1);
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
