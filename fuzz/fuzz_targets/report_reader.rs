//! Any bytes as a report (`comply-report/1` JSON): a report or a sentence, never a panic; see
//! `report_common.rs` for what is checked of a report that reads.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "report_common.rs"]
mod report_common;

fuzz_target!(|data: &[u8]| {
    let _ = report_common::exercise_report(data);
});
