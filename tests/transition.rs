//! The motion SOCP (docs/design.md §7): vertex → edge → face on a cube, an impossible transition, the
//! goal-tracking direction on `block_tracking`, and every state's command on that task.

mod common;

use common::{L, cube_on_plane, cube_task};
use comply::contact::{Classifier, ContactId, ContactState, parse_contact_label};
use comply::math::{Pose, Pt3, Twist, Vec3};
use comply::sample::{CpuSampler, SampleRange};
use comply::solve::{
    Command, DEFAULT_MARGIN, MotionConstraints, MotionSolution, MotionStatus, Role, Scale,
    SolveSettings, solve_motion, synthesise,
};
use comply::task::Task;
use nalgebra::{Translation3, UnitQuaternion, Vector6};

fn id(task: &Task, label: &str) -> ContactId {
    parse_contact_label(&task.scene, label).expect("a valid contact label")
}

fn state(ids: impl IntoIterator<Item = ContactId>) -> ContactState {
    ContactState::from_ids(ids).unwrap()
}

/// The cube at rotation `r` resting on the plane z = 0 (lowest vertex at 0).
fn resting(task: &Task, r: UnitQuaternion<f64>) -> Pose {
    let low = task
        .scene
        .moving
        .shape
        .vertices
        .iter()
        .map(|v| (r * v).z)
        .fold(f64::INFINITY, f64::min);
    Pose::from_parts(Translation3::new(0.0, 0.0, -low), r)
}

/// Vertex indices by ascending height at `pose`.
fn by_height(task: &Task, pose: &Pose) -> Vec<usize> {
    let v = &task.scene.moving.shape.vertices;
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| (pose * v[a]).z.total_cmp(&(pose * v[b]).z));
    idx
}

/// `plane:+z / cube:<vertex>`.
fn on_plane(task: &Task, vertex: usize) -> ContactId {
    id(
        task,
        &format!(
            "plane:+z / cube:{}",
            task.scene.moving.shape.vertex_labels[vertex]
        ),
    )
}

/// `h = [z; ρ × z]` of a cube vertex on the plane, computed here from the geometry alone.
fn h_vertex(task: &Task, pose: &Pose, vertex: usize) -> Vector6<f64> {
    let rho = pose * task.scene.moving.shape.vertices[vertex] - Pt3::from(pose.translation.vector);
    let m = rho.cross(&Vec3::z());
    Vector6::new(0.0, 0.0, 1.0, m.x, m.y, m.z)
}

fn classified(task: &Task, pose: &Pose) -> ContactState {
    let mut c = Classifier::new(&task.scene, task.contact.tolerance);
    state(c.classify(pose).iter().map(|k| k.id))
}

fn solve(task: &Task, pose: &Pose, from: &ContactState, to: &ContactState) -> MotionSolution {
    let c =
        MotionConstraints::transition(&task.scene, task.contact.tolerance, pose, from, to, None);
    solve_motion(&c, Scale::new(L), DEFAULT_MARGIN)
}

/// `‖S v‖` with `S = diag(1, 1, 1, L, L, L)`.
fn s_norm(v: &Twist) -> f64 {
    Scale::new(L).twist(v).norm()
}

#[test]
fn vertex_to_edge_to_face_maintains_what_it_keeps_and_approaches_what_it_acquires() {
    let task = cube_on_plane();

    // Vertex: tilted about x and y, one vertex touches; the next lowest shares an edge with it.
    let pose = resting(
        &task,
        UnitQuaternion::from_scaled_axis(Vec3::new(0.12, 0.05, 0.0)),
    );
    let order = by_height(&task, &pose);
    let vertex = state([on_plane(&task, order[0])]);
    assert_eq!(classified(&task, &pose), vertex, "one vertex touches");
    let edge = state([on_plane(&task, order[0]), on_plane(&task, order[1])]);
    let s = solve(&task, &pose, &vertex, &edge);
    assert_eq!(s.status, MotionStatus::Feasible);
    assert!((s_norm(&s.twist) - 1.0).abs() < 1e-9);
    let kept = h_vertex(&task, &pose, order[0]).dot(&s.twist);
    let acquired = -h_vertex(&task, &pose, order[1]).dot(&s.twist);
    assert!(
        kept.abs() < 1e-9,
        "the touching vertex stays on the plane: hᵀv = {kept}"
    );
    assert!(
        s.margin > 1e-3 && acquired >= s.margin - 1e-12,
        "the next vertex approaches: −hᵀv = {acquired} ≥ t* = {}",
        s.margin
    );

    // Edge: tilted about x only, the bottom edge's two vertices touch; acquire the other two.
    let pose = resting(
        &task,
        UnitQuaternion::from_scaled_axis(Vec3::new(0.12, 0.0, 0.0)),
    );
    let order = by_height(&task, &pose);
    let edge = state([on_plane(&task, order[0]), on_plane(&task, order[1])]);
    assert_eq!(classified(&task, &pose), edge, "one edge touches");
    let face = state(order[..4].iter().map(|&v| on_plane(&task, v)));
    let s = solve(&task, &pose, &edge, &face);
    assert_eq!(s.status, MotionStatus::Feasible);
    for &v in &order[..2] {
        let kept = h_vertex(&task, &pose, v).dot(&s.twist);
        assert!(kept.abs() < 1e-9, "vertex {v} stays on the plane: {kept}");
    }
    for &v in &order[2..4] {
        let acquired = -h_vertex(&task, &pose, v).dot(&s.twist);
        assert!(s.margin > 1e-3 && acquired >= s.margin - 1e-12);
    }
    // The acquired vertices were evaluated where they are, above the plane.
    let c = MotionConstraints::transition(
        &task.scene,
        task.contact.tolerance,
        &pose,
        &edge,
        &face,
        None,
    );
    assert_eq!(c.rows.iter().filter(|r| r.role == Role::Acquire).count(), 2);

    // Face: flat, all four bottom vertices; nothing to acquire, tracking along the plane works.
    let pose = resting(&task, UnitQuaternion::identity());
    assert_eq!(classified(&task, &pose), face);
    let c = MotionConstraints::tracking(
        &task.scene,
        task.contact.tolerance,
        &pose,
        &face,
        &Vec3::y(),
    );
    let s = solve_motion(&c, Scale::new(L), DEFAULT_MARGIN);
    assert!(s.is_feasible() && (s.twist - Twist::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-6);
}

/// A cube between two walls: touching the left one with its −x face, 1 cm from the right one.
fn slot() -> Task {
    cube_task(
        r#"[[fixed]]
name = "slot"
pieces = [
  { name = "left", shape = { box = [0.02, 0.2, 0.2] }, pose = { position = [-0.035, 0.0, 0.0] } },
  { name = "right", shape = { box = [0.02, 0.2, 0.2] }, pose = { position = [0.045, 0.0, 0.0] } },
]"#,
    )
}

#[test]
fn acquiring_a_contact_on_the_far_side_while_maintaining_one_here_is_infeasible() {
    let task = slot();
    let pose = Pose::identity();
    let left = state(
        ["-x-y-z", "-x+y-z", "-x-y+z", "-x+y+z"]
            .map(|v| id(&task, &format!("slot.left:+x / cube:{v}"))),
    );
    assert_eq!(
        classified(&task, &pose),
        left,
        "the −x face is on the left wall"
    );
    let far = id(&task, "slot.right:-x / cube:+x-y-z");
    let mut both = left;
    both.insert(far);
    let s = solve(&task, &pose, &left, &both);
    assert_eq!(s.status, MotionStatus::Infeasible, "margin {}", s.margin);
    assert!(s.margin <= DEFAULT_MARGIN);
    // Letting go of the left wall makes it possible: the test tells the two apart.
    let s = solve(&task, &pose, &left, &state([far]));
    assert!(s.is_feasible() && s.twist[0] > 0.5, "{:?}", s.twist);

    // On a plane: the face cannot bring a top vertex down to the plane.
    let task = cube_on_plane();
    let pose = resting(&task, UnitQuaternion::identity());
    let face = classified(&task, &pose);
    let mut through = face;
    through.insert(id(&task, "plane:+z / cube:-x-y+z"));
    assert_eq!(
        solve(&task, &pose, &face, &through).status,
        MotionStatus::Infeasible
    );
}

#[test]
fn block_tracking_tracks_along_x_holding_both_line_contact_vertices_and_routes_every_state() {
    let task = common::shipped("block_tracking");
    let goal = task.goal.clone().unwrap();
    let (syn, _, _) = common::build(&task, 20_000);
    let g = &syn.states[syn.goal().index()];
    assert!(g.goal && g.state == goal.state);
    let Command::Track { velocity, margin } = &g.command else {
        panic!("the goal tracks: {:?}", g.command)
    };
    let v = Twist::from(*velocity);
    assert!(v[0] > 1.0 - 1e-9, "along +x: {v:?}");
    assert!(v.rows(1, 5).norm() < 1e-6, "and nothing else: {v:?}");
    assert!((margin - 1.0).abs() < 1e-9, "uᵀv = {margin}");
    let reference = Pt3::from(g.pose.translation.vector);
    for vertex in ["-x-y-z", "-x+y-z"] {
        let i = task.scene.moving.shape.find(vertex).unwrap().index;
        let rho = g.pose * task.scene.moving.shape.vertices[i] - reference;
        let h = Vector6::new(0.0, 0.0, 1.0, rho.y, -rho.x, 0.0);
        assert!(h.dot(&v).abs() < 1e-9, "{vertex} stays on the block's face");
    }

    // Every other state has a route, and its command satisfies its own constraints.
    for s in syn.states.iter().filter(|s| !s.goal) {
        let Command::Transition {
            next,
            velocity,
            margin,
        } = &s.command
        else {
            panic!("state {} is not routed: {:?}", s.id, s.command)
        };
        assert!(next.index() < syn.states.len() && *margin > DEFAULT_MARGIN);
        let check = s
            .constraints
            .as_ref()
            .unwrap()
            .check(&Twist::from(*velocity));
        assert!(check.maintain < 1e-9, "state {}: {check:?}", s.id);
        assert!(
            (check.push - margin).abs() < 1e-9,
            "state {}: {check:?}",
            s.id
        );
    }
}

#[test]
fn the_screen_never_contradicts_clarabel() {
    // Every transition between the states of a small peg-in-hole run, screened and not.
    let task = common::shipped("peg_in_hole");
    let h = CpuSampler::new(&task).run(SampleRange::first(1_000), 1 << 16, |_| {});
    let inputs = comply::report::state_inputs(&task, &h);
    let sampler = CpuSampler::new(&task);
    let poses: Vec<Pose> = inputs
        .iter()
        .filter_map(|s| s.representatives.first())
        .map(|&i| {
            sampler
                .touch_pose(&comply::sample::draw_sample(&task, task.sampling.seed, i))
                .unwrap()
        })
        .collect();
    let scale = Scale::new(task.contact.length_scale);
    let (mut screened, mut infeasible, mut feasible, mut nearest) = (0, 0, 0, 0);
    for (i, from) in inputs.iter().enumerate().take(poses.len()).step_by(4) {
        for to in inputs.iter().step_by(3) {
            if to.id == from.id {
                continue;
            }
            let c = MotionConstraints::transition(
                &task.scene,
                task.contact.tolerance,
                &poses[i],
                &from.state,
                &to.state,
                None,
            );
            let fast = solve_motion(&c, scale, DEFAULT_MARGIN);
            let reference = comply::solve::solve_motion_clarabel(&c, scale, DEFAULT_MARGIN);
            assert!(!reference.screened);
            if fast.screened {
                screened += 1;
                assert_ne!(
                    reference.status,
                    MotionStatus::Feasible,
                    "{} → {}: screened out, but clarabel finds t* = {}",
                    from.id,
                    to.id,
                    reference.margin
                );
            } else if fast.nearest {
                // Answered at the screen's nearest point: the optimum clarabel approaches, to
                // its tolerance (the feasibility verdict only differs within it of the margin).
                nearest += 1;
                let tol = 1e-6 * reference.margin.abs().max(1.0);
                assert!(
                    (fast.margin - reference.margin).abs() <= tol,
                    "{} → {}: t* = {} at the nearest point, {} by clarabel",
                    from.id,
                    to.id,
                    fast.margin,
                    reference.margin
                );
                let gap = comply::solve::NEAREST_TOLERANCE * fast.margin.abs() + 1e-12;
                assert!(
                    fast.margin >= reference.margin - gap,
                    "{} → {}: t* = {} at the nearest point, worse than clarabel's {} by more than its certificate",
                    from.id,
                    to.id,
                    fast.margin,
                    reference.margin
                );
                if (reference.margin - DEFAULT_MARGIN).abs() > tol {
                    assert_eq!(fast.status, reference.status, "{} → {}", from.id, to.id);
                }
            } else {
                assert_eq!(
                    fast, reference,
                    "problems neither screen decides go to clarabel unchanged"
                );
            }
            match reference.status {
                MotionStatus::Feasible => feasible += 1,
                _ => infeasible += 1,
            }
        }
    }
    println!(
        "{screened} of {infeasible} infeasible transitions screened; {feasible} feasible; {nearest} answered at the nearest point"
    );
    assert!(feasible > 50 && infeasible > 50, "both kinds are covered");
    assert!(
        nearest * 2 > feasible,
        "the nearest point answers most feasible ones"
    );
    assert!(
        screened * 2 > infeasible,
        "the screen proves most infeasible ones"
    );
}

#[test]
fn layer_by_layer_search_finds_the_routes_of_the_complete_graph() {
    for (name, samples) in [("block_tracking", 20_000), ("box_in_corner", 1_000)] {
        let task = common::shipped(name);
        let goal = task.goal.clone().unwrap();
        let h = CpuSampler::new(&task).run(SampleRange::first(samples), 1 << 16, |_| {});
        let complete = SolveSettings {
            complete_graph_nodes: usize::MAX,
            ..SolveSettings::default()
        };
        let layered = SolveSettings {
            complete_graph_nodes: 0,
            ..SolveSettings::default()
        };
        let a = synthesise(
            &task,
            &goal,
            comply::report::state_inputs(&task, &h),
            &complete,
        );
        let b = synthesise(
            &task,
            &goal,
            comply::report::state_inputs(&task, &h),
            &layered,
        );
        assert!(b.counts.socps <= a.counts.socps);
        let hops = |s: &comply::solve::Synthesis| -> Vec<Option<usize>> {
            s.routes.iter().map(|r| r.map(|r| r.hops)).collect()
        };
        assert_eq!(hops(&a), hops(&b), "{name}: the same distances to the goal");
        for (x, y) in a.states.iter().zip(&b.states) {
            assert_eq!(x.command, y.command, "{name}: state {}", x.id);
        }
        println!(
            "{name}: {} states, {} SOCPs complete, {} layered",
            a.states.len(),
            a.counts.socps,
            b.counts.socps
        );
    }
}
