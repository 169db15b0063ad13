//! Properties (proptest) of the whole pipeline:
//!
//! - **Rigid motion.** Moving the whole scene by a rigid motion `T = (Q, t)` — the moving part's
//!   start pose, the commanded direction and every fixed piece — moves every touch pose by `T`
//!   and so leaves every sample's state, by labels, unchanged. In exact arithmetic that is exact;
//!   in floating point the transformed coordinates differ by rounding (~1e-16 relative) and parry's
//!   time of impact by its tolerance, so a sample may change state only where it is *borderline*:
//!   some feature pair within `1e-4·δ` of a rule's threshold at the original touch pose, or a touch
//!   distance that changed by more than `1e-4·δ`. The property checks that every disagreement is
//!   borderline and that they are rare. The random draws are made in the original frame and
//!   carried by `T` (drawing anew in the moved frame would pick other samples: the cap about the
//!   direction is sampled in a frame that depends on the direction).
//! - **Reordering fixed pieces** permutes contact ids but not labels: every sample's state by
//!   labels, and the histogram by labels, are *exactly* unchanged (each piece's sweep and
//!   classification do not depend on the others, and the earliest touch is a minimum).
//! - **Merge** is associative and commutative: shard reports merged in any order and grouping
//!   equal the one-run report (`timing` aside: its sum of floats depends on the grouping).

mod common;

use common::{borderline, label_set, task};
use comply::contact::Classifier;
use comply::geometry::{Aabb, FixedPiece};
use comply::math::{Pose, Vec3};
use comply::merge::{Input, merge};
use comply::report::Report;
use comply::sample::{
    CpuSampler, SampleDraw, SampleOutcome, SampleRange, Shard, StateHistogram, draw_sample,
};
use comply::task::Task;
use nalgebra::{Translation3, UnitQuaternion};
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::sync::OnceLock;

const TASKS: [&str; 3] = ["box_in_corner", "peg_in_hole", "mesh_block_tracking"];

fn tasks() -> &'static [Task] {
    static T: OnceLock<Vec<Task>> = OnceLock::new();
    T.get_or_init(|| TASKS.iter().map(|n| task(n)).collect())
}

/// The task with the whole scene moved by `t`.
fn moved(task: &Task, t: &Pose) -> Task {
    let mut m = task.clone();
    m.scene.moving.pose = t * task.scene.moving.pose;
    m.motion.direction = t.rotation * task.motion.direction;
    m.scene.pieces = task
        .scene
        .pieces
        .iter()
        .map(|p| {
            let world = p.world.transformed(t);
            FixedPiece {
                label: p.label.clone(),
                primitive: p.primitive.clone(),
                pose: t * p.pose,
                aabb: Aabb::from_points(&world.vertices),
                hidden: p.hidden.clone(),
                world,
            }
        })
        .collect();
    m
}

/// A sample's outcome: its state by labels, and its touch distance and pose.
#[derive(Debug, PartialEq)]
enum Labelled {
    Touch {
        labels: Option<Vec<String>>,
        s: f64,
        pose: Pose,
    },
    Missed,
    StartOverlap,
}

fn outcome(task: &Task, sampler: &CpuSampler, c: &mut Classifier, draw: &SampleDraw) -> Labelled {
    match sampler.touch_pose(draw) {
        Ok(pose) => {
            let ids = c.classify(&pose).iter().map(|x| x.id);
            let state = comply::contact::ContactState::from_ids(ids);
            Labelled::Touch {
                labels: state.map(|s| label_set(&task.scene, &s)),
                s: (pose.translation.vector - draw.start.translation.vector).norm(),
                pose,
            }
        }
        Err(comply::sample::SweepOutcome::StartOverlap) => Labelled::StartOverlap,
        Err(_) => Labelled::Missed,
    }
}

fn rotation() -> impl Strategy<Value = Vec3> {
    (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64).prop_map(|(x, y, z)| {
        let v = Vec3::new(x, y, z);
        // Angles up to π.
        if v.norm() > std::f64::consts::PI {
            v * (std::f64::consts::PI / v.norm())
        } else {
            v
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn a_rigid_motion_of_the_whole_scene_leaves_the_states_by_label_unchanged(
        which in 0..TASKS.len(),
        rotation in rotation(),
        shift in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        first in 0u64..1_000_000,
    ) {
        let task = &tasks()[which];
        let t = Pose::from_parts(
            Translation3::new(shift.0, shift.1, shift.2),
            UnitQuaternion::from_scaled_axis(rotation),
        );
        let other = moved(task, &t);
        let (a, b) = (CpuSampler::new(task), CpuSampler::new(&other));
        let (mut ca, mut cb) = (a.classifier(), b.classifier());
        let delta = task.contact.tolerance;
        let n = 300;
        let mut disagreements = 0;
        for i in first..first + n {
            let d = draw_sample(task, task.sampling.seed, i);
            let moved_draw = SampleDraw { start: t * d.start, direction: t.rotation * d.direction };
            let (x, y) = (outcome(task, &a, &mut ca, &d), outcome(&other, &b, &mut cb, &moved_draw));
            let same = match (&x, &y) {
                (Labelled::Touch { labels: l1, .. }, Labelled::Touch { labels: l2, .. }) => l1 == l2,
                (p, q) => p == q,
            };
            if same {
                continue;
            }
            disagreements += 1;
            let excused = match (&x, &y) {
                (Labelled::Touch { s: s1, pose, .. }, Labelled::Touch { s: s2, .. }) => {
                    (s1 - s2).abs() > 1e-4 * delta || borderline(task, pose, 1e-4)
                }
                // A touch at the very start or the very end of the travel on one side only.
                (Labelled::Touch { s, .. }, _) | (_, Labelled::Touch { s, .. }) => {
                    *s <= 1e-4 * delta || (task.motion.travel - s).abs() <= 1e-4 * delta
                }
                _ => false,
            };
            prop_assert!(excused, "{}: sample {i} under {t:?}: {x:?} vs {y:?}", task.name);
        }
        prop_assert!(disagreements <= 3, "{}: {disagreements} of {n} samples differ", task.name);
    }

    #[test]
    fn reordering_the_fixed_pieces_leaves_the_states_by_label_unchanged(
        which in 0..2usize,
        order in Just((0..5usize).collect::<Vec<_>>()).prop_shuffle(),
        first in 0u64..1_000_000,
    ) {
        let task = &tasks()[which];
        let mut other = task.clone();
        let order: Vec<usize> = order.into_iter().filter(|&i| i < task.scene.pieces.len()).collect();
        other.scene.pieces = order.iter().map(|&i| task.scene.pieces[i].clone()).collect();
        let range = SampleRange::new(first, first + 2_000);
        let by_labels = |t: &Task, h: &StateHistogram| -> BTreeMap<Vec<String>, u64> {
            h.states.iter().map(|(s, st)| (label_set(&t.scene, s), st.count)).collect()
        };
        let (a, b) = (CpuSampler::new(task), CpuSampler::new(&other));
        let (ha, hb) = (a.run(range, 1 << 18, |_| {}), b.run(range, 1 << 18, |_| {}));
        prop_assert_eq!(by_labels(task, &ha), by_labels(&other, &hb));
        prop_assert_eq!((ha.missed, ha.start_overlap, ha.overflow), (hb.missed, hb.start_overlap, hb.overflow));
        // Sample by sample, with the same representatives.
        let (mut ca, mut cb) = (a.classifier(), b.classifier());
        for i in range.start..range.start + 300 {
            let label = |t: &Task, o: SampleOutcome| match o {
                SampleOutcome::Touch { state: Some(s), pose } => (Some(label_set(&t.scene, &s)), Some(pose)),
                SampleOutcome::Touch { state: None, pose } => (None, Some(pose)),
                _ => (None, None),
            };
            prop_assert_eq!(label(task, a.outcome(i, &mut ca)), label(&other, b.outcome(i, &mut cb)));
        }
    }
}

/// Every sample's outcome of box_in_corner (`keep = 3`, so representatives are truncated) for
/// `[0, N)`, to build any range's histogram from.
const N: u64 = 3_000;

fn corner() -> &'static (Task, Vec<SampleOutcome>) {
    static C: OnceLock<(Task, Vec<SampleOutcome>)> = OnceLock::new();
    C.get_or_init(|| {
        let mut t = task("box_in_corner");
        t.sampling.keep = 3;
        t.sampling.samples = N;
        let s = CpuSampler::new(&t);
        let mut c = s.classifier();
        let outcomes = (0..N).map(|i| s.outcome(i, &mut c)).collect();
        (t, outcomes)
    })
}

fn histogram(range: SampleRange) -> StateHistogram {
    let (t, outcomes) = corner();
    let mut h = StateHistogram::new(t.sampling.keep);
    for i in range.start..range.end {
        match outcomes[i as usize] {
            SampleOutcome::Touch { state: Some(s), .. } => h.record_state(s, i),
            SampleOutcome::Touch { state: None, .. } => h.record_overflow(),
            SampleOutcome::Missed => h.record_missed(),
            SampleOutcome::StartOverlap => h.record_start_overlap(),
        }
    }
    h
}

fn shard_report(k: u64, count: u64) -> Input {
    let (t, _) = corner();
    let shard = Shard { index: k, count };
    let range = shard.range(N).unwrap();
    let r = Report::from_shard(
        t,
        &histogram(range),
        shard,
        range,
        "cpu".into(),
        Some(2),
        1.0,
    );
    Input {
        name: format!("shard {shard}"),
        report: r,
    }
}

fn untimed(mut r: Report) -> Report {
    r.timing.sample_s = 0.0;
    r.timing.samples_per_s = 0.0;
    r
}

/// Merges `parts` pairwise in the order `picks` chooses (each pick takes two of the remaining
/// reports, by index modulo how many remain) until one is left.
fn merge_in_order(mut parts: Vec<Input>, picks: &[(usize, usize)]) -> Report {
    let mut picks = picks.iter().cycle();
    while parts.len() > 1 {
        let &(a, b) = picks.next().unwrap();
        let a = a % parts.len();
        let x = parts.remove(a);
        let b = b % parts.len();
        let y = parts.remove(b);
        let merged = merge(&[x, y]).expect("disjoint shards of one run merge");
        parts.push(Input {
            name: "partial".into(),
            report: merged,
        });
    }
    parts.pop().unwrap().report
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn merge_in_any_order_and_grouping_equals_one_run(
        count in 1u64..9,
        picks in proptest::collection::vec((0usize..16, 0usize..16), 1..16),
    ) {
        let (t, _) = corner();
        let all = SampleRange::first(N);
        let one = Report::from_histogram(t, &histogram(all), "cpu".into(), Some(2), 1.0);
        let parts: Vec<Input> = (0..count).map(|k| shard_report(k, count)).collect();
        let merged = merge_in_order(parts, &picks);
        prop_assert_eq!(untimed(merged), untimed(one));
    }

    #[test]
    fn merge_is_associative_and_commutative_on_partial_runs(
        count in 3u64..9,
        take in proptest::collection::vec(any::<bool>(), 8),
        picks_a in proptest::collection::vec((0usize..16, 0usize..16), 1..8),
        picks_b in proptest::collection::vec((0usize..16, 0usize..16), 1..8),
    ) {
        let chosen: Vec<u64> = (0..count).filter(|&k| take[k as usize]).collect();
        prop_assume!(!chosen.is_empty());
        let parts = || chosen.iter().map(|&k| shard_report(k, count)).collect::<Vec<_>>();
        let a = untimed(merge_in_order(parts(), &picks_a));
        let b = untimed(merge_in_order(parts(), &picks_b));
        prop_assert_eq!(&a, &b);
        // And all at once, in reverse order.
        let mut rev = parts();
        rev.reverse();
        prop_assert_eq!(untimed(merge(&rev).unwrap()), a);
    }
}

/// Proptest's counterexample, kept: peg-in-hole sample 349 575 touches a wall's corner within δ
/// of two of the peg's face planes, 1.2 δ outside the peg's bounds; a piece cull at δ (instead of
/// 2δ) dropped that piece in one frame and kept it in the rotated one.
#[test]
fn a_corner_beyond_the_bounds_by_more_than_delta_is_classified_in_every_frame() {
    let task = &tasks()[1];
    let t = Pose::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.0, 1.6900823187865246)),
    );
    let other = moved(task, &t);
    let (a, b) = (CpuSampler::new(task), CpuSampler::new(&other));
    let (mut ca, mut cb) = (a.classifier(), b.classifier());
    let d = draw_sample(task, task.sampling.seed, 349_575);
    let moved_draw = SampleDraw {
        start: t * d.start,
        direction: t.rotation * d.direction,
    };
    let (x, y) = (
        outcome(task, &a, &mut ca, &d),
        outcome(&other, &b, &mut cb, &moved_draw),
    );
    let (Labelled::Touch { labels: l1, .. }, Labelled::Touch { labels: l2, .. }) = (&x, &y) else {
        panic!("both touch: {x:?} vs {y:?}");
    };
    assert_eq!(l1, l2);
    assert!(
        l1.as_ref()
            .unwrap()
            .iter()
            .any(|l| l.contains("hole.wall_front:-x+y+z"))
    );
}
