//! The library façade (docs/design.md §13) as an embedding program uses it: one call per stage,
//! options that default to the task file, one error type whose sentences name keys and files
//! but no command-line flag, progress through a callback, and the `Sampler` trait.

mod common;

use comply::sample::{CpuSampler, SampleRange, Shard};
use comply::{
    Backend, BuildOptions, Error, Map, Progress, SampleOptions, SampleOutcome, Sampler, SimOptions,
    Task,
};
use std::sync::{Arc, Mutex};

fn cpu(samples: u64) -> SampleOptions {
    SampleOptions {
        samples: Some(samples),
        backend: Backend::Cpu,
        ..Default::default()
    }
}

fn build(task: &Task, samples: u64) -> comply::Built {
    comply::build(
        task,
        &BuildOptions {
            sampling: cpu(samples),
            ..Default::default()
        },
    )
    .expect("the task builds")
}

/// A library sentence: no flag of the binary in it.
fn assert_no_flag(e: &Error) {
    let text = e.to_string();
    assert!(
        !text.contains("--"),
        "a library message names a flag: {text}"
    );
}

#[test]
fn sampling_defaults_to_the_task_file_and_overrides_copy_nothing_into_it() {
    let task = common::task("block_tracking");
    let run = comply::sample(&task, &cpu(20_000)).unwrap();
    assert_eq!(run.report.samples, 20_000);
    assert_eq!(run.report.seed, task.sampling.seed);
    assert_eq!(run.report.backend, "cpu");
    assert_eq!(task.sampling.samples, 1_000_000, "the task is not changed");
    // The same samples straight from the CPU sampler: the façade adds nothing to the histogram.
    let mut small = task.clone();
    small.sampling.samples = 20_000;
    let direct = CpuSampler::new(&small).run(SampleRange::first(20_000), 4096, |_| {});
    assert_eq!(run.histogram, direct);
    let other = comply::sample(
        &task,
        &SampleOptions {
            seed: Some(task.sampling.seed + 1),
            ..cpu(20_000)
        },
    )
    .unwrap();
    assert_eq!(other.report.seed, task.sampling.seed + 1);
    assert_ne!(other.histogram, run.histogram);
}

#[test]
fn shards_of_a_run_merge_into_the_run() {
    let task = common::task("box_in_corner");
    let whole = comply::sample(&task, &cpu(6_000)).unwrap();
    let inputs: Vec<comply::merge::Input> = (0..3)
        .map(|k| {
            let shard = Shard::parse(&format!("{k}/3")).unwrap();
            let run = comply::sample(
                &task,
                &SampleOptions {
                    shard,
                    ..cpu(6_000)
                },
            )
            .unwrap();
            assert_eq!(run.report.samples, 2_000);
            comply::merge::Input {
                name: format!("shard {k}"),
                report: run.report,
            }
        })
        .collect();
    let merged = comply::merge_reports(&inputs).unwrap();
    assert!(merged.complete && merged.warnings.is_empty());
    assert_eq!(merged.report.states, whole.report.states);
}

#[test]
fn progress_is_a_callback_that_ends_at_the_total() {
    let task = common::task("cube_on_plane");
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = Arc::clone(&seen);
    let progress = Progress::new(move |what, done, total| {
        log.lock().unwrap().push((what.to_string(), done, total));
    });
    comply::sample(
        &task,
        &SampleOptions {
            progress,
            ..cpu(600_000)
        },
    )
    .unwrap();
    let seen = seen.lock().unwrap();
    assert!(seen.len() >= 2, "one call per batch: {seen:?}");
    assert!(seen.windows(2).all(|w| w[0].1 < w[1].1), "{seen:?}");
    assert_eq!(
        seen.last().unwrap(),
        &("sampling (cpu)".to_string(), 600_000, 600_000)
    );
}

#[test]
fn the_cpu_sampler_through_the_trait_gives_one_outcome_per_sample_and_the_same_histogram() {
    let task = common::task("box_in_corner");
    let cpu = CpuSampler::new(&task);
    let sampler: &dyn Sampler = &cpu;
    assert_eq!(sampler.backend(), "cpu");
    let range = SampleRange::new(1_000, 4_000);
    let outcomes = sampler.outcomes(range).unwrap();
    assert_eq!(outcomes.len(), 3_000);
    let h = sampler.histogram(range, &mut |_| {}).unwrap();
    let touched = outcomes
        .iter()
        .filter(|o| matches!(o, SampleOutcome::Touch { state: Some(_), .. }))
        .count() as u64;
    let in_states: u64 = h.states.values().map(|s| s.count).sum();
    assert_eq!(touched, in_states);
    let missed = outcomes
        .iter()
        .filter(|o| matches!(o, SampleOutcome::Missed))
        .count() as u64;
    assert_eq!(missed, h.missed);
}

#[test]
fn a_built_map_round_trips_and_its_hits_list_weighted_candidates() {
    // box_in_corner: its states overlap in wrench space (block_tracking's, one per feature pair
    // since principal contacts, no longer do at this sample count).
    let task = common::task("box_in_corner");
    let built = build(&task, 20_000);
    assert!(built.report.map.is_some() && built.report.overlap.is_some());
    assert!(built.dot().starts_with("digraph"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.cmap");
    built.map.write(&path).unwrap();
    let map = Map::read(&path).unwrap();
    assert_eq!(map.body(), built.map.body());
    assert_eq!(map.body().meta.task_fingerprint, task.fingerprint);
    let mut ambiguous = 0;
    for p in &map.body().points {
        let hit = map
            .query_scaled(&nalgebra::Vector6::from(*p))
            .expect("a map's own point has an entry");
        let c = hit.candidates.as_slice();
        assert!(!c.is_empty());
        // A full list keeps the heaviest candidates, which need not include the nearest point's.
        let full = c.len() == comply::map::MAX_CANDIDATES;
        assert!(
            c.iter().any(|c| c.state == hit.state) || hit.ambiguous || full,
            "{hit:?}"
        );
        assert!(c.windows(2).all(|w| w[0].weight >= w[1].weight), "{c:?}");
        let sum: f64 = c.iter().map(|c| c.weight).sum();
        assert!((sum - 1.0).abs() < 1e-9 || c.len() == comply::map::MAX_CANDIDATES);
        ambiguous += usize::from(c.len() > 1);
    }
    assert!(ambiguous > 0, "box_in_corner has overlapping states");
    // `[f64; 6]` and `Wrench` ask the same question.
    let w = [0.0, 0.0, 9.32, 0.0, 0.126, 0.0];
    assert_eq!(map.query(&w), map.query(&comply::math::Wrench::from(w)));
}

#[test]
fn a_campaign_runs_the_map_or_the_baseline_and_refuses_another_tasks_map() {
    let task = common::task("block_tracking");
    let built = build(&task, 20_000);
    let options = SimOptions {
        trials: 6,
        ..Default::default()
    };
    let with = comply::simulate(&task, Some(&built.map), &options).unwrap();
    let without = comply::simulate(&task, None, &options).unwrap();
    assert_eq!((with.trials, with.map.as_str()), (6, "map"));
    assert_eq!((without.trials, without.map.as_str()), (6, "none"));
    assert_eq!(with.seed, task.sampling.seed + 1);
    let trial = comply::simulate_trial(&task, Some(&built.map), &options, 2).unwrap();
    assert!(!trial.trace.is_empty());

    // The same name, other parts: matched by fingerprint, not by name.
    let mut text =
        std::fs::read_to_string(common::tasks_dir().join("block_tracking.toml")).unwrap();
    text = text.replace("box = [0.030, 0.035, 0.100]", "box = [0.030, 0.036, 0.100]");
    let other = Task::from_toml(&text, common::tasks_dir()).unwrap();
    assert_eq!(other.name, task.name);
    assert_ne!(other.fingerprint, task.fingerprint);
    let e = comply::simulate(&other, Some(&built.map), &options).unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    assert!(e.to_string().contains("another task"), "{e}");
    assert_no_flag(&e);
}

#[test]
fn errors_are_one_type_that_names_keys_and_files_and_says_whose_fault() {
    let bad = Task::from_toml("name = \"x\"\n[moving]\nname = 1\n", "tasks").unwrap_err();
    assert!(matches!(bad, Error::Task(_)) && bad.is_bad_input(), "{bad}");
    assert!(bad.to_string().contains("<task text>:3:"), "{bad}");

    let missing = Task::load("tasks/no_such_task.toml").unwrap_err();
    assert!(missing.is_bad_input());
    assert!(
        missing.to_string().contains("no_such_task.toml"),
        "{missing}"
    );

    // No goal: sampling works, building is refused naming the file.
    let plane = common::cube_on_plane();
    assert!(plane.goal.is_none());
    let e = comply::build(&plane, &BuildOptions::default()).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("[goal]"), "{e}");
    assert_no_flag(&e);

    // A run that touches nothing is refused at the key to change, with its line.
    let mut away = common::task("cube_on_plane");
    away.motion.direction = -away.motion.direction;
    let e = comply::sample(&away, &cpu(1_000)).unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    assert!(
        e.to_string().contains("cube_on_plane.toml:") && e.to_string().contains("motion.travel"),
        "{e}"
    );
    assert_no_flag(&e);

    // Options out of range, a shard's map, a report and samples together.
    let task = common::task("block_tracking");
    for options in [
        BuildOptions {
            cell: Some(-1.0),
            ..Default::default()
        },
        BuildOptions {
            margin: f64::NAN,
            ..Default::default()
        },
        BuildOptions {
            sampling: SampleOptions {
                shard: Shard::parse("1/4").unwrap(),
                ..Default::default()
            },
            ..Default::default()
        },
        BuildOptions {
            sampling: cpu(10),
            from_report: Some("r.json".into()),
            ..Default::default()
        },
    ] {
        let e = comply::build(&task, &options).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert_no_flag(&e);
    }
    let e = Map::read("tasks/block_tracking.toml").unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("not a compliance map"),
        "{e}"
    );
    let e = comply::Report::read(std::path::Path::new("tasks/block_tracking.toml")).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("not JSON"),
        "{e}"
    );
    assert!(!Error::Internal("x".into()).is_bad_input());
}

/// Merged reports whose counts wrap u64 passed the "counts add up" check and built a map from a
/// 9.2·10¹⁸ count: counts are added without wrapping.
#[test]
fn shard_reports_whose_counts_wrap_u64_are_refused() {
    let task = common::task("block_tracking");
    let inputs: Vec<comply::merge::Input> = (0..2)
        .map(|k| {
            let shard = Shard::parse(&format!("{k}/2")).unwrap();
            let run = comply::sample(
                &task,
                &SampleOptions {
                    shard,
                    ..cpu(4_000)
                },
            )
            .unwrap();
            comply::merge::Input {
                name: format!("shard {k}"),
                report: run.report,
            }
        })
        .collect();
    assert!(comply::merge_reports(&inputs).is_ok());
    let mut forged = inputs.clone();
    let states = &mut forged[1].report.states;
    states[0].count = states[0].count.wrapping_add(1 << 63);
    states[1].count = states[1].count.wrapping_add(1 << 63);
    let e = comply::merge_reports(&forged).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("add up"), "{e}");
}

/// merge said keys were missing when they were present but zero: it names the key, and says
/// "missing or 0".
#[test]
fn a_report_with_a_zero_key_is_named_by_that_key() {
    let task = common::task("cube_on_plane");
    let run = comply::sample(&task, &cpu(1_000)).unwrap();
    let mut report = run.report;
    report.keep = 0;
    let e = comply::merge_reports(&[comply::merge::Input {
        name: "r.json".into(),
        report,
    }])
    .unwrap_err();
    assert!(e.to_string().contains("`keep` is missing or 0"), "{e}");
}
