//! Any bytes as a `.cmap` file: `comply::map::decode` returns a checked map body or a
//! `MapProblem`, never panics, and a body it accepts can be indexed and queried without a panic.
//! Most mutations break the CRC-32, so each input is also tried sealed anew — its length field and
//! checksum fixed up — which lets the fuzzer reach the postcard body and the index checks.
#![no_main]

use comply::map::{ComplianceMap, decode, encode};
use comply::math::Wrench;
use libfuzzer_sys::fuzz_target;

/// Header (magic, version, body length) and trailer (CRC-32) around the body (bytes).
const HEADER: usize = 16;
const TRAILER: usize = 4;

fn exercise(bytes: &[u8]) {
    let body = match decode(bytes) {
        Ok(body) => body,
        Err(problem) => {
            let _ = problem.to_string();
            return;
        }
    };
    assert!(
        decode(&encode(&body)).is_ok(),
        "a body that decodes encodes into a file that decodes"
    );
    let probes: Vec<Wrench> = body
        .points
        .iter()
        .take(16)
        .map(|p| Wrench::from(*p))
        .chain([
            Wrench::zeros(),
            Wrench::repeat(1e300),
            Wrench::repeat(-1e300),
            Wrench::repeat(f64::NAN),
        ])
        .collect();
    let map = ComplianceMap::new(body);
    let _ = (map.entries(), map.ambiguous_entries());
    for q in &probes {
        if let Some(hit) = map.query_scaled(q) {
            assert!(hit.state.index() < map.body().states.len());
        }
        let _ = map.query(q);
    }
}

fuzz_target!(|data: &[u8]| {
    exercise(data);
    if data.len() >= HEADER + TRAILER {
        let mut sealed = data.to_vec();
        let body = (data.len() - HEADER - TRAILER) as u64;
        sealed[8..16].copy_from_slice(&body.to_le_bytes());
        let end = sealed.len() - TRAILER;
        let crc = crc32fast::hash(&sealed[..end]);
        sealed[end..].copy_from_slice(&crc.to_le_bytes());
        exercise(&sealed);
    }
});
