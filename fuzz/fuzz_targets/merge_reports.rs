//! Any bytes as up to eight reports to merge, split at `report_common::SEPARATOR`: a merged
//! report or a sentence, never a panic; see `report_common.rs` for what is checked of a merge.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "report_common.rs"]
mod report_common;

fuzz_target!(|data: &[u8]| {
    let _ = report_common::exercise_merge(data);
});
