//! Input files under hostile paths: a device (`/dev/zero`), a FIFO, a link to a device, or a
//! 1 GB sparse file, given as the task, a mesh, a report or a map, is refused at once with a
//! sentence naming the file — never read without end, blocked on, or loaded into memory.
#![cfg(unix)]

mod common;

use common::{BIN, tasks_dir};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary, killing it after 10 s (a hang is a failure, not a stuck test).
fn run(args: &[&str]) -> (Output, Duration) {
    let started = Instant::now();
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the comply binary runs");
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            panic!("comply {args:?} ran for more than 10 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    (child.wait_with_output().unwrap(), started.elapsed())
}

/// The hostile paths, made in `dir`: name → path.
fn hostile(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let fifo = dir.join("fifo.stl");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let sparse = dir.join("sparse.stl");
    std::fs::File::create(&sparse)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let link = dir.join("zero-link.stl");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let mut v = vec![
        ("/dev/zero", PathBuf::from("/dev/zero")),
        ("a link to /dev/zero", link),
        ("a 1 GB sparse file", sparse),
    ];
    if made.is_ok_and(|s| s.success()) {
        v.push(("a FIFO", fifo));
    }
    v
}

fn refused(args: &[&str], what: &str, path: &Path) {
    let (o, took) = run(args);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what} as {args:?}: {e}");
    let line = e
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line: {e}"));
    assert!(line.len() < 300, "{line}");
    let name = path.file_name().unwrap().to_string_lossy();
    assert!(
        line.contains(&*name),
        "{what}: should name the file: {line}"
    );
    assert!(took < Duration::from_secs(5), "{what}: {took:?}");
}

#[test]
fn a_map_or_report_that_is_a_device_fifo_or_huge_file_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for (what, path) in hostile(dir.path()) {
        let p = path.to_str().unwrap();
        refused(&["query", p, "--wrench", "0,0,1,0,0,0"], what, &path);
        refused(&["inspect", p], what, &path);
        let out = dir.path().join("f.svg");
        refused(&["plot", p, "--out", out.to_str().unwrap()], what, &path);
        let merged = dir.path().join("m.json");
        refused(
            &["merge", p, "--out", merged.to_str().unwrap()],
            what,
            &path,
        );
        let task = tasks_dir().join("block_tracking.toml");
        refused(
            &[
                "simulate",
                task.to_str().unwrap(),
                "--map",
                p,
                "--trials",
                "1",
            ],
            what,
            &path,
        );
    }
}

#[test]
fn a_task_or_mesh_that_is_a_device_fifo_or_huge_file_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for (what, path) in hostile(dir.path()) {
        let p = path.to_str().unwrap();
        refused(&["sample", p, "--samples", "10"], what, &path);
        let task = dir.path().join("mesh_task.toml");
        let text = std::fs::read_to_string(tasks_dir().join("mesh_block_tracking.toml")).unwrap();
        let line = text
            .lines()
            .find(|l| l.contains("mesh = "))
            .expect("the mesh task names a mesh");
        let start = line.find('"').unwrap();
        let end = start + 1 + line[start + 1..].find('"').unwrap();
        let edited = text.replace(&line[start..=end], &format!("\"{p}\""));
        std::fs::write(&task, edited).unwrap();
        refused(
            &["sample", task.to_str().unwrap(), "--samples", "10"],
            what,
            &path,
        );
    }
}
