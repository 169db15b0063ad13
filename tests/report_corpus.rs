//! The `report_reader` and `merge_reports` fuzz targets' corpus, with truncations, byte flips
//! and value mutations of it (numbers set to 0, −1, u64::MAX, 1e308; keys removed; arrays
//! emptied), read and merged through the targets' own checks (`fuzz/fuzz_targets/
//! report_common.rs`): on stable, in every test run, what the fuzzer checks at length.

mod common;
#[path = "../fuzz/fuzz_targets/report_common.rs"]
mod report_common;

use common::{fuzz_corpus, splitmix};

use report_common::{SEPARATOR, exercise_merge, exercise_report, split};
use serde_json::Value;

/// A truncation or a few flipped bits.
fn mutate_bytes(bytes: &[u8], rng: &mut u64) -> Vec<u8> {
    let mut m = bytes.to_vec();
    if splitmix(rng).is_multiple_of(2) {
        m.truncate((splitmix(rng) % bytes.len() as u64) as usize);
    } else {
        for _ in 0..1 + splitmix(rng) % 4 {
            let at = (splitmix(rng) % m.len() as u64) as usize;
            m[at] ^= 1 << (splitmix(rng) % 8);
        }
    }
    m
}

/// Every value of `v`, depth first, as a path of keys and indices.
fn paths(v: &Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    out.push(at.clone());
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                at.push(k.clone());
                paths(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(i.to_string());
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn at_path<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match v {
        Value::Object(o) => o.get_mut(k).unwrap(),
        Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        _ => unreachable!("paths go through containers"),
    })
}

/// One value of the report's JSON replaced by a hostile one (or removed, or emptied).
fn mutate_value(bytes: &[u8], rng: &mut u64) -> Vec<u8> {
    let mut v: Value = serde_json::from_slice(bytes).unwrap();
    let mut all = Vec::new();
    paths(&v, &mut Vec::new(), &mut all);
    let path = &all[1 + (splitmix(rng) % (all.len() as u64 - 1)) as usize];
    let hostile = [
        Value::from(0),
        Value::from(-1),
        Value::from(u64::MAX),
        Value::from(1e308),
        Value::from(""),
        Value::Null,
        Value::Array(Vec::new()),
    ];
    let choice = splitmix(rng) % (hostile.len() as u64 + 1);
    if choice == hostile.len() as u64 {
        // Remove the key (or array element).
        let (last, parent) = path.split_last().unwrap();
        match at_path(&mut v, parent) {
            Value::Object(o) => {
                o.remove(last);
            }
            Value::Array(a) => {
                a.remove(last.parse::<usize>().unwrap());
            }
            _ => unreachable!(),
        }
    } else {
        *at_path(&mut v, path) = hostile[choice as usize].clone();
    }
    serde_json::to_vec(&v).unwrap()
}

#[test]
fn the_report_corpus_and_its_mutations_read_or_fail_cleanly() {
    let files = fuzz_corpus("report_reader");
    assert_eq!(
        files.len(),
        3,
        "{:?}",
        files.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    let mut rng = 11;
    let mut read = 0;
    for (name, bytes) in &files {
        // The corpus must be of the current format, or it seeds nothing deep: rebuild it with
        // fuzz/regenerate_report_corpus.py after a format change.
        assert!(exercise_report(bytes).is_some(), "{name} no longer reads");
        for _ in 0..300 {
            read += usize::from(exercise_report(&mutate_bytes(bytes, &mut rng)).is_some());
            read += usize::from(exercise_report(&mutate_value(bytes, &mut rng)).is_some());
        }
    }
    // Value mutations that keep a report (a count changed, a representative removed) must occur,
    // or the replay no longer reaches past the parser.
    assert!(read > 100, "{read} of 1800 mutated reports read");
}

#[test]
fn the_merge_corpus_and_its_mutations_merge_or_fail_cleanly() {
    let files = fuzz_corpus("merge_reports");
    assert_eq!(
        files.len(),
        3,
        "{:?}",
        files.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    let mut rng = 13;
    let mut merged = 0;
    for (name, bytes) in &files {
        assert_eq!(exercise_merge(bytes), !name.contains("twice"), "{name}");
        let parts: Vec<&[u8]> = split(bytes).collect();
        assert!(parts.len() >= 2, "{name} holds several reports");
        for _ in 0..150 {
            // One shard mutated, the others kept: the merge's own checks, not the parser, decide.
            let k = (splitmix(&mut rng) % parts.len() as u64) as usize;
            let mutated = if splitmix(&mut rng).is_multiple_of(4) {
                mutate_bytes(parts[k], &mut rng)
            } else {
                mutate_value(parts[k], &mut rng)
            };
            let mut joined = Vec::new();
            for (i, p) in parts.iter().enumerate() {
                if i > 0 {
                    joined.extend_from_slice(SEPARATOR);
                }
                joined.extend_from_slice(if i == k { &mutated } else { p });
            }
            merged += usize::from(exercise_merge(&joined));
        }
    }
    // Mutations the merge accepts (a count or a representative changed) must occur, or the
    // replay no longer reaches past the merge's checks.
    assert!(merged > 30, "{merged} of 450 mutated merges merged");
}
