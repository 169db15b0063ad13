//! A short friction campaign with its bound (docs/design.md §15), as CI runs it: the shipped
//! block-tracking map, built frictionless, still tracks at μ = 0.3 (`simulate --friction`); a
//! task written with `friction = 0` runs the frictionless trials themselves; and a peg-in-hole
//! build at μ = 0.3 names the actions that jammed without choosing one that always does.

use comply::{Backend, BuildOptions, SampleOptions, SimOptions, Task};

const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks");

fn shipped(name: &str) -> Task {
    Task::load(format!("{TASKS}/{name}.toml")).expect("the shipped task loads")
}

/// The shipped task with `[contact] friction = mu` written into its text.
fn with_friction(name: &str, mu: f64) -> Task {
    let path = format!("{TASKS}/{name}.toml");
    let text = std::fs::read_to_string(&path).expect("the shipped task reads");
    let at = text.find("[contact]").expect("a [contact] table") + "[contact]".len();
    let text = format!("{}\nfriction = {mu}{}", &text[..at], &text[at..]);
    Task::from_toml(&text, TASKS).expect("the task with friction loads")
}

fn cpu(samples: u64) -> SampleOptions {
    SampleOptions {
        samples: Some(samples),
        backend: Backend::Cpu,
        ..Default::default()
    }
}

#[test]
fn a_frictionless_tracking_map_keeps_tracking_at_a_friction_of_three_tenths() {
    let task = shipped("block_tracking");
    let built = comply::build(
        &task,
        &BuildOptions {
            sampling: cpu(200_000),
            ..Default::default()
        },
    )
    .expect("the map builds");
    let run = |friction| {
        comply::simulate(
            &task,
            Some(&built.map),
            &SimOptions {
                trials: 60,
                seed: Some(101),
                friction,
                ..Default::default()
            },
        )
        .expect("the campaign runs")
    };
    let rough = run(Some(0.3));
    assert_eq!(rough.friction, 0.3);
    // 200 of 200 at seed 101 with the 10⁶-sample map (BENCHMARKS.md); the bound leaves room for
    // the smaller map.
    assert!(
        rough.successes >= 54,
        "{} of 60 at μ = 0.3: {:?}",
        rough.successes,
        rough.failures
    );
    // Out of range is bad input, not a campaign.
    let bad = comply::simulate(
        &task,
        Some(&built.map),
        &SimOptions {
            friction: Some(-0.1),
            ..Default::default()
        },
    );
    assert!(matches!(bad, Err(e) if e.is_bad_input()));
}

#[test]
fn a_task_written_frictionless_runs_the_frictionless_trials() {
    let plain = shipped("block_tracking");
    let zero = with_friction("block_tracking", 0.0);
    assert_eq!(
        plain.fingerprint, zero.fingerprint,
        "friction = 0 is the default"
    );
    let rough = with_friction("block_tracking", 0.3);
    assert_ne!(plain.fingerprint, rough.fingerprint);
    let options = SimOptions {
        trials: 3,
        seed: Some(5),
        ..Default::default()
    };
    for k in 0..3 {
        let a = comply::simulate_trial(&plain, None, &options, k).unwrap();
        let b = comply::simulate_trial(&zero, None, &options, k).unwrap();
        assert_eq!(a, b, "trial {k}: the same periods, bit for bit");
        let c = comply::simulate_trial(&rough, None, &options, k).unwrap();
        assert_ne!(a.trace, c.trace, "trial {k}: friction changes the motion");
    }
}

#[test]
fn a_rough_peg_in_hole_build_names_its_jams_and_avoids_them() {
    let task = with_friction("peg_in_hole", 0.3);
    let built = comply::build(
        &task,
        &BuildOptions {
            sampling: cpu(5_000),
            rollouts: Some(2),
            // The default's 64, not the shipped task's 192: the jams are met well within them,
            // and CI's two cores pay for every state explored.
            rollout_states: Some(64),
            ..Default::default()
        },
    )
    .expect("the map builds");
    let summary = built.report.rollouts.as_ref().expect("a rollout summary");
    let jams = summary.failures.get("jammed").copied().unwrap_or(0);
    let mut named = 0;
    for s in &built.report.states {
        let Some(r) = &s.rollouts else { continue };
        for j in &r.jammed {
            named += 1;
            assert!(
                j.jammed >= 1 && j.jammed <= j.rollouts,
                "state {}: {j:?}",
                s.id
            );
            // An action that jammed in every rollout never reaches the goal: where another
            // does, the policy does not choose it.
            if j.jammed == j.rollouts && r.success > 0.0 && !r.borrowed {
                let v: [f64; 6] = j.velocity;
                assert!(
                    !(j.action == r.action && v == r.velocity),
                    "state {} chose `{}`, which jammed in all its {} rollouts",
                    s.id,
                    j.action,
                    j.rollouts
                );
            }
        }
    }
    assert!(
        named == 0 || jams > 0,
        "{named} jammed actions named, no jammed rollout"
    );
    eprintln!("{jams} jammed rollouts; {named} jammed actions named over the states");
}

#[test]
fn an_edge_edge_artefact_at_the_last_pose_does_not_end_a_rough_trial_in_physics() {
    // Push trial 15 of peg_in_hole at μ = 0.1, seed 101: the peg slides down the hole's wall with
    // an edge–edge contact found 0.48 mm deep at the last period's pose (the EE test's
    // discontinuity), which the settle once tried to undo; with friction that had no solution
    // and the trial failed `physics`. It now presses on, as the frictionless trial does.
    let task = shipped("peg_in_hole");
    let options = SimOptions {
        trials: 16,
        seed: Some(101),
        friction: Some(0.1),
        ..Default::default()
    };
    let r = comply::simulate_trial(&task, None, &options, 15).unwrap();
    assert_ne!(r.outcome, Err(comply::sim::Failure::Physics));
}
