//! Every shader parses and validates with naga, and every buffer struct shared with WGSL has the
//! same size and field offsets in Rust as naga's layouter gives. No GPU needed.

use comply::gpu::{
    BOX_EDGES, GpuEdge, GpuFace, GpuParams, GpuPiece, GpuPoly, GpuScene, RngParams, shaders,
};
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

/// The `vec2<u32>` literal words of WGSL constant `name`.
fn constant_words(module: &naga::Module, name: &str) -> Vec<u32> {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL constant {name}"));
    let naga::Expression::Compose { components, .. } = &module.global_expressions[c.init] else {
        panic!("{name} is not a composite");
    };
    components
        .iter()
        .map(|&e| match module.global_expressions[e] {
            naga::Expression::Literal(naga::Literal::U32(w)) => w,
            ref other => panic!("{name}: {other:?}"),
        })
        .collect()
}

#[test]
fn the_shaders_box_edge_table_is_the_hosts() {
    let m = parse("aggregate", &shaders::aggregate_source());
    let (a, b) = (
        constant_words(&m, "BOX_EDGE_A"),
        constant_words(&m, "BOX_EDGE_B"),
    );
    for (e, pair) in BOX_EDGES.iter().enumerate() {
        let (word, shift) = (e / 8, 4 * (e % 8));
        assert_eq!(
            [(a[word] >> shift) & 15, (b[word] >> shift) & 15],
            *pair,
            "edge {e}"
        );
    }
}

#[test]
fn box_moving_parts_take_the_closed_forms_and_meshes_do_not() {
    let task = |name: &str| {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tasks/{name}.toml"));
        comply::task::load(&path).unwrap()
    };
    for name in [
        "block_tracking",
        "cube_on_plane",
        "box_in_corner",
        "peg_in_hole",
    ] {
        assert!(GpuScene::new(&task(name)).unwrap().moving_box, "{name}");
    }
    // A box read from an STL: its vertices are numbered in mesh order, not by sign bits.
    assert!(
        !GpuScene::new(&task("mesh_block_tracking"))
            .unwrap()
            .moving_box
    );
}
