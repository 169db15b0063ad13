//! Curved surfaces and edge chains (docs/design.md §3, §4) on the shipped round peg and tray:
//! the 72-sided peg reads as two caps, two chamfer cones, a side and four rims; the tray's bore
//! and mouth chamfer as two curved surfaces with their rims; sampling the round tray no longer
//! overflows, its states name those features, and goals and labels take them.

mod common;

use comply::contact::{ContactKind, ContactLabel, PrincipalKind, parse_contact_label};
use comply::geometry::FeatureKind;
use comply::sample::{CpuSampler, SampleRange};
use comply::task::Task;

fn round() -> Task {
    Task::load(common::tasks_dir().join("round_peg_tray.toml")).expect("the shipped task loads")
}

#[test]
fn the_round_peg_is_two_caps_two_cones_a_side_and_four_rims() {
    let task = round();
    let features = comply::features(&task);
    let of = |part: &str, kind: &str| {
        features
            .iter()
            .filter(|f| f.part == part && f.kind == kind)
            .count()
    };
    assert_eq!(
        [
            of("peg", "face"),
            of("peg", "curved"),
            of("peg", "edge"),
            of("peg", "vertex")
        ],
        [2, 3, 4, 0]
    );
    // The tray: its mouth chamfer and its bore are curved, with a rim above and below the
    // chamfer; its box faces, edges and corners are as they were.
    assert_eq!(of("tray", "curved"), 2);
    assert_eq!(of("tray", "vertex"), 8);
    let side = features
        .iter()
        .find(|f| f.part == "peg" && f.kind == "curved" && f.size > 0.04)
        .expect("the peg's side, 50 mm long");
    assert!((side.size - (0.05f64.powi(2) + 0.008f64.powi(2)).sqrt()).abs() < 1e-3);
    // Every listed label resolves to its feature.
    for f in &features {
        let r = task
            .scene
            .resolve(&f.label)
            .expect("a listed label resolves");
        let kind = match r.feature.kind {
            FeatureKind::Vertex => "vertex",
            FeatureKind::Edge => "edge",
            FeatureKind::Face => "face",
            FeatureKind::Curved => "curved",
        };
        assert_eq!(kind, f.kind, "{}", f.label);
    }
}

#[test]
fn the_round_tray_samples_without_overflow_into_states_on_its_curved_features() {
    let task = round();
    let n = 2_000;
    let h = CpuSampler::new(&task).run(SampleRange::first(n), 1 << 12, |_| {});
    let touched = n - h.missed - h.start_overlap;
    assert!(touched > n * 9 / 10, "{touched} of {n} touch");
    // Before curved surfaces, 72 % of touching samples had more than 16 principal contacts.
    assert_eq!(h.overflow, 0);
    assert!(h.states.len() <= 80, "{} states", h.states.len());
    let on_curved: u64 = h
        .states
        .iter()
        .filter(|(s, _)| s.ids().any(|id| id.kind() == ContactKind::Lifted))
        .map(|(_, st)| st.count)
        .sum();
    assert!(
        on_curved > touched / 2,
        "{on_curved} of {touched} on curved features"
    );
    // The most frequent state names the peg's rim and chamfer against the tray's mouth, every
    // contact by a feature `comply features` lists.
    let (top, _) = h
        .states
        .iter()
        .max_by_key(|(_, st)| st.count)
        .expect("some state");
    let listed: Vec<String> = comply::features(&task)
        .into_iter()
        .map(|f| f.label)
        .collect();
    for id in top.ids() {
        let label = ContactLabel::of(&task.scene, id);
        assert!(listed.contains(&label.fixed), "{}", label.fixed);
        assert!(listed.contains(&label.moving), "{}", label.moving);
        // The text reads back to the same contact.
        assert_eq!(
            parse_contact_label(&task.scene, &label.to_string()).unwrap(),
            id
        );
    }
    // Some samples drop straight to the floor: the goal, the peg's cap flat on it.
    let goal = task.goal.as_ref().expect("a goal").state;
    assert!(h.states.contains_key(&goal));
    assert_eq!(
        goal.ids().map(|id| id.principal_kind()).collect::<Vec<_>>(),
        vec![PrincipalKind::FF]
    );
}

#[test]
fn a_primitive_label_names_the_feature_it_is_part_of() {
    let task = round();
    let scene = &task.scene;
    let peg = &scene.moving.shape;
    // A vertex of the peg's bottom rim, written by its mesh label, is the rim.
    let rim_vertex = peg
        .vertex_labels
        .iter()
        .enumerate()
        .find(|(v, _)| peg.vertices[*v].z.abs() < 1e-9)
        .map(|(_, l)| l.clone())
        .expect("a vertex on the cap's rim");
    let floor = comply::features(&task)
        .into_iter()
        .find(|f| f.part == "tray" && f.kind == "face" && f.size < 0.0095)
        .expect("the hole's floor");
    let contact =
        parse_contact_label(scene, &format!("{} / peg:{rim_vertex}", floor.label)).unwrap();
    assert_eq!(contact.principal_kind(), PrincipalKind::FE);
    assert_eq!(contact.kind(), ContactKind::Lifted);
    let label = ContactLabel::of(scene, contact);
    assert!(label.moving.starts_with("peg:e"), "{label:?}");
    assert_eq!(
        parse_contact_label(scene, &label.to_string()).unwrap(),
        contact
    );
}

#[test]
fn the_crease_angle_is_a_task_key() {
    let path = common::tasks_dir().join("round_peg_tray.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    // At 3°, below the side's 5° between facets and the 45° chamfer cones' 3.5°, nothing is
    // curved; at 4° only the cones are.
    let flat = text.replace(
        "length_scale = 0.008",
        "length_scale = 0.008\ncrease_angle = 3.0",
    );
    let t = comply::task::parse(&path, &flat).unwrap();
    assert!(t.scene.moving.shape.curved.is_empty());
    let cones = text.replace(
        "length_scale = 0.008",
        "length_scale = 0.008\ncrease_angle = 4.0",
    );
    let t = comply::task::parse(&path, &cones).unwrap();
    assert_eq!(t.scene.moving.shape.curved.surfaces.len(), 2);
    let bad = text.replace(
        "length_scale = 0.008",
        "length_scale = 0.008\ncrease_angle = 120.0",
    );
    let err = comply::task::parse(&path, &bad).unwrap_err().to_string();
    assert!(err.contains("contact.crease_angle"), "{err}");
}

#[test]
fn a_contact_on_a_rim_is_drawn_where_it_touches() {
    use comply::contact::Classifier;
    use comply::picture::sketch::{Mark, mark};
    let task = round();
    let delta = task.contact.tolerance;
    let sampler = CpuSampler::new(&task);
    let h = sampler.run(SampleRange::first(500), 1 << 10, |_| {});
    let (state, stats) = h
        .states
        .iter()
        .filter(|(s, _)| s.ids().any(|id| id.kind() == ContactKind::Lifted))
        .max_by_key(|(_, st)| st.count)
        .expect("a state on curved features");
    let draw = comply::sample::draw_sample(&task, task.sampling.seed, stats.representatives[0]);
    let pose = sampler.touch_pose(&draw).expect("a representative touches");
    let mut classifier = Classifier::new(&task.scene, delta);
    let touching: Vec<_> = classifier.classify(&pose).iter().map(|c| c.point).collect();
    for id in state.ids().filter(|id| id.kind() == ContactKind::Lifted) {
        let Mark::Many(marks) = mark(&task.scene, id, &pose, delta) else {
            panic!("a lifted contact is drawn as its points");
        };
        assert!(!marks.is_empty());
        for m in marks {
            let Mark::Point(p) = m else {
                panic!("a rim's touch is a vertex or a crossing: {m:?}")
            };
            assert!(
                touching.iter().any(|t| (t - p).norm() < 1e-9),
                "{p:?} is not one of the pose's contact points"
            );
        }
    }
}
