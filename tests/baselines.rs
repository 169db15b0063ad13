//! The baselines a map must beat, run on the same seeds (docs/design.md §9): a spiral search
//! finds a hole the nominal push misses, deterministically, and its parameters are checked as
//! every `[sim]` key is.

mod common;

use comply::sim::Baseline;
use comply::{SimOptions, Task};

/// `tasks/peg_in_hole.toml` with no uncertainty and the peg started `(dx, dy)` off the hole's
/// axis, so that it lands on the walls' tops.
fn off_centre(dx: f64, dy: f64) -> Task {
    let dir = common::tasks_dir();
    let text = std::fs::read_to_string(dir.join("peg_in_hole.toml"))
        .unwrap()
        .replace(
            "pose = { position = [0.0, 0.0, 0.035] }",
            &format!("pose = {{ position = [{dx}, {dy}, 0.035] }}"),
        )
        .replace("position = 0.001", "position = 0.0")
        .replace("orientation = 0.02", "orientation = 0.0")
        .replace("velocity = 0.02", "velocity = 0.0")
        .replace("force = 0.5", "force = 0.0");
    Task::from_toml(&format!("{text}\n[sim]\ntime_limit = 30.0\n"), &dir)
        .expect("the off-centre task loads")
}

fn trial(task: &Task, baseline: Baseline) -> comply::sim::TrialResult {
    let options = SimOptions {
        trials: 1,
        baseline,
        ..Default::default()
    };
    comply::simulate_trial(task, None, &options, 0).expect("the trial runs")
}

#[test]
fn a_spiral_search_finds_a_hole_off_centre_that_the_push_misses() {
    // 1.5 mm and 1 mm off: the peg's corner rests on two walls, 1 mm beyond the 0.5 mm
    // clearance.
    let task = off_centre(0.0015, 0.001);
    let spiral = trial(&task, Baseline::Spiral);
    assert_eq!(spiral.outcome, Ok(()), "{spiral:?}");
    let push = trial(&task, Baseline::Push);
    assert!(
        push.outcome.is_err(),
        "the push cannot leave the walls' tops"
    );
    // Deterministic: the same trial twice is the same trial.
    assert_eq!(trial(&task, Baseline::Spiral), spiral);
    // The search is an Archimedean spiral of 0.5 mm per turn at 5 mm/s: reaching 1.8 mm off
    // (plus pressing and pushing home) takes seconds, not the whole time limit.
    let t = spiral.time_to_goal.unwrap();
    assert!(t > 1.0 && t < 15.0, "{t} s");
}

#[test]
fn a_tilt_insertion_enters_a_chamfer_less_hole_whose_clearance_is_below_the_position_error() {
    // `peg_in_hole` with its 1 mm position error alone (the hole's 0.5 mm clearance is below
    // it): pushing straight down leaves the pegs that land across a rim there; tilted 5° toward
    // the hole's axis, slid until the leading edge catches, and turned upright, every one goes in.
    let text = std::fs::read_to_string(common::tasks_dir().join("peg_in_hole.toml"))
        .unwrap()
        .replace("orientation = 0.02", "orientation = 0.0")
        .replace("velocity = 0.02", "velocity = 0.0")
        .replace("force = 0.5", "force = 0.0");
    let task = Task::from_toml(&text, common::tasks_dir()).unwrap();
    let options = |baseline| SimOptions {
        trials: 16,
        baseline,
        ..Default::default()
    };
    let tilt = comply::simulate(&task, None, &options(Baseline::Tilt)).unwrap();
    let push = comply::simulate(&task, None, &options(Baseline::Push)).unwrap();
    assert_eq!(tilt.successes, 16, "{:?}", tilt.failures);
    assert!(push.successes <= 12, "push {} of 16", push.successes);
    // Deterministic: the same trial twice is the same trial.
    assert_eq!(trial(&task, Baseline::Tilt), trial(&task, Baseline::Tilt));
}

#[test]
fn the_campaign_report_names_its_controller() {
    let task = common::shipped("peg_in_hole");
    let options = |baseline| SimOptions {
        trials: 4,
        baseline,
        ..Default::default()
    };
    let spiral = comply::simulate(&task, None, &options(Baseline::Spiral)).unwrap();
    assert_eq!(
        (spiral.map.as_str(), spiral.controller.as_str()),
        ("none", "spiral")
    );
    let push = comply::simulate(&task, None, &options(Baseline::Push)).unwrap();
    assert_eq!(push.controller, "push");
    assert_eq!((spiral.seed, spiral.trials), (push.seed, push.trials));
}

#[test]
fn search_parameters_out_of_range_are_bad_input_naming_the_key_and_line() {
    for (setting, key) in [
        ("spiral_pitch = -0.001", "sim.spiral_pitch"),
        ("spiral_speed = 0.0", "sim.spiral_speed"),
        ("drop = 1e308", "sim.drop"),
        ("tilt_angle = 0.8", "sim.tilt_angle"),
        ("tilt_angle = -0.1", "sim.tilt_angle"),
    ] {
        let text = std::fs::read_to_string(common::tasks_dir().join("peg_in_hole.toml")).unwrap();
        let text = format!("{text}\n[sim]\n{setting}\n");
        let line = text.lines().count();
        let e = Task::from_toml(&text, common::tasks_dir()).unwrap_err();
        assert!(e.is_bad_input());
        let message = e.to_string();
        assert!(
            message.contains(&format!("`{key}`")) && message.contains(&format!(":{line}:")),
            "{setting}: {message}"
        );
    }
}
