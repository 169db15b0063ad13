//! Principal contacts (docs/design.md §4): every version-1 state of the box tasks (a set of
//! elementary contacts by label) maps onto its principal-contact state, by a table written by
//! hand; the fixed side's groupings (`VF` → `EF`, `FF`); labels read back; and the mechanics
//! expansion gives the elementary contacts back.

mod common;

use comply::contact::{
    ContactKind, ContactLabel, PrincipalKind, elementary, parse_contact_label, points_of, reduce,
};
use comply::geometry::Side;
use comply::math::Pose;

fn principal(task: &comply::Task, elementary: &[&str]) -> Vec<String> {
    let ids = elementary
        .iter()
        .map(|l| parse_contact_label(&task.scene, l).unwrap_or_else(|e| panic!("{l}: {e}")));
    let state = reduce(&task.scene, task.contact.tolerance, ids).expect("fits a state");
    state
        .ids()
        .map(|id| ContactLabel::of(&task.scene, id).to_string())
        .collect()
}

/// block_tracking's 13 version-1 states at 10⁵ samples (seed 1) and the 9 they become.
#[test]
fn block_tracking_s_version_1_states_map_onto_principal_contacts() {
    let task = common::shipped("block_tracking");
    let flat = ["block:+z / peg:-z"];
    let table: [(&[&str], &[&str]); 13] = [
        (
            &["block:+z / peg:-x+y-z", "block:+z / peg:+x+y-z"],
            &["block:+z / peg:+y-z"],
        ),
        (
            &["block:+z / peg:-x-y-z", "block:+z / peg:+x-y-z"],
            &["block:+z / peg:-y-z"],
        ),
        (
            &["block:+z / peg:-x-y-z", "block:+z / peg:-x+y-z"],
            &["block:+z / peg:-x-z"],
        ),
        (
            &["block:+z / peg:+x-y-z", "block:+z / peg:+x+y-z"],
            &["block:+z / peg:+x-z"],
        ),
        (
            &[
                "block:+z / peg:-x-y-z",
                "block:+z / peg:+x-y-z",
                "block:+z / peg:-x+y-z",
                "block:+z / peg:+x+y-z",
            ],
            &flat,
        ),
        (&["block:+z / peg:-x+y-z"], &["block:+z / peg:-x+y-z"]),
        (&["block:+z / peg:-x-y-z"], &["block:+z / peg:-x-y-z"]),
        (&["block:+z / peg:+x-y-z"], &["block:+z / peg:+x-y-z"]),
        (&["block:+z / peg:+x+y-z"], &["block:+z / peg:+x+y-z"]),
        (
            &[
                "block:+z / peg:+x-y-z",
                "block:+z / peg:-x+y-z",
                "block:+z / peg:+x+y-z",
            ],
            &flat,
        ),
        (
            &[
                "block:+z / peg:-x-y-z",
                "block:+z / peg:-x+y-z",
                "block:+z / peg:+x+y-z",
            ],
            &flat,
        ),
        (
            &[
                "block:+z / peg:-x-y-z",
                "block:+z / peg:+x-y-z",
                "block:+z / peg:-x+y-z",
            ],
            &flat,
        ),
        (
            &[
                "block:+z / peg:-x-y-z",
                "block:+z / peg:+x-y-z",
                "block:+z / peg:+x+y-z",
            ],
            &flat,
        ),
    ];
    let mut distinct = std::collections::BTreeSet::new();
    for (v1, want) in table {
        assert_eq!(principal(&task, v1), want, "{v1:?}");
        distinct.insert(want);
    }
    assert_eq!(distinct.len(), 9);
}

/// box_in_corner: contacts with several pieces make one principal contact per piece, and an
/// edge-edge contact stays as it is.
#[test]
fn box_in_corner_s_states_group_per_piece() {
    let task = common::shipped("box_in_corner");
    assert_eq!(
        principal(
            &task,
            &[
                "corner.floor:+z / box:-x-y-z",
                "corner.floor:+z / box:+x-y-z",
                "corner.wall_x:+x / box:-x-y-z",
                "corner.wall_x:+x / box:-x+y-z",
                "corner.wall_x:+x / box:-x-y+z",
                "corner.wall_x:+x / box:-x+y+z",
            ]
        ),
        ["corner.floor:+z / box:-y-z", "corner.wall_x:+x / box:-x"]
    );
    // A box vertex within δ of two faces of one wall (its top and its side) is two FV contacts.
    assert_eq!(
        principal(
            &task,
            &[
                "corner.wall_x:+x / box:-x-y-z",
                "corner.floor:+z / box:-x-y-z"
            ]
        )
        .len(),
        2
    );
}

/// The fixed side: a moving face on a fixed edge's two ends is `EF`, on a fixed face's corners
/// `FF` (the same id as the moving face's corners on the fixed face give); labels read back
/// in either order, and `FF` expands to the corners over the other face.
#[test]
fn fixed_vertices_on_a_moving_face_group_into_ef_and_ff() {
    let task = common::shipped("block_tracking");
    let scene = &task.scene;
    let block = &scene.pieces[0].world;
    let top = block.faces.iter().position(|f| f.normal.z > 0.999).unwrap();
    let peg = &scene.moving.shape;
    let bottom = peg.faces.iter().position(|f| f.normal.z < -0.999).unwrap();
    let vf = |u: usize| {
        comply::contact::ContactId::new(ContactKind::MovingFaceFixedVertex, 0, u, bottom)
    };
    let on_edge = block
        .edges
        .iter()
        .position(|e| {
            e.vertices
                .iter()
                .all(|v| block.faces[top].vertices.contains(v))
        })
        .unwrap();
    let [a, b] = block.edges[on_edge].vertices;
    let ef = reduce(scene, task.contact.tolerance, [vf(a), vf(b)]).unwrap();
    let id = ef.ids().next().unwrap();
    assert_eq!(ef.len(), 1);
    assert_eq!(id.principal_kind(), PrincipalKind::EF);
    assert_eq!(id.fixed_feature().index, on_edge);
    let text = ContactLabel::of(scene, id).to_string();
    assert!(text.starts_with("peg:-z / block:"), "{text}");
    assert_eq!(parse_contact_label(scene, &text).unwrap(), id);

    let corners = block.faces[top].vertices.iter().map(|&u| vf(u));
    let ff = reduce(scene, task.contact.tolerance, corners).unwrap();
    let by_moving_corners = reduce(
        scene,
        task.contact.tolerance,
        peg.faces[bottom].vertices.iter().map(|&v| {
            comply::contact::ContactId::new(ContactKind::FixedFaceMovingVertex, 0, top, v)
        }),
    )
    .unwrap();
    assert_eq!(ff, by_moving_corners);
    let id = ff.ids().next().unwrap();
    assert_eq!(id.principal_kind(), PrincipalKind::FF);
    assert_eq!(ContactLabel::of(scene, id).to_string(), "block:+z / peg:-z");
    // Either face first reads as the same contact.
    assert_eq!(parse_contact_label(scene, "peg:-z / block:+z").unwrap(), id);

    // At the peg's start pose, above the middle of the block, the peg's four bottom corners are
    // over the block's top face: the face contact stands as those four vertex contacts.
    let pose: Pose = scene.moving.pose;
    let points = elementary(scene, &ff, &pose, task.contact.tolerance);
    assert_eq!(points.len(), 4, "{points:?}");
    assert!(points.iter().all(|p| {
        p.is_elementary()
            && p.kind() == ContactKind::FixedFaceMovingVertex
            && peg.faces[bottom]
                .vertices
                .contains(&p.moving_feature().index)
    }));
    assert_eq!(points_of(scene, id).len(), 4);
    assert_eq!(scene.label(Side::Moving, id.moving_feature()), "peg:-z");
}

/// A face inside the fixed solid — a wall's foot on the hole's floor, a wall's end against its
/// neighbour — is no boundary: before it was left out of the grouping, 1 601 of peg_in_hole's
/// 3 462 states at 10⁵ samples (22 % of the touching samples) named one, a peg corner at a wall's
/// foot touching the wall's bottom face (whose normal points down into the floor) as well as the
/// floor.
#[test]
fn no_state_names_a_face_inside_the_fixed_solid() {
    use comply::sample::{CpuSampler, SampleRange};
    let task = common::task("peg_in_hole");
    let scene = &task.scene;
    assert!(scene.pieces.iter().any(|p| p.hidden.contains(&true)));
    let h = CpuSampler::new(&task).run(SampleRange::first(20_000), 1 << 14, |_| {});
    assert!(h.states.len() > 100);
    for state in h.states.keys() {
        for id in state.ids() {
            let f = id.fixed_feature();
            assert!(
                f.kind != comply::geometry::FeatureKind::Face
                    || !scene.pieces[id.piece()].hidden[f.index],
                "{}",
                ContactLabel::of(scene, id)
            );
        }
    }
}
