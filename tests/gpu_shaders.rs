//! Every shader parses and validates with naga, and every buffer struct shared with WGSL has the
//! same size and field offsets in Rust as naga's layouter gives. No GPU needed.

use comply::gpu::{GpuEdge, GpuFace, GpuParams, GpuPiece, GpuPoly, RngParams, shaders};
use std::mem::{offset_of, size_of};
use wgpu::naga;

fn parse(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    module
}

#[test]
fn every_shader_parses_and_validates() {
    for (name, source) in shaders::all() {
        parse(name, &source);
    }
}

/// The size and member offsets naga gives struct `name`.
fn wgsl_layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

macro_rules! check_layout {
    ($module:expr, $wgsl:literal, $rust:ty, [$($field:ident),* $(,)?]) => {{
        let (size, members) = wgsl_layout($module, $wgsl);
        assert_eq!(size as usize, size_of::<$rust>(), "size of {}", $wgsl);
        let rust: Vec<(String, u32)> = vec![$((stringify!($field).to_string(), offset_of!($rust, $field) as u32)),*];
        assert_eq!(members, rust, "member offsets of {}", $wgsl);
    }};
}

#[test]
fn buffer_structs_match_naga_layouts() {
    let m = parse("aggregate", &shaders::aggregate_source());
    check_layout!(
        &m,
        "Poly",
        GpuPoly,
        [
            vertex_start,
            vertex_count,
            edge_start,
            edge_count,
            face_start,
            face_count,
            dir_start,
            dir_count
        ]
    );
    check_layout!(
        &m,
        "Params",
        GpuParams,
        [
            nominal_position,
            nominal_rotation,
            direction,
            uncertainty,
            moving_center,
            moving_half,
            seed,
            base_lo,
            base_hi,
            count,
            delta,
            piece_count,
            capacity,
            keep,
            row,
            _pad0,
            _pad1,
            _pad2,
            moving
        ]
    );
    check_layout!(
        &m,
        "Face",
        GpuFace,
        [plane, side_start, side_count, support, _pad0]
    );
    check_layout!(&m, "Edge", GpuEdge, [a, b, f0, f1]);
    check_layout!(&m, "Piece", GpuPiece, [aabb_min, aabb_max, half_axes, poly]);
    let r = parse("rng_check", &shaders::rng_check_source());
    check_layout!(
        &r,
        "RngParams",
        RngParams,
        [seed, base_lo, base_hi, count, draw, row, _pad0, _pad1]
    );
}
