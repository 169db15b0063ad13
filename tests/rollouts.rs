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
        rollouts: 2,
        ..Default::default()
    };
    let built = comply::build(&task, &options).expect("the map builds");
    let summary = built.report.rollouts.as_ref().expect("a rollout summary");
    assert_eq!(summary.per_action, 2);
    assert!(summary.rollouts > 0 && summary.explored > 0);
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
        assert!(["press", "plan", "slide", "turn"].contains(&r.action.as_str()));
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
        let Command::Rollout { velocity, .. } = &s.command else {
            continue;
        };
        let Some(g) = s.signatures.first() else {
            continue;
        };
        let w = built.synthesis.scale.unscale_wrench(&g.force.wrench);
        // Along the ray the signature may be nearer another state's point, or (its push-back
        // outside the ray's range) beyond every reach: only a state identified by its own
        // signature is checked.
        let Some(hit) = policy.identify(&w) else {
            continue;
        };
        if hit.nearest != s.id {
            continue;
        }
        match policy.answer(&w, &seen) {
            Some(comply::sim::Answer::Move(m)) => {
                assert_eq!(<[f64; 6]>::from(m.twist), *velocity);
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
