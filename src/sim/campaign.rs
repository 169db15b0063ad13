//! Success-rate campaigns: many trials in parallel, each from its own deterministic start.

use super::trial::{Failure, Policy, run_trial};
use crate::task::Task;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` key of a campaign's JSON report, [`SimReport`] (docs/design.md §11).
pub const FORMAT: &str = "comply-sim/1";

/// How many failed trials the report lists per reason.
pub const LISTED_FAILURES: usize = 10;

/// `time_to_goal_s`: over the trials that reached the goal state.
///
/// Taken over every trial whose goal was held at some control period, failed trials included:
/// the sorted times at index `round((n − 1) q)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// The median time to goal (s, `q = 0.5`); `None` (null) when no trial reached the goal.
    pub median: Option<f64>,
    /// The 95th percentile time to goal (s, `q = 0.95`); `None` (null) when no trial reached
    /// the goal.
    pub p95: Option<f64>,
}

/// The campaign's report (docs/design.md §11, `comply-sim/1`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimReport {
    /// Always [`FORMAT`], `"comply-sim/1"`.
    pub format: String,
    /// The task's `name`.
    pub task: String,
    /// The map used, or `"none"` for a baseline.
    pub map: String,
    /// What controlled the trials: `map`, or the baseline `push`, `spiral` or `tilt`.
    #[serde(default)]
    pub controller: String,
    /// The simulation seed the trials' starts and sensor noise are drawn under (docs/design.md
    /// §5 draws 0–2 and 16 + 2j, 17 + 2j); `simulate` defaults it to `sampling.seed + 1`.
    pub seed: u32,
    /// The Coulomb friction coefficient μ the trials ran at (the task's `contact.friction`, or
    /// `simulate --friction`); 0 in reports written before friction existed.
    #[serde(default)]
    pub friction: f64,
    /// Trials run, indices `0 … trials − 1`.
    pub trials: u64,
    /// Trials that ended in success (docs/design.md §9 `sim.goal`).
    pub successes: u64,
    /// `successes / trials`, in [0, 1]; 0 when `trials` is 0.
    pub success_rate: f64,
    /// Failures by reason: `timeout`, `over_force`, `lost_contact`, `left_goal`, `unrecoverable`,
    /// `unknown_wrench`, `physics`; every reason listed, zero or not.
    pub failures: BTreeMap<String, u64>,
    /// The first few failed trials (their indices, for `simulate --trial K --trace T.csv`) by
    /// reason; only reasons that occurred.
    pub failed_trials: BTreeMap<String, Vec<u64>>,
    /// When trials first held the goal (s), median and 95th percentile.
    pub time_to_goal_s: Quantiles,
    /// The largest sensed force over all trials (N).
    pub peak_force: f64,
    /// Of all control periods spent tracking with the whole part over the goal face, the
    /// fraction that held the goal state (null when no trial tracked).
    pub goal_held_fraction: Option<f64>,
    /// Each trial's time to success in trial order (s): when it first held the goal, for a
    /// trial that succeeded; null for one that failed. The fraction of trials succeeded within
    /// a time budget `t` is the share of entries at most `t` (`comply plot S1.json S2.json …`).
    #[serde(default)]
    pub success_times_s: Vec<Option<f64>>,
}

impl SimReport {
    /// Reads a campaign report from its JSON `bytes` (`name` says where it came from, for the
    /// error); another `format`, or keys missing or of the wrong type, are bad input.
    pub fn from_json(bytes: &[u8], name: &str) -> crate::Result<SimReport> {
        let value: serde_json::Value = serde_json::from_slice(bytes)
            .map_err(|e| crate::Error::bad_input(format!("`{name}` is not JSON: {e}")))?;
        let format = value.get("format").and_then(|f| f.as_str()).unwrap_or("");
        if format != FORMAT {
            return Err(crate::Error::bad_input(format!(
                "`{name}` is not a campaign report: its format is `{format}`, not `{FORMAT}`"
            )));
        }
        let report: SimReport = serde_json::from_value(value).map_err(|e| {
            crate::Error::bad_input(format!("`{name}` is a damaged {FORMAT} report: {e}"))
        })?;
        if report.success_times_s.len() as u64 != report.trials
            || report
                .success_times_s
                .iter()
                .flatten()
                .filter(|t| t.is_finite() && **t >= 0.0)
                .count() as u64
                != report.successes
        {
            return Err(crate::Error::bad_input(format!(
                "`{name}` holds no time to success for each of its {} trials ({} listed, {} successes): write it again with this version of `comply simulate --report`",
                report.trials,
                report.success_times_s.len(),
                report.successes
            )));
        }
        Ok(report)
    }
}

fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    Some(sorted[i])
}

/// Runs trials `0..trials` under `seed` in parallel; the report does not depend on the thread
/// count.
pub fn run_campaign(
    task: &Task,
    policy: &dyn Policy,
    map: &str,
    seed: u32,
    trials: u64,
) -> SimReport {
    let results: Vec<_> = (0..trials)
        .into_par_iter()
        .map(|i| run_trial(task, policy, seed, i, false))
        .collect();
    let mut failures: BTreeMap<String, u64> = Failure::ALL
        .iter()
        .map(|f| (f.key().to_string(), 0))
        .collect();
    let mut times: Vec<f64> = results.iter().filter_map(|r| r.time_to_goal).collect();
    times.sort_by(f64::total_cmp);
    let mut successes = 0;
    let mut failed_trials: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for (i, r) in results.iter().enumerate() {
        match r.outcome {
            Ok(()) => successes += 1,
            Err(f) => {
                *failures.entry(f.key().to_string()).or_default() += 1;
                let listed = failed_trials.entry(f.key().to_string()).or_default();
                if listed.len() < LISTED_FAILURES {
                    listed.push(i as u64);
                }
            }
        }
    }
    SimReport {
        format: FORMAT.to_string(),
        task: task.name.clone(),
        map: map.to_string(),
        // The caller that knows the baseline names it (`comply::simulate` does).
        controller: if map == "none" { "push" } else { "map" }.to_string(),
        seed,
        friction: task.contact.friction,
        trials,
        successes,
        success_rate: if trials > 0 {
            successes as f64 / trials as f64
        } else {
            0.0
        },
        failures,
        failed_trials,
        time_to_goal_s: Quantiles {
            median: quantile(&times, 0.5),
            p95: quantile(&times, 0.95),
        },
        peak_force: results.iter().map(|r| r.peak_force).fold(0.0, f64::max),
        goal_held_fraction: {
            let tracking: u64 = results.iter().map(|r| r.tracking_periods).sum();
            let held: u64 = results.iter().map(|r| r.goal_periods).sum();
            (tracking > 0).then(|| held as f64 / tracking as f64)
        },
        success_times_s: results
            .iter()
            .map(|r| match r.outcome {
                Ok(()) => r.time_to_goal,
                Err(_) => None,
            })
            .collect(),
    }
}
