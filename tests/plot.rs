//! `comply plot` end to end: a build report of `block_tracking` drawn as SVG and PNG with every
//! state's force signature, bar and first sighting; a sampling report drawn without the scatter,
//! saying why; the transition graph through Graphviz (a stand-in `dot` on PATH, the real one when
//! installed) or skipped with a note when there is none; bad input exits 2 and writes nothing.

mod common;

use common::{BIN, tasks_dir};
use comply::report::Report;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;

fn run(args: &[&str], path_env: Option<&Path>) -> Output {
    let mut c = Command::new(BIN);
    c.args(args).stdin(Stdio::null());
    if let Some(p) = path_env {
        c.env("PATH", p);
    }
    c.output().expect("the comply binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(0), "{what}: {}", stderr(o));
}

/// One build of `block_tracking` (10⁴ samples, CPU) and one sampling run: (folder, build
/// report, graph, sampling report).
fn reports() -> &'static (tempfile::TempDir, PathBuf, PathBuf, PathBuf) {
    static R: OnceLock<(tempfile::TempDir, PathBuf, PathBuf, PathBuf)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let task = tasks_dir().join("block_tracking.toml");
        let (r, g, s) = (
            dir.path().join("build.json"),
            dir.path().join("graph.dot"),
            dir.path().join("sample.json"),
        );
        let t = task.to_str().unwrap();
        let common = ["--samples", "10000", "--backend", "cpu"];
        let mut args = vec!["build", t, "--out"];
        let map = dir.path().join("m.cmap");
        args.push(map.to_str().unwrap());
        args.extend([
            "--report",
            r.to_str().unwrap(),
            "--dot",
            g.to_str().unwrap(),
        ]);
        args.extend(common);
        ok(&run(&args, None), "build");
        let mut args = vec!["sample", t, "--report", s.to_str().unwrap()];
        args.extend(common);
        ok(&run(&args, None), "sample");
        (dir, r, g, s)
    })
}

fn report(path: &Path) -> Report {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// The SVG's text elements: plotters writes each one's text on a line of its own.
fn lines(svg: &str) -> Vec<&str> {
    svg.lines().map(str::trim).collect()
}

/// A folder holding an executable `dot` that answers `script`'s output.
fn fake_dot(script: &str) -> tempfile::TempDir {
    use std::os::unix::fs::PermissionsExt;
    let bin = tempfile::tempdir().unwrap();
    let dot = bin.path().join("dot");
    std::fs::write(&dot, format!("#!/bin/sh\n{script}\n")).unwrap();
    std::fs::set_permissions(&dot, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

#[test]
fn a_build_report_is_drawn_with_every_states_signature_bar_and_first_sighting() {
    let (_, r, _, _) = reports();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.svg");
    let o = run(
        &["plot", r.to_str().unwrap(), "--out", out.to_str().unwrap()],
        None,
    );
    ok(&o, "plot");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        format!("plot: {}", out.display())
    );
    assert_eq!(stderr(&o), "", "no graph beside build.json, no note");
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let text = lines(&svg);
    let rep = report(r);
    let reached: Vec<_> = rep.states.iter().filter(|s| s.count > 0).collect();
    assert_eq!(reached.len(), 9);
    let mut points = 0;
    for s in &reached {
        let bar = format!("{} {}{}", s.id, s.form, if s.goal { " goal" } else { "" });
        assert_eq!(text.iter().filter(|l| **l == bar).count(), 1, "bar `{bar}`");
        let legend = format!(
            "state {} {}{}: {} samples",
            s.id,
            s.form,
            if s.goal { ", goal" } else { "" },
            s.count
        );
        assert_eq!(text.iter().filter(|l| **l == legend).count(), 1, "{legend}");
        let w = s.representative_wrenches.as_ref().expect("a build report");
        assert_eq!(w.len(), s.representatives.len().min(64));
        points += w.len();
    }
    // Three panels of dots (one per pixel, so at most one per representative, at least one per
    // state), and a sensor-ball circle around them.
    let dots = svg.matches("<circle").count();
    assert!(
        dots >= 3 * reached.len() && dots <= 3 * points,
        "{dots} dots for {points} representatives"
    );
    assert!(svg.matches("<polyline").count() >= 3 * reached.len());
    for caption in [
        "fz (N) against fx (N)",
        "fz (N) against fy (N)",
        "my / L (N) against mx / L (N)",
        "samples per state",
        "distinct states against samples: 9 in 10000",
        "circles: sensor ball, radius 0.5 scaled N",
        "block-tracking: 10000 samples, seed 1, 9 distinct states, map of 5080 entries",
    ] {
        assert!(text.contains(&caption), "`{caption}` in the figure");
    }

    // The same figure as PNG.
    let png = dir.path().join("f.png");
    ok(
        &run(
            &["plot", r.to_str().unwrap(), "--out", png.to_str().unwrap()],
            None,
        ),
        "png",
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1560);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 1084);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        2,
        "no temporaries"
    );
}

#[test]
fn a_sampling_report_is_drawn_without_the_scatter_and_says_why() {
    let (_, _, _, s) = reports();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.svg");
    let o = run(
        &["plot", s.to_str().unwrap(), "--out", out.to_str().unwrap()],
        None,
    );
    ok(&o, "plot");
    let e = stderr(&o);
    assert!(
        e.starts_with("note: ") && e.contains("comply build --report") && e.lines().count() == 1,
        "{e}"
    );
    let svg = std::fs::read_to_string(&out).unwrap();
    let text = lines(&svg);
    assert_eq!(svg.matches("<circle").count(), 0, "no scatter");
    assert!(!text.iter().any(|l| l.starts_with("state ")), "no legend");
    for s in report(s).states.iter().filter(|s| s.count > 0) {
        let bar = format!("{} {}{}", s.id, s.form, if s.goal { " goal" } else { "" });
        assert!(text.contains(&bar.as_str()), "bar `{bar}`");
    }
    assert!(text.contains(&"distinct states against samples: 9 in 10000"));
}

#[test]
fn the_graph_is_drawn_by_dot_on_path_and_skipped_with_a_note_without_it() {
    let (_, r, g, _) = reports();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.svg");
    let graph = dir.path().join("f-graph.svg");
    let args = [
        "plot",
        r.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--dot",
        g.to_str().unwrap(),
    ];

    // No `dot` on PATH: the figure, a note, exit 0.
    let empty = tempfile::tempdir().unwrap();
    let o = run(&args, Some(empty.path()));
    ok(&o, "no dot");
    let e = stderr(&o);
    assert!(
        e.starts_with("note: Graphviz `dot` is not on PATH") && e.contains("graph.dot"),
        "{e}"
    );
    assert!(out.exists() && !graph.exists());

    // A `dot` on PATH draws it, asked for SVG of the given file's text (comply reads the file,
    // bounded, and hands it to `dot` on its standard input).
    // (PATH holds the fake alone, so it echoes its input with shell built-ins, not `cat`.)
    let fake = fake_dot(
        "printf '<svg>%s ' \"$1\"; while IFS= read -r l; do printf '%s\\n' \"$l\"; done; printf '</svg>'",
    );
    let o = run(&args, Some(fake.path()));
    ok(&o, "fake dot");
    let text = std::fs::read_to_string(g).unwrap();
    assert_eq!(
        std::fs::read_to_string(&graph).unwrap(),
        format!("<svg>-Tsvg {text}</svg>")
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("graph: "));

    // Beside the report, `build.dot` is found without --dot.
    let beside = dir.path().join("build.json");
    std::fs::copy(r, &beside).unwrap();
    std::fs::copy(g, dir.path().join("build.dot")).unwrap();
    let png = dir.path().join("p.png");
    let o = run(
        &[
            "plot",
            beside.to_str().unwrap(),
            "--out",
            png.to_str().unwrap(),
        ],
        Some(fake.path()),
    );
    ok(&o, "beside");
    let drawn = std::fs::read_to_string(dir.path().join("p-graph.png")).unwrap();
    assert!(
        drawn.contains("-Tpng") && drawn.contains(text.trim()),
        "{drawn}"
    );

    // A graph `dot` cannot draw is bad input, and nothing is written.
    let failing = fake_dot("echo 'Error: graph.dot: syntax error in line 1 near x' >&2; exit 1");
    let out2 = dir.path().join("g.svg");
    let o = run(
        &[
            "plot",
            r.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
            "--dot",
            g.to_str().unwrap(),
        ],
        Some(failing.path()),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("syntax error in line 1"),
        "{}",
        stderr(&o)
    );
    assert!(!out2.exists() && !dir.path().join("g-graph.svg").exists());

    // The real Graphviz, where it is installed.
    if Command::new("dot").arg("-V").output().is_ok() {
        std::fs::remove_file(&graph).unwrap();
        ok(&run(&args, None), "graphviz");
        let svg = std::fs::read_to_string(&graph).unwrap();
        assert!(svg.contains("<svg") && svg.contains("Generated by graphviz"));
    } else {
        println!("Graphviz is not installed: the real `dot` is not tried");
    }
}

#[test]
fn bad_input_is_one_sentence_exit_2_and_nothing_written() {
    let (_, r, _, _) = reports();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("garbage.json"),
        "{\"format\": \"comply-report/2\", \"states\": [",
    )
    .unwrap();
    std::fs::write(
        d.join("sim.json"),
        "{\"format\": \"comply-sim/1\", \"trials\": 8}",
    )
    .unwrap();
    std::fs::write(d.join("bare.json"), "[1, 2, 3]").unwrap();
    std::fs::write(
        d.join("damaged.json"),
        "{\"format\": \"comply-report/2\", \"task\": 3}",
    )
    .unwrap();
    // Numbers no map holds, which no finite axes could draw.
    let mut beyond: serde_json::Value = serde_json::from_slice(&std::fs::read(r).unwrap()).unwrap();
    beyond["states"][0]["representative_wrenches"][0]["wrench"][2] = 1e300.into();
    std::fs::write(d.join("beyond.json"), beyond.to_string()).unwrap();
    // An empty report: no state (plot said "from this version of comply (rebuild the map)").
    let mut empty: serde_json::Value = serde_json::from_slice(&std::fs::read(r).unwrap()).unwrap();
    empty["states"] = serde_json::json!([]);
    std::fs::write(d.join("empty.json"), empty.to_string()).unwrap();
    std::fs::create_dir(d.join("folder.svg")).unwrap();
    let p = |n: &str| d.join(n).display().to_string();
    let report = r.to_str().unwrap().to_string();
    let out = p("f.svg");
    // (arguments after `plot`, more arguments, what the sentence says, the file it names)
    let cases: Vec<([String; 3], Vec<&str>, &str, String)> = vec![
        (
            [p("missing.json"), "--out".into(), out.clone()],
            vec![],
            "cannot read the report",
            p("missing.json"),
        ),
        (
            [p("garbage.json"), "--out".into(), out.clone()],
            vec![],
            "it is not JSON",
            p("garbage.json"),
        ),
        (
            [p("bare.json"), "--out".into(), out.clone()],
            vec![],
            "has no `format` key",
            p("bare.json"),
        ),
        (
            [p("sim.json"), "--out".into(), out.clone()],
            vec![],
            "damaged comply-sim/1 report",
            p("sim.json"),
        ),
        (
            [p("damaged.json"), "--out".into(), out.clone()],
            vec![],
            "damaged comply-report/2",
            p("damaged.json"),
        ),
        (
            [p("beyond.json"), "--out".into(), out.clone()],
            vec![],
            "has a contact wrench beyond 1e9 scaled N",
            p("beyond.json"),
        ),
        (
            [p("empty.json"), "--out".into(), out.clone()],
            vec![],
            "holds no sampled state",
            p("empty.json"),
        ),
        (
            [report.clone(), "--out".into(), p("f.pdf")],
            vec![],
            ".svg or .png",
            p("f.pdf"),
        ),
        (
            [report.clone(), "--out".into(), p("no/such/f.svg")],
            vec![],
            "cannot write",
            p("no/such/f.svg"),
        ),
        (
            [report.clone(), "--out".into(), p("folder.svg")],
            vec![],
            "it is a folder",
            p("folder.svg"),
        ),
        (
            [report.clone(), "--out".into(), out.clone()],
            vec!["--dot", "no.dot"],
            "cannot read the graph",
            "no.dot".into(),
        ),
    ];
    for (args, extra, says, names) in cases {
        let mut all = vec!["plot"];
        all.extend(args.iter().map(String::as_str));
        all.extend(extra);
        let o = run(&all, None);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {e}");
        assert!(e.starts_with("error: ") && e.contains(says), "{all:?}: {e}");
        assert!(e.contains(&names), "{all:?}: names `{names}`: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{all:?}: one sentence: {e}");
    }
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".json") && n != "folder.svg")
        .collect();
    assert!(left.is_empty(), "written: {left:?}");
}
