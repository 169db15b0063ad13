//! The simulator's time limit covers the task (docs/design.md §9): by default at least three
//! times the commanded travel at `sim.speed` (the approach, plus the tracking distance to the
//! goal face's far edge) plus the press; an explicit limit that cannot cover it gets a warning.

mod common;

use comply::Task;

/// `tasks/block_tracking.toml` with its block `length` (m) long along the track (+x), its near
/// edge where the shipped block's is, and `sim` appended.
fn tracking(length: f64, sim: &str) -> Task {
    let dir = common::tasks_dir();
    let text = std::fs::read_to_string(dir.join("block_tracking.toml"))
        .unwrap()
        .replace(
            "shape = { box = [0.20, 0.20, 0.05] }\npose = { position = [0.0, 0.0, -0.025] }",
            &format!(
                "shape = {{ box = [{length}, 0.20, 0.05] }}\npose = {{ position = [{}, 0.0, -0.025] }}",
                length / 2.0 - 0.1
            ),
        );
    assert!(
        text.contains(&format!("box = [{length}")),
        "the block was replaced"
    );
    Task::from_toml(&format!("{text}\n{sim}\n"), &dir).expect("the tracking task loads")
}

#[test]
fn the_default_limit_covers_a_long_track() {
    // Approach 20 mm, then track to the block's far edge 0.1 m (shipped) or 0.3 m (a block
    // twice as long) ahead of the peg's start, at 10 mm/s: 3 × 0.12 / 0.01 + 8 = 44 s and
    // 3 × 0.32 / 0.01 + 8 = 104 s.
    let shipped = tracking(0.20, "");
    assert!(
        (shipped.sim.time_limit - 44.0).abs() < 1e-9,
        "{}",
        shipped.sim.time_limit
    );
    let long = tracking(0.40, "");
    assert!(
        (long.sim.time_limit - 104.0).abs() < 1e-9,
        "{}",
        long.sim.time_limit
    );
    assert!(long.warnings.is_empty(), "{:?}", long.warnings);
    // A task with no track: the approach alone, under the 20 s floor.
    let peg = Task::load(common::tasks_dir().join("peg_in_hole.toml")).unwrap();
    assert_eq!(peg.sim.time_limit, 20.0);
}

#[test]
fn an_explicit_limit_too_short_for_the_track_is_warned_about_and_kept() {
    let long = tracking(0.40, "[sim]\ntime_limit = 20.0");
    assert_eq!(long.sim.time_limit, 20.0);
    assert_eq!(long.warnings.len(), 1, "{:?}", long.warnings);
    let w = &long.warnings[0];
    assert!(
        w.contains("`sim.time_limit` = 20 s cannot cover the task") && w.contains("104 s"),
        "{w}"
    );
    let enough = tracking(0.40, "[sim]\ntime_limit = 120.0");
    assert!(enough.warnings.is_empty(), "{:?}", enough.warnings);
}
