//! The closed loop on hand-built cases: a peg already in the goal state slides off the block
//! along +x under the nominal tracking command; trials are deterministic.

use comply::math::{Vec3, pose_from};
use comply::sim::{Nominal, run_trial};
use comply::task::Task;
use std::path::Path;

/// block_tracking with no pose or direction uncertainty, the peg tilted by −0.1 rad about y so
/// that its −x bottom edge rests on the block's top face near the block's +x edge.
fn peg_in_line_contact() -> Task {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/block_tracking.toml");
    let mut task = comply::task::load(Path::new(path)).unwrap();
    task.uncertainty.position = 0.0;
    task.uncertainty.orientation = 0.0;
    task.uncertainty.velocity = 0.0;
    let theta: f64 = -0.1;
    // The −x bottom vertices' height below the reference point after the tilt.
    let drop = -0.015 * theta.sin() + 0.05 * theta.cos();
    task.scene.moving.pose = pose_from(Vec3::new(0.07, 0.0, drop), Vec3::new(0.0, theta, 0.0));
    task
}

#[test]
fn a_peg_already_in_the_goal_state_slides_to_free_space() {
    let task = peg_in_line_contact();
    let r = run_trial(&task, &Nominal::of(&task), 7, 0, true);
    assert_eq!(
        r.outcome,
        Ok(()),
        "last rows: {:?}",
        &r.trace[r.trace.len().saturating_sub(3)..]
    );
    assert_eq!(r.time_to_goal, Some(0.0));
    // It tracked: the peg moved along +x past the block's edge at x = 0.1.
    let last = r.trace.last().unwrap();
    assert!(last.position.x > 0.1, "ended at x = {}", last.position.x);
    // While tracking, the normal force is regulated near f_ref (10 N).
    let mid = &r.trace[r.trace.len() / 2];
    assert!(
        (mid.sensed[2] - task.sim.f_ref).abs() < 3.0,
        "fz = {}",
        mid.sensed[2]
    );
}

#[test]
fn the_same_seed_gives_the_same_trial() {
    let task = peg_in_line_contact();
    let a = run_trial(&task, &Nominal::of(&task), 3, 5, true);
    let b = run_trial(&task, &Nominal::of(&task), 3, 5, true);
    assert_eq!(a, b);
}

/// A trial copied at a period and resumed with its own noise stream runs on exactly as the
/// original does: the copy carries everything the trial needs (what rollouts rely on).
#[test]
fn a_trial_resumed_from_a_copy_runs_on_as_the_original() {
    use comply::sim::{Stepper, Trial};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/peg_in_hole.toml");
    let task = comply::task::load(Path::new(path)).unwrap();
    let policy = Nominal::of(&task);
    let whole = run_trial(&task, &policy, 11, 2, false);
    let mut stepper = Stepper::new(&task);
    let mut run = Trial::start(&task, 11, 2);
    for _ in 0..40 {
        assert!(!stepper.period(&mut run, &policy, false), "ended early");
    }
    let mut copy = run.resumed((11, 2));
    assert_eq!(copy.periods(), 40);
    while !stepper.period(&mut copy, &policy, false) {}
    assert_eq!(copy.result().outcome, whole.outcome);
    assert_eq!(copy.result().time_to_goal, whole.time_to_goal);
    assert_eq!(copy.result().peak_force, whole.peak_force);
    // Another noise stream is another trial from the same period on.
    let mut other = run.resumed((12, 2));
    while !stepper.period(&mut other, &policy, false) {}
    assert_ne!(other.result().peak_force, whole.peak_force);
}
