//! `comply sample --shard k/K` and `comply merge` (docs/design.md §12): shards merged in any order equal
//! one run byte for byte except `timing`; partial merges are reports too and merge on; and
//! reports of different runs, overlapping shards, corrupt reports and an unwritable output are
//! refused with one sentence naming the file, exit code 2, and nothing written. `build --shard`
//! writes a shard's report and no map; `build --from-report` of merged shards gives the map of
//! one run byte for byte, and refuses a report of another task, a partial one, and flags the
//! report fixes.

mod common;

use common::{run, tasks_dir};
use std::path::{Path, PathBuf};
use std::process::Output;

fn ok(out: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{what}: {stderr}");
    stderr
}

fn task(name: &str) -> String {
    tasks_dir()
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

/// `comply sample` on the CPU with `--samples n`, and `--shard` when given; returns the report.
fn sample(dir: &Path, file: &str, task: &str, n: u64, shard: Option<&str>) -> PathBuf {
    let report = dir.join(file);
    let n = n.to_string();
    let mut args = vec!["sample", task, "--backend", "cpu", "--samples", &n];
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    args.extend(["--report", report.to_str().unwrap()]);
    ok(&run(&args), file);
    report
}

fn merge(out: &Path, inputs: &[&Path]) -> Output {
    let mut args = vec!["merge".to_string()];
    args.extend(inputs.iter().map(|p| p.display().to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&args)
}

/// The report's text with `timing` (wall times) taken out.
fn without_timing(path: &Path) -> String {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn merged_shards_equal_one_run_byte_for_byte_but_timing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // box_in_corner: hundreds of states, overflows, ties; 7 shards of 6 000 samples: uneven
    // ranges (857 or 858 samples each).
    let t = task("box_in_corner");
    let one = sample(d, "one.json", &t, 6_000, None);
    let shards: Vec<PathBuf> = (0..7)
        .map(|k| sample(d, &format!("s{k}.json"), &t, 6_000, Some(&format!("{k}/7"))))
        .collect();
    let text = std::fs::read_to_string(&shards[3]).unwrap();
    assert!(text.contains("\"shards\": [\n    \"3/7\"\n  ]"), "{text}");
    assert!(text.contains("\"total_samples\": 6000"), "{text}");
    // Out of order.
    let order = [5, 0, 6, 2, 1, 4, 3];
    let inputs: Vec<&Path> = order.iter().map(|&k| shards[k].as_path()).collect();
    let merged = d.join("merged.json");
    ok(&merge(&merged, &inputs), "merge");
    assert_eq!(without_timing(&merged), without_timing(&one));

    // A partial merge is a report that merges on: {0, 1, 2} then {3…6}.
    let first = d.join("first.json");
    let stderr = ok(
        &merge(&first, &[&shards[2], &shards[0], &shards[1]]),
        "partial",
    );
    assert!(
        stderr.contains("holds 2571 of the run's 6000 samples; missing: 2571…5999"),
        "{stderr}"
    );
    let partial = std::fs::read_to_string(&first).unwrap();
    assert!(partial.contains("\"ranges\": [\n    [\n      0,\n      2571\n    ]\n  ]"));
    let rest = d.join("rest.json");
    ok(
        &merge(&rest, &[&shards[6], &shards[3], &shards[5], &shards[4]]),
        "rest",
    );
    let all = d.join("all.json");
    ok(&merge(&all, &[&rest, &first]), "partials");
    assert_eq!(without_timing(&all), without_timing(&one));
}

#[test]
fn shards_of_different_splits_merge() {
    // And of different backends: tests/gpu/shards.rs.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = task("mesh_block_tracking");
    let one = sample(d, "one.json", &t, 3_000, None);
    // Half the run as 0/2, the other half as 2/4 and 3/4.
    let a = sample(d, "a.json", &t, 3_000, Some("0/2"));
    let b = sample(d, "b.json", &t, 3_000, Some("2/4"));
    let c = sample(d, "c.json", &t, 3_000, Some("3/4"));
    let m = d.join("m.json");
    ok(&merge(&m, &[&c, &a, &b]), "mixed splits");
    assert_eq!(without_timing(&m), without_timing(&one));
}

/// Exit code 2 and one `error: ` line naming each needle; nothing written at `out`.
fn refused(out: &Output, target: &Path, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(String::from_utf8_lossy(&out.stdout), "");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line:\n{stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "should name {n}:\n{stderr}");
    }
    assert!(!target.exists(), "the merge output was written");
}

#[test]
fn reports_of_different_runs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = task("block_tracking");
    let s0 = sample(d, "s0.json", &t, 1_000, Some("0/2"));
    let out = d.join("out.json");
    let name = |p: &Path| p.display().to_string();

    // Another task.
    let other = sample(d, "other.json", &task("cube_on_plane"), 1_000, Some("1/2"));
    refused(
        &merge(&out, &[&s0, &other]),
        &out,
        &[
            &name(&other),
            &name(&s0),
            "are of different tasks (`cube-on-plane` and `block-tracking`)",
        ],
    );

    // The same name, another task file (a changed tolerance): the fingerprints differ.
    let text = std::fs::read_to_string(&t)
        .unwrap()
        .replace("tolerance = 0.0005", "tolerance = 0.0004");
    let changed = d.join("changed.toml");
    std::fs::write(&changed, text).unwrap();
    let s1 = sample(d, "s1.json", changed.to_str().unwrap(), 1_000, Some("1/2"));
    refused(
        &merge(&out, &[&s0, &s1]),
        &out,
        &[
            &name(&s1),
            "task fingerprints",
            "different task files or meshes",
        ],
    );

    // Another seed, another total.
    let seed = d.join("seed.json");
    ok(
        &run(&[
            "sample",
            &t,
            "--backend",
            "cpu",
            "--samples",
            "1000",
            "--seed",
            "9",
            "--shard",
            "1/2",
            "--report",
            seed.to_str().unwrap(),
        ]),
        "seed",
    );
    refused(
        &merge(&out, &[&s0, &seed]),
        &out,
        &["were sampled with different seeds (9 and 1)"],
    );
    let total = sample(d, "total.json", &t, 1_200, Some("1/2"));
    refused(
        &merge(&out, &[&s0, &total]),
        &out,
        &["runs of different sizes (1200 and 1000 samples)"],
    );

    // The same shard twice, and overlapping splits.
    refused(
        &merge(&out, &[&s0, &s0]),
        &out,
        &["both hold samples 0…499", "given twice"],
    );
    let q = sample(d, "q.json", &t, 1_000, Some("1/4"));
    refused(
        &merge(&out, &[&q, &s0]),
        &out,
        &["both hold samples 250…499"],
    );
}

#[test]
fn corrupt_reports_and_an_unwritable_output_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = task("cube_on_plane");
    let s0 = sample(d, "s0.json", &t, 500, Some("0/2"));
    let s1 = sample(d, "s1.json", &t, 500, Some("1/2"));
    let out = d.join("out.json");
    let text = std::fs::read_to_string(&s0).unwrap();

    let truncated = d.join("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    refused(
        &merge(&out, &[&truncated, &s1]),
        &out,
        &["truncated.json", "is not a comply-report/2 report", "EOF"],
    );
    let garbage = d.join("garbage.json");
    std::fs::write(&garbage, [0xff, 0x00, 0x13, 0x37]).unwrap();
    refused(
        &merge(&out, &[&s1, &garbage]),
        &out,
        &["garbage.json", "not a comply-report/2"],
    );
    let missing = d.join("missing.json");
    refused(
        &merge(&out, &[&s1, &missing]),
        &out,
        &["missing.json", "cannot read"],
    );

    // Edited counts that no longer add up.
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut edited = v.clone();
    edited["states"][0]["count"] = serde_json::json!(1);
    let bad = d.join("edited.json");
    std::fs::write(&bad, serde_json::to_vec(&edited).unwrap()).unwrap();
    refused(
        &merge(&out, &[&bad, &s1]),
        &out,
        &["edited.json", "add up to"],
    );
    // A report without the keys merge needs (as an older comply wrote them).
    let mut old = v.clone();
    old.as_object_mut().unwrap().remove("task_fingerprint");
    let old_path = d.join("old.json");
    std::fs::write(&old_path, serde_json::to_vec(&old).unwrap()).unwrap();
    refused(
        &merge(&out, &[&s1, &old_path]),
        &out,
        &["old.json", "task_fingerprint"],
    );

    // An output in a missing folder is refused before anything is read; a folder as the output
    // too. Nothing is left behind.
    let nowhere = d.join("no_such_folder").join("out.json");
    refused(
        &merge(&nowhere, &[&s0, &s1]),
        &nowhere,
        &["no_such_folder", "cannot write"],
    );
    assert!(!nowhere.parent().unwrap().exists());
    let folder = d.join("folder");
    std::fs::create_dir(&folder).unwrap();
    let o = merge(&folder, &[&s0, &s1]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 0);
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn a_whole_merged_run_in_which_no_sample_touched_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = std::fs::read_to_string(task("cube_on_plane"))
        .unwrap()
        .replace("travel = 0.02", "travel = 0.001");
    let short = d.join("short.toml");
    std::fs::write(&short, text).unwrap();
    let s: Vec<PathBuf> = (0..2)
        .map(|k| {
            sample(
                d,
                &format!("s{k}.json"),
                short.to_str().unwrap(),
                100,
                Some(&format!("{k}/2")),
            )
        })
        .collect();
    let out = d.join("out.json");
    // Half the run: a warning, and the partial report is written.
    let stderr = ok(&merge(&out, &[&s[0]]), "half");
    assert!(
        stderr.contains("warning: the merged shards: no sample touched anything"),
        "{stderr}"
    );
    std::fs::remove_file(&out).unwrap();
    refused(
        &merge(&out, &[&s[0], &s[1]]),
        &out,
        &[
            "the merged run",
            "no sample touched anything",
            "100 samples missed",
        ],
    );
}

/// `comply build` on the CPU with `extra` flags.
fn build(task: &str, extra: &[&str]) -> Output {
    let mut args = vec!["build", task, "--backend", "cpu"];
    args.extend(extra);
    run(&args)
}

#[test]
fn a_map_built_from_merged_shards_is_the_map_of_one_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = |n: &str| d.join(n).display().to_string();
    let t = task("block_tracking");
    // One run.
    ok(
        &build(
            &t,
            &[
                "--samples",
                "10000",
                "--out",
                &p("one.cmap"),
                "--report",
                &p("one.json"),
            ],
        ),
        "one build",
    );
    // Three shards, two through `build --shard`, one through `sample --shard`: the same reports.
    for k in 0..2 {
        let o = build(
            &t,
            &[
                "--samples",
                "10000",
                "--shard",
                &format!("{k}/3"),
                "--report",
                &p(&format!("b{k}.json")),
            ],
        );
        ok(&o, "build --shard");
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("no map from a shard") && stdout.contains("--from-report"),
            "{stdout}"
        );
        let s = sample(
            d,
            &format!("s{k}.json"),
            &t,
            10_000,
            Some(&format!("{k}/3")),
        );
        assert_eq!(
            without_timing(&d.join(format!("b{k}.json"))),
            without_timing(&s)
        );
    }
    let s2 = sample(d, "s2.json", &t, 10_000, Some("2/3"));
    let merged = d.join("merged.json");
    ok(
        &merge(&merged, &[&s2, &d.join("b0.json"), &d.join("b1.json")]),
        "merge",
    );
    let o = build(
        &t,
        &[
            "--from-report",
            &p("merged.json"),
            "--out",
            &p("two.cmap"),
            "--report",
            &p("two.json"),
        ],
    );
    ok(&o, "build --from-report");
    assert!(
        std::fs::read(p("one.cmap")).unwrap() == std::fs::read(p("two.cmap")).unwrap(),
        "the maps differ"
    );
    // And the reports, but for wall times.
    let strip = |path: &str| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("timing");
        for s in v["states"].as_array_mut().unwrap() {
            s.as_object_mut().unwrap().remove("solve_s");
        }
        v
    };
    assert_eq!(strip(&p("one.json")), strip(&p("two.json")));
    assert!(
        std::fs::read_dir(d).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with('.'))
    );
}

#[test]
fn build_refuses_shards_with_maps_and_reports_that_are_not_one_whole_run_of_its_task() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = |n: &str| d.join(n).display().to_string();
    let t = task("block_tracking");
    let map = d.join("m.cmap");
    let m = map.to_str().unwrap();
    // A shard's map would hold part of the run.
    refused(
        &build(&t, &["--samples", "1000", "--shard", "1/4"]),
        &map,
        &["--shard 1/4", "--report", "comply merge", "--from-report"],
    );
    refused(
        &build(
            &t,
            &[
                "--samples",
                "1000",
                "--shard",
                "1/4",
                "--report",
                &p("r.json"),
                "--out",
                m,
            ],
        ),
        &d.join("r.json"),
        &["--shard 1/4", "--out and --dot"],
    );
    refused(
        &build(&t, &["--shard", "4/4", "--report", &p("r.json")]),
        &d.join("r.json"),
        &["--shard", "4/4"],
    );
    // Reports: of another task, of half the run, of one task but with flags the report fixes.
    let other = sample(d, "cube.json", &task("cube_on_plane"), 1_000, None);
    refused(
        &build(&t, &["--from-report", other.to_str().unwrap(), "--out", m]),
        &map,
        &[
            "cube.json",
            "is not a run of",
            "block_tracking.toml",
            "fingerprint",
        ],
    );
    let half = sample(d, "half.json", &t, 1_000, Some("0/2"));
    refused(
        &build(&t, &["--from-report", half.to_str().unwrap(), "--out", m]),
        &map,
        &[
            "half.json",
            "holds 500 of the run's 1000 samples",
            "missing 500…999",
            "comply merge",
        ],
    );
    let whole = sample(d, "whole.json", &t, 1_000, None);
    for flag in [["--samples", "10"], ["--seed", "3"], ["--shard", "0/2"]] {
        refused(
            &build(
                &t,
                &[
                    "--from-report",
                    whole.to_str().unwrap(),
                    "--out",
                    m,
                    flag[0],
                    flag[1],
                ],
            ),
            &map,
            &[flag[0], "--from-report"],
        );
    }
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{\"format\": \"comply-sim/1\"}").unwrap();
    refused(
        &build(&t, &["--from-report", bad.to_str().unwrap(), "--out", m]),
        &map,
        &["bad.json", "comply-sim/1"],
    );
    // A report whose counts do not add up is refused as merge refuses it.
    let text =
        std::fs::read_to_string(&whole)
            .unwrap()
            .replacen("\"missed\": 0", "\"missed\": 7", 1);
    let broken = d.join("broken.json");
    std::fs::write(&broken, text).unwrap();
    refused(
        &build(&t, &["--from-report", broken.to_str().unwrap(), "--out", m]),
        &map,
        &["broken.json", "add up"],
    );
}
