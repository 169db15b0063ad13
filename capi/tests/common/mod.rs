//! Maps for the ABI's tests: built through the library from a shipped task, written to a
//! temporary folder, with wrenches a sensor would read in and around the states' regions.

#![allow(dead_code)]

use comply::{Backend, BuildOptions, Map, SampleOptions, Task};
use std::ffi::CString;
use std::path::PathBuf;

/// The task `tasks/NAME.toml` built from `samples` CPU samples, written to a `.cmap` file in a
/// folder that lives as long as the returned guard.
pub fn built_map(name: &str, samples: u64) -> (tempfile::TempDir, PathBuf, Map) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let task = Task::load(root.join(format!("tasks/{name}.toml"))).expect("a shipped task");
    let sampling = SampleOptions {
        samples: Some(samples),
        backend: Backend::Cpu,
        ..Default::default()
    };
    let built = comply::build(
        &task,
        &BuildOptions {
            sampling,
            ..Default::default()
        },
    )
    .expect("the task builds");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join(format!("{name}.cmap"));
    built.map.write(&path).expect("the map is written");
    let map = Map::read(&path).expect("the map reads back");
    (dir, path, map)
}

/// The path as C takes it.
pub fn c_path(path: &std::path::Path) -> CString {
    CString::new(path.to_str().expect("a UTF-8 path")).expect("no NUL in the path")
}

/// `n` wrenches `[f; m]`: the map's representative wrenches moved by a deterministic error of up
/// to twice the sensor radius (so some land outside every region), and every 16th one far out.
pub fn wrenches(map: &Map, n: usize) -> Vec<[f64; 6]> {
    let scale = map.scale();
    let points = &map.body().points;
    let radius = 2.0 * map.body().meta.sensor_radius / 6f64.sqrt();
    let mut s = 0x2545_f491_u32;
    let mut noise = move || {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        2.0 * (s as f64 / u32::MAX as f64) - 1.0
    };
    (0..n)
        .map(|i| {
            let p = comply::math::Wrench::from(points[i * 7919 % points.len()]);
            let r = if i % 16 == 15 { 40.0 * radius } else { radius };
            let sensed = p + comply::math::Wrench::from_fn(|_, _| noise() * r);
            scale.unscale_wrench(&sensed).into()
        })
        .collect()
}
