//! Mesh parts (docs/design.md §3): the shipped box meshes become boxes of 8 vertices, 12 edges and 6
//! faces with stable labels, and the mesh block-tracking task gives the box task's states under
//! the mesh labels (features mapped geometrically), sample by sample, on the CPU (on the GPU in
//! tests/gpu/mesh.rs). A non-convex fixed mesh is decomposed with a stated volume error. The mesh
//! task runs end to end through the binary: sample, build, simulate without and with the map.

mod common;
mod mesh_support;

use common::{map_state, scene_map, task, tasks_dir};
use comply::geometry::mesh::{convex_hull, decompose, read_obj, read_stl};
use comply::geometry::{FeatureKind, Polyhedron};
use comply::math::{Pt3, Vec3};
use comply::sample::{SampleRange, draw_sample};
use mesh_support::{Outcome, cpu_outcomes, disagreements, part};
use std::process::Command;

fn hull_mm(mesh: comply::geometry::mesh::TriangleMesh) -> Polyhedron {
    convex_hull(&mesh.scaled_down(1000.0).vertices).unwrap()
}

#[test]
fn shipped_box_meshes_are_boxes_with_8_vertices_12_edges_and_6_faces() {
    // block.stl splits every face into four triangles around a centre point; peg.stl into two.
    let block = read_stl(&part("block.stl")).unwrap().0;
    assert_eq!((block.vertices.len(), block.triangles.len()), (14, 24));
    for (mesh, size) in [
        (block, [0.2, 0.2, 0.05]),
        (read_stl(&part("peg.stl")).unwrap().0, [0.03, 0.035, 0.1]),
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
    let ascii = hull_mm(read_stl(&part("peg.stl")).unwrap().0);
    let obj = hull_mm(read_obj(&part("peg.obj")).unwrap().0);
    assert_eq!(ascii, obj);
    // The same triangles as binary STL.
    let m = read_stl(&part("peg.stl")).unwrap().0;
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
    assert_eq!(hull_mm(read_stl(&binary).unwrap().0), ascii);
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
fn a_non_convex_fixed_mesh_is_decomposed_with_a_small_volume_error() {
    let slot = read_obj(&part("slot.obj")).unwrap().0.scaled_down(1000.0);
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

/// The output of `comply sample` on `mesh_block_tracking` with the block replaced by
/// `slot.obj`, its shape table ending in `extra`, the goal `goal`, `contact.tolerance` the
/// given one (m).
fn sample_over_the_slot(extra: &str, goal: &str, tolerance: f64) -> std::process::Output {
    let (dir, text) = mesh_task_with_parts(&["slot.obj", "peg.stl"]);
    let text = text
        .replace("tolerance = 0.0005", &format!("tolerance = {tolerance}"))
        .replace(
            "shape = { mesh = \"parts/block.stl\", units = \"mm\" }\npose = { position = [0.0, 0.0, -0.025] }",
            &format!("shape = {{ mesh = \"parts/slot.obj\", units = \"mm\"{extra} }}\npose = {{ position = [0.0, 0.0, -0.015] }}"),
        )
        .replace("[goal]\ncontacts = [\"block:f3 / peg:e1\"]", &format!("[goal]\ncontacts = [\"{goal}\"]"));
    let path = dir.path().join("slot.toml");
    std::fs::write(&path, &text).unwrap();
    Command::new(common::BIN)
        .args([
            "sample",
            path.to_str().unwrap(),
            "--samples",
            "2000",
            "--backend",
            "cpu",
        ])
        .output()
        .unwrap()
}

#[test]
fn a_non_convex_fixed_mesh_is_used_as_its_own_surface_without_a_warning() {
    let out = sample_over_the_slot("", "block:f0 / peg:v0", 0.0005);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("warning:"), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("block:f") && !stdout.contains("block.hull"),
        "{stdout}"
    );
}

#[test]
fn a_non_convex_fixed_mesh_decomposed_on_request_warns_with_the_volume_error_and_samples() {
    // VHACD's pieces reach 1.74 mm out of the slot: refused at the task's δ of 0.5 mm, taken at
    // 2 mm.
    let vhacd = ", decompose = \"vhacd\"";
    let out = sample_over_the_slot(vhacd, "block.hull0:f0 / peg:v0", 0.0005);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("`fixed[0].shape.decompose`")
            && stderr.contains("reach 1.74 mm outside")
            && stderr.contains("leave `decompose` out"),
        "{stderr}"
    );
    let out = sample_over_the_slot(vhacd, "block.hull0:f0 / peg:v0", 0.002);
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
    // A 200 m block also makes a 100 m track, which no default time limit covers: that warning
    // follows from the first.
    assert_eq!(t.warnings.len(), 2, "{:?}", t.warnings);
    let w = &t.warnings[0];
    assert!(
        w.contains("block.stl") && w.contains("200 m across") && w.contains("units = \"mm\""),
        "{w}"
    );
    assert!(t.warnings[1].contains("more than the 600 s a default time limit may be"));
    // The shipped task, in millimetres, has no warning.
    assert!(task("mesh_block_tracking").warnings.is_empty());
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
    assert_eq!(bs[goal]["contacts"][0]["fixed"], "block:f3");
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
