//! Classification against hand-computed answers (docs/design.md §4): a cube on a plane, tilted cubes,
//! crossing edges, a vertex on a face, and the δ boundaries.

use comply::contact::{Classifier, ContactLabel, ContactState, form};
use comply::math::{Pose, Pt3, Vec3, pose_from};
use comply::task::{Task, parse};
use nalgebra::{Rotation3, Translation3, UnitQuaternion};
use std::path::Path;

const DELTA: f64 = 0.0005;
/// Cube side (m).
const A: f64 = 0.05;

/// A task with a moving part `cube` (side `A`) and one fixed part; `fixed` is its TOML body.
fn task(fixed: &str) -> Task {
    let text = format!(
        r#"
name = "classify"
[moving]
name = "cube"
shape = {{ box = [{A}, {A}, {A}] }}
pose = {{ position = [0.0, 0.0, 0.1] }}
[[fixed]]
{fixed}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.1
[uncertainty]
position = 0.0
orientation = 0.0
velocity = 0.0
force = 0.0
[contact]
tolerance = {DELTA}
applied_force = 10.0
length_scale = 0.05
"#
    );
    parse(Path::new("classify.toml"), &text).expect("a valid test task")
}

/// A plane: the top face of a 1 m slab at z = 0.
fn plane() -> Task {
    task(
        r#"name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    )
}

/// A 0.1 m block with its top face at z = 0.05.
fn block() -> Task {
    task(
        r#"name = "block"
shape = { box = [0.1, 0.1, 0.1] }"#,
    )
}

fn state_at(t: &Task, pose: &Pose) -> (ContactState, Vec<String>) {
    let mut c = Classifier::new(&t.scene, t.contact.tolerance);
    let contacts = c.classify(pose);
    let state = ContactState::from_ids(contacts.iter().map(|c| c.id)).expect("no overflow");
    let mut labels: Vec<String> = state
        .ids()
        .map(|id| ContactLabel::of(&t.scene, id).to_string())
        .collect();
    labels.sort();
    (state, labels)
}

fn sorted(v: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

/// `rotation` applied, then translated so that the lowest vertex sits at height `z` (m).
fn lowest_at(rotation: UnitQuaternion<f64>, z: f64) -> Pose {
    let h = A / 2.0;
    let lowest = (0..8)
        .map(|i| {
            let v = Vec3::new(
                if i & 1 == 1 { h } else { -h },
                if i & 2 == 2 { h } else { -h },
                if i & 4 == 4 { h } else { -h },
            );
            (rotation * v).z
        })
        .fold(f64::INFINITY, f64::min);
    Pose::from_parts(Translation3::new(0.0, 0.0, z - lowest), rotation)
}

#[test]
fn a_cube_flat_on_a_plane_is_four_vertices_on_the_face() {
    let t = plane();
    let (state, labels) = state_at(
        &t,
        &pose_from(Vec3::new(0.01, -0.02, A / 2.0), Vec3::zeros()),
    );
    assert_eq!(
        labels,
        sorted(&[
            "plane:+z / cube:-x-y-z",
            "plane:+z / cube:+x-y-z",
            "plane:+z / cube:-x+y-z",
            "plane:+z / cube:+x+y-z"
        ])
    );
    assert_eq!(form(&t.scene, &state), "(S,S)");
}

#[test]
fn tilted_about_one_axis_the_cube_rests_on_an_edge() {
    let t = plane();
    let pose = lowest_at(
        UnitQuaternion::from_scaled_axis(Vec3::new(0.1, 0.0, 0.0)),
        0.0,
    );
    let (state, labels) = state_at(&t, &pose);
    // Rotating about +x by +0.1 lowers the y = − side.
    assert_eq!(
        labels,
        sorted(&["plane:+z / cube:-x-y-z", "plane:+z / cube:+x-y-z"])
    );
    assert_eq!(form(&t.scene, &state), "(S,E)");
}

#[test]
fn tilted_about_two_axes_the_cube_rests_on_a_vertex() {
    let t = plane();
    // +0.1 about x lowers y = −; +0.07 about y lowers x = +.
    let pose = lowest_at(
        UnitQuaternion::from_scaled_axis(Vec3::new(0.1, 0.07, 0.0)),
        0.0,
    );
    let (state, labels) = state_at(&t, &pose);
    assert_eq!(labels, sorted(&["plane:+z / cube:+x-y-z"]));
    assert_eq!(form(&t.scene, &state), "(S,V)");
}

#[test]
fn the_tolerance_bounds_the_gap_on_both_sides() {
    let t = plane();
    for (gap, expected) in [
        (0.99 * DELTA, 4),
        (1.01 * DELTA, 0),
        (-0.99 * DELTA, 4),
        (-1.01 * DELTA, 0),
    ] {
        let pose = pose_from(Vec3::new(0.0, 0.0, A / 2.0 + gap), Vec3::zeros());
        let (state, _) = state_at(&t, &pose);
        assert_eq!(state.len(), expected, "gap {gap}");
    }
}

#[test]
fn a_vertex_just_outside_the_tolerance_is_no_contact() {
    let t = plane();
    let pose = lowest_at(
        UnitQuaternion::from_scaled_axis(Vec3::new(0.1, 0.07, 0.0)),
        1.01 * DELTA,
    );
    assert!(state_at(&t, &pose).0.is_empty());
}

#[test]
fn a_vertex_over_a_face_boundary_within_tolerance_is_counted() {
    let t = block();
    let r = UnitQuaternion::from_scaled_axis(Vec3::new(0.1, 0.07, 0.0));
    // The lowest vertex (+x-y-z) just beyond the block's +x side, at the height of its top face.
    let low = r * Vec3::new(A / 2.0, -A / 2.0, -A / 2.0);
    for (beyond, expected) in [(0.5 * DELTA, true), (1.5 * DELTA, false)] {
        let target = Vec3::new(0.05 + beyond, 0.0, 0.05);
        let pose = Pose::from_parts(Translation3::from(target - low), r);
        let (_, labels) = state_at(&t, &pose);
        let on_top = labels.contains(&"block:+z / cube:+x-y-z".to_string());
        assert_eq!(on_top, expected, "{beyond}: {labels:?}");
        // Within δ of the side face's plane and over its polygon too: both faces count.
        let on_side = labels.contains(&"block:+x / cube:+x-y-z".to_string());
        assert_eq!(on_side, expected, "{beyond}: {labels:?}");
    }
}

#[test]
fn two_crossing_edges_are_one_edge_edge_contact() {
    let t = block();
    // Ry(π/4) makes edge +x-z (parallel to y) the lowest; Rx(−0.2) then slopes it down toward +y,
    // so it rises over the block's top face and falls away beyond the block's +y side.
    let r = UnitQuaternion::from(Rotation3::from_scaled_axis(Vec3::new(-0.2, 0.0, 0.0)))
        * UnitQuaternion::from_scaled_axis(Vec3::new(0.0, std::f64::consts::FRAC_PI_4, 0.0));
    let crossing = Vec3::new(0.0, 0.05, 0.05);
    let mid = r * Vec3::new(A / 2.0, 0.0, -A / 2.0);
    let pose = Pose::from_parts(Translation3::from(crossing - mid), r);
    let mut c = Classifier::new(&t.scene, DELTA);
    let contacts = c.classify(&pose).to_vec();
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let state = ContactState::from_ids([contacts[0].id]).unwrap();
    assert_eq!(
        ContactLabel::of(&t.scene, contacts[0].id).to_string(),
        "cube:+x-z x block:+y+z"
    );
    assert_eq!(form(&t.scene, &state), "(E,E)");
    let contact = contacts[0];
    assert!((contact.point - Pt3::from(crossing)).norm() < 1e-9);
    // The normal is ±(ê₁ × ê₂), turned away from the block: toward +y+z.
    let e1 = r * Vec3::y();
    let n = e1.cross(&Vec3::x()).normalize();
    assert!((contact.normal.dot(&n).abs() - 1.0).abs() < 1e-12);
    assert!(contact.normal.dot(&Vec3::new(0.0, 1.0, 1.0)) > 0.0);
}

#[test]
fn a_face_on_a_fixed_vertex_is_a_moving_face_contact_with_the_normal_up() {
    // A fixed cube standing on its +x+y+z vertex's diagonal: that vertex on top.
    let axis = Vec3::new(1.0, -1.0, 0.0).normalize();
    let angle = (1.0f64 / 3.0f64.sqrt()).acos();
    let rv = axis * angle;
    let t = task(&format!(
        r#"name = "pin"
shape = {{ box = [0.02, 0.02, 0.02] }}
pose = {{ rotation = [{}, {}, {}] }}"#,
        rv.x, rv.y, rv.z
    ));
    let top = 0.01 * 3.0f64.sqrt();
    let pose = pose_from(Vec3::new(0.003, -0.002, top + A / 2.0), Vec3::zeros());
    let mut c = Classifier::new(&t.scene, DELTA);
    let contacts = c.classify(&pose).to_vec();
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    assert_eq!(
        ContactLabel::of(&t.scene, contacts[0].id).to_string(),
        "cube:-z / pin:+x+y+z"
    );
    assert!((contacts[0].normal - Vec3::z()).norm() < 1e-12);
    let h = contacts[0].h(&Pt3::from(pose.translation.vector));
    // ρ = (−0.003, 0.002, −A/2 − 0) from the reference point; h = [n; ρ × n].
    let rho = contacts[0].point - Pt3::from(pose.translation.vector);
    assert!((h.fixed_rows::<3>(3) - rho.cross(&Vec3::z())).norm() < 1e-15);
    let state = ContactState::from_ids([contacts[0].id]).unwrap();
    assert_eq!(form(&t.scene, &state), "(S,V)");
}
