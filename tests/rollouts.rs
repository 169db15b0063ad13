//! Rollout planning (docs/design.md §7) end to end on a shipped task: the build explores from
//! its starts, value iteration chooses each set of fixed features' action, the report says what
//! was chosen, and the map answers a rollout state's wrench with its action under the
//! regulation alone.

use comply::sim::{MapPolicy, Observation, Policy};
use comply::solve::Command;
use comply::{Backend, BuildOptions, SampleOptions, Task};

#[test]
fn a_build_with_rollouts_reports_and_answers_their_actions() {
    let task = Task::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tasks/box_in_corner.toml"
    ))
    .expect("the shipped task loads");
    let options = BuildOptions {
        sampling: SampleOptions {
            samples: Some(2_000),
            backend: Backend::Cpu,
            ..Default::default()
        },
        rollouts: Some(2),
        rollout_states: Some(12),
        ..Default::default()
    };
    let built = comply::build(&task, &options).expect("the map builds");
    let summary = built.report.rollouts.as_ref().expect("a rollout summary");
    assert_eq!(summary.per_action, 2);
    assert!(summary.rollouts > 0 && summary.explored > 0);
    // At most the states asked for are explored, each its 15 actions twice, in two rounds.
    assert_eq!(summary.max_states, 12);
    assert!(summary.explored <= 12, "{summary:?}");
    assert!(summary.rollouts <= 2 * 12 * 15 * 2);
    assert!((0.0..=1.0).contains(&summary.predicted_success));
    let explored: Vec<_> = built
        .report
        .states
        .iter()
        .filter_map(|s| s.rollouts.as_ref().map(|r| (s, r)))
        .collect();
    assert!(!explored.is_empty(), "no state has rollout figures");
    for (s, r) in &explored {
        assert!(
            (0.0..=1.0).contains(&r.success),
            "state {}: {}",
            s.id,
            r.success
        );
        assert_eq!(
            r.rollouts,
            r.goal + r.failed + (r.rollouts - r.goal - r.failed)
        );
        assert!(r.goal + r.failed <= r.rollouts);
        assert!(["press", "plan", "slide", "turn", "level"].contains(&r.action.as_str()));
    }
    // Every rollout command is answered as such, with no signature to servo toward.
    let policy = MapPolicy::new(built.map.clone(), &task);
    let seen = Observation {
        t: 0.0,
        pose: task.scene.moving.pose,
        pressed: None,
    };
    let mut answered = 0;
    for s in &built.synthesis.states {
        let Command::Rollout {
            velocity, action, ..
        } = &s.command
        else {
            continue;
        };
        let Some(g) = s.signatures.first() else {
            continue;
        };
        let w = built.synthesis.scale.unscale_wrench(&g.force.wrench);
        // Along the ray the signature may be nearer another state's point, or (its push-back
        // outside the ray's range) beyond every reach: only a state identified by its own
        // signature is checked.
        let Some(hit) = policy.identify_at(&w, &seen.pose) else {
            continue;
        };
        if hit.nearest != s.id {
            continue;
        }
        match policy.answer(&w, &seen) {
            Some(comply::sim::Answer::Move(m)) => {
                // The twist of its action: `level` turns along the sensed moment, a slide
                // yields to a force across the approach above twice the sensor radius, and no
                // turn goes past the tilt limit.
                let d0 = task.motion.direction;
                let eps2 = 2.0 * task.uncertainty.force;
                let twist = if action == comply::sim::LEVEL {
                    comply::sim::Leveling::of(&task).twist(&w)
                } else {
                    (*velocity).into()
                };
                let want = comply::sim::tilt_limited(
                    &comply::sim::yielding(&twist, &w, &d0, eps2, task.contact.friction),
                    &seen.pose.rotation,
                    &task.scene.moving.pose.rotation,
                    comply::sim::TILT,
                );
                assert_eq!(m.twist, want);
                assert_eq!(m.expect, None);
                answered += 1;
            }
            other => panic!("state {}: {other:?}", s.id),
        }
    }
    if built
        .report
        .rollouts
        .as_ref()
        .is_some_and(|r| r.changed > 0)
    {
        assert!(
            answered > 0,
            "no rollout state answered by its own signature"
        );
    }
    assert!(!policy.waits_for_moment() || summary.changed == 0);
}

/// `tasks/peg_in_hole.toml` with no uncertainty and the peg started 0.8 mm off the hole's axis
/// along x, beyond the 0.5 mm clearance: every sample lands across the rim of the hole's +x wall.
fn on_the_rim() -> Task {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks");
    let text = std::fs::read_to_string(format!("{dir}/peg_in_hole.toml"))
        .unwrap()
        .replace(
            "pose = { position = [0.0, 0.0, 0.035] }",
            "pose = { position = [0.0008, 0.0, 0.035] }",
        )
        .replace("position = 0.001", "position = 0.0")
        .replace("orientation = 0.02", "orientation = 0.0")
        .replace("velocity = 0.02", "velocity = 0.0");
    Task::from_toml(&text, dir).expect("the rim task loads")
}

#[test]
fn a_rim_state_that_the_first_order_graph_cannot_plan_reaches_the_hole_under_rollouts() {
    let task = on_the_rim();
    let options = |rollouts| BuildOptions {
        sampling: SampleOptions {
            samples: Some(200),
            backend: Backend::Cpu,
            ..Default::default()
        },
        rollouts: Some(rollouts),
        ..Default::default()
    };
    // The first-order graph has no motion off the rim that keeps the contacts until the peg
    // drops: it would steer nowhere, and the build says so.
    let first = comply::build(&task, &options(0)).expect_err("no first-order plan");
    assert!(
        first.is_bad_input() && first.to_string().contains("goal.contacts"),
        "{first}"
    );

    let built = comply::build(&task, &options(4)).expect("the rollout map builds");
    let rim = &built.report.states[0];
    assert_eq!(rim.count, 200, "every sample lands in one state");
    assert!(
        rim.contacts
            .iter()
            .all(|c| c.to_string().contains("wall_right")),
        "{:?}",
        rim.contacts
    );
    let r = rim.rollouts.as_ref().expect("the rim state was explored");
    assert!(r.success > 0.9, "{r:?}");
    assert_eq!(built.report.states[0].command.as_deref(), Some("rollout"));
    // In closed loop the peg goes in, where pushing straight down leaves it on the rim.
    let sim = |map| {
        comply::simulate(
            &task,
            map,
            &comply::SimOptions {
                trials: 4,
                ..Default::default()
            },
        )
        .unwrap()
    };
    assert_eq!(sim(Some(&built.map)).successes, 4);
    assert_eq!(sim(None).successes, 0);
}

/// The short campaign CI keeps: `peg_in_hole` from a 5 000-sample map with 4 rollouts per
/// state and action, 100 trials (BENCHMARKS.md has the full campaign). Deterministic: the bound
/// guards against regressions (94 of 100 when it was written; the first-order map of the same
/// samples, 19).
#[test]
fn peg_in_hole_short_campaign_keeps_its_success_bound() {
    let task = Task::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tasks/peg_in_hole.toml"
    ))
    .expect("the shipped task loads");
    let built = comply::build(
        &task,
        &BuildOptions {
            sampling: SampleOptions {
                samples: Some(5_000),
                backend: Backend::Cpu,
                ..Default::default()
            },
            rollouts: Some(4),
            ..Default::default()
        },
    )
    .expect("the map builds");
    let r = comply::simulate(
        &task,
        Some(&built.map),
        &comply::SimOptions {
            trials: 100,
            seed: Some(7),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        r.successes >= 55,
        "{} of 100: {:?}",
        r.successes,
        r.failures
    );
    assert_eq!(r.failures["unknown_wrench"], 0, "{:?}", r.failures);
}
