//! The closed-form separating-axis sweep that the CPU sampler runs (`sample::SatSweeper`, the
//! GPU's algorithm in f64) against parry's time of impact (`sample::Sweeper`), its reference: on
//! every shipped task, sample by sample, the same outcome and the same touch distance.

mod common;

use comply::math::{Pose, Vec3};
use comply::sample::{SatSweeper, SweepOutcome, Sweeper, draw_sample};
use nalgebra::{Translation3, UnitQuaternion};

/// The shipped tasks, one per kind of scene: boxes, a union of box pieces, convex meshes, a
/// non-convex fixed mesh used as its surface.
const TASKS: [&str; 6] = [
    "block_tracking",
    "cube_on_plane",
    "box_in_corner",
    "peg_in_hole",
    "mesh_block_tracking",
    "rect_peg_tray",
];

#[test]
fn the_separating_axis_sweep_touches_where_parry_does_on_every_shipped_task() {
    for name in TASKS {
        let task = common::shipped(name);
        let travel = task.motion.travel;
        let (sat, parry) = (
            SatSweeper::new(&task.scene, travel),
            Sweeper::new(&task.scene, travel),
        );
        let (mut touches, mut worst) = (0, 0.0f64);
        for index in 0..20_000 {
            let draw = draw_sample(&task, task.sampling.seed, index);
            let (a, b) = (
                sat.sweep(&draw.start, &draw.direction),
                parry.sweep(&draw.start, &draw.direction),
            );
            match (a, b) {
                (SweepOutcome::Touch { s, .. }, SweepOutcome::Touch { s: t, .. }) => {
                    touches += 1;
                    worst = worst.max((s - t).abs());
                    assert!(
                        (s - t).abs() <= 1e-9,
                        "{name} sample {index}: sat {s}, parry {t}"
                    );
                }
                (x, y) => assert_eq!(x, y, "{name} sample {index}"),
            }
        }
        println!("{name}: {touches} touches, largest difference {worst:.1e} m");
        assert!(touches > 10_000, "{name}: {touches} touches");
    }
}

#[test]
fn a_sweep_started_in_the_bore_and_beside_it_agrees_with_parry() {
    // Starts placed by hand against the tray's surface: inside the bore (touching the floor
    // after 5 mm), overlapping a wall, and above the top beside the mouth.
    let task = common::shipped("rect_peg_tray");
    let (sat, parry) = (
        SatSweeper::new(&task.scene, task.motion.travel),
        Sweeper::new(&task.scene, task.motion.travel),
    );
    let down = Vec3::new(0.0, 0.0, -1.0);
    for (x, z) in [
        (0.0, -0.005),
        (0.001, -0.005),
        (0.008, 0.002),
        (-0.0049, 0.001),
    ] {
        let start = Pose::translation(x, 0.0, z);
        let (a, b) = (sat.sweep(&start, &down), parry.sweep(&start, &down));
        match (a, b) {
            (SweepOutcome::Touch { s, .. }, SweepOutcome::Touch { s: t, .. }) => {
                assert!((s - t).abs() <= 1e-9, "({x}, {z}): {s} vs {t}")
            }
            (a, b) => assert_eq!(a, b, "({x}, {z})"),
        }
    }
}

#[test]
fn a_cube_dropped_on_a_slab_touches_after_its_gap_and_tilted_at_its_lowest_corner() {
    let t = common::cube_on_plane();
    let sat = SatSweeper::new(&t.scene, t.motion.travel);
    let down = Vec3::new(0.0, 0.0, -1.0);
    // The cube's bottom at 0.075 m above the slab's top: it falls 0.075 m.
    match sat.sweep(&t.scene.moving.pose, &down) {
        SweepOutcome::Touch { s, piece: 0 } => assert!((s - 0.075).abs() < 1e-12, "{s}"),
        other => panic!("{other:?}"),
    }
    // Sideways it misses; started inside the slab it overlaps.
    assert_eq!(
        sat.sweep(&t.scene.moving.pose, &Vec3::x()),
        SweepOutcome::Missed
    );
    assert_eq!(
        sat.sweep(&Pose::translation(0.0, 0.0, 0.0), &down),
        SweepOutcome::StartOverlap
    );
    // Tilted, it falls until its lowest corner is on the slab.
    let start = Pose::from_parts(
        Translation3::new(0.0, 0.0, 0.1),
        UnitQuaternion::from_scaled_axis(Vec3::new(0.3, 0.2, 0.1)),
    );
    let lowest = t
        .scene
        .moving
        .shape
        .vertices
        .iter()
        .map(|v| (start * v).z)
        .fold(f64::INFINITY, f64::min);
    match sat.sweep(&start, &down) {
        SweepOutcome::Touch { s, .. } => assert!((s - lowest).abs() < 1e-12, "{s} {lowest}"),
        other => panic!("{other:?}"),
    }
}
