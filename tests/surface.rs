//! A fixed mesh used as it is (docs/design.md §3): the generated tray of `rect_peg_tray`, one
//! closed mesh with a blind, chamfered hole and T-junctions, is swept against and classified on
//! its own surface, so the hole stays open down to its floor.

mod common;

use comply::Task;
use comply::contact::{ContactKind, PrincipalKind};
use comply::geometry::{FeatureKind, Side};
use comply::math::{Pose, Vec3};
use comply::sample::{CpuSampler, SweepOutcome, draw_sample};
use nalgebra::{Translation3, UnitQuaternion};

/// Half the hole's opening below its chamfer (m): 9 × 8 mm.
const HOLE: [f64; 2] = [0.0045, 0.004];
/// The hole's floor, 10 mm below the tray's top at z = 0 (m).
const FLOOR: f64 = -0.010;

fn tray_task() -> Task {
    common::shipped("rect_peg_tray")
}

/// `rect_peg_tray.toml` with `from` replaced by `to`.
fn edited(from: &str, to: &str) -> Result<Task, comply::Error> {
    let text = std::fs::read_to_string(common::tasks_dir().join("rect_peg_tray.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    Task::from_toml(&text.replacen(from, to, 1), common::tasks_dir())
}

#[test]
fn the_tray_is_one_surface_whose_floor_walls_chamfers_and_top_are_faces() {
    let task = tray_task();
    assert_eq!(task.scene.pieces.len(), 1, "no decomposition");
    let tray = &task.scene.pieces[0];
    assert_eq!(tray.label, "tray");
    assert!(tray.primitive.is_surface());
    // The outer bottom and sides 5, the top around the mouth 1, chamfers 4, walls 4, floor 1.
    assert_eq!(tray.world.faces.len(), 15);
    let up: Vec<_> = tray
        .world
        .faces
        .iter()
        .filter(|f| (f.normal - Vec3::z()).norm() < 1e-9)
        .map(|f| f.offset)
        .collect();
    assert_eq!(up.len(), 2, "the top and the floor");
    assert!(up.iter().any(|o| (o - FLOOR).abs() < 1e-9));
    // The repair of the T-junctions is stated.
    assert!(
        task.notes
            .iter()
            .any(|n| n.contains("rect_tray.obj") && n.contains("T-junctions")),
        "{:?}",
        task.notes
    );
}

#[test]
fn samples_whose_peg_fits_the_opening_reach_the_floor() {
    let task = tray_task();
    let sampler = CpuSampler::new(&task);
    let mut classifier = sampler.classifier();
    let (mut inside, mut floored) = (0, 0);
    for index in 0..20_000 {
        let draw = draw_sample(&task, task.sampling.seed, index);
        let Ok(pose) = sampler.touch_pose(&draw) else {
            panic!("sample {index} did not touch");
        };
        // Whether every corner of the peg, at the start and where the sweep would bring its
        // lowest corner to the floor, lies inside the opening: then, the peg being convex, its
        // whole path down lies in the bore and nothing stops it before the floor.
        let corners: Vec<_> = task
            .scene
            .moving
            .shape
            .vertices
            .iter()
            .map(|v| draw.start * v)
            .collect();
        let lowest = corners.iter().map(|c| c.z).fold(f64::INFINITY, f64::min);
        let to_floor = (FLOOR - lowest) / draw.direction.z;
        let fits = corners.iter().all(|c| {
            let end = c + draw.direction * to_floor;
            (0..2).all(|k| c[k].abs() < HOLE[k] - 1e-4 && end[k].abs() < HOLE[k] - 1e-4)
        });
        if !fits {
            continue;
        }
        inside += 1;
        let contacts = classifier.classify(&pose);
        let on_floor = contacts.iter().any(|c| {
            c.id.kind() == ContactKind::FixedFaceMovingVertex && (c.point.z - FLOOR).abs() < 2e-4
        });
        assert!(
            on_floor,
            "sample {index} stopped at z = {} without touching the floor: {:?}",
            pose.translation.vector.z,
            contacts
                .iter()
                .map(|c| (
                    comply::contact::ContactLabel::of(&task.scene, c.id).to_string(),
                    c.point,
                    c.gap
                ))
                .collect::<Vec<_>>()
        );
        floored += 1;
    }
    println!("{floored} of {inside} samples in the opening reached the floor");
    assert!(
        inside > 0,
        "no sample fitted the opening: loosen the test's bounds"
    );
}

#[test]
fn a_peg_started_inside_the_bore_does_not_overlap_and_stops_on_the_floor() {
    let task = tray_task();
    let sampler = CpuSampler::new(&task);
    let mut draw = draw_sample(&task, task.sampling.seed, 0);
    // The peg's reference point (its bottom face's centre) 5 mm down the bore, upright.
    draw.start = Pose::from_parts(
        Translation3::new(0.0, 0.0, -0.005),
        UnitQuaternion::identity(),
    );
    draw.direction = Vec3::new(0.0, 0.0, -1.0);
    let pose = sampler
        .touch_pose(&draw)
        .expect("it touches, without overlap");
    assert!(
        (pose.translation.vector.z - FLOOR).abs() < 1e-6,
        "stopped at {}",
        pose.translation.vector.z
    );
    // Started overlapping the wall, it is reported as such.
    draw.start = Pose::from_parts(
        Translation3::new(0.001, 0.0, -0.005),
        UnitQuaternion::identity(),
    );
    assert_eq!(sampler.touch_pose(&draw), Err(SweepOutcome::StartOverlap));
}

#[test]
fn the_goal_by_pose_is_the_peg_flat_on_the_floor_and_equals_it_by_labels() {
    let task = tray_task();
    let goal = task.goal.as_ref().unwrap();
    let floor = task
        .scene
        .resolve(goal.labels[0].split(" / ").next().unwrap())
        .unwrap();
    assert_eq!(floor.side, Side::Fixed(0));
    assert_eq!(floor.feature.kind, FeatureKind::Face);
    let face = &task.scene.pieces[0].world.faces[floor.feature.index];
    assert!((face.offset - FLOOR).abs() < 1e-9 && (face.normal - Vec3::z()).norm() < 1e-9);
    // One principal contact: the peg's bottom face flat on the floor.
    assert_eq!(goal.labels.len(), 1, "{:?}", goal.labels);
    let id = goal.state.ids().next().unwrap();
    assert_eq!(id.principal_kind(), PrincipalKind::FF);
    let bottom = &task.scene.moving.shape.faces[id.moving_feature().index];
    assert!((bottom.normal + Vec3::z()).norm() < 1e-9);
    let goal_by = |list: &[String]| {
        let list = list
            .iter()
            .map(|l| format!("\"{l}\""))
            .collect::<Vec<_>>()
            .join(", ");
        edited(
            "pose = { position = [0.0, 0.0, -0.013] }",
            &format!("contacts = [{list}]"),
        )
        .unwrap()
        .goal
        .unwrap()
        .state
    };
    assert_eq!(goal_by(&goal.labels), goal.state);
    // Its four corners on the floor, as elementary contacts, group into the same state.
    let floor_label = goal.labels[0].split(" / ").next().unwrap();
    let corners: Vec<String> = bottom
        .vertices
        .iter()
        .map(|&v| {
            let vertex = comply::geometry::Feature {
                kind: FeatureKind::Vertex,
                index: v,
            };
            format!("{floor_label} / {}", task.scene.label(Side::Moving, vertex))
        })
        .collect();
    assert_eq!(corners.len(), 4);
    assert_eq!(goal_by(&corners), goal.state);
}

#[test]
fn the_reference_point_moves_the_local_origin_and_keeps_the_world_geometry() {
    let task = tray_task();
    let without = edited("reference = [0.0, 0.0, 0.003]\n", "").unwrap();
    let (a, b) = (&task.scene.moving, &without.scene.moving);
    assert_eq!(a.reference, Vec3::new(0.0, 0.0, 0.003));
    assert_eq!(b.reference, Vec3::zeros());
    // The same peg in the world at the start, its local origin 3 mm higher in the mesh.
    for (u, v) in a.shape.vertices.iter().zip(&b.shape.vertices) {
        assert!(((a.pose * u) - (b.pose * v)).norm() < 1e-12);
        assert!((u.coords + a.reference - v.coords).norm() < 1e-12);
    }
    assert_eq!(a.shape.vertex_labels, b.shape.vertex_labels);
    // The bottom face's centre is the origin: its plane passes through it.
    let bottom = a
        .shape
        .faces
        .iter()
        .find(|f| (f.normal + Vec3::z()).norm() < 1e-9)
        .unwrap();
    assert!(bottom.offset.abs() < 1e-12);
    // The goal, written for the file's frame, is the same state either way.
    assert_eq!(
        without.goal.as_ref().unwrap().labels,
        task.goal.as_ref().unwrap().labels
    );
}

#[test]
fn a_box_with_a_reference_point_is_swept_as_a_convex_mesh_and_touches_alike() {
    let base = common::shipped("peg_in_hole");
    let text = std::fs::read_to_string(common::tasks_dir().join("peg_in_hole.toml")).unwrap();
    let moved = text.replacen(
        "pose = { position = [0.0, 0.0, 0.035] }",
        "reference = [0.0, 0.0, -0.030]\npose = { position = [0.0, 0.0, 0.035] }",
        1,
    );
    let task = Task::from_toml(&moved, common::tasks_dir()).unwrap();
    let m = &task.scene.moving;
    assert!(!m.primitive.is_box());
    assert!((m.pose.translation.vector.z - 0.005).abs() < 1e-12);
    // The same world placements (the base task's draws, moved to the new local origin) touch
    // at the same poses in the same states, under the box's labels.
    let offset = Translation3::from(m.reference);
    let (a, b) = (CpuSampler::new(&task), CpuSampler::new(&base));
    let (mut ca, mut cb) = (a.classifier(), b.classifier());
    let mut touched = 0;
    for index in 0..2000 {
        let draw = draw_sample(&base, base.sampling.seed, index);
        let mut moved_draw = draw;
        moved_draw.start = draw.start * offset;
        match (b.touch_pose(&draw), a.touch_pose(&moved_draw)) {
            (Ok(p), Ok(q)) => {
                assert!(((p * offset).translation.vector - q.translation.vector).norm() < 1e-9);
                let label = |t: &Task, c: &[comply::contact::Contact]| {
                    let mut v: Vec<String> = c
                        .iter()
                        .map(|c| comply::contact::ContactLabel::of(&t.scene, c.id).to_string())
                        .collect();
                    v.sort();
                    v
                };
                let (lb, la) = (label(&base, cb.classify(&p)), label(&task, ca.classify(&q)));
                if lb != la {
                    assert!(
                        common::borderline(&base, &p, 1e-4),
                        "sample {index}: {lb:?} vs {la:?}"
                    );
                }
                touched += 1;
            }
            (x, y) => assert_eq!(x.is_ok(), y.is_ok(), "sample {index}"),
        }
    }
    assert!(touched > 1000);
}

#[test]
fn decompose_takes_vhacd_only_and_only_on_a_fixed_mesh() {
    // VHACD's pieces reach 3.3 mm into the hole: refused at the task's δ (0.1 mm), taken at 4 mm.
    let vhacd = "shape = { mesh = \"parts/rect_tray.obj\", decompose = \"vhacd\" }";
    let e = edited("shape = { mesh = \"parts/rect_tray.obj\" }", vhacd).unwrap_err();
    assert!(e.is_bad_input());
    let m = e.to_string();
    assert!(
        m.contains("`fixed[0].shape.decompose`") && m.contains("outside its mesh, more than"),
        "{m}"
    );
    let text = std::fs::read_to_string(common::tasks_dir().join("rect_peg_tray.toml"))
        .unwrap()
        .replacen("shape = { mesh = \"parts/rect_tray.obj\" }", vhacd, 1)
        .replacen("tolerance = 0.0001", "tolerance = 0.004", 1);
    // Without the goal, which at so coarse a δ touches through more contacts than a state holds.
    let (head, rest) = text.split_once("[goal]").unwrap();
    let text = format!("{head}{}", &rest[rest.find("[sampling]").unwrap()..]);
    let task = Task::from_toml(&text, common::tasks_dir()).unwrap();
    assert!(task.scene.pieces.len() > 1);
    assert!(task.scene.pieces.iter().all(|p| !p.primitive.is_surface()));
    assert!(
        task.warnings.iter().any(|w| w.contains("VHACD")),
        "{:?}",
        task.warnings
    );
    for (from, to, why) in [
        (
            "shape = { mesh = \"parts/rect_tray.obj\" }",
            "shape = { mesh = \"parts/rect_tray.obj\", decompose = \"convex\" }",
            "must be \"vhacd\"",
        ),
        (
            "shape = { mesh = \"parts/rect_peg.obj\" }",
            "shape = { mesh = \"parts/rect_peg.obj\", decompose = \"vhacd\" }",
            "a fixed part's `shape` only",
        ),
    ] {
        let e = edited(from, to).unwrap_err();
        assert!(e.is_bad_input());
        let m = e.to_string();
        assert!(m.contains("decompose") && m.contains(why), "{m}");
    }
}

#[test]
fn the_mesh_fuzz_corpora_and_their_mutations_give_surfaces_or_errors_never_a_panic() {
    use comply::geometry::mesh::{MeshFormat, read_mesh, surface};
    let mut state = 7u64;
    let mut surfaces = 0;
    for (target, format) in [
        ("obj_reader", MeshFormat::Obj),
        ("stl_reader", MeshFormat::Stl),
    ] {
        for (name, bytes) in common::fuzz_corpus(target) {
            for round in 0..8 {
                let mut b = bytes.clone();
                // Round 0 is the seed itself; then a few bytes overwritten.
                for _ in 0..round {
                    if b.is_empty() {
                        break;
                    }
                    let at = (common::splitmix(&mut state) % b.len() as u64) as usize;
                    b[at] = common::splitmix(&mut state) as u8;
                }
                let Ok((mesh, _)) = read_mesh(&b, format) else {
                    continue;
                };
                if let Ok(s) = surface(&mesh) {
                    surfaces += 1;
                    let cells: usize = s.faces.iter().map(|f| f.cells.len()).sum();
                    assert_eq!(cells, mesh.triangles.len(), "{target}/{name} round {round}");
                    assert!(
                        s.edges
                            .iter()
                            .all(|e| e.faces[0] < e.faces[1] && e.vertices[1] < s.vertices.len()),
                        "{target}/{name}"
                    );
                }
            }
        }
    }
    assert!(surfaces > 0);
}

#[test]
fn every_generated_part_is_a_surface_whose_cells_enclose_its_volume() {
    use comply::geometry::mesh::{MeshFormat, read_mesh, surface};
    for file in [
        "rect_peg.obj",
        "rect_tray.obj",
        "round_peg.obj",
        "round_tray.obj",
    ] {
        let bytes = std::fs::read(common::tasks_dir().join("parts").join(file)).unwrap();
        let (mesh, _) = read_mesh(&bytes, MeshFormat::Obj).unwrap();
        let s = surface(&mesh).unwrap();
        assert!(
            (s.volume() - mesh.volume()).abs() < 1e-12 * mesh.volume().abs().max(1e-9),
            "{file}"
        );
        // Each face's cells lie in its plane.
        for f in &s.faces {
            for c in f.cells.iter().flatten() {
                assert!(f.plane_distance(c).abs() < 1e-9, "{file}");
            }
        }
    }
}
