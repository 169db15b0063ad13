//! The WGSL sources, one file per stage, composed per pipeline by plain concatenation after a
//! prelude of constants generated from Rust ([`prelude`]): every number that the shaders share
//! with Rust is written once, in Rust, and the shader files use it by name.

use super::each;
use super::layout::BOX_EDGES;
use super::sampler::{RNG_CHECK_WORDS, WORKGROUP};
use super::table;
use crate::contact::{
    ContactId, ContactKind, ELEMENT_BITS, MAX_CONTACTS, MEMBER_FRACTION, PARALLEL_EDGES,
};
use crate::random;
use std::fmt::Write;

/// shaders/rng.wgsl: the counter-based generator (`pcg4d`, `words`, `unit`, `unit_open`), twin
/// of src/random.rs.
pub const RNG: &str = include_str!("../../shaders/rng.wgsl");
/// shaders/draw.wgsl: a sample's start pose and direction, twin of src/sample/draw.rs.
pub const DRAW: &str = include_str!("../../shaders/draw.wgsl");
/// shaders/scene.wgsl: `Params`, the geometry structs and bindings, and the moving part's
/// features.
pub const SCENE: &str = include_str!("../../shaders/scene.wgsl");
/// shaders/sweep.wgsl: the sweep to the first touch by separating axes.
pub const SWEEP: &str = include_str!("../../shaders/sweep.wgsl");
/// shaders/classify.wgsl: the touch pose's principal contacts and `sample_outcome`, twin of
/// src/contact/classify.rs.
pub const CLASSIFY: &str = include_str!("../../shaders/classify.wgsl");
/// shaders/aggregate.wgsl: the entry point that counts states in the hash table.
pub const AGGREGATE: &str = include_str!("../../shaders/aggregate.wgsl");
/// shaders/each.wgsl: the entry point that writes every sample's outcome.
pub const EACH: &str = include_str!("../../shaders/each.wgsl");
/// shaders/rng_check.wgsl: the entry point that writes the generator's raw words.
pub const RNG_CHECK: &str = include_str!("../../shaders/rng_check.wgsl");

/// The name of the pipeline-overridable constant (`override MOVING_BOX: bool` in
/// shaders/scene.wgsl) that tells the shaders the moving part is a box in closed form.
pub const MOVING_BOX: &str = "MOVING_BOX";

/// Bindings of group 0 in the sampling pipelines (shaders/scene.wgsl, aggregate.wgsl, each.wgsl).
pub mod binding {
    /// The uniform `params` ([`GpuParams`](crate::gpu::GpuParams)).
    pub const PARAMS: u32 = 0;
    /// `points`, [`GpuScene::points`](crate::gpu::GpuScene::points).
    pub const POINTS: u32 = 1;
    /// `faces`, [`GpuScene::faces`](crate::gpu::GpuScene::faces).
    pub const FACES: u32 = 2;
    /// `edges`, [`GpuScene::edges`](crate::gpu::GpuScene::edges).
    pub const EDGES: u32 = 3;
    /// `pieces`, [`GpuScene::pieces`](crate::gpu::GpuScene::pieces).
    pub const PIECES: u32 = 4;
    /// The state table or the per-sample outcomes.
    pub const OUTPUT: u32 = 5;
    /// `lifts`, [`GpuScene::lifts`](crate::gpu::GpuScene::lifts).
    pub const LIFTS: u32 = 6;
    /// shaders/rng_check.wgsl's uniform and output.
    ///
    /// The uniform `rng` ([`RngParams`](crate::gpu::RngParams)).
    pub const RNG_PARAMS: u32 = 0;
    /// The output `out`: `RNG_CHECK_VEC4S` `vec4<u32>` per sample.
    pub const RNG_OUTPUT: u32 = 1;
}

/// The `pcg4d` constants as shaders/rng.wgsl uses them. `random::pcg4d` writes them inline;
/// tests/gpu_shaders.rs checks that a `pcg4d` built from these equals it, word for word.
pub mod pcg4d {
    /// The LCG step `v · MULTIPLIER + INCREMENT` applied to each word first.
    pub const MULTIPLIER: u32 = 1_664_525;
    /// The LCG step's increment (see [`MULTIPLIER`]).
    pub const INCREMENT: u32 = 1_013_904_223;
    /// The xor-shift between the two mixing rounds.
    pub const SHIFT: u32 = 16;
    /// `unit(x)` keeps the top `32 − UNIT_SHIFT` bits: exact in f32.
    pub const UNIT_SHIFT: u32 = 8;
    /// `unit(x) = (x >> UNIT_SHIFT) · UNIT_SCALE`, `2⁻²⁴`.
    pub const UNIT_SCALE: f64 = 1.0 / (1u64 << (32 - UNIT_SHIFT)) as f64;
}

/// A WGSL constant's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// Written as a `u32` literal: `const NAME: u32 = 5u;`.
    U32(u32),
    /// Written as the f64 literal; WGSL rounds it to f32 as `as f32` does.
    F32(f64),
    /// Written `const NAME = vec2<u32>(…);` in hexadecimal.
    Vec2U32([u32; 2]),
}

/// The bit position of the one field set in `id`.
fn shift(id: ContactId) -> u32 {
    debug_assert_eq!(id.0.count_ones(), 1);
    id.0.trailing_zeros()
}

/// `BOX_EDGES` as WGSL packs them: `a` and `b` as 4-bit fields, edges 0–7 in the first word of
/// each `vec2`, 8–11 in the second.
fn box_edge_words() -> [[u32; 2]; 2] {
    let mut words = [[0u32; 2]; 2];
    for (e, pair) in BOX_EDGES.iter().enumerate() {
        for (side, &v) in pair.iter().enumerate() {
            words[side][e / 8] |= v << (4 * (e % 8));
        }
    }
    words
}

/// Every constant of the prelude by WGSL name, which is the Rust name (or its module path
/// joined by `_`).
pub fn constants() -> Vec<(&'static str, Value)> {
    use Value::*;
    let kind = |k: ContactKind| U32(k as u32);
    let [box_a, box_b] = box_edge_words();
    let n = |x: usize| U32(x as u32);
    vec![
        // Workgroup size of every compute entry point (src/gpu/sampler.rs).
        ("WORKGROUP", U32(WORKGROUP)),
        ("BINDING_PARAMS", U32(binding::PARAMS)),
        ("BINDING_POINTS", U32(binding::POINTS)),
        ("BINDING_FACES", U32(binding::FACES)),
        ("BINDING_EDGES", U32(binding::EDGES)),
        ("BINDING_PIECES", U32(binding::PIECES)),
        ("BINDING_OUTPUT", U32(binding::OUTPUT)),
        ("BINDING_LIFTS", U32(binding::LIFTS)),
        ("NO_LIFT", U32(super::layout::NO_LIFT)),
        ("HIDDEN_FACE", U32(super::layout::HIDDEN_FACE)),
        ("BINDING_RNG_PARAMS", U32(binding::RNG_PARAMS)),
        ("BINDING_RNG_OUTPUT", U32(binding::RNG_OUTPUT)),
        // The generator (src/random.rs) and its draw numbers.
        ("PCG4D_MULTIPLIER", U32(pcg4d::MULTIPLIER)),
        ("PCG4D_INCREMENT", U32(pcg4d::INCREMENT)),
        ("PCG4D_SHIFT", U32(pcg4d::SHIFT)),
        ("UNIT_SHIFT", U32(pcg4d::UNIT_SHIFT)),
        ("UNIT_SCALE", F32(pcg4d::UNIT_SCALE)),
        ("RNG_CHECK_VEC4S", n(RNG_CHECK_WORDS / 4)),
        ("DRAW_POSITION", U32(random::draw::POSITION)),
        ("DRAW_ORIENTATION", U32(random::draw::ORIENTATION)),
        ("DRAW_DIRECTION", U32(random::draw::DIRECTION)),
        ("TAU", F32(std::f64::consts::TAU)),
        // A box moving part's edges (src/gpu/layout.rs).
        ("BOX_EDGE_A", Vec2U32(box_a)),
        ("BOX_EDGE_B", Vec2U32(box_b)),
        // Classification (src/contact) and the contact id's fields (src/contact/id.rs).
        ("MAX_CONTACTS", n(MAX_CONTACTS)),
        ("PARALLEL_EDGES", F32(PARALLEL_EDGES)),
        ("MEMBER_FRACTION", F32(MEMBER_FRACTION)),
        ("ELEMENT_EDGE", U32(1 << ELEMENT_BITS)),
        ("ELEMENT_FACE", U32(2 << ELEMENT_BITS)),
        (
            "KIND_FIXED_FACE_MOVING_VERTEX",
            kind(ContactKind::FixedFaceMovingVertex),
        ),
        (
            "KIND_MOVING_FACE_FIXED_VERTEX",
            kind(ContactKind::MovingFaceFixedVertex),
        ),
        ("KIND_EDGE_EDGE", kind(ContactKind::EdgeEdge)),
        ("KIND_LIFTED", kind(ContactKind::Lifted)),
        (
            "ID_KIND_SHIFT",
            U32(shift(ContactId::new(
                ContactKind::MovingFaceFixedVertex,
                0,
                0,
                0,
            ))),
        ),
        ("ID_PIECE_SHIFT", U32(shift(id_with(1, 0, 0)))),
        ("ID_FIXED_SHIFT", U32(shift(id_with(0, 1, 0)))),
        ("ID_MOVING_SHIFT", U32(shift(id_with(0, 0, 1)))),
        // A sample's outcome and the per-sample output (src/gpu/each.rs).
        ("OUTCOME_STATE", U32(each::OUTCOME_STATE)),
        ("OUTCOME_MISSED", U32(each::OUTCOME_MISSED)),
        ("OUTCOME_START_OVERLAP", U32(each::OUTCOME_START_OVERLAP)),
        ("OUTCOME_OVERFLOW", U32(each::OUTCOME_OVERFLOW)),
        ("EACH_OUTCOME", n(each::EACH_OUTCOME)),
        ("EACH_COUNT", n(each::EACH_COUNT)),
        ("EACH_S", n(each::EACH_S)),
        ("EACH_IDS", n(each::EACH_IDS)),
        ("EACH_WORDS", n(each::EACH_WORDS)),
        // The state table and its hash (src/gpu/table.rs).
        ("HEADER_WORDS", n(table::HEADER_WORDS)),
        ("HEADER_MISSED", n(table::HEADER_MISSED)),
        ("HEADER_START_OVERLAP", n(table::HEADER_START_OVERLAP)),
        ("HEADER_OVERFLOW", n(table::HEADER_OVERFLOW)),
        ("HEADER_TABLE_FULL", n(table::HEADER_TABLE_FULL)),
        ("SLOT_H1", n(table::SLOT_H1)),
        ("SLOT_H2", n(table::SLOT_H2)),
        ("SLOT_COUNT", n(table::SLOT_COUNT)),
        ("SLOT_LENGTH", n(table::SLOT_LENGTH)),
        ("SLOT_IDS", n(table::SLOT_IDS)),
        ("SLOT_WORDS", n(table::SLOT_WORDS)),
        ("HASH_MIX_MUL_1", U32(table::hash::MIX_MUL_1)),
        ("HASH_MIX_SHIFT_1", U32(table::hash::MIX_SHIFT_1)),
        ("HASH_MIX_MUL_2", U32(table::hash::MIX_MUL_2)),
        ("HASH_MIX_SHIFT_2", U32(table::hash::MIX_SHIFT_2)),
        ("HASH_SEED_1", U32(table::hash::SEED_1)),
        ("HASH_SEED_2", U32(table::hash::SEED_2)),
        ("HASH_SALT_2", U32(table::hash::SALT_2)),
    ]
}

/// A fixed-face/moving-vertex id with these fields.
fn id_with(piece: usize, fixed: usize, moving: usize) -> ContactId {
    ContactId::new(ContactKind::FixedFaceMovingVertex, piece, fixed, moving)
}

/// The f64 `x` as a WGSL float literal that parses back to `x` exactly.
fn float_literal(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e']) { s } else { s + ".0" }
}

/// `const NAME: type = value;` for every constant of [`constants`]: the first part of every
/// pipeline's source. The shader files declare none of these themselves.
pub fn prelude() -> String {
    let mut s = String::from(
        "// Generated from Rust by `comply::gpu::shaders::prelude` (src/gpu/shaders.rs).\n",
    );
    for (name, value) in constants() {
        let _ = match value {
            Value::U32(v) => writeln!(s, "const {name}: u32 = {v}u;"),
            Value::F32(v) => writeln!(s, "const {name}: f32 = {};", float_literal(v)),
            Value::Vec2U32([a, b]) => {
                writeln!(s, "const {name} = vec2<u32>({a:#010x}u, {b:#010x}u);")
            }
        };
    }
    s.push('\n');
    s
}

/// Sampling with aggregation into the state table.
pub fn aggregate_source() -> String {
    [&prelude(), RNG, DRAW, SCENE, SWEEP, CLASSIFY, AGGREGATE].concat()
}

/// Sampling with one outcome per sample (checks).
pub fn each_source() -> String {
    [&prelude(), RNG, DRAW, SCENE, SWEEP, CLASSIFY, EACH].concat()
}

/// The generator's raw words (checks).
pub fn rng_check_source() -> String {
    [&prelude(), RNG, RNG_CHECK].concat()
}

/// Every pipeline's source by name: what the naga test validates.
pub fn all() -> [(&'static str, String); 3] {
    [
        ("aggregate", aggregate_source()),
        ("each", each_source()),
        ("rng_check", rng_check_source()),
    ]
}

/// Every shader file by name, without the prelude.
pub fn files() -> [(&'static str, &'static str); 8] {
    [
        ("rng.wgsl", RNG),
        ("draw.wgsl", DRAW),
        ("scene.wgsl", SCENE),
        ("sweep.wgsl", SWEEP),
        ("classify.wgsl", CLASSIFY),
        ("aggregate.wgsl", AGGREGATE),
        ("each.wgsl", EACH),
        ("rng_check.wgsl", RNG_CHECK),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_id_shifts_pack_every_field_as_contact_id_new_does() {
        let c = constants();
        let get = |name: &str| match c.iter().find(|(n, _)| *n == name).unwrap().1 {
            Value::U32(v) => v,
            other => panic!("{other:?}"),
        };
        for kind in [
            ContactKind::FixedFaceMovingVertex,
            ContactKind::MovingFaceFixedVertex,
            ContactKind::EdgeEdge,
        ] {
            // The largest fields (63 pieces, 4 095 features) and a few others: no field spills
            // into its neighbour.
            for (p, f, m) in [(63, 4095, 4095), (0, 4095, 0), (63, 0, 1), (5, 17, 4094)] {
                let packed = (kind as u32) << get("ID_KIND_SHIFT")
                    | (p as u32) << get("ID_PIECE_SHIFT")
                    | (f as u32) << get("ID_FIXED_SHIFT")
                    | (m as u32) << get("ID_MOVING_SHIFT");
                let id = ContactId::new(kind, p, f, m);
                assert_eq!(packed, id.0);
                assert_eq!((id.kind(), id.piece()), (kind, p), "{kind:?} {p} {f} {m}");
            }
        }
    }

    #[test]
    fn float_literals_round_trip() {
        for x in [std::f64::consts::TAU, 1e-3, 2.0, pcg4d::UNIT_SCALE] {
            let s = float_literal(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.contains(['.', 'e']), "{s}");
        }
    }
}
