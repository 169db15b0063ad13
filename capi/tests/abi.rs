//! The C ABI called as C calls it: its answers are the library's, a bad path or a damaged file is
//! an error status with a sentence, bad arguments are refused, and many threads querying one map
//! at once get the answers one thread gets.

mod common;

use comply::Map;
use comply_c::*;
use std::ffi::{CStr, c_char};

/// Opens `path` through the ABI: the map, or the message written into the error buffer.
fn open(path: &CStr) -> Result<*mut ComplyMap, String> {
    let mut err = [0 as c_char; 512];
    let map = unsafe { comply_map_open(path.as_ptr(), err.as_mut_ptr(), err.len()) };
    if map.is_null() {
        let text = unsafe { CStr::from_ptr(err.as_ptr()) };
        return Err(text.to_str().expect("a UTF-8 message").to_string());
    }
    Ok(map)
}

fn query(map: *const ComplyMap, w: &[f64; 6]) -> (ComplyStatus, ComplyHit) {
    let mut hit = std::mem::MaybeUninit::<ComplyHit>::zeroed();
    let status = unsafe { comply_map_query(map, w.as_ptr(), hit.as_mut_ptr()) };
    (status, unsafe { hit.assume_init() })
}

/// The hit the library gives, as the ABI must write it.
fn expected(map: &Map, w: &[f64; 6]) -> (ComplyStatus, Option<comply::Hit>) {
    let hit = map.query(w);
    let status = if hit.is_some() {
        ComplyStatus::ComplyOk
    } else {
        ComplyStatus::ComplyNoEntry
    };
    (status, hit)
}

fn assert_same(map: &Map, w: &[f64; 6], status: ComplyStatus, got: &ComplyHit) {
    let (want_status, want) = expected(map, w);
    assert_eq!(status, want_status, "{w:?}");
    let Some(h) = want else {
        assert!(!got.found, "{w:?}");
        return;
    };
    assert!(got.found);
    assert_eq!(got.state, h.state.0);
    assert_eq!(got.has_twist, h.twist.is_some());
    assert_eq!(got.twist, h.twist.map_or([0.0; 6], Into::into));
    assert_eq!(got.distance, h.distance);
    assert_eq!(got.signature, <[f64; 6]>::from(h.signature));
    assert_eq!(
        (got.inside, got.cone, got.ambiguous),
        (h.inside, h.cone, h.ambiguous)
    );
    let command = &map.state(h.state).command;
    assert_eq!(got.next, command.next().map_or(u32::MAX, |n| n.0));
    let kind = match got.command {
        ComplyCommand::ComplyTransition => "transition",
        ComplyCommand::ComplyTrack => "track",
        ComplyCommand::ComplyHold => "hold",
        ComplyCommand::ComplyUnrecoverable => "unrecoverable",
        ComplyCommand::ComplyRollout => "rollout",
    };
    assert_eq!(kind, command.kind());
    let c = h.candidates.as_slice();
    assert_eq!(got.candidate_count as usize, c.len());
    for (k, c) in c.iter().enumerate() {
        assert_eq!(
            (got.candidate_states[k], got.candidate_weights[k]),
            (c.state.0, c.weight)
        );
    }
}

#[test]
fn answers_are_the_librarys_inside_outside_and_beyond_every_region() {
    let (_dir, path, map) = common::built_map("block_tracking", 20_000);
    let cmap = open(&common::c_path(&path)).expect("the map opens");
    let wrenches = common::wrenches(&map, 20_000);
    let (mut inside, mut outside, mut none) = (0, 0, 0);
    for w in &wrenches {
        let (status, hit) = query(cmap, w);
        assert_same(&map, w, status, &hit);
        match (status, hit.inside) {
            (ComplyStatus::ComplyOk, true) => inside += 1,
            (ComplyStatus::ComplyOk, false) => outside += 1,
            _ => none += 1,
        }
    }
    assert!(
        inside > 0 && outside > 0 && none > 0,
        "the wrenches exercise every answer: {inside} inside, {outside} outside, {none} none"
    );
    // The points read through the ABI are the map's own.
    let n = unsafe { comply_map_points(cmap) };
    assert_eq!(n, map.body().points.len());
    let (mut w, mut state) = ([0.0; 6], u32::MAX);
    assert_eq!(
        unsafe { comply_map_point(cmap, n - 1, w.as_mut_ptr(), &mut state) },
        ComplyStatus::ComplyOk
    );
    assert_eq!(state, map.body().point_states[n - 1].0);
    let (status, hit) = query(cmap, &w);
    assert_eq!(
        (status, hit.inside, hit.distance < 1e-9),
        (ComplyStatus::ComplyOk, true, true)
    );
    assert_eq!(
        unsafe { comply_map_point(cmap, n, w.as_mut_ptr(), &mut state) },
        ComplyStatus::ComplyNullArgument
    );
    unsafe { comply_map_close(cmap) };
}

#[test]
fn a_wrong_path_or_a_damaged_map_is_an_error_with_the_sentence_naming_the_file() {
    let (dir, path, _map) = common::built_map("block_tracking", 5_000);
    let missing = dir.path().join("no-such.cmap");
    let e = open(&common::c_path(&missing)).unwrap_err();
    assert!(e.contains("no-such.cmap"), "{e}");

    let bytes = std::fs::read(&path).unwrap();
    let damaged = dir.path().join("damaged.cmap");
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x40;
    std::fs::write(&damaged, &flipped).unwrap();
    let e = open(&common::c_path(&damaged)).unwrap_err();
    assert!(e.contains("damaged.cmap"), "{e}");
    let cut = dir.path().join("cut.cmap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let e = open(&common::c_path(&cut)).unwrap_err();
    assert!(e.contains("cut.cmap"), "{e}");
    let text = dir.path().join("text.cmap");
    std::fs::write(&text, "not a map at all\n").unwrap();
    assert!(open(&common::c_path(&text)).is_err());

    // A short buffer takes as much of the sentence as fits, NUL-terminated; none is fine too.
    let mut small = [0x55 as c_char; 8];
    let p = common::c_path(&missing);
    let map = unsafe { comply_map_open(p.as_ptr(), small.as_mut_ptr(), small.len()) };
    assert!(map.is_null());
    let got = unsafe { CStr::from_ptr(small.as_ptr()) };
    assert_eq!(got.to_bytes().len(), 7);
    assert!(e.len() > 7);
    assert!(unsafe { comply_map_open(p.as_ptr(), std::ptr::null_mut(), 0) }.is_null());
    assert!(open(c"").is_err());
    let mut err = [0 as c_char; 64];
    assert!(unsafe { comply_map_open(std::ptr::null(), err.as_mut_ptr(), 64) }.is_null());
    assert!(
        unsafe { CStr::from_ptr(err.as_ptr()) }
            .to_bytes()
            .starts_with(b"comply_map_open")
    );
}

#[test]
fn null_arguments_and_non_finite_wrenches_are_refused() {
    let (_dir, path, _map) = common::built_map("block_tracking", 5_000);
    let cmap = open(&common::c_path(&path)).unwrap();
    let w = [0.0, 0.0, 9.32, 0.0, 0.126, 0.0];
    let mut hit = std::mem::MaybeUninit::<ComplyHit>::zeroed();
    let null_map = unsafe { comply_map_query(std::ptr::null(), w.as_ptr(), hit.as_mut_ptr()) };
    assert_eq!(null_map, ComplyStatus::ComplyNullArgument);
    let null_w = unsafe { comply_map_query(cmap, std::ptr::null(), hit.as_mut_ptr()) };
    assert_eq!(null_w, ComplyStatus::ComplyNullArgument);
    let null_out = unsafe { comply_map_query(cmap, w.as_ptr(), std::ptr::null_mut()) };
    assert_eq!(null_out, ComplyStatus::ComplyNullArgument);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut v = w;
        v[4] = bad;
        let (status, hit) = query(cmap, &v);
        assert_eq!((status, hit.found), (ComplyStatus::ComplyNotFinite, false));
    }
    let (status, hit) = query(cmap, &w);
    assert_eq!(
        (status, hit.state),
        (ComplyStatus::ComplyOk, 3),
        "the README's line contact (state 3 since states are principal contacts)"
    );
    assert_eq!(unsafe { comply_map_points(std::ptr::null()) }, 0);
    unsafe { comply_map_close(cmap) };
    unsafe { comply_map_close(std::ptr::null_mut()) };
    let version = unsafe { CStr::from_ptr(comply_version()) };
    assert_eq!(version.to_str().unwrap(), comply::VERSION);
}

#[test]
fn many_threads_querying_one_map_at_once_get_one_threads_answers() {
    let (_dir, path, map) = common::built_map("block_tracking", 20_000);
    let cmap = open(&common::c_path(&path)).unwrap();
    let wrenches = common::wrenches(&map, 20_000);
    let alone: Vec<(ComplyStatus, ComplyHit)> = wrenches.iter().map(|w| query(cmap, w)).collect();
    /// The map pointer, shared read-only across threads as a C program would share it.
    #[derive(Clone, Copy)]
    struct Shared(*const ComplyMap);
    unsafe impl Send for Shared {}
    let shared = Shared(cmap);
    let barrier = std::sync::Barrier::new(8);
    std::thread::scope(|s| {
        for t in 0..8 {
            let (wrenches, alone, barrier) = (&wrenches, &alone, &barrier);
            s.spawn(move || {
                let shared = shared;
                barrier.wait();
                for round in 0..3 {
                    // Each thread walks the wrenches from its own offset, so that different
                    // threads are in different cells at the same time.
                    for k in 0..wrenches.len() {
                        let i = (k + t * 2503 + round * 101) % wrenches.len();
                        let got = query(shared.0, &wrenches[i]);
                        assert_eq!(got, alone[i], "thread {t}, wrench {i}");
                    }
                }
            });
        }
    });
    unsafe { comply_map_close(cmap) };
}
