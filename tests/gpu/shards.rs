//! `comply sample --backend gpu --shard` merges with CPU shards, and the merged report lists both
//! backends (the CPU shards alone: tests/shards.rs).

use crate::common::{BIN, tasks_dir};
use comply::gpu::Gpu;
use std::process::{Command, Stdio};

/// Runs the binary with `args`; asserts it succeeded.
fn comply(args: &[&str], what: &str) {
    let out = Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the comply binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{what}: {stderr}");
}

pub fn a_gpu_shard_merges_with_a_cpu_shard_and_the_backends_are_listed(_: &Gpu) {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).display().to_string();
    let t = tasks_dir().join("mesh_block_tracking.toml");
    let t = t.to_str().unwrap();
    let shard = |backend: &str, k: &str, report: &str| {
        comply(
            &[
                "sample",
                t,
                "--backend",
                backend,
                "--samples",
                "3000",
                "--shard",
                k,
                "--report",
                &p(report),
            ],
            &format!("{backend} shard"),
        )
    };
    shard("cpu", "0/2", "a.json");
    shard("gpu", "1/2", "g.json");
    comply(
        &["merge", &p("g.json"), &p("a.json"), "--out", &p("mg.json")],
        "cpu + gpu",
    );
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(p("mg.json")).unwrap()).unwrap();
    let backend = r["backend"].as_str().unwrap();
    assert!(backend.starts_with("cpu + gpu:"), "{backend}");
    assert_eq!(r["samples"], 3000);
    assert!(r.get("shards").is_none(), "a whole run lists no shards");
}
