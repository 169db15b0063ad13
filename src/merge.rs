//! `comply merge`: shard reports of one run combined into exactly the report one run gives
//! (docs/design.md §12).
//!
//! The reports must come from the same task (name and fingerprint), seed, total sample count and
//! `keep`, and hold disjoint sample ranges. They may cover the whole run — the result then equals
//! one run's report except for `backend`, `threads` and `timing` — or only part of it: the result
//! is then a partial report that lists its shards and ranges, and merging it with the remaining
//! shards later gives the whole run. Merging is associative and commutative: counts add, and each
//! state keeps the `keep` smallest representatives of all its shards, which is exactly what one
//! run keeps.

use crate::report::{FORMAT, Report, StateEntry, Timing};
use crate::sample::merge_smallest;
use std::collections::BTreeMap;

/// A report to merge, with the name (path) that errors call it by.
#[derive(Clone, Debug)]
pub struct Input {
    /// What errors call the report: its path as given, or any name the caller chooses.
    pub name: String,
    /// The parsed `comply-report/2` (docs/design.md §11); checked only by [`merge`].
    pub report: Report,
}

impl Input {
    /// The report at `path`, named by its path; a file that is not a report's JSON is refused
    /// naming it.
    pub fn read(path: &std::path::Path) -> crate::Result<Input> {
        let name = path.display().to_string();
        let bytes = crate::input::read_bounded(path, crate::input::MAX_REPORT_BYTES, "a report")
            .map_err(|e| {
                crate::Error::bad_input(format!("cannot read the report `{name}`: {e}"))
            })?;
        let report: Report = serde_json::from_slice(&bytes).map_err(|e| {
            crate::Error::bad_input(format!("`{name}` is not a {FORMAT} report: {e}"))
        })?;
        Ok(Input { name, report })
    }
}

/// Why reports cannot be merged: each names the report (and the other report) at fault.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MergeError {
    /// The list of inputs was empty.
    #[error("no reports to merge")]
    Nothing,
    /// `file` has another `format`, or lacks `task_fingerprint`, `total_samples`, `ranges` or
    /// `keep` (a report written by an older comply).
    #[error("`{file}` is not a {FORMAT} report: {why}")]
    NotAReport {
        /// The input's [`Input::name`].
        file: String,
        /// What is wrong with it, as a clause ("its format is `…`").
        why: String,
    },
    /// `file` is not of the run `other` is: a different task name, task fingerprint, seed,
    /// `total_samples` or `keep`. `other` is always the first input.
    #[error("`{file}` and `{other}` {how}: only shards of one run can be merged")]
    Different {
        /// The input that differs.
        file: String,
        /// The first input, which the others are compared with.
        other: String,
        /// How they differ, e.g. "are of different tasks (`a` and `b`)".
        how: String,
    },
    #[error("`{file}` and `{other}` both hold samples {start}…{last}: a shard was given twice, or shards of different splits overlap", last = end - 1)]
    /// Two inputs hold some of the same sample indices, `start..end` (half-open), so their
    /// counts cannot simply be added.
    Overlap {
        /// The later of the two inputs, in input order.
        file: String,
        /// The earlier of the two inputs.
        other: String,
        /// First sample index both hold.
        start: u64,
        /// One past the last sample index both hold (the first overlap found, sorted by start).
        end: u64,
    },
    /// `file` contradicts itself: ranges not ascending, disjoint and within the run, ranges that
    /// do not hold `samples`, counts that do not add up to `samples`, representatives that are not
    /// a state's `min(count, keep)` smallest indices within the ranges, or a state whose contacts
    /// match another report's state but whose form or goal flag does not.
    #[error("`{file}`: {why}")]
    Inconsistent {
        /// The input at fault.
        file: String,
        /// What does not agree, as a clause.
        why: String,
    },
}

fn inconsistent(file: &str, why: impl Into<String>) -> MergeError {
    MergeError::Inconsistent {
        file: file.to_string(),
        why: why.into(),
    }
}

/// Checks that one report is a self-consistent sampling report: a `comply-report/2` with the
/// keys merging needs, whose ranges, counts and representatives agree.
fn check(input: &Input) -> Result<(), MergeError> {
    check_header(input)?;
    check_ranges(input)?;
    check_counts(input)?;
    check_representatives(input)
}

/// The format, and the keys that older reports lack.
fn check_header(input: &Input) -> Result<(), MergeError> {
    let (f, r) = (input.name.as_str(), &input.report);
    let not = |why: &str| MergeError::NotAReport {
        file: f.to_string(),
        why: why.to_string(),
    };
    if r.format != FORMAT {
        return Err(not(&format!("its format is `{}`", r.format)));
    }
    // Missing keys read as empty or 0, so each is named with both readings.
    let absent = [
        (
            "task_fingerprint",
            r.task_fingerprint.is_empty(),
            "missing or empty",
        ),
        ("total_samples", r.total_samples == 0, "missing or 0"),
        ("ranges", r.ranges.is_empty(), "missing or empty"),
        ("keep", r.keep == 0, "missing or 0"),
    ];
    if let Some((key, _, how)) = absent.iter().find(|(_, bad, _)| *bad) {
        return Err(not(&format!(
            "its `{key}` is {how}, and a sampling report has one (written by an older comply, or edited? sample it again)"
        )));
    }
    Ok(())
}

/// The ranges: ascending, disjoint, within the run, and holding `samples` samples.
fn check_ranges(input: &Input) -> Result<(), MergeError> {
    let (f, r) = (input.name.as_str(), &input.report);
    let mut held = 0u64;
    let mut last_end = 0u64;
    for (i, &[a, b]) in r.ranges.iter().enumerate() {
        if a >= b || b > r.total_samples || (i > 0 && a <= last_end) {
            return Err(inconsistent(
                f,
                format!(
                    "its ranges {:?} are not ascending, disjoint and within 0…{}",
                    r.ranges, r.total_samples
                ),
            ));
        }
        held += b - a;
        last_end = b;
    }
    if held != r.samples {
        return Err(inconsistent(
            f,
            format!(
                "its ranges hold {held} samples but it says `samples` = {}",
                r.samples
            ),
        ));
    }
    Ok(())
}

/// Every sample is counted once: in a state, or as missed, start-overlap or overflow.
fn check_counts(input: &Input) -> Result<(), MergeError> {
    let (f, r) = (input.name.as_str(), &input.report);
    // In u128: counts of a forged or damaged report can wrap a u64 sum back onto `samples`.
    let counted: u128 = r.states.iter().map(|s| s.count as u128).sum::<u128>()
        + r.missed as u128
        + r.start_overlap as u128
        + r.overflow as u128;
    if counted != r.samples as u128 {
        return Err(inconsistent(
            f,
            format!(
                "its states and missed, start-overlap and overflow counts add up to {counted}, not `samples` = {}",
                r.samples
            ),
        ));
    }
    Ok(())
}

/// Each state's representatives are `min(count, keep)` ascending samples within the ranges.
fn check_representatives(input: &Input) -> Result<(), MergeError> {
    let (f, r) = (input.name.as_str(), &input.report);
    for s in &r.states {
        let reps = &s.representatives;
        let inside = |i: &u64| r.ranges.iter().any(|&[a, b]| a <= *i && *i < b);
        if reps.len() as u64 != s.count.min(r.keep as u64)
            || !reps.windows(2).all(|w| w[0] < w[1])
            || !reps.iter().all(inside)
        {
            return Err(inconsistent(
                f,
                format!(
                    "state {} has representatives that are not its min(count, keep) smallest samples within the report's ranges",
                    s.id
                ),
            ));
        }
    }
    Ok(())
}

/// Merges shard reports (in any order and grouping: the result is the same).
pub fn merge(inputs: &[Input]) -> Result<Report, MergeError> {
    let first = inputs.first().ok_or(MergeError::Nothing)?;
    for i in inputs {
        check(i)?;
    }
    for i in &inputs[1..] {
        check_same_run(first, i)?;
    }
    let ranges = disjoint_ranges(inputs)?;
    let states = merged_states(inputs, first.report.keep)?;
    let mut out = merged_header(inputs);
    out.assemble(shard_names(inputs), ranges, states);
    Ok(out)
}

/// `input` is a shard of the run `first` is: the same task (name and fingerprint), seed, total
/// sample count and `keep`.
fn check_same_run(first: &Input, input: &Input) -> Result<(), MergeError> {
    let (r0, r) = (&first.report, &input.report);
    let differ = |how: String| MergeError::Different {
        file: input.name.clone(),
        other: first.name.clone(),
        how,
    };
    if r.task != r0.task {
        return Err(differ(format!(
            "are of different tasks (`{}` and `{}`)",
            r.task, r0.task
        )));
    }
    if r.task_fingerprint != r0.task_fingerprint {
        return Err(differ(format!(
            "come from different task files or meshes (task fingerprints {} and {})",
            r.task_fingerprint, r0.task_fingerprint
        )));
    }
    if r.seed != r0.seed {
        return Err(differ(format!(
            "were sampled with different seeds ({} and {})",
            r.seed, r0.seed
        )));
    }
    if r.total_samples != r0.total_samples {
        return Err(differ(format!(
            "are shards of runs of different sizes ({} and {} samples)",
            r.total_samples, r0.total_samples
        )));
    }
    if r.keep != r0.keep {
        return Err(differ(format!(
            "keep different numbers of representatives ({} and {})",
            r.keep, r0.keep
        )));
    }
    Ok(())
}

/// All the inputs' ranges, ascending and coalesced; an error names two inputs whose ranges
/// overlap (sorted by start, each range must end before the next begins).
fn disjoint_ranges(inputs: &[Input]) -> Result<Vec<[u64; 2]>, MergeError> {
    let mut ranges: Vec<([u64; 2], usize)> = inputs
        .iter()
        .enumerate()
        .flat_map(|(k, i)| i.report.ranges.iter().map(move |&r| (r, k)))
        .collect();
    ranges.sort_unstable();
    for w in ranges.windows(2) {
        let ((a, ka), (b, kb)) = (w[0], w[1]);
        if b[0] < a[1] {
            return Err(MergeError::Overlap {
                file: inputs[ka.max(kb)].name.clone(),
                other: inputs[ka.min(kb)].name.clone(),
                start: b[0],
                end: a[1].min(b[1]),
            });
        }
    }
    let mut coalesced: Vec<[u64; 2]> = Vec::new();
    for ([a, b], _) in ranges {
        match coalesced.last_mut() {
            Some(last) if last[1] == a => last[1] = b,
            _ => coalesced.push([a, b]),
        }
    }
    Ok(coalesced)
}

/// The inputs' states, one per set of contacts (the same labels in the same order: the inputs
/// share a fingerprint): counts added, the `keep` smallest representatives kept.
fn merged_states(inputs: &[Input], keep: usize) -> Result<Vec<StateEntry>, MergeError> {
    let mut states: BTreeMap<String, StateEntry> = BTreeMap::new();
    for i in inputs {
        for s in &i.report.states {
            #[allow(
                clippy::expect_used,
                reason = "a list of label strings always serialises to JSON"
            )]
            let key = serde_json::to_string(&s.contacts).expect("labels serialise");
            match states.get_mut(&key) {
                None => {
                    states.insert(
                        key,
                        StateEntry {
                            count: s.count,
                            contacts: s.contacts.clone(),
                            form: s.form.clone(),
                            goal: s.goal,
                            representatives: s.representatives.clone(),
                        },
                    );
                }
                Some(e) => {
                    if e.form != s.form || e.goal != s.goal {
                        return Err(inconsistent(
                            &i.name,
                            format!(
                                "state {} has the contacts of a state in another report but a different form or goal flag",
                                s.id
                            ),
                        ));
                    }
                    e.count += s.count;
                    e.representatives =
                        merge_smallest(&e.representatives, &s.representatives, keep);
                }
            }
        }
    }
    Ok(states.into_values().collect())
}

/// The shards the inputs hold (`k/K`), by `K` then `k`, each once.
fn shard_names(inputs: &[Input]) -> Vec<String> {
    let mut shards: Vec<(u64, u64)> = inputs
        .iter()
        .flat_map(|i| i.report.shards.iter())
        .filter_map(|s| {
            let (k, n) = s.split_once('/')?;
            Some((n.parse().ok()?, k.parse().ok()?))
        })
        .collect();
    shards.sort_unstable();
    shards.dedup();
    shards.iter().map(|(n, k)| format!("{k}/{n}")).collect()
}

/// The merged report's header: the first input's run, every input's backend (each once, joined
/// by ` + `), the thread count when all agree, and the sample counts and sampling time added.
fn merged_header(inputs: &[Input]) -> Report {
    let r0 = &inputs[0].report;
    let mut backends: Vec<&str> = inputs.iter().map(|i| i.report.backend.as_str()).collect();
    backends.sort_unstable();
    backends.dedup();
    let threads = inputs
        .iter()
        .map(|i| i.report.threads)
        .reduce(|a, b| if a == b { a } else { None })
        .flatten();
    let sum = |f: fn(&Report) -> u64| inputs.iter().map(|i| f(&i.report)).sum::<u64>();
    Report {
        format: FORMAT.to_string(),
        task: r0.task.clone(),
        task_fingerprint: r0.task_fingerprint.clone(),
        backend: backends.join(" + "),
        threads,
        samples: sum(|r| r.samples),
        total_samples: r0.total_samples,
        shards: Vec::new(),
        ranges: Vec::new(),
        seed: r0.seed,
        keep: r0.keep,
        missed: sum(|r| r.missed),
        start_overlap: sum(|r| r.start_overlap),
        overflow: sum(|r| r.overflow),
        timing: Timing {
            sample_s: inputs.iter().map(|i| i.report.timing.sample_s).sum(),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Whether a report holds every sample of its run.
pub fn is_complete(r: &Report) -> bool {
    r.ranges == [[0, r.total_samples]]
}

/// The sample ranges of `[0, total_samples)` a report lacks.
pub fn missing_ranges(r: &Report) -> Vec<[u64; 2]> {
    let mut out = Vec::new();
    let mut at = 0;
    for &[a, b] in &r.ranges {
        if a > at {
            out.push([at, a]);
        }
        at = b;
    }
    if at < r.total_samples {
        out.push([at, r.total_samples]);
    }
    out
}
