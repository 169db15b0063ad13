//! Bad mesh parts, bad `--shard` flags and runs in which no sample touches anything (docs/design.md §10,
//! §12): each runs the real binary on `tasks/mesh_block_tracking.toml` (copied with its parts
//! into a fresh folder) with one defect, and checks that it exits 2 with one `error: ` line on
//! stderr naming the file, the line and the key (or the flag), with no panic, nothing on stdout
//! and no report written. Then `comply build` on a goal that no sampled state can reach
//! (refused the same way, naming `goal.contacts`, with no map, report or graph written) and on a
//! task where only some states cannot (a warning).

mod common;

use common::{run, tasks_dir};
use std::path::{Path, PathBuf};
use std::process::Output;

const TASK: &str = "mesh_block_tracking.toml";

fn base() -> String {
    std::fs::read_to_string(tasks_dir().join(TASK)).unwrap()
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` once in the task");
    text.replacen(from, to, 1)
}

/// A folder holding the task text as `task.toml` and the shipped parts under `parts/`, plus
/// `extra` files (name, bytes) under `parts/`.
fn folder(task: &str, extra: &[(&str, &[u8])]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let parts = dir.path().join("parts");
    std::fs::create_dir(&parts).unwrap();
    for f in ["peg.stl", "block.stl", "peg.obj", "slot.obj"] {
        std::fs::copy(tasks_dir().join("parts").join(f), parts.join(f)).unwrap();
    }
    for (name, bytes) in extra {
        std::fs::write(parts.join(name), bytes).unwrap();
    }
    let path = dir.path().join("task.toml");
    std::fs::write(&path, task).unwrap();
    (dir, path)
}

fn sample(task: &Path, report: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sample", task.to_str().unwrap(), "--backend", "cpu"];
    args.extend(["--report", report.to_str().unwrap()]);
    args.extend(extra);
    if !extra.contains(&"--samples") {
        args.extend(["--samples", "200"]);
    }
    run(&args)
}

/// Exit code 2, no panic, nothing on stdout, exactly one `error: ` line on stderr; returns it.
fn refused(out: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{what}: panicked:\n{stderr}");
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: exit code; stderr:\n{stderr}"
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout), "", "{what}: stdout");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{what}: one line on stderr, got:\n{stderr}");
    assert!(lines[0].starts_with("error: "), "{what}: {stderr}");
    lines[0].to_string()
}

/// The task with `from` replaced by `to` (and `extra` part files) is refused: the message starts
/// `error: <task>:<line of marker>:` and names each needle; no report is written.
fn bad(what: &str, from: &str, to: &str, extra: &[(&str, &[u8])], marker: &str, needles: &[&str]) {
    let text = edit(&base(), from, to);
    let (dir, path) = folder(&text, extra);
    let report = dir.path().join("R.json");
    let message = refused(&sample(&path, &report, &[]), what);
    let line = text[..text.find(marker).expect("marker in the task")]
        .matches('\n')
        .count()
        + 1;
    let at = format!("error: {}:{line}:", path.display());
    assert!(
        message.starts_with(&at),
        "{what}: expected `{at}…`, got:\n{message}"
    );
    for n in needles {
        assert!(
            message.contains(n),
            "{what}: the message should name {n}:\n{message}"
        );
    }
    assert!(!report.exists(), "{what}: a report was written");
}

const BLOCK: &str = "shape = { mesh = \"parts/block.stl\", units = \"mm\" }";

fn block(file: &str) -> String {
    format!("shape = {{ mesh = \"parts/{file}\", units = \"mm\" }}")
}

/// An ASCII STL of `triangles`.
fn ascii_stl(triangles: &[[[f64; 3]; 3]]) -> Vec<u8> {
    let mut s = String::from("solid test\n");
    for t in triangles {
        s += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            s += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "endloop\nendfacet\n";
    }
    (s + "endsolid test\n").into_bytes()
}

/// A tetrahedron's four outward triangles.
fn tetrahedron() -> Vec<[[f64; 3]; 3]> {
    let p = [
        [0.0, 0.0, 0.0],
        [100.0, 0.0, 0.0],
        [0.0, 100.0, 0.0],
        [0.0, 0.0, 100.0],
    ];
    [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
        .iter()
        .map(|t| t.map(|i| p[i]))
        .collect()
}

#[test]
fn a_missing_mesh_file() {
    bad(
        "missing mesh",
        BLOCK,
        &block("no_such_block.stl"),
        &[],
        "no_such_block",
        &["`fixed[0].shape.mesh`", "no_such_block.stl", "cannot read"],
    );
}

#[test]
fn a_zero_volume_mesh() {
    // A triangle, both sides: closed and oriented but flat.
    let t = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0]];
    let flat = ascii_stl(&[t, [t[0], t[2], t[1]]]);
    bad(
        "zero volume",
        BLOCK,
        &block("flat.stl"),
        &[("flat.stl", &flat)],
        "flat.stl",
        &["`fixed[0].shape.mesh`", "flat.stl", "encloses no volume"],
    );
}

#[test]
fn a_non_manifold_mesh() {
    // A tetrahedron with a fin: a third triangle on the edge from (0,0,0) to (100,0,0).
    let mut tris = tetrahedron();
    tris.push([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [50.0, -50.0, -50.0]]);
    bad(
        "non-manifold",
        BLOCK,
        &block("fin.stl"),
        &[("fin.stl", &ascii_stl(&tris))],
        "fin.stl",
        &[
            "fin.stl",
            "not a manifold",
            "borders 3 triangles",
            "(0, 0, 0)",
        ],
    );
}

#[test]
fn an_open_mesh() {
    let tris = tetrahedron()[1..].to_vec();
    bad(
        "open",
        BLOCK,
        &block("open.stl"),
        &[("open.stl", &ascii_stl(&tris))],
        "open.stl",
        &["open.stl", "not closed", "only one triangle"],
    );
}

#[test]
fn a_mesh_with_a_flipped_triangle() {
    let mut tris = tetrahedron();
    tris[0].swap(1, 2);
    bad(
        "flipped",
        BLOCK,
        &block("flipped.stl"),
        &[("flipped.stl", &ascii_stl(&tris))],
        "flipped.stl",
        &["flipped.stl", "not consistently oriented"],
    );
}

#[test]
fn garbage_bytes_as_stl() {
    // 4 KiB of a fixed pseudo-random sequence: neither ASCII STL nor a binary STL of that size.
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let garbage: Vec<u8> = (0..4096)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    bad(
        "garbage STL",
        BLOCK,
        &block("garbage.stl"),
        &[("garbage.stl", &garbage)],
        "garbage.stl",
        &["garbage.stl", "not a readable STL file"],
    );
    // ASCII that starts like STL and then is not.
    bad(
        "bad ASCII STL",
        BLOCK,
        &block("words.stl"),
        &[(
            "words.stl",
            b"solid x\nfacet normal 0 0 1\n  outer loop\n    vertex 1 2\n",
        )],
        "words.stl",
        &["words.stl", "not a readable STL file"],
    );
}

#[test]
fn a_truncated_binary_stl() {
    let full = std::fs::read(tasks_dir().join("parts/block.stl")).unwrap();
    bad(
        "truncated STL",
        BLOCK,
        &block("cut.stl"),
        &[("cut.stl", &full[..full.len() / 2])],
        "cut.stl",
        &["cut.stl", "announces 24 triangles", "truncated"],
    );
}

#[test]
fn a_binary_stl_with_a_nan_coordinate() {
    let mut b = std::fs::read(tasks_dir().join("parts/block.stl")).unwrap();
    // Triangle 5, vertex 1, y: byte 84 + 5·50 + 12 + 12 + 4.
    b[84 + 250 + 28..84 + 250 + 32].copy_from_slice(&f32::NAN.to_le_bytes());
    bad(
        "NaN in STL",
        BLOCK,
        &block("nan.stl"),
        &[("nan.stl", &b)],
        "nan.stl",
        &["nan.stl", "not a finite number"],
    );
}

#[test]
fn an_empty_obj() {
    bad(
        "empty OBJ",
        BLOCK,
        &block("empty.obj"),
        &[("empty.obj", b"# exported with nothing in it\n")],
        "empty.obj",
        &["`fixed[0].shape.mesh`", "empty.obj", "holds no triangles"],
    );
    bad(
        "OBJ of points only",
        BLOCK,
        &block("points.obj"),
        &[("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n")],
        "points.obj",
        &["points.obj", "holds no triangles"],
    );
}

#[test]
fn an_obj_face_naming_no_vertex() {
    bad(
        "OBJ index",
        BLOCK,
        &block("index.obj"),
        &[("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")],
        "index.obj",
        &["index.obj", "not a readable OBJ file"],
    );
}

#[test]
fn a_mesh_format_comply_does_not_read() {
    bad(
        "PLY",
        BLOCK,
        &block("block.ply"),
        &[("block.ply", b"ply\n")],
        "block.ply",
        &["`fixed[0].shape.mesh`", ".stl", ".obj"],
    );
}

#[test]
fn units_other_than_m_and_mm() {
    bad(
        "inches",
        BLOCK,
        "shape = { mesh = \"parts/block.stl\", units = \"in\" }",
        &[],
        "units = \"in\"",
        &["`fixed[0].shape.units`", "\"m\" or \"mm\"", "\"in\""],
    );
}

#[test]
fn a_shape_with_both_box_and_mesh() {
    bad(
        "box and mesh",
        BLOCK,
        "shape = { box = [0.2, 0.2, 0.05], mesh = \"parts/block.stl\" }",
        &[],
        "box = [0.2",
        &["`fixed[0].shape`", "either `box` or `mesh`"],
    );
}

#[test]
fn a_non_convex_mesh_as_a_piece() {
    bad(
        "non-convex piece",
        &format!("{BLOCK}\n"),
        "pieces = [ { name = \"slot\", shape = { mesh = \"parts/slot.obj\", units = \"mm\" } } ]\n",
        &[],
        "pieces",
        &[
            "`fixed[0].pieces[0].shape.mesh`",
            "not convex",
            "larger in volume",
            "own surface",
        ],
    );
}

#[test]
fn a_mesh_label_naming_no_feature() {
    bad(
        "no such face",
        "\"block:f3 / peg:e1\"",
        "\"block:f9 / peg:e1\"",
        &[],
        "block:f9",
        &[
            "`goal.contacts[0]`",
            "`block:f9`",
            "names no feature",
            "`block:f0`",
        ],
    );
}

#[test]
fn every_sample_missed_names_the_travel() {
    // The peg starts 5.2 mm above the block; 1 mm of travel reaches nothing.
    bad(
        "all missed",
        "travel = 0.02",
        "travel = 0.001",
        &[],
        "travel = 0.001",
        &[
            "`motion.travel`",
            "every one of the 200 samples missed",
            "0.001 m",
        ],
    );
}

#[test]
fn every_sample_overlapping_at_the_start_names_the_pose() {
    bad(
        "all overlap",
        "position = [0.0, 0.0, 0.0552]",
        "position = [0.0, 0.0, 0.02]",
        &[],
        "position = [0.0, 0.0, 0.02]",
        &[
            "`moving.pose`",
            "every one of the 200 samples overlaps a fixed part",
        ],
    );
}

#[test]
fn a_shard_in_which_every_sample_missed_warns_and_writes_its_report() {
    let text = edit(&base(), "travel = 0.02", "travel = 0.001");
    let (dir, path) = folder(&text, &[]);
    let report = dir.path().join("R.json");
    let out = sample(&path, &report, &["--shard", "1/2"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.starts_with("warning: shard 1/2: every one of the 100 samples missed"),
        "{stderr}"
    );
    assert!(report.exists());
}

#[test]
fn bad_shard_flags() {
    let (dir, path) = folder(&base(), &[]);
    let report = dir.path().join("R.json");
    for (shard, needles) in [
        (
            "3/3",
            &["--shard `3/3`", "below the shard count K = 3", "k = 0 … 2"][..],
        ),
        ("1/0", &["--shard `1/0`", "at least 1"][..]),
        ("two/4", &["--shard `two/4`", "not of the form k/K"][..]),
        ("-1/4", &["--shard `-1/4`", "not of the form k/K"][..]),
        ("1", &["--shard `1`", "not of the form k/K"][..]),
        (
            "3/500",
            &["--shard `3/500`", "500 shards of 200 samples"][..],
        ),
    ] {
        let message = refused(&sample(&path, &report, &["--shard", shard]), shard);
        for n in needles {
            assert!(
                message.contains(n),
                "--shard {shard}: should name {n}:\n{message}"
            );
        }
        assert!(!report.exists());
    }
}

/// `comply build` on the CPU with 2000 samples, writing a map, a report and a graph in `dir`.
fn build(task: &Path, dir: &Path) -> (Output, [PathBuf; 3]) {
    let outs = ["m.cmap", "r.json", "g.dot"].map(|n| dir.join(n));
    let [m, r, g] = outs.each_ref().map(|p| p.to_str().unwrap());
    let args = [
        "build",
        task.to_str().unwrap(),
        "--backend",
        "cpu",
        "--samples",
        "2000",
        "--out",
        m,
        "--report",
        r,
        "--dot",
        g,
    ];
    (run(&args), outs)
}

#[test]
fn a_goal_no_state_can_reach_names_goal_contacts_and_writes_nothing() {
    // The cube's vertex -x-y-z on the plane's top face and on its bottom face: labels of real
    // features, each pair a valid `SV` contact, but the two ask opposite things of one vertex
    // (h₂ = −h₁), so no twist acquires both, or keeps one and acquires the other. No sampled
    // state has a transition into the goal, and no sample reaches it.
    let cube = std::fs::read_to_string(tasks_dir().join("cube_on_plane.toml")).unwrap();
    let from = cube[cube.find("contacts = [").unwrap()..]
        .split_inclusive(']')
        .next()
        .unwrap()
        .to_string();
    let to = r#"contacts = ["plane:+z / cube:-x-y-z", "plane:-z / cube:-x-y-z"]"#;
    let text = edit(&cube, &from, to);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("task.toml");
    std::fs::write(&path, &text).unwrap();
    let (out, written) = build(&path, dir.path());
    let message = refused(&out, "unreachable goal");
    let line = text[..text.find(to).unwrap()].matches('\n').count() + 1;
    let at = format!("error: {}:{line}:", path.display());
    assert!(message.starts_with(&at), "expected `{at}…`:\n{message}");
    for n in [
        "`goal.contacts`",
        "no sample reached the goal",
        "none of the 9 sampled states has a feasible motion toward it",
    ] {
        assert!(message.contains(n), "should say {n}:\n{message}");
    }
    for p in &written {
        assert!(!p.exists(), "{} was written", p.display());
    }

    // The same task with its own goal builds without a word on stderr: the refusal is the goal's.
    std::fs::write(&path, &cube).unwrap();
    let (out, written) = build(&path, dir.path());
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
    assert!(written.iter().all(|p| p.exists()));
}

#[test]
fn states_that_cannot_reach_a_reachable_goal_are_a_warning() {
    // A peg dropped over two blocks 10 mm apart, the goal flat on the first: a peg that lands
    // wedged in the gap, a side on each block, has no feasible path to the goal. (box_in_corner
    // served here until faces inside the solid left the states: 294 of its 575 states had no
    // path then, none of its 478 has now.)
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("two_blocks.toml");
    std::fs::write(
        &task,
        r#"name = "two-blocks"
[moving]
name = "peg"
shape = { box = [0.01, 0.01, 0.02] }
pose = { position = [0.0, 0.0, 0.06] }
[[fixed]]
name = "a"
shape = { box = [0.04, 0.04, 0.02] }
pose = { position = [-0.025, 0.0, 0.0] }
[[fixed]]
name = "b"
shape = { box = [0.04, 0.04, 0.02] }
pose = { position = [0.025, 0.0, 0.0] }
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.08
[uncertainty]
position = 0.02
orientation = 0.02
velocity = 0.02
force = 0.5
[contact]
tolerance = 0.0005
applied_force = 10.0
length_scale = 0.02
[goal]
contacts = ["a:+z / peg:-z"]
"#,
    )
    .unwrap();
    let (out, written) = build(&task, dir.path());
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert!(
        warnings[0].contains("have no feasible path to the goal (`goal.contacts`)"),
        "{stderr}"
    );
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&written[1]).unwrap()).unwrap();
    let lost = r["unrecoverable"].as_array().unwrap().len();
    assert!(lost > 0);
    assert!(
        warnings[0].starts_with(&format!("warning: {lost} of the ")),
        "{lost} unrecoverable: {stderr}"
    );
    assert!(written.iter().all(|p| p.exists()));
}

/// `--samples 18446744073709551615 --shard 999999999999999999/1000000000000000000`: the last
/// shard's indices end at `u64::MAX`, where the CPU batch's chunk end wrapped past it and the
/// sampler panicked with "sample range … runs backwards". `sample` and `build --shard` both run
/// it now and report the shard's 19 samples.
#[test]
fn a_shard_at_the_end_of_the_u64_sample_range_does_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let task = tasks_dir().join("block_tracking.toml");
    let report = dir.path().join("r.json");
    let flags = [
        "--samples",
        "18446744073709551615",
        "--backend",
        "cpu",
        "--shard",
        "999999999999999999/1000000000000000000",
        "--report",
        report.to_str().unwrap(),
    ];
    for command in ["sample", "build"] {
        let mut args = vec![command, task.to_str().unwrap()];
        args.extend(flags);
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{command}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{command}: {stderr}");
        let r: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
        let at = |k: u128| (k * u64::MAX as u128 / 1_000_000_000_000_000_000) as u64;
        let expected = at(1_000_000_000_000_000_000) - at(999_999_999_999_999_999);
        assert_eq!(r["samples"].as_u64(), Some(expected), "{command}");
        assert_eq!(r["ranges"][0][1].as_u64(), Some(u64::MAX), "{command}");
        std::fs::remove_file(&report).unwrap();
    }
}

/// `[sim] period = 1e-300` and `[sim] time_limit = 1e308` ran forever: a trial's control periods
/// are bounded, and the key the user wrote is named with the bound (a time limit of 1e308 s is
/// past the 10⁶ any value may be). `sample` loads the task, so the refusal comes before any work.
#[test]
fn sim_period_1e_300_and_time_limit_1e308_are_refused_as_never_finishing() {
    let with_sim = |table: &str| format!("{}\n[sim]\n{table}\n", base());
    for (table, key, bound) in [
        ("period = 1e-300", "`sim.period`", "periods"),
        ("time_limit = 1e308", "`sim.time_limit`", "≤ 1000000"),
        (
            "period = 0.001\ntime_limit = 2000.0",
            "`sim.time_limit`",
            "periods",
        ),
        ("period = 30.0", "`sim.period`", "no period"),
    ] {
        let (dir, path) = folder(&with_sim(table), &[]);
        let report = dir.path().join("R.json");
        let message = refused(&sample(&path, &report, &[]), table);
        assert!(
            message.contains(key) && message.contains(bound),
            "{table}: {message}"
        );
        assert!(!report.exists());
    }
}

/// `tolerance = 1e-300` put 88 % of the samples in a state with no contacts, and the GPU gave
/// other states: a tolerance below what the sweep resolves is refused at load.
#[test]
fn a_tolerance_of_1e_300_is_refused_at_load() {
    bad(
        "tolerance 1e-300",
        "tolerance = 0.0005",
        "tolerance = 1e-300",
        &[],
        "tolerance = 1e-300",
        &["`contact.tolerance`", "1e-9"],
    );
}

/// `tolerance = 1e308` overflowed every sample and exited 0 with an empty map: it is past the
/// 10⁶ m any length may be, and a legal tolerance that still overflows more than 1 % of the
/// touching samples (1 m, around a 3 cm peg) is refused, naming the tolerance.
#[test]
fn a_tolerance_of_1e308_that_overflows_every_sample_is_refused() {
    for (tolerance, why) in [("1e308", "≤ 1000000"), ("1.0", "principal contacts")] {
        let text = edit(
            &base(),
            "tolerance = 0.0005",
            &format!("tolerance = {tolerance}"),
        );
        let (dir, path) = folder(&text, &[]);
        let report = dir.path().join("R.json");
        let message = refused(&sample(&path, &report, &[]), tolerance);
        assert!(
            message.contains("`contact.tolerance`") && message.contains(why),
            "{tolerance}: {message}"
        );
        assert!(!report.exists());
    }
}

/// A report state with no contacts was accepted by `build --from-report` and given a command.
#[test]
fn a_report_state_with_no_contacts_is_refused() {
    let (dir, path) = folder(&base(), &[]);
    let report = dir.path().join("R.json");
    let o = sample(&path, &report, &[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    r["states"][0]["contacts"] = serde_json::json!([]);
    // Without its key, which would otherwise be refused first as contradicting the contacts.
    r["states"][0].as_object_mut().unwrap().remove("key");
    std::fs::write(&report, serde_json::to_vec(&r).unwrap()).unwrap();
    let map = dir.path().join("m.cmap");
    let o = run(&[
        "build",
        path.to_str().unwrap(),
        "--from-report",
        report.to_str().unwrap(),
        "--out",
        map.to_str().unwrap(),
    ]);
    let message = refused(&o, "a state with no contacts");
    assert!(message.contains("lists no contacts"), "{message}");
    assert!(!map.exists());
}

/// Numbers printed as 309-digit decimals and a deep dotted key made a 200 KB error line: a
/// message shows large and tiny numbers in scientific notation and cuts a long key.
#[test]
fn errors_stay_one_short_line_for_huge_numbers_and_deep_keys() {
    let text = edit(&base(), "applied_force = 10.0", "applied_force = -1e308");
    let (dir, path) = folder(&text, &[]);
    let report = dir.path().join("R.json");
    let message = refused(&sample(&path, &report, &[]), "applied_force -1e308");
    assert!(
        message.contains("-1e308") && message.len() < 300,
        "{message}"
    );

    let deep = format!("{}\n{}k = 1\n", base(), "k.".repeat(20_000));
    let (dir, path) = folder(&deep, &[]);
    let report = dir.path().join("R.json");
    let message = refused(&sample(&path, &report, &[]), "a deep dotted key");
    assert!(
        message.len() < 300,
        "{} bytes: {}…",
        message.len(),
        &message[..200]
    );
}

/// A direction of norm 1e308 was blamed on `motion.travel` (its square overflowed and the
/// normalised direction was 0/0), and a 1e300 box on "face 0 is degenerate": coordinates, sizes
/// and rotation components beyond a million are refused at their own key, with the range.
#[test]
fn magnitudes_beyond_a_million_are_refused_at_their_own_key() {
    for (from, to, key) in [
        (
            "direction = [0.0, 0.0, -1.0]",
            "direction = [0.0, 0.0, -1e308]",
            "`motion.direction[2]`",
        ),
        ("travel = 0.02", "travel = 1e300", "`motion.travel`"),
    ] {
        bad(key, from, to, &[], to, &[key, "1000000"]);
    }
}
