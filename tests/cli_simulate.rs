//! `comply simulate` end to end: build a small map, run campaigns with and without it, write the
//! trace, plot and report; bad input exits 2 and writes nothing.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_comply");
const TASK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/block_tracking.toml");

fn comply(args: &[&str]) -> std::process::Output {
    Command::new(BIN).args(args).output().expect("comply runs")
}

/// Builds `block_tracking`'s map from `samples` samples on the CPU into `path`; returns `path`.
fn build_map(path: &str, samples: &str) -> String {
    let out = comply(&[
        "build",
        TASK,
        "--samples",
        samples,
        "--backend",
        "cpu",
        "--out",
        path,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    path.to_string()
}

/// Runs `trials` trials of `block_tracking` with `extra` options, the report written to
/// `report`; returns the report.
fn simulate(report: &str, trials: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["simulate", TASK, "--trials", trials, "--report", report];
    args.extend(extra);
    let out = comply(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(report).unwrap()).unwrap()
}

#[test]
fn simulate_writes_report_trace_and_plot_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let map = build_map(&p("m.cmap"), "20000");
    for (report, extra) in [
        ("a.json", vec!["--map", map.as_str()]),
        ("b.json", vec!["--no-map"]),
    ] {
        let json = simulate(&p(report), "8", &extra);
        assert_eq!(json["format"], "comply-sim/1");
        assert_eq!(json["trials"], 8);
        let failures: u64 = json["failures"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(json["successes"].as_u64().unwrap() + failures, 8);
    }
    // Determinism: the same seed gives the same report.
    let again = p("again.json");
    let out = comply(&[
        "simulate", TASK, "--trials", "8", "--no-map", "--report", &again,
    ]);
    assert!(out.status.success());
    assert_eq!(
        std::fs::read(p("b.json")).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // Trace and plot of trial 0.
    let (trace, plot) = (p("t.csv"), p("f.svg"));
    let out = comply(&[
        "simulate", TASK, "--trials", "1", "--no-map", "--trace", &trace, "--plot", &plot,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(&trace).unwrap();
    assert!(
        csv.starts_with(
            "t,px,py,pz,rx,ry,rz,fx,fy,fz,mx,my,mz,state,vx,vy,vz,wx,wy,wz,recognised\n"
        )
    );
    assert!(csv.lines().count() > 10);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("<svg") && svg.contains("fz (N)"));
}

#[test]
fn simulate_refuses_bad_input_with_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("r.json");
    let r = report.to_str().unwrap();
    let missing = dir.path().join("missing.cmap");
    let bad_plot = dir.path().join("f.jpg");
    for args in [
        vec![
            "simulate",
            TASK,
            "--map",
            missing.to_str().unwrap(),
            "--report",
            r,
        ],
        vec![
            "simulate",
            TASK,
            "--no-map",
            "--plot",
            bad_plot.to_str().unwrap(),
            "--report",
            r,
        ],
        vec!["simulate", TASK, "--report", r],
        vec![
            "simulate",
            TASK,
            "--no-map",
            "--report",
            "/nonexistent/dir/r.json",
        ],
        // A trial outside the campaign was replayed as if it were one of it.
        vec![
            "simulate", TASK, "--no-map", "--trials", "3", "--trial", "7", "--report", r,
        ],
    ] {
        let out = comply(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!report.exists(), "{args:?} wrote a report");
        assert!(!bad_plot.exists());
    }
}

/// The map closes the loop on the paper's experiment: from starts drawn from the task's
/// uncertainty, the peg reaches line contact over the block, tracks +x holding it, and slides off
/// the block's edge. The nominal baseline (approach, then +x) reaches line contact only where
/// the peg tips over the edge, which is no tracking.
#[test]
fn the_block_tracking_map_closes_the_loop_where_the_baseline_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let rate = |extra: &[&str], report: &str| {
        let v = simulate(&p(report), "60", extra);
        (v["success_rate"].as_f64().unwrap(), v)
    };
    let map = build_map(&p("m.cmap"), "10000");
    let (with_map, report) = rate(&["--map", map.as_str()], "map.json");
    let (baseline, _) = rate(&["--no-map"], "nominal.json");
    assert!(with_map >= 0.95, "map: {with_map}: {report}");
    assert!(
        report["goal_held_fraction"].as_f64().unwrap() > 0.95,
        "{report}"
    );
    assert!(
        baseline < with_map - 0.3,
        "baseline {baseline} vs map {with_map}"
    );
}

/// `--baseline spiral` runs the spiral search on the same seeds and says so in the report;
/// `--baseline` with `--map` is a usage error.
#[test]
fn a_baseline_is_chosen_by_name_and_named_in_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("s.json");
    let peg = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/peg_in_hole.toml");
    let out = comply(&[
        "simulate",
        peg,
        "--baseline",
        "spiral",
        "--trials",
        "2",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("with baseline spiral"));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(
        (r["map"].as_str(), r["controller"].as_str()),
        (Some("none"), Some("spiral"))
    );
    let clash = comply(&["simulate", peg, "--baseline", "spiral", "--map", "m.cmap"]);
    assert_eq!(clash.status.code(), Some(2));
}

/// Each trial's time to success is in the report, and `comply plot` draws campaigns of one task
/// and seed as trials succeeded within a time budget; campaigns of other seeds, a report
/// without the times, and `--states` with campaigns are bad input that writes nothing.
#[test]
fn campaigns_are_drawn_as_success_within_a_time_budget() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let (push, spiral, other) = (path("push.json"), path("spiral.json"), path("other.json"));
    let mut reports = Vec::new();
    for (report, extra) in [
        (&push, vec!["--baseline", "push", "--seed", "7"]),
        (&spiral, vec!["--baseline", "spiral", "--seed", "7"]),
        (&other, vec!["--baseline", "push", "--seed", "8"]),
    ] {
        reports.push(simulate(report, "12", &extra));
    }
    for r in &reports {
        let times = r["success_times_s"].as_array().unwrap();
        assert_eq!(times.len(), 12);
        let succeeded = times.iter().filter(|t| t.is_number()).count() as u64;
        assert_eq!(succeeded, r["successes"].as_u64().unwrap());
        assert!(times.iter().flat_map(|t| t.as_f64()).all(|t| t > 0.0));
    }
    let svg = path("success.svg");
    let out = comply(&["plot", &push, &spiral, "--out", &svg]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("push: ") && text.contains("spiral: "),
        "one legend entry each"
    );

    let refused = |args: &[&str], says: &str| {
        let out = comply(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    };
    let bad = path("bad.svg");
    refused(&["plot", &push, &other, "--out", &bad], "same seeds");
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&push).unwrap()).unwrap();
    old.as_object_mut().unwrap().remove("success_times_s");
    let old_path = path("old.json");
    std::fs::write(&old_path, serde_json::to_vec(&old).unwrap()).unwrap();
    refused(
        &["plot", &old_path, &spiral, "--out", &bad],
        "no time to success",
    );
    refused(
        &[
            "plot",
            &push,
            "--out",
            &bad,
            "--states",
            &path("s.svg"),
            "--task",
            TASK,
        ],
        "--out alone",
    );
    assert!(!std::path::Path::new(&bad).exists());
}
