//! The quasi-static contact physics against known answers: a box pressed onto a plane, a box
//! pushed into a corner, a free part that does not move, and a box at a block's edge (pushed
//! neither out through the side face nor held up past the edge).

use comply::contact::ContactKind;
use comply::math::{Pose, Vec3, pose_from};
use comply::sim::{ContactModel, Settled, SimError, StepLimit, Stiffness, settle};
use comply::task::Task;
use nalgebra::Vector6;

mod common;
use common::{DELTA, cube_task as task};

fn stiffness() -> Stiffness {
    Stiffness(Vector6::new(2000.0, 2000.0, 2000.0, 20.0, 20.0, 20.0))
}

/// The settled pose for `commanded`, linearised first at `guess`, with the simulator's reach 4δ.
fn settle_at(t: &Task, commanded: &Pose, guess: &Pose) -> Result<Settled, SimError> {
    settle(
        &t.scene,
        commanded,
        guess,
        &stiffness(),
        &ContactModel::of(DELTA, 0.0),
        StepLimit::NONE,
    )
}

#[test]
fn a_box_pressed_onto_a_plane_rests_on_it_with_the_spring_wrench() {
    let t = task(
        r#"[[fixed]]
name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    );
    // Commanded 1 mm into the plane, slightly off-centre laterally: the box must stop on it.
    let commanded = pose_from(Vec3::new(0.003, -0.002, 0.025 - 0.001), Vec3::zeros());
    let s = settle_at(&t, &commanded, &commanded).unwrap();
    assert!(
        s.penetration < DELTA / 10.0,
        "penetration {}",
        s.penetration
    );
    let z = s.pose.translation.vector.z;
    assert!((z - 0.025).abs() < DELTA / 10.0, "rests at z = {z}");
    // The contact wrench is the spring's: K Δ, here 2 N along +z, no moment, no tangential force.
    let spring = stiffness().0.component_mul(&s.displacement);
    assert!(
        (s.wrench - spring).norm() < 1e-6,
        "contact {:?} vs spring {:?}",
        s.wrench,
        spring
    );
    assert!((s.wrench[2] - 2.0).abs() < 0.05, "fz = {}", s.wrench[2]);
    assert!(s.wrench.fixed_rows::<2>(0).norm() < 1e-6 && s.wrench.fixed_rows::<3>(3).norm() < 1e-6);
    assert!(s.contacts.iter().all(|(_, f)| *f >= 0.0));
    assert!(s.contacts.len() >= 3);
}

#[test]
fn a_box_pushed_into_a_corner_settles_with_three_faces_in_contact() {
    let t = task(
        r#"[[fixed]]
name = "corner"
pieces = [
  { name = "floor", shape = { box = [0.32, 0.32, 0.02] }, pose = { position = [0.14, 0.14, -0.01] } },
  { name = "wall_x", shape = { box = [0.02, 0.32, 0.20] }, pose = { position = [-0.01, 0.14, 0.10] } },
  { name = "wall_y", shape = { box = [0.30, 0.02, 0.20] }, pose = { position = [0.15, -0.01, 0.10] } },
]"#,
    );
    // Commanded 1 mm into each of the three faces, slightly rotated about z.
    let commanded = pose_from(Vec3::new(0.024, 0.024, 0.024), Vec3::new(0.0, 0.0, 0.01));
    let guess = pose_from(Vec3::new(0.03, 0.03, 0.03), Vec3::zeros());
    let s = settle_at(&t, &commanded, &guess).unwrap();
    assert!(s.penetration < DELTA / 10.0);
    let mut pieces: Vec<usize> = s.contacts.iter().map(|(c, _)| c.id.piece()).collect();
    pieces.sort();
    pieces.dedup();
    assert_eq!(pieces, vec![0, 1, 2], "contacts: {:?}", s.contacts);
    let c = s.pose.translation.vector;
    assert!(
        (c - Vec3::new(0.025, 0.025, 0.025)).norm() < DELTA,
        "settled at {c:?}"
    );
    // The force pushes back out of all three faces.
    assert!(
        s.wrench[0] > 1.0 && s.wrench[1] > 1.0 && s.wrench[2] > 1.0,
        "{:?}",
        s.wrench
    );
}

#[test]
fn with_nothing_in_reach_the_part_is_where_it_is_commanded() {
    let t = task(
        r#"[[fixed]]
name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    );
    let commanded: Pose = pose_from(Vec3::new(0.01, 0.02, 0.05), Vec3::new(0.1, 0.0, 0.0));
    let s = settle_at(&t, &commanded, &commanded).unwrap();
    assert_eq!(s.pose, commanded);
    assert!(s.contacts.is_empty());
    assert_eq!(s.wrench, Vector6::zeros());
}

/// A 0.2 m block whose top face is z = 0 and whose +x face is x = 0.1.
const BLOCK: &str = r#"[[fixed]]
name = "block"
shape = { box = [0.2, 0.2, 0.05] }
pose = { position = [0.0, 0.0, -0.025] }"#;

/// The 50 mm cube commanded 1 mm into [`BLOCK`] with its centre at `x`, linearised (as the
/// simulator does) at the previous period's pose: resting on the block.
fn pressed_onto_block_at(x: f64) -> Settled {
    let t = task(BLOCK);
    let commanded = pose_from(Vec3::new(x, 0.0, 0.025 - 0.001), Vec3::zeros());
    let resting = pose_from(Vec3::new(x, 0.0, 0.025), Vec3::zeros());
    settle_at(&t, &commanded, &resting).unwrap()
}

#[test]
fn a_vertex_above_the_top_face_near_its_edge_is_not_pushed_out_sideways() {
    // A 50 mm box pressed onto the block with its +x face 0.3 mm short of the block's +x edge:
    // its +x bottom vertices lie over the top face, within reach of the side face's plane on
    // the inside. Only the top face separates them from the block.
    let x = 0.1 - 0.025 - 0.0003;
    let s = pressed_onto_block_at(x);
    let p = s.pose.translation.vector;
    assert!((p.x - x).abs() < 1e-9, "moved sideways to x = {}", p.x);
    assert!((p.z - 0.025).abs() < DELTA / 10.0, "z = {}", p.z);
    assert!((s.wrench[2] - 2.0).abs() < 1e-3, "fz = {}", s.wrench[2]);
}

#[test]
fn a_vertex_that_slid_past_the_edge_is_not_held_up() {
    // The same box with its +x bottom vertices 3 mm past the block's edge: they touch nothing,
    // so the push is carried by the −x vertices and the block's edge under the bottom face
    // (edge–edge contacts with the box's bottom edges), and the box stays level.
    let s = pressed_onto_block_at(0.1 - 0.025 + 0.003);
    let beyond: Vec<_> = s
        .contacts
        .iter()
        .filter(|(c, _)| c.point.x > 0.1 && c.normal.z > 0.5)
        .collect();
    assert!(
        beyond.is_empty(),
        "points past the edge pushed up by the top face: {beyond:?}"
    );
    assert!(s.penetration < DELTA / 10.0);
    let on_edge: f64 = s
        .contacts
        .iter()
        .filter(|(c, _)| c.id.kind() == ContactKind::EdgeEdge)
        .map(|(_, f)| f)
        .sum();
    assert!(on_edge > 0.5, "the block's edge carries {on_edge} N");
    assert!((s.wrench[2] - 2.0).abs() < 1e-3, "fz = {}", s.wrench[2]);
    assert!(s.displacement.fixed_rows::<3>(3).norm() < 1e-3);
}

/// The plane of the first test, and the box resting on it at `z` = 0.025 with nothing pressed.
fn plane() -> Task {
    task(
        r#"[[fixed]]
name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    )
}

#[test]
fn a_step_moves_the_part_no_farther_than_its_limit() {
    // Free of contact, commanded 10 mm sideways and 5 mm up from where it was: unlimited, the part
    // goes there; limited to 1 mm and 0.01 rad a component, it stops 1 mm along each axis.
    let t = plane();
    let from = pose_from(Vec3::new(0.0, 0.0, 0.030), Vec3::zeros());
    let to = pose_from(Vec3::new(0.010, 0.0, 0.035), Vec3::new(0.0, 0.0, 0.2));
    let free = settle_at(&t, &to, &from).unwrap();
    assert!((free.pose.translation.vector - to.translation.vector).norm() < 1e-9);
    let limit = StepLimit {
        translation: 0.001,
        rotation: 0.01,
    };
    let s = settle(
        &t.scene,
        &to,
        &from,
        &stiffness(),
        &ContactModel::of(DELTA, 0.0),
        limit,
    )
    .unwrap();
    let moved = s.pose.translation.vector - from.translation.vector;
    assert!(
        (moved.x - 0.001).abs() < 1e-9 && (moved.z - 0.001).abs() < 1e-9,
        "{moved:?}"
    );
    let turned = (s.pose.rotation * from.rotation.inverse()).scaled_axis();
    assert!((turned.z - 0.01).abs() < 1e-9, "{turned:?}");
    assert!(!s.held && s.contacts.is_empty());
}

#[test]
fn a_limited_press_approaches_the_plane_without_passing_it() {
    // Commanded 1 mm into the plane from 0.5 mm above it, in steps of at most 0.2 mm: the part
    // comes down 0.2 mm a period and stops on the plane, never through it.
    let t = plane();
    let commanded = pose_from(Vec3::new(0.0, 0.0, 0.025 - 0.001), Vec3::zeros());
    let mut pose = pose_from(Vec3::new(0.0, 0.0, 0.0255), Vec3::zeros());
    let limit = StepLimit {
        translation: 0.0002,
        rotation: 0.01,
    };
    let mut heights = Vec::new();
    for _ in 0..5 {
        let s = settle(
            &t.scene,
            &commanded,
            &pose,
            &stiffness(),
            &ContactModel::of(DELTA, 0.0),
            limit,
        )
        .unwrap();
        let dz = s.pose.translation.vector.z - pose.translation.vector.z;
        assert!(dz >= -0.0002 - 1e-9, "moved {dz}");
        assert!(s.penetration < DELTA / 10.0);
        pose = s.pose;
        heights.push(pose.translation.vector.z);
    }
    assert!((heights[0] - 0.0253).abs() < 1e-6, "{heights:?}");
    assert!((heights[4] - 0.025).abs() < DELTA / 10.0, "{heights:?}");
}

#[test]
fn a_peg_seated_at_a_walls_foot_is_not_pushed_down_by_the_walls_bottom_face() {
    // `peg_in_hole`'s walls stand on its floor: their bottom faces lie on the floor's top face.
    // A peg seated on the floor against the left wall has its bottom corners on the edge of the
    // wall's bottom face; that hidden face must not push it down (it once did, with the load
    // the floor carried), so the wrench is the floor's alone, the spring's 1 N.
    let t = common::shipped("peg_in_hole");
    let resting = pose_from(Vec3::new(-0.0005, 0.0004, 0.010), Vec3::zeros());
    let commanded = pose_from(Vec3::new(-0.0005, 0.0004, 0.010 - 0.0005), Vec3::zeros());
    let s = settle_at(&t, &commanded, &resting).unwrap();
    assert!(
        s.contacts.iter().all(|(c, _)| c.normal.z > -0.5),
        "{:?}",
        s.contacts
    );
    assert!((s.wrench[2] - 1.0).abs() < 1e-3, "{:?}", s.wrench);
    assert!(s.wrench.fixed_rows::<2>(0).norm() < 1e-3, "{:?}", s.wrench);
}
