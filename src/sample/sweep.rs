//! The sweep of the moving part along its commanded direction to the first touch, with parry's
//! time of impact against every fixed piece whose bounds the swept bounds reach.

use crate::geometry::{Aabb, Primitive, Scene};
use crate::math::{Pose, Pt3, Vec3, to_parry};
use parry3d_f64::query::{self, ShapeCastOptions, ShapeCastStatus};
use parry3d_f64::shape::Shape;

/// Where a sweep ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SweepOutcome {
    /// The first touch at distance `s` (m) along the direction, with fixed piece `piece`.
    Touch {
        /// Distance travelled along the unit direction (m).
        s: f64,
        /// Index of the fixed piece touched (`Scene::pieces`).
        piece: usize,
    },
    /// Nothing touched within the travel.
    Missed,
    /// The part already overlaps a fixed piece at the start.
    StartOverlap,
}

/// The collision shapes of a scene, built once.
pub struct Sweeper {
    moving: Box<dyn Shape>,
    moving_vertices: Vec<Pt3>,
    pieces: Vec<(parry3d_f64::math::Pose, Box<dyn Shape>, Aabb)>,
    travel: f64,
}

#[allow(
    clippy::expect_used,
    reason = "task validation builds every collision shape once and refuses a mesh parry cannot take"
)]
fn parry_shape(p: &Primitive) -> Box<dyn Shape> {
    p.collision_shape()
        .expect("task validation checked that parry takes every convex mesh")
}

impl Sweeper {
    /// `travel`: the longest sweep (m).
    pub fn new(scene: &Scene, travel: f64) -> Self {
        Sweeper {
            moving: parry_shape(&scene.moving.primitive),
            moving_vertices: scene.moving.shape.vertices.clone(),
            pieces: scene
                .pieces
                .iter()
                .map(|p| (to_parry::pose(&p.pose), parry_shape(&p.primitive), p.aabb))
                .collect(),
            travel,
        }
    }

    /// Sweeps from `start` along the unit `direction`; the earliest touch over all pieces wins.
    pub fn sweep(&self, start: &Pose, direction: &Vec3) -> SweepOutcome {
        let at_start = self
            .moving_vertices
            .iter()
            .fold(Aabb::empty(), |b, v| b.include(&(start * v)));
        let shift = direction * self.travel;
        let swept = at_start.union(&Aabb {
            min: at_start.min + shift,
            max: at_start.max + shift,
        });
        let pose = to_parry::pose(start);
        let velocity = to_parry::vector(direction);
        let options = ShapeCastOptions {
            max_time_of_impact: self.travel,
            target_distance: 0.0,
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };
        let mut best: Option<(f64, usize)> = None;
        for (i, (piece_pose, shape, aabb)) in self.pieces.iter().enumerate() {
            if !swept.overlaps(aabb, 1e-9) {
                continue;
            }
            #[allow(
                clippy::expect_used,
                reason = "parry's dispatcher supports every pair of the convex shapes comply builds (boxes and convex polyhedra)"
            )]
            let hit = query::cast_shapes(
                &pose,
                velocity,
                self.moving.as_ref(),
                piece_pose,
                parry3d_f64::math::Vector::ZERO,
                shape.as_ref(),
                options,
            )
            .expect("parry supports every primitive comply builds");
            let Some(hit) = hit else { continue };
            if hit.status == ShapeCastStatus::PenetratingOrWithinTargetDist
                && hit.time_of_impact <= 0.0
            {
                return SweepOutcome::StartOverlap;
            }
            if best.is_none_or(|(s, _)| hit.time_of_impact < s) {
                best = Some((hit.time_of_impact, i));
            }
        }
        match best {
            Some((s, piece)) => SweepOutcome::Touch { s, piece },
            None => SweepOutcome::Missed,
        }
    }
}
