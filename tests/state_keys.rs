//! A state's key names it across runs: the same contacts give the same key at any sample count,
//! seed or shard (a report id is a rank by count and does not), a merged report keeps them, and a
//! report whose key contradicts its contacts is refused.

mod common;

use comply::{Backend, Report, SampleOptions, merge::Input, sample::Shard};
use std::collections::BTreeMap;

/// Key by contact labels, and id by key, of a CPU run.
fn keys(samples: u64, seed: u32, shard: Shard) -> (BTreeMap<String, String>, Report) {
    let task = common::shipped("block_tracking");
    let options = SampleOptions {
        samples: Some(samples),
        seed: Some(seed),
        backend: Backend::Cpu,
        shard,
        ..Default::default()
    };
    let report = comply::sample(&task, &options)
        .expect("the task samples")
        .report;
    let by_labels = report
        .states
        .iter()
        .map(|s| {
            let labels: Vec<String> = s.contacts.iter().map(ToString::to_string).collect();
            (labels.join(", "), s.key.clone())
        })
        .collect();
    (by_labels, report)
}

#[test]
fn a_state_has_one_key_at_every_sample_count_seed_and_shard_while_its_id_moves() {
    let (small, small_report) = keys(1_000, 1, Shard::WHOLE);
    let (large, large_report) = keys(50_000, 9, Shard::WHOLE);
    let (shard, _) = keys(50_000, 9, Shard::parse("1/3").unwrap());
    for (labels, key) in &small {
        for other in [&large, &shard] {
            if let Some(k) = other.get(labels) {
                assert_eq!(k, key, "{labels}");
            }
        }
    }
    // The goal, the peg's edge -x-z on the block: its key is pinned for scripts and CI.
    let goal = |r: &Report| r.states.iter().find(|s| s.goal).unwrap().clone();
    assert_eq!(goal(&small_report).key, "s274209626b");
    assert_eq!(goal(&large_report).key, "s274209626b");
    // Ids are ranks: across these runs some state changes id, which is why keys exist.
    let id_of = |r: &Report| -> BTreeMap<String, u32> {
        r.states.iter().map(|s| (s.key.clone(), s.id.0)).collect()
    };
    let (a, b) = (id_of(&small_report), id_of(&large_report));
    assert!(
        a.iter().any(|(k, id)| b.get(k).is_some_and(|j| j != id)),
        "{a:?} {b:?}"
    );
    // Distinct contact sets, distinct keys.
    let distinct: std::collections::BTreeSet<&String> = large.values().collect();
    assert_eq!(distinct.len(), large.len());
}

#[test]
fn merged_shards_keep_the_keys_of_the_whole_run() {
    let (_, whole) = keys(6_000, 3, Shard::WHOLE);
    let shards: Vec<Input> = (0..3)
        .map(|k| Input {
            name: format!("shard{k}"),
            report: keys(6_000, 3, Shard::parse(&format!("{k}/3")).unwrap()).1,
        })
        .collect();
    let merged = comply::merge_reports(&shards)
        .expect("the shards merge")
        .report;
    let pairs = |r: &Report| -> Vec<(u32, String)> {
        r.states.iter().map(|s| (s.id.0, s.key.clone())).collect()
    };
    assert_eq!(pairs(&merged), pairs(&whole));
}

#[test]
fn a_report_without_keys_gets_them_and_one_with_a_wrong_key_is_refused() {
    let (_, report) = keys(2_000, 1, Shard::WHOLE);
    let mut value = serde_json::to_value(&report).unwrap();
    for s in value["states"].as_array_mut().unwrap() {
        s.as_object_mut().unwrap().remove("key");
    }
    let read = Report::from_json(&serde_json::to_vec(&value).unwrap(), "old.json").unwrap();
    assert_eq!(read.states, report.states);

    value["states"][0]["key"] = "s0000000000".into();
    let e = Report::from_json(&serde_json::to_vec(&value).unwrap(), "edited.json").unwrap_err();
    assert!(e.is_bad_input());
    let message = e.to_string();
    assert!(
        message.contains("edited.json") && message.contains("s0000000000"),
        "{message}"
    );
}
