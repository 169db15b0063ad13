//! Every reason a trial can fail (docs/design.md §9), each provoked on a case where it is the
//! right verdict: hand-made policies for the policy's own verdicts (an unknown wrench, an
//! unrecoverable state, a part lifted off the goal while tracking), a force limit below the
//! regulated push for `over_force`, a part started inside the block for `physics`, a slide that
//! friction holds for `jammed`, and trials of the nominal push baseline (`simulate --no-map`, seed
//! 101) that the campaigns recorded as `timeout` and `left_goal` — run again here, deterministic,
//! with the trace to show why.

use comply::Task;
use comply::math::Wrench;
use comply::math::{Vec3, pose_from};
use comply::sim::{Answer, Failure, MotionCommand, Nominal, Observation, Policy, run_trial};
use nalgebra::Vector6;
use std::path::Path;

fn shipped(name: &str) -> Task {
    let path = format!("{}/tasks/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    comply::task::load(Path::new(&path)).unwrap()
}

/// `block_tracking` with no pose or direction uncertainty: the peg comes down flat on the block.
fn flat_approach() -> Task {
    let mut task = shipped("block_tracking");
    task.uncertainty.position = 0.0;
    task.uncertainty.orientation = 0.0;
    task.uncertainty.velocity = 0.0;
    task
}

/// One answer, whatever the wrench.
struct Always(Option<Answer>);

impl Policy for Always {
    fn answer(&self, _: &Wrench, _: &Observation) -> Option<Answer> {
        self.0
    }
}

fn outcome(task: &Task, policy: &dyn Policy, seed: u32, trial: u64) -> Result<(), Failure> {
    run_trial(task, policy, seed, trial, false).outcome
}

#[test]
fn a_wrench_the_policy_does_not_know_is_unknown_wrench() {
    let task = flat_approach();
    let r = run_trial(&task, &Always(None), 1, 0, true);
    assert_eq!(r.outcome, Err(Failure::UnknownWrench));
    // Asked only once pressed: the last sensed push-back is near f_ref.
    let last = r.trace.last().unwrap();
    assert!(
        last.sensed[2] > 0.7 * task.sim.f_ref,
        "fz = {}",
        last.sensed[2]
    );
}

#[test]
fn a_state_with_no_path_to_the_goal_is_unrecoverable() {
    let task = flat_approach();
    assert_eq!(
        outcome(&task, &Always(Some(Answer::Unrecoverable)), 1, 0),
        Err(Failure::Unrecoverable)
    );
}

#[test]
fn a_part_pressed_still_that_never_reaches_the_goal_times_out() {
    let mut task = flat_approach();
    task.sim.time_limit = 3.0;
    let hold = Always(Some(Answer::Move(MotionCommand::twist(Vector6::zeros()))));
    let r = run_trial(&task, &hold, 1, 0, true);
    assert_eq!(r.outcome, Err(Failure::Timeout));
    let periods = (task.sim.time_limit / task.sim.period).ceil() as usize;
    assert!(r.trace.len() >= periods - 1, "{} rows", r.trace.len());
}

#[test]
fn a_force_above_the_limit_on_a_settled_part_is_over_force() {
    // The regulation presses to f_ref = 10 N; a 5 N limit is passed on the way, by a part the
    // contact model settled (not a held one, which would be physics).
    let mut task = flat_approach();
    task.sim.max_force = 5.0;
    let r = run_trial(&task, &Nominal::of(&task), 1, 0, true);
    assert_eq!(r.outcome, Err(Failure::OverForce));
    let last = r.trace.last().unwrap();
    assert!(last.sensed.fixed_rows::<3>(0).norm() > 5.0);
}

#[test]
fn lifting_off_the_goal_face_while_tracking_is_lost_contact() {
    // The peg starts on its −x edge (the goal) near the block's middle, and the policy lifts it.
    let mut task = flat_approach();
    let theta: f64 = -0.1;
    let drop = -0.015 * theta.sin() + 0.05 * theta.cos();
    task.scene.moving.pose = pose_from(Vec3::new(0.0, 0.0, drop), Vec3::new(0.0, theta, 0.0));
    let up = Always(Some(Answer::Move(MotionCommand::twist(Vector6::new(
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
    )))));
    let r = run_trial(&task, &up, 1, 0, true);
    assert_eq!(r.outcome, Err(Failure::LostContact));
    assert_eq!(r.time_to_goal, Some(0.0), "it held the goal first");
    let last = r.trace.last().unwrap();
    assert!(
        last.position.x < 0.05,
        "over the block, at x = {}",
        last.position.x
    );
}

#[test]
fn the_nominal_push_slides_off_the_block_in_the_wrong_state_left_goal() {
    // Trial 0 of the campaigns' `block_tracking --no-map`, seed 101.
    assert_eq!(
        outcome(
            &shipped("block_tracking"),
            &Nominal::of(&shipped("block_tracking")),
            101,
            0
        ),
        Err(Failure::LeftGoal)
    );
}

#[test]
fn the_nominal_push_on_peg_in_hole_presses_on_the_rim_until_it_times_out() {
    // The campaigns' `peg_in_hole --no-map`, seed 101: trial 0 presses on the rim until the time
    // limit. (Its trial 2 used to wedge the peg where the contact model held it, `physics`: a
    // deep edge–edge contact at the last pose that the settle tried to undo, docs/design.md §9.)
    let task = shipped("peg_in_hole");
    let push = Nominal::of(&task);
    assert_eq!(outcome(&task, &push, 101, 0), Err(Failure::Timeout));
    assert_ne!(outcome(&task, &push, 101, 2), Err(Failure::Physics));
}

#[test]
fn a_part_started_inside_the_block_that_no_step_can_free_is_physics() {
    // The peg's bottom 5 mm inside the block: a period may move it only δ plus the command, so
    // the contact model cannot bring it out without penetrating.
    let mut task = flat_approach();
    task.scene.moving.pose = pose_from(Vec3::new(0.0, 0.0, 0.045), Vec3::zeros());
    assert_eq!(
        outcome(&task, &Nominal::of(&task), 1, 0),
        Err(Failure::Physics)
    );
}

#[test]
fn a_part_that_friction_holds_against_the_tracking_push_is_jammed() {
    // Flat on the block at f_ref = 10 N and told to slide along +x, expecting the flat peg's
    // signature (so the moments are left to the stiffness, not servoed: the peg does not tip
    // over its leading edge): the force servo holds the spring's pull across at
    // speed / k_f = 20 N, below μ f_n = 30 N at μ = 3, so the peg does not move, and past the
    // time limit the trial is jammed, not a timeout.
    let mut task = flat_approach();
    task.sim.time_limit = 16.0;
    assert!(comply::sim::jam_time(&task) <= 12.0);
    let slide = Always(Some(Answer::Move(MotionCommand {
        twist: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        expect: Some(Vector6::new(0.0, 0.0, task.sim.f_ref, 0.0, 0.0, 0.0)),
        state: None,
        next: None,
    })));
    task.contact.friction = 3.0;
    let r = run_trial(&task, &slide, 1, 0, true);
    assert_eq!(r.outcome, Err(Failure::Jammed));
    // Still over the last jam time.
    let still = (comply::sim::jam_time(&task) / task.sim.period) as usize;
    let (first, last) = (&r.trace[r.trace.len() - still], r.trace.last().unwrap());
    assert!(
        (last.position - first.position).norm() < task.contact.tolerance,
        "moved {:?}",
        last.position - first.position
    );
    // Without friction the same command slides the peg off the block.
    task.contact.friction = 0.0;
    assert_ne!(outcome(&task, &slide, 1, 0), Err(Failure::Jammed));
    // Pressed still, with nothing across for friction to hold, it times out.
    task.contact.friction = 3.0;
    let hold = Always(Some(Answer::Move(MotionCommand::twist(Vector6::zeros()))));
    assert_eq!(outcome(&task, &hold, 1, 0), Err(Failure::Timeout));
}

/// Every reason, by an exhaustive match: a new one does not compile here until it is listed
/// (and given its test above).
fn listed(f: Failure) -> Failure {
    match f {
        Failure::Timeout
        | Failure::OverForce
        | Failure::LostContact
        | Failure::LeftGoal
        | Failure::Unrecoverable
        | Failure::UnknownWrench
        | Failure::Physics
        | Failure::Jammed => f,
    }
}

#[test]
fn every_failure_reason_has_its_own_key() {
    let keys: std::collections::BTreeSet<&str> =
        Failure::ALL.iter().map(|&f| listed(f).key()).collect();
    assert_eq!(keys.len(), Failure::ALL.len());
    // As many as the arms of `listed`'s exhaustive match: `ALL` misses none.
    assert_eq!(Failure::ALL.len(), 8);
}
