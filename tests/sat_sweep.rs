//! The closed-form separating-axis sweep that the CPU sampler runs (`sample::SatSweeper`, the
//! GPU's algorithm in f64) against parry's time of impact (`sample::Sweeper`), its reference: on
//! every shipped task, sample by sample, the same outcome and the same touch distance.

mod common;

use comply::sample::{SatSweeper, SweepOutcome, Sweeper, draw_sample};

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
    let down = comply::math::Vec3::new(0.0, 0.0, -1.0);
    for (x, z) in [
        (0.0, -0.005),
        (0.001, -0.005),
        (0.008, 0.002),
        (-0.0049, 0.001),
    ] {
        let start = comply::math::Pose::translation(x, 0.0, z);
        let (a, b) = (sat.sweep(&start, &down), parry.sweep(&start, &down));
        match (a, b) {
            (SweepOutcome::Touch { s, .. }, SweepOutcome::Touch { s: t, .. }) => {
                assert!((s - t).abs() <= 1e-9, "({x}, {z}): {s} vs {t}")
            }
            (a, b) => assert_eq!(a, b, "({x}, {z})"),
        }
    }
}
