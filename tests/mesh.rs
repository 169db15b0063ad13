//! Mesh parts (DESIGN §3): the shipped box meshes become boxes of 8 vertices, 12 edges and 6
//! faces with stable labels, and the mesh block-tracking task gives the box task's states under
//! the mesh labels (features mapped geometrically), sample by sample, on the CPU and the GPU.
//! A non-convex fixed mesh is decomposed with a stated volume error. The mesh task runs end to
//! end through the binary: sample, build, simulate without and with the map.

mod common;

use common::{borderline, gpu, map_state, scene_map, task, tasks_dir};
use comply::contact::{Classifier, ContactState};
use comply::geometry::mesh::{convex_hull, decompose, read_obj, read_stl};
use comply::geometry::{FeatureKind, Polyhedron};
use comply::gpu::{GpuOutcome, GpuSampler};
use comply::math::{Pose, Pt3, Vec3};
use comply::sample::{CpuSampler, SampleOutcome, SampleRange, draw_sample};
use comply::task::Task;
use rayon::prelude::*;
use std::process::Command;

fn part(file: &str) -> Vec<u8> {
    std::fs::read(tasks_dir().join("parts").join(file)).expect("shipped part")
}

fn hull_mm(mesh: comply::geometry::mesh::TriangleMesh) -> Polyhedron {
    convex_hull(&mesh.scaled_down(1000.0).vertices).unwrap()
}

#[test]
fn shipped_box_meshes_are_boxes_with_8_vertices_12_edges_and_6_faces() {
    // block.stl splits every face into four triangles around a centre point; peg.stl into two.
    let block = read_stl(&part("block.stl")).unwrap();
    assert_eq!((block.vertices.len(), block.triangles.len()), (14, 24));
    for (mesh, size) in [
        (block, [0.2, 0.2, 0.05]),
        (read_stl(&part("peg.stl")).unwrap(), [0.03, 0.035, 0.1]),
    ] {
        let h = hull_mm(mesh);
        assert_eq!((h.vertices.len(), h.edges.len(), h.faces.len()), (8, 12, 6));
        let b = comply::geometry::box_polyhedron(size).unwrap();
        // Millimetres divided by 1000 are the metre literals: the vertices are bit-identical.
        common::feature_map(&h, &b, 0.0);
    }
}

#[test]
fn the_peg_reads_the_same_from_binary_stl_ascii_stl_and_obj() {
    let ascii = hull_mm(read_stl(&part("peg.stl")).unwrap());
    let obj = hull_mm(read_obj(&part("peg.obj")).unwrap());
    assert_eq!(ascii, obj);
    // The same triangles as binary STL.
    let m = read_stl(&part("peg.stl")).unwrap();
    let tris: Vec<stl_io::Triangle> = m
        .triangles
        .iter()
        .map(|t| stl_io::Triangle {
            normal: stl_io::Normal::new([0.0; 3]),
            vertices: t.map(|i| {
                let p = m.vertices[i as usize];
                stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32])
            }),
        })
        .collect();
    let mut binary = Vec::new();
    stl_io::write_stl(&mut binary, tris.iter()).unwrap();
    assert_eq!(hull_mm(read_stl(&binary).unwrap()), ascii);
}

#[test]
fn mesh_labels_follow_the_documented_order() {
    let t = task("mesh_block_tracking");
    let peg = &t.scene.moving.shape;
    // Vertices by (x, y, z): v0 is the −x−y−z corner, v2 the −x+y−z one.
    assert_eq!(peg.vertices[0], Pt3::new(-0.015, -0.0175, -0.05));
    assert_eq!(peg.vertices[2], Pt3::new(-0.015, 0.0175, -0.05));
    assert_eq!(peg.vertices[7], Pt3::new(0.015, 0.0175, 0.05));
    // Faces by their sorted vertex numbers: f3 = {1, 3, 5, 7}, the top (+z).
    let block = &t.scene.pieces[0].world;
    let f = block.find("f3").unwrap();
    assert_eq!(f.kind, FeatureKind::Face);
    assert!((block.faces[f.index].normal - Vec3::z()).norm() < 1e-12);
    // Edges by their (lower, higher) vertex numbers: e0 joins v0 and v1.
    assert_eq!(peg.edges[peg.find("e0").unwrap().index].vertices, [0, 1]);
    let v3 = comply::geometry::Feature {
        kind: FeatureKind::Vertex,
        index: 3,
    };
    assert_eq!(t.scene.label(comply::geometry::Side::Moving, v3), "peg:v3");
    assert!(peg.find("v8").is_none() && peg.find("e12").is_none() && peg.find("f6").is_none());
}

/// What became of a sample, with states as box-task ids.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Outcome {
    State(ContactState),
    Overflow,
    Missed,
    StartOverlap,
}

fn cpu_outcomes(t: &Task, range: SampleRange) -> Vec<(Outcome, Option<Pose>)> {
    let sampler = CpuSampler::new(t);
    (range.start..range.end)
        .into_par_iter()
        .map_init(
            || sampler.classifier(),
            |c: &mut Classifier, i| match sampler.outcome(i, c) {
                SampleOutcome::Touch {
                    pose,
                    state: Some(s),
                } => (Outcome::State(s), Some(pose)),
                SampleOutcome::Touch { pose, state: None } => (Outcome::Overflow, Some(pose)),
                SampleOutcome::Missed => (Outcome::Missed, None),
                SampleOutcome::StartOverlap => (Outcome::StartOverlap, None),
            },
        )
        .collect()
}

/// Counts the samples where `got` differs from the box task's CPU outcomes, asserting that each
/// is borderline at the box task's touch pose (within `1e-4·δ` of a rule's threshold, or a touch
/// distance that differs).
fn disagreements(
    boxes: &Task,
    want: &[(Outcome, Option<Pose>)],
    got: &[(Outcome, Option<f64>)],
    range: SampleRange,
    what: &str,
) -> usize {
    let sampler = CpuSampler::new(boxes);
    let mut n = 0;
    for (k, ((w, pose), (g, s))) in want.iter().zip(got).enumerate() {
        if w == g {
            continue;
        }
        n += 1;
        let index = range.start + k as u64;
        let draw = draw_sample(boxes, boxes.sampling.seed, index);
        let s_box = sampler
            .touch_pose(&draw)
            .ok()
            .map(|p| (p.translation.vector - draw.start.translation.vector).norm());
        let s_gap = match (s_box, s) {
            (Some(a), Some(b)) => (a - b).abs(),
            _ => f64::INFINITY,
        };
        let ok = s_gap > 1e-4 * boxes.contact.tolerance
            || pose.is_some_and(|p| borderline(boxes, &p, 1e-4));
        println!("{what}: sample {index}: box {w:?}, mesh {g:?}");
        assert!(ok, "{what}: sample {index} disagrees and is not borderline");
    }
    n
}

#[test]
fn the_mesh_task_gives_the_box_tasks_states_under_mesh_labels_on_the_cpu() {
    let (mesh, boxes) = (task("mesh_block_tracking"), task("block_tracking"));
    let (moving, pieces) = scene_map(&mesh.scene, &boxes.scene);
    let range = SampleRange::first(100_000);
    let want = cpu_outcomes(&boxes, range);
    let got: Vec<(Outcome, Option<f64>)> = cpu_outcomes(&mesh, range)
        .into_iter()
        .zip(range.start..range.end)
        .map(|((o, pose), i)| {
            let o = match o {
                Outcome::State(s) => Outcome::State(map_state(&s, &moving, &pieces)),
                other => other,
            };
            let start = draw_sample(&mesh, mesh.sampling.seed, i)
                .start
                .translation
                .vector;
            (o, pose.map(|p| (p.translation.vector - start).norm()))
        })
        .collect();
    let d = disagreements(&boxes, &want, &got, range, "cpu");
    println!("cpu: {d} of {} samples differ", range.len());
    // The sweep differs only in parry's shape (ConvexPolyhedron against Cuboid): every touch
    // pose agrees to rounding.
    assert!(d as f64 <= 1e-4 * range.len() as f64, "{d} disagreements");
    // The goal written in mesh labels is the box task's goal.
    let goal = mesh.goal.as_ref().unwrap().state;
    assert_eq!(
        map_state(&goal, &moving, &pieces),
        boxes.goal.as_ref().unwrap().state
    );
}

#[test]
fn the_mesh_task_gives_the_box_tasks_states_under_mesh_labels_on_the_gpu() {
    let Some(g) = gpu() else { return };
    let (mesh, boxes) = (task("mesh_block_tracking"), task("block_tracking"));
    let (moving, pieces) = scene_map(&mesh.scene, &boxes.scene);
    let range = SampleRange::first(100_000);
    let sampler = GpuSampler::new(&g.device, &g.queue, &mesh).unwrap();
    let got: Vec<(Outcome, Option<f64>)> = sampler
        .outcomes(range)
        .unwrap()
        .into_iter()
        .map(|o| match o {
            GpuOutcome::State { state, s } => (
                Outcome::State(map_state(&state, &moving, &pieces)),
                Some(s as f64),
            ),
            GpuOutcome::Overflow { s, .. } => (Outcome::Overflow, Some(s as f64)),
            GpuOutcome::Missed => (Outcome::Missed, None),
            GpuOutcome::StartOverlap => (Outcome::StartOverlap, None),
        })
        .collect();
    let want = cpu_outcomes(&boxes, range);
    let d = disagreements(&boxes, &want, &got, range, "gpu");
    println!("gpu ({}): {d} of {} samples differ", g.label(), range.len());
    assert!(d as f64 <= 1e-3 * range.len() as f64, "{d} disagreements");
    // And the aggregated histogram: the same states as the CPU's, counts within the
    // disagreements.
    let gh = sampler.run(range, 1 << 22, |_| {}).unwrap();
    let ch = CpuSampler::new(&mesh).run(range, 1 << 18, |_| {});
    let mut a: Vec<_> = gh.states.keys().collect();
    let mut b: Vec<_> = ch.states.keys().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
    for (s, c) in &ch.states {
        assert!(c.count.abs_diff(gh.states[s].count) as usize <= d.max(1));
    }
}

#[test]
fn a_non_convex_fixed_mesh_is_decomposed_with_a_small_volume_error() {
    let slot = read_obj(&part("slot.obj")).unwrap().scaled_down(1000.0);
    assert!((slot.volume() - 84_000e-9).abs() < 1e-15);
    let d = decompose(&slot, 64).unwrap();
    assert!(d.pieces.len() >= 3, "{} pieces", d.pieces.len());
    assert!(
        d.volume_error().abs() < 0.05,
        "volume error {}",
        d.volume_error()
    );
    // No piece reaches into the slot (x in (−10, 10) mm above z = 0) by more than a voxel.
    let voxel = 0.080 / 64.0;
    for p in &d.pieces {
        for v in &p.vertices {
            let inside = v.x.abs() < 0.010 - voxel && v.z > voxel;
            assert!(!inside, "a piece fills the slot at {v:?}");
        }
    }
    // The floor pieces reach up into the slot by about two voxels (1.25 mm each): stated.
    assert!(
        d.overshoot > 0.0 && d.overshoot < 3.0 * voxel,
        "overshoot {}",
        d.overshoot
    );
    // Deterministic: the same pieces every time.
    let again = decompose(&slot, 64).unwrap();
    assert_eq!(again.pieces, d.pieces);
}

/// A temporary folder holding the shipped `parts` named, and the text of
/// `mesh_block_tracking.toml` to edit and write beside them.
fn mesh_task_with_parts(parts: &[&str]) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("parts")).unwrap();
    for f in parts {
        std::fs::write(dir.path().join("parts").join(f), part(f)).unwrap();
    }
    let text = std::fs::read_to_string(tasks_dir().join("mesh_block_tracking.toml")).unwrap();
    (dir, text)
}

#[test]
fn a_task_with_a_non_convex_fixed_mesh_warns_with_the_volume_error_and_samples() {
    let (dir, text) = mesh_task_with_parts(&["slot.obj", "peg.stl"]);
    let text = text
        .replace(
            "shape = { mesh = \"parts/block.stl\", units = \"mm\" }\npose = { position = [0.0, 0.0, -0.025] }",
            "shape = { mesh = \"parts/slot.obj\", units = \"mm\" }\npose = { position = [0.0, 0.0, -0.015] }",
        )
        .replace("[goal]\ncontacts = [\"block:f3 / peg:v0\", \"block:f3 / peg:v2\"]", "[goal]\ncontacts = [\"block.hull0:f0 / peg:v0\"]");
    let path = dir.path().join("slot.toml");
    std::fs::write(&path, &text).unwrap();
    let out = Command::new(common::BIN)
        .args([
            "sample",
            path.to_str().unwrap(),
            "--samples",
            "2000",
            "--backend",
            "cpu",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning: fixed part `block`"))
        .unwrap_or_else(|| panic!("no decomposition warning in:\n{stderr}"));
    assert!(
        warning.contains("not convex")
            && warning.contains("VHACD")
            && warning.contains("volume error of +"),
        "{warning}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("block.hull"), "{stdout}");
}

#[test]
fn a_mesh_of_metres_that_looks_like_millimetres_gets_a_hint() {
    let (dir, text) = mesh_task_with_parts(&["block.stl", "peg.stl"]);
    let text = text.replace(
        "shape = { mesh = \"parts/block.stl\", units = \"mm\" }",
        "shape = { mesh = \"parts/block.stl\" }",
    );
    let path = dir.path().join("task.toml");
    let t = comply::task::parse(&path, &text).unwrap();
    assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    let w = &t.warnings[0];
    assert!(
        w.contains("block.stl") && w.contains("200 m across") && w.contains("units = \"mm\""),
        "{w}"
    );
    // The shipped task, in millimetres, has no warning.
    assert!(task("mesh_block_tracking").warnings.is_empty());
}

/// A peg over `slot.obj`, decomposed into convex pieces, with the peg's shape from `shape`.
fn slot_task(dir: &std::path::Path, shape: &str, z: f64) -> Task {
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    for f in ["slot.obj", "peg.obj"] {
        std::fs::write(dir.join("parts").join(f), part(f)).unwrap();
    }
    let text = format!(
        r#"name = "peg-over-slot"
[moving]
name = "peg"
shape = {shape}
pose = {{ position = [0.0, 0.0, {z}], rotation = [0.0, 0.0, 0.3] }}
[[fixed]]
name = "slot"
shape = {{ mesh = "parts/slot.obj", units = "mm" }}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.04
[uncertainty]
position = 0.003
orientation = 0.08
velocity = 0.05
force = 0.5
[contact]
tolerance = 0.0005
applied_force = 10.0
length_scale = 0.05
"#
    );
    comply::task::parse(&dir.join("slot.toml"), &text).unwrap()
}

#[test]
fn a_decomposed_fixed_mesh_and_a_mesh_peg_sample_alike_on_both_backends() {
    let Some(g) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    // The peg as an OBJ hull (generic GPU loops on both sides), wider than the slot: it lands on
    // the shoulders, the slot's edges and the pieces' shared faces. Then an 18 mm box peg,
    // turned, that drops into the 20 mm slot and touches its walls and floor.
    let pegs = [
        ("{ mesh = \"parts/peg.obj\", units = \"mm\" }", 0.070),
        ("{ box = [0.018, 0.018, 0.05] }", 0.042),
    ];
    for (shape, z) in pegs {
        let t = slot_task(dir.path(), shape, z);
        assert!(t.scene.pieces.len() >= 3);
        assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
        let range = SampleRange::first(30_000);
        let got: Vec<(Outcome, Option<f64>)> = GpuSampler::new(&g.device, &g.queue, &t)
            .unwrap()
            .outcomes(range)
            .unwrap()
            .into_iter()
            .map(|o| match o {
                GpuOutcome::State { state, s } => (Outcome::State(state), Some(s as f64)),
                GpuOutcome::Overflow { s, .. } => (Outcome::Overflow, Some(s as f64)),
                GpuOutcome::Missed => (Outcome::Missed, None),
                GpuOutcome::StartOverlap => (Outcome::StartOverlap, None),
            })
            .collect();
        let want = cpu_outcomes(&t, range);
        let touched = want.iter().filter(|(_, p)| p.is_some()).count();
        assert!(
            touched > range.len() as usize / 2,
            "{shape}: {touched} touches"
        );
        let d = disagreements(&t, &want, &got, range, shape);
        println!("slot, peg {shape}: {d} of {} samples differ", range.len());
        assert!(
            d as f64 <= 1e-3 * range.len() as f64,
            "{shape}: {d} disagreements"
        );
    }
}

/// A 64-sided prism (a tessellated cylinder, 18 mm across, 50 mm long) as OBJ, in mm.
fn cylinder_obj() -> Vec<u8> {
    let n = 64;
    let mut s = String::new();
    for z in [-25.0, 25.0] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            s += &format!("v {} {} {z}\n", 9.0 * a.cos(), 9.0 * a.sin());
        }
    }
    for i in 0..n {
        let j = (i + 1) % n;
        s += &format!("f {} {} {} {}\n", i + 1, j + 1, n + j + 1, n + i + 1);
    }
    s += &format!(
        "f {}\n",
        (1..=n)
            .rev()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    s += &format!(
        "f {}\n",
        (n + 1..=2 * n)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    s.into_bytes()
}

#[test]
fn a_scene_too_heavy_for_lavapipe_is_refused_there_and_agrees_elsewhere() {
    // llvmpipe ends every shader after 65 535 loop iterations in all; a tessellated cylinder over
    // four decomposed pieces needs more per sample, and was silently mis-swept before this check
    // (the fourth piece's sweep cut short: 1 in 3 samples wrong).
    let Some(g) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("parts")).unwrap();
    std::fs::write(dir.path().join("parts/cylinder.obj"), cylinder_obj()).unwrap();
    let t = slot_task(
        dir.path(),
        "{ mesh = \"parts/cylinder.obj\", units = \"mm\" }",
        0.042,
    );
    let m = &t.scene.moving.shape;
    assert_eq!(
        (m.vertices.len(), m.edges.len(), m.faces.len()),
        (128, 192, 66)
    );
    let bound = comply::gpu::GpuScene::new(&t).unwrap().loop_bound;
    assert!(bound > comply::gpu::LLVMPIPE_LOOP_LIMIT, "{bound}");
    match GpuSampler::new(&g.device, &g.queue, &t) {
        Err(comply::gpu::GpuError::Unsupported(why)) => {
            assert!(
                g.info.name.contains("llvmpipe"),
                "refused on {}: {why}",
                g.label()
            );
            assert!(
                why.contains("65535") && why.contains("--backend cpu"),
                "{why}"
            );
        }
        Err(e) => panic!("{e}"),
        Ok(sampler) => {
            assert!(!g.info.name.contains("llvmpipe"));
            let range = SampleRange::first(20_000);
            let got: Vec<(Outcome, Option<f64>)> = sampler
                .outcomes(range)
                .unwrap()
                .into_iter()
                .map(|o| match o {
                    GpuOutcome::State { state, s } => (Outcome::State(state), Some(s as f64)),
                    GpuOutcome::Overflow { s, .. } => (Outcome::Overflow, Some(s as f64)),
                    GpuOutcome::Missed => (Outcome::Missed, None),
                    GpuOutcome::StartOverlap => (Outcome::StartOverlap, None),
                })
                .collect();
            let want = cpu_outcomes(&t, range);
            let d = disagreements(&t, &want, &got, range, "cylinder");
            assert!(d as f64 <= 1e-3 * range.len() as f64, "{d} disagreements");
        }
    }
    // The shipped tasks stay far below the limit.
    for name in [
        "block_tracking",
        "peg_in_hole",
        "box_in_corner",
        "mesh_block_tracking",
    ] {
        let b = comply::gpu::GpuScene::new(&task(name)).unwrap().loop_bound;
        assert!(b < comply::gpu::LLVMPIPE_LOOP_LIMIT / 8, "{name}: {b}");
    }
}

#[test]
fn the_mesh_task_samples_builds_and_simulates_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    let t = tasks_dir().join("mesh_block_tracking.toml");
    let t = t.to_str().unwrap();
    let json = |path: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(path).expect("written")).expect("JSON")
    };
    let comply = |args: &[&str]| {
        let o = Command::new(common::BIN)
            .args(args)
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("warning"), "{args:?}: {stderr}");
    };
    let n = ["--samples", "10000", "--backend", "cpu"];
    comply(&[&["sample", t, "--report", &p("s.json")][..], &n].concat());
    comply(
        &[
            &["build", t, "--out", &p("m.cmap"), "--report", &p("b.json")][..],
            &n,
        ]
        .concat(),
    );
    let (s, b) = (json(&p("s.json")), json(&p("b.json")));
    assert_eq!(s["task"], "mesh-block-tracking");
    assert_eq!(b["samples"], 10000);
    // The build sampled the same states as `sample`, by id, count, contacts and representatives.
    let (ss, bs) = (
        s["states"].as_array().unwrap(),
        b["states"].as_array().unwrap(),
    );
    assert_eq!(ss.len(), bs.len());
    assert!(ss.len() >= 9, "{} states", ss.len());
    for (a, c) in ss.iter().zip(bs) {
        for key in ["id", "count", "contacts", "form", "goal", "representatives"] {
            assert_eq!(a[key], c[key], "state {}: {key}", a["id"]);
        }
    }
    let goal = b["goal"].as_u64().unwrap() as usize;
    assert_eq!(bs[goal]["contacts"][0]["face"], "block:f3");
    assert_eq!(bs[goal]["command"], "track");
    // The map holds the report's states.
    let o = Command::new(common::BIN)
        .args(["inspect", &p("m.cmap"), "--json"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let i: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(i["task"], "mesh-block-tracking");
    assert_eq!(i["entries"], b["map"]["entries"]);
    let is = i["states"].as_array().unwrap();
    assert_eq!(is.len(), bs.len());
    for (m, r) in is.iter().zip(bs) {
        assert_eq!(m["id"], r["id"]);
        assert_eq!(m["count"], r["count"]);
        assert_eq!(m["command"], r["command"]);
    }
    // Closed loop, without and with the map: each run reports every trial.
    for (report, mode) in [
        ("nominal.json", vec!["--no-map"]),
        ("mapped.json", vec!["--map", &p("m.cmap")]),
    ] {
        let r = p(report);
        comply(
            &[
                &["simulate", t, "--trials", "20", "--report", &r][..],
                &mode,
            ]
            .concat(),
        );
        let sim = json(&r);
        assert_eq!(sim["format"], "comply-sim/1");
        assert_eq!(sim["task"], "mesh-block-tracking");
        assert_eq!(sim["trials"], 20);
        let failures: u64 = sim["failures"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(sim["successes"].as_u64().unwrap() + failures, 20, "{sim}");
    }
}
