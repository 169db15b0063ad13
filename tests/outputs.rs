//! Output files under hostile paths: an output that names an input or another output is refused
//! before any work; devices stay devices; a link's target is replaced, not the link; a legal
//! long name is written; a command's outputs are written all or none; a full stdout is an error.
//! Each test is named after the case that once went wrong.
#![cfg(unix)]

mod common;

use common::{BIN, run, tasks_dir};
use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 2 with one `error: ` line that names each needle.
fn refused(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    let lines: Vec<&str> = e.lines().filter(|l| l.starts_with("error: ")).collect();
    assert_eq!(lines.len(), 1, "{e}");
    for n in needles {
        assert!(lines[0].contains(n), "should name {n}: {e}");
    }
}

fn copy_task(dir: &Path) -> String {
    let to = dir.join("task.toml");
    std::fs::copy(tasks_dir().join("block_tracking.toml"), &to).unwrap();
    to.to_str().unwrap().to_string()
}

fn small_sample(task: &str, report: &str) -> Output {
    run(&[
        "sample",
        task,
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--report",
        report,
    ])
}

#[test]
fn a_report_named_as_the_task_file_is_refused_and_the_task_kept() {
    let dir = tempfile::tempdir().unwrap();
    let task = copy_task(dir.path());
    let before = std::fs::read(&task).unwrap();
    refused(&small_sample(&task, &task), &["--report", "task file"]);
    assert_eq!(std::fs::read(&task).unwrap(), before);
    // The same file by another spelling.
    let other = format!("{}/./task.toml", dir.path().display());
    refused(&small_sample(&task, &other), &["--report"]);
    assert_eq!(std::fs::read(&task).unwrap(), before);
}

#[test]
fn out_report_and_dot_naming_one_file_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let task = copy_task(dir.path());
    let one = dir.path().join("one").to_str().unwrap().to_string();
    for flags in [
        ["--out", &one, "--report", &one],
        ["--report", &one, "--dot", &one],
        ["--out", &one, "--dot", &one],
    ] {
        let mut args = vec!["build", &task, "--samples", "2000", "--backend", "cpu"];
        args.extend(flags);
        refused(&run(&args), &["names the same file"]);
        assert!(!Path::new(&one).exists(), "{flags:?}");
    }
    let o = run(&[
        "simulate", &task, "--no-map", "--trials", "1", "--report", &task,
    ]);
    refused(&o, &["--report", "task file"]);
}

#[test]
fn a_report_to_a_device_leaves_the_device_a_device() {
    let task = tasks_dir().join("block_tracking.toml");
    let task = task.to_str().unwrap();
    let o = small_sample(task, "/dev/null");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let kind = std::fs::metadata("/dev/null").unwrap().file_type();
    assert!(kind.is_char_device(), "/dev/null was replaced");
    if Path::new("/dev/full").exists() {
        let o = small_sample(task, "/dev/full");
        refused(&o, &["/dev/full"]);
        let kind = std::fs::metadata("/dev/full").unwrap().file_type();
        assert!(kind.is_char_device(), "/dev/full was replaced");
    }
}

#[test]
fn a_report_through_a_symbolic_link_replaces_its_target_and_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.json");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let task = tasks_dir().join("block_tracking.toml");
    let o = small_sample(task.to_str().unwrap(), link.to_str().unwrap());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(written.contains("comply-report/2"), "{written}");
}

#[test]
fn a_legal_245_character_output_name_is_written_and_a_256_character_one_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let task = copy_task(dir.path());
    let long = |n: usize| {
        dir.path()
            .join(format!("{}.json", "r".repeat(n - 5)))
            .to_str()
            .unwrap()
            .to_string()
    };
    let (map, report) = (long(245), long(244));
    let o = run(&[
        "build",
        &task,
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--out",
        &map,
        "--report",
        &report,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(Path::new(&map).is_file() && Path::new(&report).is_file());
    let (map2, too_long) = (dir.path().join("m2.cmap"), long(256));
    let o = run(&[
        "build",
        &task,
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--out",
        map2.to_str().unwrap(),
        "--report",
        &too_long,
    ]);
    refused(&o, &["cannot write", "long"]);
    assert!(
        !map2.exists(),
        "the map was written before the report failed"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn query_json_to_a_full_stdout_fails() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m.cmap");
    let task = tasks_dir().join("block_tracking.toml");
    let o = run(&[
        "build",
        task.to_str().unwrap(),
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = Command::new(BIN)
        .args([
            "query",
            map.to_str().unwrap(),
            "--wrench",
            "0,0,9.32,0,0.126,0",
            "--json",
        ])
        .stdin(Stdio::null())
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    refused(&o, &["standard output"]);
}

/// A full disk under one of several outputs left the others written: `build` and `simulate`
/// write theirs all or none (here the report goes to `/dev/full`).
#[test]
fn several_outputs_are_written_all_or_none() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let task = copy_task(dir.path());
    let map = dir.path().join("m.cmap");
    let dot = dir.path().join("g.dot");
    let o = run(&[
        "build",
        &task,
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--out",
        map.to_str().unwrap(),
        "--dot",
        dot.to_str().unwrap(),
        "--report",
        "/dev/full",
    ]);
    refused(&o, &["/dev/full"]);
    assert!(
        !map.exists() && !dot.exists(),
        "build wrote part of its outputs"
    );
    let trace = dir.path().join("t.csv");
    let plot = dir.path().join("p.svg");
    let o = run(&[
        "simulate",
        &task,
        "--no-map",
        "--trials",
        "2",
        "--trace",
        trace.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--report",
        "/dev/full",
    ]);
    refused(&o, &["/dev/full"]);
    assert!(
        !trace.exists() && !plot.exists(),
        "simulate wrote part of its outputs"
    );
}
