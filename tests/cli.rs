//! `comply build`, `query` and `inspect` end to end, and their bad-input exits (code 2, one
//! sentence on stderr, nothing written).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn comply(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_comply"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn task(name: &str) -> String {
    format!("{}/tasks/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// One build of `block_tracking` shared by the tests: (folder, map, report, graph).
fn built() -> &'static (tempfile::TempDir, PathBuf, PathBuf, PathBuf) {
    static BUILT: OnceLock<(tempfile::TempDir, PathBuf, PathBuf, PathBuf)> = OnceLock::new();
    BUILT.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let (m, r, g) = (
            dir.path().join("m.cmap"),
            dir.path().join("r.json"),
            dir.path().join("g.dot"),
        );
        let o = comply(&[
            "build",
            &task("block_tracking"),
            "--samples",
            "20000",
            "--backend",
            "cpu",
            "--out",
            m.to_str().unwrap(),
            "--report",
            r.to_str().unwrap(),
            "--dot",
            g.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "build failed: {}", stderr(&o));
        assert!(stdout(&o).contains("entries"), "{}", stdout(&o));
        (dir, m, r, g)
    })
}

fn report() -> Value {
    serde_json::from_slice(&std::fs::read(&built().2).unwrap()).unwrap()
}

#[test]
fn the_build_report_has_every_key_of_the_design() {
    let r = report();
    assert_eq!(r["format"], "comply-report/2");
    assert_eq!(r["samples"], 20000);
    let states = r["states"].as_array().unwrap();
    let goal = r["goal"].as_u64().unwrap() as usize;
    assert_eq!(states[goal]["goal"], true);
    for s in states {
        for key in [
            "id", "count", "fraction", "contacts", "form", "next", "margin", "velocity",
        ] {
            assert!(s.get(key).is_some(), "state {} lacks `{key}`", s["id"]);
        }
        if s["count"].as_u64().unwrap() > 0 {
            for part in ["mean", "min", "max"] {
                assert_eq!(s["wrench"][part].as_array().unwrap().len(), 6);
            }
        }
        if s["goal"] == true {
            assert!(s["next"].is_null(), "the goal has no next state");
        } else if s["command"] == "transition" {
            assert!(s["next"].as_u64().unwrap() < states.len() as u64);
            assert!(s["margin"].as_f64().unwrap() > 0.0);
        }
    }
    assert_eq!(states[goal]["command"], "track");
    assert!(r["timing"]["solve_s"].as_f64().unwrap() > 0.0);
    let n = states.len();
    assert_eq!(r["overlap"]["states"].as_array().unwrap().len(), n);
    let pairs = r["overlap"]["pairs"].as_array().unwrap();
    // Every state with itself (its own cells), then only pairs that meet, in order.
    let at = |p: &serde_json::Value| (p["a"].as_u64().unwrap(), p["b"].as_u64().unwrap());
    for i in 0..n as u64 {
        assert!(
            pairs.iter().any(|p| at(p) == (i, i)),
            "state {i} with itself"
        );
    }
    assert!(
        pairs.windows(2).all(|w| at(&w[0]) < at(&w[1])),
        "sorted, once each"
    );
    assert!(pairs.iter().all(|p| {
        let (a, b) = at(p);
        a <= b && b < n as u64 && p["cells"].as_u64().unwrap() > 0
    }));
    assert!(r["map"]["entries"].as_u64().unwrap() > 0);
}

#[test]
fn sample_reports_still_end_at_form() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("s.json");
    let o = comply(&[
        "sample",
        &task("block_tracking"),
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--report",
        r.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&r).unwrap();
    for key in [
        "\"wrench\"",
        "\"next\"",
        "\"velocity\"",
        "\"overlap\"",
        "\"solve_s\"",
    ] {
        assert!(!text.contains(key), "`comply sample` wrote {key}");
    }
}

#[test]
fn query_answers_the_goal_state_for_the_goals_wrench() {
    let r = report();
    let goal = r["goal"].as_u64().unwrap() as usize;
    let w: Vec<String> = r["states"][goal]["wrench"]["mean"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect();
    let map = built().1.to_str().unwrap();
    let o = comply(&["query", map, "--wrench", &w.join(","), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let q: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(q["state"].as_u64().unwrap() as usize, goal);
    assert_eq!(q["ambiguous"], false);
    assert!(q["distance"].as_f64().unwrap() < 0.5);
    assert!(q["velocity"][0].as_f64().unwrap() > 0.999, "tracks +x: {q}");
    let o = comply(&["query", map, "--wrench", &w.join(",")]);
    assert!(stdout(&o).contains("(goal)") && stdout(&o).contains("velocity"));
    // Free space: no entry, said plainly, still exit 0.
    let o = comply(&["query", map, "--wrench", "0,0,0,0,0,0", "--json"]);
    assert!(o.status.success());
    let q: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(q["state"].is_null() && q["velocity"].is_null());
}

#[test]
fn inspect_shows_task_seed_samples_entries_and_states() {
    let o = comply(&["inspect", built().1.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let i: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = report();
    assert_eq!(i["task"], "block-tracking");
    assert_eq!(i["seed"], 1);
    assert_eq!(i["samples"], 20000);
    assert_eq!(i["entries"], r["map"]["entries"]);
    assert_eq!(i["ambiguous"], r["map"]["ambiguous"]);
    assert_eq!(
        i["states"].as_array().unwrap().len(),
        r["states"].as_array().unwrap().len()
    );
    let o = comply(&["inspect", built().1.to_str().unwrap()]);
    assert!(stdout(&o).contains("entries") && stdout(&o).contains("<- goal"));
}

#[test]
fn the_graph_is_dot_with_the_goal_highlighted() {
    let dot = std::fs::read_to_string(&built().3).unwrap();
    assert!(dot.starts_with("digraph"));
    assert!(dot.contains("fillcolor=gold") && dot.contains("->") && dot.contains("count "));
    assert!(dot.trim_end().ends_with('}'));
}

fn assert_bad_input(o: &Output, says: &str) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let e = stderr(o);
    assert!(e.contains(says), "`{says}` not in: {e}");
    assert!(e.trim().lines().count() <= 2, "one clear sentence: {e}");
}

/// A copy of the built map with `edit` applied.
fn damaged(name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let mut bytes = std::fs::read(&built().1).unwrap();
    edit(&mut bytes);
    let path = built().0.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn damaged_maps_exit_2_with_a_clear_error() {
    let corrupt = damaged("corrupt.cmap", |b| {
        let mid = b.len() / 2;
        b[mid] ^= 1;
    });
    let truncated = damaged("truncated.cmap", |b| b.truncate(b.len() - 100));
    let future = damaged("future.cmap", |b| b[4] = 99);
    let other = damaged("other.cmap", |b| b[..4].copy_from_slice(b"ZIP!"));
    for (path, says) in [
        (&corrupt, "checksum"),
        (&truncated, "truncated"),
        (&future, "newer than this comply reads"),
        (&other, "not a compliance map"),
    ] {
        let p = path.to_str().unwrap();
        assert_bad_input(&comply(&["query", p, "--wrench", "0,0,9,0,0,0"]), says);
        assert_bad_input(&comply(&["inspect", p]), says);
        assert!(
            stderr(&comply(&["inspect", p])).contains(p),
            "the error names the file"
        );
    }
    let missing = built().0.path().join("none.cmap");
    assert_bad_input(
        &comply(&["inspect", missing.to_str().unwrap()]),
        "cannot read the map",
    );
}

#[test]
fn bad_wrenches_exit_2() {
    let map = built().1.to_str().unwrap();
    assert_bad_input(&comply(&["query", map, "--wrench", "1,2,3"]), "six");
    assert_bad_input(
        &comply(&["query", map, "--wrench", "1,2,3,4,5,nan"]),
        "finite",
    );
}

#[test]
fn build_without_a_goal_exits_2_naming_the_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(task("cube_on_plane")).unwrap();
    let start = text.find("[goal]").unwrap();
    let end = text.find("[sampling]").unwrap();
    let path = dir.path().join("no_goal.toml");
    std::fs::write(&path, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let out = dir.path().join("m.cmap");
    let o = comply(&[
        "build",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_bad_input(&o, "[goal]");
    assert!(stderr(&o).contains("no_goal.toml"));
    assert!(!out.exists());
}

#[test]
fn unwritable_outputs_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let nowhere = Path::new("/nonexistent-comply-dir/m.cmap");
    let started = std::time::Instant::now();
    let o = comply(&[
        "build",
        &task("block_tracking"),
        "--samples",
        "1000000",
        "--out",
        nowhere.to_str().unwrap(),
    ]);
    assert_bad_input(&o, "/nonexistent-comply-dir/m.cmap");
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "refused before sampling"
    );
    let report = dir.path().join("r.json");
    let o = comply(&[
        "build",
        &task("block_tracking"),
        "--samples",
        "1000",
        "--out",
        dir.path().join("m.cmap").to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--dot",
        dir.path().to_str().unwrap(),
    ]);
    assert_bad_input(&o, "folder");
    assert!(!report.exists() && !dir.path().join("m.cmap").exists());
    let o = comply(&["build", &task("block_tracking"), "--cell", "-1"]);
    assert_bad_input(&o, "--cell");
}
