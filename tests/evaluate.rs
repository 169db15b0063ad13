//! `contact::evaluate` is the twin of the classifier: on every contact the classifier finds it
//! gives the same point, normal and gap; away from contact it measures the separation.

mod common;

use comply::contact::{ContactKind, evaluate, parse_contact_label};
use comply::math::{Pose, Pt3, Vec3};
use comply::sample::{CpuSampler, SampleOutcome};
use nalgebra::{Translation3, UnitQuaternion};

#[test]
fn evaluate_agrees_with_the_classifier_on_every_classified_contact() {
    let mut kinds = [0usize; 3];
    for name in [
        "block_tracking",
        "peg_in_hole",
        "box_in_corner",
        "cube_on_plane",
    ] {
        let task = common::shipped(name);
        let sampler = CpuSampler::new(&task);
        let mut classifier = sampler.classifier();
        for index in 0..3_000 {
            let SampleOutcome::Touch { pose, .. } = sampler.outcome(index, &mut classifier) else {
                continue;
            };
            for c in classifier.classify(&pose).to_vec() {
                let e = evaluate(&task.scene, c.id, &pose);
                assert!((e.point - c.point).norm() < 1e-12, "{name} #{index}: point");
                assert!(
                    (e.normal - c.normal).norm() < 1e-12,
                    "{name} #{index}: normal"
                );
                assert!((e.gap - c.gap).abs() < 1e-12, "{name} #{index}: gap");
                kinds[c.id.kind() as usize] += 1;
            }
        }
    }
    assert!(
        kinds.iter().all(|&k| k > 0),
        "every kind of contact is covered: {kinds:?}"
    );
}

#[test]
fn away_from_contact_the_gap_is_the_separation_and_the_normal_keeps_its_side() {
    let task = common::cube_on_plane();
    let pose = Pose::from_parts(
        Translation3::new(0.0, 0.0, 0.025 + 0.01),
        UnitQuaternion::identity(),
    );
    let sv = parse_contact_label(&task.scene, "plane:+z / cube:-x-y-z").unwrap();
    let c = evaluate(&task.scene, sv, &pose);
    assert!((c.gap - 0.01).abs() < 1e-12 && (c.normal - Vec3::z()).norm() < 1e-15);
    assert!((c.point - Pt3::new(-0.025, -0.025, 0.01)).norm() < 1e-12);

    // Parallel edges: the cube's −x−z edge runs along y at x = 0.475, z = 0.01, from y = 0.51;
    // the plane's +x+z edge along y at x = 0.5, z = 0, ending at y = 0.5. Clamped closest
    // points; the normal is the direction between them, from fixed to moving.
    let ee = parse_contact_label(&task.scene, "cube:-x-z x plane:+x+z").unwrap();
    assert_eq!(ee.kind(), ContactKind::EdgeEdge);
    let pose = Pose::from_parts(
        Translation3::new(0.5, 0.5 + 0.025 + 0.01, 0.025 + 0.01),
        UnitQuaternion::identity(),
    );
    let c = evaluate(&task.scene, ee, &pose);
    let between = Vec3::new(-0.025, 0.01, 0.01);
    assert!((c.gap - between.norm()).abs() < 1e-12, "{c:?}");
    assert!((c.normal - between.normalize()).norm() < 1e-12);
    assert!((c.point - Pt3::new(0.4875, 0.505, 0.005)).norm() < 1e-12);

    // Crossing edges beyond an end: the cube's −y−z edge (along x, at y = 0.52, z = 0.01) over
    // the plane's +x+z edge (along y, ending at y = 0.5): the lines cross past the plane edge's
    // end. Normal ±(ê₁ × ê₂) = ±z, turned away from the plane.
    let ee = parse_contact_label(&task.scene, "cube:-y-z x plane:+x+z").unwrap();
    let pose = Pose::from_parts(
        Translation3::new(0.5, 0.5 + 0.025 + 0.02, 0.025 + 0.01),
        UnitQuaternion::identity(),
    );
    let c = evaluate(&task.scene, ee, &pose);
    assert!((c.normal - Vec3::z()).norm() < 1e-12, "{c:?}");
    // Closest points: on the plane's edge its end (0.5, 0.5, 0); on the cube's edge (0.5, 0.52, 0.01).
    assert!(
        (c.point - Pt3::new(0.5, 0.51, 0.005)).norm() < 1e-12,
        "{c:?}"
    );
    assert!((c.gap - 0.01).abs() < 1e-12);
}
