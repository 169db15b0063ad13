//! The `.cmap` file (docs/design.md §8): exact round trips, and a clear error — never a panic or a
//! partial map — for a wrong magic, a future version, a corrupted byte, truncation, trailing
//! bytes, and a body whose checksum is right but whose contents are not; and the `cmap_loader`
//! fuzz target's corpus, with thousands of truncations and bit flips of it, loaded and queried
//! without a panic (what the fuzzer checks, on stable and in every test run).

mod common;

use common::{fuzz_corpus, splitmix};
use comply::map::{
    ComplianceMap, FORMAT_VERSION, MAGIC, MapBody, MapProblem, decode, encode, read_map, write_map,
};
use std::sync::OnceLock;

fn map() -> &'static ComplianceMap {
    static MAP: OnceLock<ComplianceMap> = OnceLock::new();
    MAP.get_or_init(|| common::build(&common::shipped("block_tracking"), 5_000).1)
}

/// Replaces the checksum so that a deliberate change gets past it.
fn reseal(bytes: &mut [u8]) {
    let end = bytes.len() - 4;
    let crc = crc32fast::hash(&bytes[..end]);
    bytes[end..].copy_from_slice(&crc.to_le_bytes());
}

#[test]
fn a_map_round_trips_exactly_through_bytes_and_files() {
    let body = map().body();
    let bytes = encode(body);
    assert_eq!(bytes[..4], MAGIC);
    assert_eq!(
        u32::from_le_bytes(bytes[4..8].try_into().unwrap()),
        FORMAT_VERSION
    );
    let back = decode(&bytes).unwrap();
    assert_eq!(&back, body, "every field, every float bit");
    assert_eq!(encode(&back), bytes);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.cmap");
    write_map(&path, map()).unwrap();
    let read = read_map(&path).unwrap();
    assert_eq!(read.body(), body);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary left"
    );
    for p in body.points.iter().step_by(7) {
        let w = nalgebra::Vector6::from(*p);
        assert_eq!(read.query_scaled(&w), map().query_scaled(&w));
    }
}

#[test]
fn a_corrupted_byte_anywhere_after_the_header_is_a_checksum_error() {
    let bytes = encode(map().body());
    for at in [
        16,
        17,
        bytes.len() / 3,
        bytes.len() / 2,
        bytes.len() - 5,
        bytes.len() - 1,
    ] {
        let mut bad = bytes.clone();
        bad[at] ^= 0x5a;
        assert!(
            matches!(decode(&bad), Err(MapProblem::Checksum { .. })),
            "byte {at}: {:?}",
            decode(&bad).err()
        );
    }
}

#[test]
fn truncated_files_and_trailing_bytes_are_named_as_such() {
    let bytes = encode(map().body());
    for len in [2, 4, 10, 16, 17, bytes.len() / 2, bytes.len() - 1] {
        let e = decode(&bytes[..len]).unwrap_err();
        assert!(
            matches!(e, MapProblem::Truncated { .. }),
            "{len} bytes: {e:?}"
        );
        assert!(e.to_string().contains("truncated"));
    }
    let mut longer = bytes.clone();
    longer.extend_from_slice(b"xx");
    assert_eq!(decode(&longer), Err(MapProblem::TrailingBytes { extra: 2 }));
}

#[test]
fn another_magic_or_a_future_version_is_refused_before_anything_is_read() {
    let bytes = encode(map().body());
    let mut other = bytes.clone();
    other[..4].copy_from_slice(b"PNG\0");
    assert_eq!(decode(&other), Err(MapProblem::NotAMap));
    assert_eq!(decode(b""), Err(MapProblem::NotAMap));
    assert_eq!(decode(b"{\"format\": 1}"), Err(MapProblem::NotAMap));

    let mut future = bytes.clone();
    future[4..8].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    reseal(&mut future);
    let e = decode(&future).unwrap_err();
    assert_eq!(
        e,
        MapProblem::FutureVersion {
            found: FORMAT_VERSION + 1,
            supported: FORMAT_VERSION
        }
    );
    assert!(e.to_string().contains("newer"), "{e}");
    let mut zero = bytes;
    zero[4..8].copy_from_slice(&0u32.to_le_bytes());
    assert!(matches!(
        decode(&zero),
        Err(MapProblem::UnknownVersion { .. })
    ));
}

#[test]
fn a_sealed_but_inconsistent_body_is_malformed_not_a_panic() {
    // Indices that point nowhere, written by a buggy or hostile writer with a good checksum.
    let mut body: MapBody = map().body().clone();
    body.cell_points[0] = u32::MAX;
    let e = decode(&encode(&body)).unwrap_err();
    assert!(matches!(e, MapProblem::Malformed(_)), "{e:?}");
    let mut body: MapBody = map().body().clone();
    body.cells[0].len = u32::MAX;
    assert!(matches!(
        decode(&encode(&body)),
        Err(MapProblem::Malformed(_))
    ));
    // Garbage of the right length with a good checksum.
    let mut bytes = encode(map().body());
    for b in &mut bytes[16..40] {
        *b = 0xff;
    }
    reseal(&mut bytes);
    assert!(matches!(decode(&bytes), Err(MapProblem::Malformed(_))));
}

/// What the fuzz target does with one input: decode, and when that works, index and query.
fn load_and_query(bytes: &[u8]) -> bool {
    let Ok(body) = decode(bytes) else {
        return false;
    };
    let probes: Vec<nalgebra::Vector6<f64>> = body
        .points
        .iter()
        .take(8)
        .map(|p| nalgebra::Vector6::from(*p))
        .chain([
            nalgebra::Vector6::zeros(),
            nalgebra::Vector6::repeat(1e300),
            nalgebra::Vector6::repeat(f64::NAN),
        ])
        .collect();
    let map = ComplianceMap::new(body);
    for q in &probes {
        if let Some(hit) = map.query_scaled(q) {
            assert!(hit.state.index() < map.body().states.len());
        }
    }
    true
}

#[test]
fn the_fuzz_corpus_and_its_mutations_load_or_fail_cleanly() {
    let files = fuzz_corpus("cmap_loader");
    let valid: Vec<&(String, Vec<u8>)> = files
        .iter()
        .filter(|(name, _)| name.starts_with("cube_on_plane"))
        .collect();
    assert_eq!(
        valid.len(),
        2,
        "the corpus holds its two valid maps: {:?}",
        files.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (name, bytes) in &files {
        let loads = load_and_query(bytes);
        // The valid maps must still be of the current format, or the corpus seeds nothing deep:
        // rebuild them with fuzz/regenerate_cmap_corpus.py after a format change.
        assert!(
            loads || !name.starts_with("cube_on_plane"),
            "{name} no longer loads"
        );
        assert!(!loads || !name.contains("truncated"), "{name} loads");
    }
    let mut rng = 7;
    for (name, bytes) in valid {
        for _ in 0..1500 {
            let mut m = bytes.clone();
            match splitmix(&mut rng) % 3 {
                0 => m.truncate((splitmix(&mut rng) % bytes.len() as u64) as usize),
                1 => {
                    for _ in 0..1 + splitmix(&mut rng) % 4 {
                        let at = (splitmix(&mut rng) % m.len() as u64) as usize;
                        m[at] ^= 1 << (splitmix(&mut rng) % 8);
                    }
                }
                _ => {
                    // Past the checksum: flip body bytes, then seal again.
                    let at = 16 + (splitmix(&mut rng) % (m.len() as u64 - 20)) as usize;
                    m[at] = splitmix(&mut rng) as u8;
                    reseal(&mut m);
                }
            }
            let _ = load_and_query(&m);
        }
        assert!(load_and_query(bytes), "{name} still loads");
    }
}
