//! What the report targets do with their bytes, shared with `tests/report_corpus.rs`, which
//! replays the corpus and mutations of it on stable in every test run.
//!
//! One report: `Report::from_json` gives a report or a sentence, never a panic; a report it
//! accepts writes JSON that reads back as the same report, and each of its states' contacts is
//! parsed against the block-tracking task or refused. Several reports (split at [`SEPARATOR`]):
//! `merge_reports` merges them or refuses; a merge it accepts holds the inputs' samples, gives
//! the same report in the reverse order (but for the backend list and timing, which follow the
//! order), and reads back.

// Each target and the test use a part of this file.
#![allow(dead_code)]

use comply::merge::Input;
use comply::{Report, Task};
use std::sync::OnceLock;

/// Between the reports of one merge input.
pub const SEPARATOR: &[u8] = b"\n#next-report#\n";

/// The shipped block-tracking task, whose labels the corpus's reports use.
fn task() -> &'static Task {
    static TASK: OnceLock<Task> = OnceLock::new();
    TASK.get_or_init(|| {
        let text = include_str!("../../tasks/block_tracking.toml");
        Task::from_toml(text, ".").expect("the shipped task loads")
    })
}

/// The JSON of `report` without the fields that depend on the order of a merge's inputs.
fn comparable(report: &Report) -> serde_json::Value {
    let mut v = serde_json::to_value(report).expect("a report serialises");
    if let Some(o) = v.as_object_mut() {
        for k in ["backend", "threads", "timing"] {
            o.remove(k);
        }
    }
    v
}

/// One report's bytes; the report when they are one.
pub fn exercise_report(bytes: &[u8]) -> Option<Report> {
    let report = match Report::from_json(bytes, "fuzz.json") {
        Ok(r) => r,
        Err(e) => {
            assert!(
                e.is_bad_input(),
                "a refused report is the input's fault: {e}"
            );
            return None;
        }
    };
    let text = serde_json::to_vec(&report).expect("a report serialises");
    let again = Report::from_json(&text, "again.json").expect("a report written reads back");
    assert_eq!(comparable(&again), comparable(&report));
    for state in &report.states {
        let _ = state.to_input(&task().scene);
    }
    Some(report)
}

/// Several reports' bytes, split at [`SEPARATOR`] (at most 8 of them); whether they merged.
pub fn exercise_merge(bytes: &[u8]) -> bool {
    let inputs: Vec<Input> = split(bytes)
        .take(8)
        .enumerate()
        .filter_map(|(i, b)| {
            exercise_report(b).map(|report| Input {
                name: format!("shard{i}.json"),
                report,
            })
        })
        .collect();
    let merged = match comply::merge_reports(&inputs) {
        Ok(m) => m,
        Err(e) => {
            assert!(
                e.is_bad_input(),
                "a refused merge is the inputs' fault: {e}"
            );
            return false;
        }
    };
    let samples: u128 = inputs.iter().map(|i| u128::from(i.report.samples)).sum();
    assert_eq!(u128::from(merged.report.samples), samples);
    let mut reversed = inputs.clone();
    reversed.reverse();
    let again = comply::merge_reports(&reversed).expect("inputs that merge merge in any order");
    assert_eq!(comparable(&again.report), comparable(&merged.report));
    assert_eq!(again.complete, merged.complete);
    let text = serde_json::to_vec(&merged.report).expect("a report serialises");
    exercise_report(&text).expect("a merged report reads back");
    true
}

/// The reports of one merge input.
pub fn split(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut rest = Some(bytes);
    std::iter::from_fn(move || {
        let r = rest?;
        match r.windows(SEPARATOR.len()).position(|w| w == SEPARATOR) {
            Some(at) => {
                rest = Some(&r[at + SEPARATOR.len()..]);
                Some(&r[..at])
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}
