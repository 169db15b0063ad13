//! Any text as a task file: `comply::task::parse` returns a task or a `TaskError` (whose message
//! formatting, line and column included, must not panic either), never panics. The file is taken
//! to sit in `tasks/`, so mesh paths such as `parts/peg.stl` name the shipped parts.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tasks/fuzz.toml"));
        match comply::task::parse(path, text) {
            Ok(task) => {
                // A valid task's labels all resolve back to their features.
                let scene = &task.scene;
                for (i, p) in scene.pieces.iter().enumerate() {
                    let f = comply::geometry::Feature {
                        kind: comply::geometry::FeatureKind::Face,
                        index: 0,
                    };
                    let label = scene.label(comply::geometry::Side::Fixed(i), f);
                    let want = comply::geometry::ResolvedFeature {
                        side: comply::geometry::Side::Fixed(i),
                        feature: f,
                    };
                    assert_eq!(scene.resolve(&label), Ok(want), "{}", p.label);
                }
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
