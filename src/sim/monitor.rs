//! The goal monitor of a trial (docs/design.md §9, "Goal test by load", "Tracking and
//! success"): whether the settled part holds the goal, when tracking begins, and how a trial
//! that loses contact while tracking ends.

use super::physics::Settled;
use super::trial::Failure;
use crate::contact::{Contact, ContactId, ContactKind, ContactState, part_of, reduce_contacts};
use crate::geometry::{Scene, Side};
use crate::math::{Pose, Vec3};
use crate::task::{GoalCondition, Task};

/// Where the part stands against the goal in one period, as the monitor reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct GoalView {
    /// The settled part holds the goal ([`GoalTest::holds`]).
    pub in_goal: bool,
    /// In contact at the regulated push-back, `f_n ≥ RAMP · f_ref`.
    pub pressed: bool,
    /// Every vertex of the moving part projects into every goal face.
    pub wholly_over: bool,
    /// How many of the goal's face–vertex contacts' moving vertices lie over the goal face.
    pub over: usize,
    /// How many such vertices there are (none for a goal of edge contacts only).
    pub vertices: usize,
    /// How many of them lie at least δ inside the goal face's edges.
    pub inside: usize,
}

impl GoalView {
    /// The view of `task`'s goal at the settled pose `pose`.
    pub(super) fn at(task: &Task, pose: &Pose, in_goal: bool, pressed: bool) -> Self {
        let (over, vertices) = goal_vertices_over(task, pose, 0.0);
        // Within δ of the face's edge a goal vertex also touches the side below it.
        let (inside, _) = goal_vertices_over(task, pose, -task.contact.tolerance);
        GoalView {
            in_goal,
            pressed,
            wholly_over: wholly_over_goal_faces(task, pose),
            over,
            vertices,
            inside,
        }
    }
}

/// What the monitor remembers over a trial: whether tracking has begun, and how it went.
///
/// Tracking (a goal slid along, `sim.goal = "track"`) begins once the goal is held at the
/// regulated push-back. It must begin with the whole part over the goal face, and the part must
/// hold the goal the last period all the goal's vertices are at least δ inside the face (past
/// that it may tip as it slides off). In between the controller may lose and regain the goal;
/// the periods it holds it are counted.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(super) struct GoalMonitor {
    tracking: bool,
    /// Tracking began while some vertex of the part was off the goal face.
    never_tracked: bool,
    /// Whether the goal was held the last period all its vertices were δ inside the face.
    held_at_edge: bool,
    /// Periods spent tracking with the whole part over the goal face.
    pub tracking_periods: u64,
    /// How many of those held the goal.
    pub goal_periods: u64,
}

impl GoalMonitor {
    /// Notes period `v`; whether the trial is tracking from this period on.
    pub(super) fn observe(&mut self, v: &GoalView) -> bool {
        let began = !self.tracking && v.in_goal && v.pressed;
        self.tracking |= v.in_goal && v.pressed;
        if began && !v.wholly_over {
            self.never_tracked = true;
        }
        if self.tracking && v.wholly_over {
            self.tracking_periods += 1;
            self.goal_periods += u64::from(v.in_goal);
        }
        if self.tracking && v.inside == v.vertices {
            self.held_at_edge = v.in_goal;
        }
        self.tracking
    }

    /// How a tracking trial ends when the part is free at `v`: success once it slid off the
    /// goal face's edge holding the goal there (a goal of edge contacts only has no face to slide
    /// off: losing contact after holding it ends the task); [`Failure::LeftGoal`] if tracking
    /// began off the face, or the part slid off without holding the goal at the edge;
    /// [`Failure::LostContact`] if it lifted off over the face.
    pub(super) fn released(&self, v: &GoalView) -> Result<(), Failure> {
        let off = v.vertices > 0 && v.over == 0;
        if self.never_tracked || (off && !self.held_at_edge) {
            Err(Failure::LeftGoal)
        } else if v.vertices == 0 || off {
            Ok(())
        } else {
            Err(Failure::LostContact)
        }
    }
}

/// A contact carries load when its force exceeds this fraction of `f_ref`: far below what the
/// sensor can resolve, far above the QP's inactive multipliers.
const LOADED: f64 = 1e-2;

/// The goal test of a task's trials (docs/design.md §4, §9): what it needs of the task, fixed
/// over a trial.
#[derive(Clone, Debug)]
pub(super) struct GoalTest {
    state: ContactState,
    /// A contact carries load above this (N): [`LOADED`] `f_ref`.
    loaded: f64,
    /// [`goal_planes`].
    planes: Vec<(usize, Vec3, f64)>,
    /// δ (m).
    delta: f64,
    /// `sim.goal = "insert"`.
    insert: bool,
}

impl GoalTest {
    /// `task`'s goal test; none for a task without a goal.
    pub(super) fn of(task: &Task) -> Option<Self> {
        let goal = task.goal.as_ref()?;
        Some(GoalTest {
            state: goal.state,
            loaded: LOADED * task.sim.f_ref,
            planes: goal_planes(task),
            delta: task.contact.tolerance,
            insert: task.sim.goal == GoalCondition::Insert,
        })
    }

    /// Whether the settled part holds the goal: the touching state has every goal contact, or a
    /// larger one on the same fixed feature (the peg's face flat where the goal is one of its edges:
    /// `implies`), and no other contact carries load — on the goal's own fixed features only, when
    /// `insert` (a goal reached once, `sim.goal = "insert"`): a peg seated on a hole's floor is
    /// inserted whether or not a wall also pushes on its side, and the strict test failed 3 of 200
    /// peg_in_hole trials whose peg sat flat on the floor, pressed into a corner by 1 N, for 15 s.
    /// A tracking goal is held only with no other load: it must be slid along, and a side load is a
    /// wall in the way. A face contact is the face within δ at three or more corners, as in the
    /// states the samples give. In a frictionless quasi-static contact a feature within δ that carries
    /// no force is not in contact as far as forces (and the sensor) go: the peg of the block-tracking
    /// task resting on its edge `-x-z`, its far vertices 0.1 mm above the block, is in the line
    /// contact the goal names, although those vertices are within δ of the block.
    ///
    /// A loaded contact with *another piece* on the plane of a goal face, pushing along its normal,
    /// belongs to the same face contact (`planes`, [`goal_planes`]): a fixed part of pieces has seams
    /// there — the walls' bottom edges and corners resting on a hole's floor touch a peg seated on
    /// that floor, and the QP shares the load among every coincident support. (The goal face's own
    /// piece is not excused: another vertex loaded on it is another state, a flat peg where the goal
    /// is its edge.)
    pub(super) fn holds(&self, scene: &Scene, touching: &[Contact], settled: &Settled) -> bool {
        let goal = &self.state;
        let elsewhere = |c: &Contact| {
            self.insert
                && !goal.ids().any(|g| {
                    g.piece() == c.id.piece()
                        && g.kind() == c.id.kind()
                        && g.fixed_feature() == c.id.fixed_feature()
                })
        };
        let on_goal_plane = |c: &Contact| {
            self.planes.iter().any(|(piece, n, offset)| {
                c.id.piece() != *piece
                    && c.normal.dot(n) > 1.0 - 1e-9
                    && (n.dot(&c.point.coords) - offset).abs() <= self.delta
            })
        };
        let Some(state) = reduce_contacts(scene, self.delta, touching) else {
            return false;
        };
        goal.ids()
            .all(|g| state.ids().any(|t| implies(scene, t, g)))
            && settled.contacts.iter().all(|(c, f)| {
                *f <= self.loaded
                    || goal.ids().any(|g| part_of(scene, c.id, g))
                    || on_goal_plane(c)
                    || elsewhere(c)
            })
    }
}

/// Whether principal contact `t` holds principal contact `g`: the same, or on the same fixed
/// feature of the same piece with `t`'s moving feature containing `g`'s (a face its edges and
/// corners, an edge its ends), or likewise with the fixed and moving sides swapped.
fn implies(scene: &Scene, t: ContactId, g: ContactId) -> bool {
    if t == g {
        return true;
    }
    if t.kind() != g.kind() || t.piece() != g.piece() {
        return false;
    }
    let within = |small: Vec<usize>, large: Vec<usize>| small.iter().all(|v| large.contains(v));
    match t.kind() {
        ContactKind::FixedFaceMovingVertex => {
            let shape = &scene.moving.shape;
            t.fixed_feature() == g.fixed_feature()
                && within(
                    shape.feature_vertices(g.moving_feature()),
                    shape.feature_vertices(t.moving_feature()),
                )
        }
        ContactKind::MovingFaceFixedVertex => {
            let world = &scene.pieces[t.piece()].world;
            t.moving_feature() == g.moving_feature()
                && within(
                    world.feature_vertices(g.fixed_feature()),
                    world.feature_vertices(t.fixed_feature()),
                )
        }
        ContactKind::Lifted => {
            let (shape, world) = (&scene.moving.shape, &scene.pieces[t.piece()].world);
            (t.fixed_feature() == g.fixed_feature()
                && within(
                    shape.feature_vertices(g.moving_feature()),
                    shape.feature_vertices(t.moving_feature()),
                ))
                || (t.moving_feature() == g.moving_feature()
                    && within(
                        world.feature_vertices(g.fixed_feature()),
                        world.feature_vertices(t.fixed_feature()),
                    ))
        }
        ContactKind::EdgeEdge => false,
    }
}

/// The pieces and planes `(piece, n, offset)` (`n·x = offset`, world) of the fixed faces in the
/// goal's face–vertex contacts.
fn goal_planes(task: &Task) -> Vec<(usize, Vec3, f64)> {
    let Some(goal) = &task.goal else {
        return Vec::new();
    };
    goal.ids()
        .filter(|id| id.kind() == ContactKind::FixedFaceMovingVertex)
        .map(|id| {
            let face =
                &task.scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
            (id.piece(), face.normal, face.offset)
        })
        .collect()
}

/// How many of the moving vertices that the goal's fixed-face contacts name (a vertex, an
/// edge's ends, a face's corners) lie over the goal face's polygon grown by `grow` (m; negative
/// shrinks it), and how many there are.
fn goal_vertices_over(task: &Task, pose: &Pose, grow: f64) -> (usize, usize) {
    let Some(goal) = &task.goal else {
        return (0, 0);
    };
    let scene = &task.scene;
    let mut over = 0;
    let mut total = 0;
    for id in goal.ids() {
        if id.kind() != ContactKind::FixedFaceMovingVertex {
            continue;
        }
        let face = &scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
        for v in scene.moving.shape.feature_vertices(id.moving_feature()) {
            total += 1;
            if face.covers(&(pose * scene.moving.shape.vertices[v]), grow) {
                over += 1;
            }
        }
    }
    (over, total)
}

/// Whether every vertex of the moving part projects into the polygon of every face the goal's
/// face–vertex contacts name (true for a goal of edge contacts only).
fn wholly_over_goal_faces(task: &Task, pose: &Pose) -> bool {
    let Some(goal) = &task.goal else { return true };
    let scene = &task.scene;
    goal.ids()
        .filter(|id| id.kind() == ContactKind::FixedFaceMovingVertex)
        .all(|id| {
            let face = &scene.polyhedron(Side::Fixed(id.piece())).faces[id.fixed_feature().index];
            scene
                .moving
                .shape
                .vertices
                .iter()
                .all(|v| face.covers(&(pose * v), 0.0))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Classifier;
    use crate::contact::{PrincipalKind, parse_contact_label};
    use nalgebra::Vector6;

    /// peg_in_hole's peg seated flat on the hole's floor, its +x side at the +x wall (the
    /// reference point 0.5 mm off the axis, 30 mm above the floor), with the floor's contacts
    /// loaded 2.5 N each and the wall's `wall` N each.
    fn seated_against_the_wall(wall: f64) -> (Task, Vec<Contact>, Settled) {
        #[allow(clippy::unwrap_used, reason = "a shipped task")]
        let task = crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/peg_in_hole.toml"
        )))
        .unwrap();
        let pose = crate::math::pose_from(Vec3::new(0.0005, 0.0, 0.010), Vec3::zeros());
        let mut classifier = Classifier::new(&task.scene, task.contact.tolerance);
        let touching = classifier.classify(&pose).to_vec();
        let floor = task
            .scene
            .pieces
            .iter()
            .position(|p| p.label == "hole.floor");
        let contacts = touching
            .iter()
            .map(|c| {
                let on_floor = Some(c.id.piece()) == floor && c.normal.z > 0.5;
                (*c, if on_floor { 2.5 } else { wall })
            })
            .collect();
        let settled = Settled {
            pose,
            displacement: Vector6::zeros(),
            contacts,
            friction: Vec::new(),
            wrench: Vector6::zeros(),
            penetration: 0.0,
            iterations: 1,
            held: false,
        };
        (task, touching, settled)
    }

    /// A view with `vertices = 4` goal vertices, `over` of them over the face and `inside` at
    /// least δ inside it.
    fn view(
        in_goal: bool,
        pressed: bool,
        wholly_over: bool,
        over: usize,
        inside: usize,
    ) -> GoalView {
        GoalView {
            in_goal,
            pressed,
            wholly_over,
            over,
            vertices: 4,
            inside,
        }
    }

    #[test]
    fn tracking_begins_once_the_goal_is_held_at_the_regulated_push_and_stays() {
        let mut m = GoalMonitor::default();
        assert!(
            !m.observe(&view(true, false, true, 4, 4)),
            "held before the push built up"
        );
        assert!(
            !m.observe(&view(false, true, true, 4, 4)),
            "pressed off the goal"
        );
        assert!(m.observe(&view(true, true, true, 4, 4)));
        assert!(
            m.observe(&view(false, false, true, 4, 4)),
            "losing the goal keeps tracking"
        );
        // Over the face for both tracking periods, holding the goal in one.
        assert_eq!((m.tracking_periods, m.goal_periods), (2, 1));
        m.observe(&view(true, true, false, 3, 0));
        assert_eq!(
            (m.tracking_periods, m.goal_periods),
            (2, 1),
            "not wholly over: not counted"
        );
    }

    #[test]
    fn a_part_that_slid_off_holding_the_goal_at_the_edge_succeeds() {
        let mut m = GoalMonitor::default();
        m.observe(&view(true, true, true, 4, 4));
        m.observe(&view(true, true, false, 4, 4));
        m.observe(&view(false, true, false, 2, 0));
        assert_eq!(m.released(&view(false, false, false, 0, 0)), Ok(()));
    }

    #[test]
    fn each_way_of_losing_contact_while_tracking_has_its_verdict() {
        // Slid off, but the last period δ inside the face did not hold the goal.
        let mut m = GoalMonitor::default();
        m.observe(&view(true, true, true, 4, 4));
        m.observe(&view(false, true, true, 4, 4));
        assert_eq!(
            m.released(&view(false, false, false, 0, 0)),
            Err(Failure::LeftGoal)
        );
        // Lifted off over the face.
        let mut m = GoalMonitor::default();
        m.observe(&view(true, true, true, 4, 4));
        assert_eq!(
            m.released(&view(false, false, true, 4, 4)),
            Err(Failure::LostContact)
        );
        // Tracking began with part of the part off the face: left the goal however it ends.
        let mut m = GoalMonitor::default();
        m.observe(&view(true, true, false, 4, 4));
        assert_eq!(
            m.released(&view(false, false, false, 0, 0)),
            Err(Failure::LeftGoal)
        );
        // A goal of edge contacts only has no face to slide off: losing contact ends the task.
        let mut m = GoalMonitor::default();
        let edge = GoalView {
            vertices: 0,
            ..view(true, true, true, 0, 0)
        };
        m.observe(&edge);
        assert_eq!(m.released(&edge), Ok(()));
    }

    #[test]
    fn a_seated_peg_pushed_on_its_side_is_inserted_but_not_tracking() {
        let holds_with = |wall: f64, insert: bool| {
            let (task, touching, settled) = seated_against_the_wall(wall);
            assert!(
                touching.iter().any(|c| c.normal.x < -0.5),
                "the wall is touched: {touching:?}"
            );
            let test = GoalTest {
                insert,
                ..GoalTest::of(&task).expect("a goal")
            };
            test.holds(&task.scene, &touching, &settled)
        };
        // Unloaded, the wall changes nothing; loaded, it spoils only a goal to be tracked.
        assert!(holds_with(0.0, true) && holds_with(0.0, false));
        assert!(holds_with(1.0, true));
        assert!(!holds_with(1.0, false));
    }

    #[test]
    fn a_face_contact_holds_its_edges_and_corners_and_not_the_other_way() {
        let task = crate::task::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/block_tracking.toml"
        )))
        .unwrap();
        let scene = &task.scene;
        let id = |l: &str| parse_contact_label(scene, l).unwrap();
        let (face, edge, corner) = (
            id("block:+z / peg:-z"),
            id("block:+z / peg:-x-z"),
            id("block:+z / peg:-x-y-z"),
        );
        assert_eq!(face.principal_kind(), PrincipalKind::FF);
        assert!(implies(scene, face, edge) && implies(scene, face, corner));
        assert!(implies(scene, edge, corner) && implies(scene, edge, edge));
        assert!(!implies(scene, edge, face) && !implies(scene, corner, edge));
        // Another edge of the same face, or the same edge on another face, is not implied.
        assert!(!implies(scene, edge, id("block:+z / peg:+x-z")));
        assert!(!implies(scene, face, id("block:+x / peg:-x-z")));
    }
}
