//! Every shader parses and validates with naga; every constant the shaders share with Rust is
//! the prelude's, generated from Rust, and has Rust's value in every pipeline; entry points,
//! bindings and the pipeline-overridable constant are the ones the host uses; and every buffer
//! struct shared with WGSL has the same size and field offsets in Rust as naga's layouter gives.
//! No GPU needed.

use comply::gpu::shaders::{self, Value};
use comply::gpu::{BOX_EDGES, GpuEdge, GpuFace, GpuParams, GpuPiece, GpuPoly, GpuScene, RngParams};
use std::collections::BTreeSet;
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

/// The value naga gives WGSL constant `name`, as a prelude [`Value`].
fn wgsl_constant(module: &naga::Module, name: &str) -> Option<Value> {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))?;
    let literal = |e: naga::Handle<naga::Expression>| match module.global_expressions[e] {
        naga::Expression::Literal(l) => l,
        ref other => panic!("{name}: {other:?}"),
    };
    Some(match &module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => Value::U32(*v),
        naga::Expression::Literal(naga::Literal::F32(v)) => Value::F32(*v as f64),
        naga::Expression::Compose { components, .. } => {
            let w: Vec<u32> = components
                .iter()
                .map(|&e| match literal(e) {
                    naga::Literal::U32(w) => w,
                    other => panic!("{name}: {other:?}"),
                })
                .collect();
            Value::Vec2U32(w.try_into().unwrap_or_else(|w| panic!("{name}: {w:?}")))
        }
        other => panic!("{name}: {other:?}"),
    })
}

#[test]
fn every_prelude_constant_has_its_rust_value_in_every_pipeline() {
    for (pipeline, source) in shaders::all() {
        let m = parse(pipeline, &source);
        for (name, rust) in shaders::constants() {
            let wgsl = wgsl_constant(&m, name)
                .unwrap_or_else(|| panic!("{pipeline}: no WGSL constant {name}"));
            // WGSL rounds the f64 literal to f32 as Rust's `as f32` does.
            let rust = match rust {
                Value::F32(v) => Value::F32(v as f32 as f64),
                other => other,
            };
            assert_eq!(wgsl, rust, "{pipeline}: {name}");
        }
    }
}

/// Constants the shader files declare themselves: GPU-only values with no Rust twin. Anything
/// else shared with Rust belongs in `shaders::constants()`.
const GPU_ONLY: [&str; 3] = [
    // "No such feature" in classify.wgsl's searches for the edge or face that groups contacts.
    "NONE",
    // The sweep's results for "no touch" and "overlapping at the start" (sweep.wgsl); the host
    // reads the outcome codes, not these.
    "NO_HIT",
    "OVERLAP_AT_START",
];

#[test]
fn the_shader_files_declare_no_constant_of_their_own_but_the_gpu_only_ones() {
    let prelude: BTreeSet<&str> = shaders::constants().iter().map(|(n, _)| *n).collect();
    let mut own = BTreeSet::new();
    for (pipeline, source) in shaders::all() {
        let m = parse(pipeline, &source);
        own.extend(
            m.constants
                .iter()
                .filter_map(|(_, c)| c.name.clone())
                .filter(|n| !prelude.contains(n.as_str())),
        );
    }
    let want: BTreeSet<String> = GPU_ONLY.iter().map(|s| s.to_string()).collect();
    assert_eq!(own, want);
    // A shader file that declared a prelude name again would not parse; say which, and where.
    for (file, text) in shaders::files() {
        for name in &prelude {
            assert!(
                !text.contains(&format!("const {name}")),
                "{file} declares {name}, which the prelude generates from Rust"
            );
        }
    }
}

#[test]
fn every_entry_point_is_main_with_the_hosts_workgroup_size() {
    let Some((_, Value::U32(workgroup))) = shaders::constants()
        .into_iter()
        .find(|(n, _)| *n == "WORKGROUP")
    else {
        panic!("no WORKGROUP in the prelude")
    };
    for (pipeline, source) in shaders::all() {
        let m = parse(pipeline, &source);
        let points: Vec<_> = m
            .entry_points
            .iter()
            .map(|e| (e.name.as_str(), e.stage, e.workgroup_size))
            .collect();
        assert_eq!(
            points,
            [("main", naga::ShaderStage::Compute, [workgroup, 1, 1])],
            "{pipeline}"
        );
    }
}

#[test]
fn every_resource_is_bound_where_the_host_binds_it() {
    use shaders::binding;
    let want = [
        ("params", binding::PARAMS),
        ("points", binding::POINTS),
        ("faces", binding::FACES),
        ("edges", binding::EDGES),
        ("pieces", binding::PIECES),
        ("lifts", binding::LIFTS),
        ("table", binding::OUTPUT),
        ("each", binding::OUTPUT),
        ("rng", binding::RNG_PARAMS),
        ("out", binding::RNG_OUTPUT),
    ];
    let mut seen = BTreeSet::new();
    for (pipeline, source) in shaders::all() {
        let m = parse(pipeline, &source);
        for (_, v) in m.global_variables.iter() {
            let Some(b) = &v.binding else { continue };
            let name = v.name.as_deref().unwrap_or_default();
            let (_, at) = want.iter().find(|(n, _)| *n == name).unwrap_or_else(|| {
                panic!("{pipeline}: {name} is bound but the host binds no {name}")
            });
            assert_eq!((b.group, b.binding), (0, *at), "{pipeline}: {name}");
            seen.insert(name.to_string());
        }
    }
    assert_eq!(seen.len(), want.len(), "bound: {seen:?}");
}

#[test]
fn the_sampling_pipelines_override_moving_box() {
    for (pipeline, source) in [
        ("aggregate", shaders::aggregate_source()),
        ("each", shaders::each_source()),
    ] {
        let m = parse(pipeline, &source);
        let o = m
            .overrides
            .iter()
            .find(|(_, o)| o.name.as_deref() == Some(shaders::MOVING_BOX))
            .unwrap_or_else(|| panic!("{pipeline}: no override {}", shaders::MOVING_BOX))
            .1;
        assert_eq!(
            m.types[o.ty].inner,
            naga::TypeInner::Scalar(naga::Scalar::BOOL),
            "{pipeline}"
        );
    }
}

/// `pcg4d` as shaders/rng.wgsl computes it, from the prelude's constants.
fn wgsl_pcg4d(input: [u32; 4]) -> [u32; 4] {
    use shaders::pcg4d::{INCREMENT, MULTIPLIER, SHIFT};
    let mut v = input.map(|x| x.wrapping_mul(MULTIPLIER).wrapping_add(INCREMENT));
    let round = |v: &mut [u32; 4]| {
        v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[3]));
        v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
        v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
        v[3] = v[3].wrapping_add(v[1].wrapping_mul(v[2]));
    };
    round(&mut v);
    v = v.map(|x| x ^ (x >> SHIFT));
    round(&mut v);
    v
}

#[test]
fn the_preludes_generator_constants_are_those_of_random_rs() {
    use comply::random::{pcg4d, unit, unit_open};
    use shaders::pcg4d::{UNIT_SCALE, UNIT_SHIFT};
    let mut x = 0x1234_5678u32;
    for _ in 0..10_000 {
        let input = [x, x.rotate_left(7), !x, x.wrapping_mul(3)];
        assert_eq!(wgsl_pcg4d(input), pcg4d(input), "{input:?}");
        x = pcg4d(input)[0];
        let (u, uo) = (
            (x >> UNIT_SHIFT) as f32 * UNIT_SCALE as f32,
            ((x >> UNIT_SHIFT) + 1) as f32 * UNIT_SCALE as f32,
        );
        assert_eq!(u.to_bits(), (unit(x) as f32).to_bits());
        assert_eq!(uo.to_bits(), (unit_open(x) as f32).to_bits());
    }
    for x in [0, 255, 256, u32::MAX] {
        assert_eq!((x >> UNIT_SHIFT) as f64 * UNIT_SCALE, unit(x));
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
        [plane, side_start, side_count, support, cells]
    );
    check_layout!(&m, "Edge", GpuEdge, [a, b, f0, f1]);
    check_layout!(
        &m,
        "Piece",
        GpuPiece,
        [
            aabb_min, aabb_max, half_axes, poly, tri_start, tri_count, _pad0, _pad1
        ]
    );
    let r = parse("rng_check", &shaders::rng_check_source());
    check_layout!(
        &r,
        "RngParams",
        RngParams,
        [seed, base_lo, base_hi, count, draw, row, _pad0, _pad1]
    );
}

/// The `vec2<u32>` words of WGSL constant `name`.
fn constant_words(module: &naga::Module, name: &str) -> [u32; 2] {
    match wgsl_constant(module, name) {
        Some(Value::Vec2U32(w)) => w,
        other => panic!("{name}: {other:?}"),
    }
}

#[test]
fn the_shaders_box_edge_table_decodes_to_the_hosts() {
    // Decoded as `box_edge` in shaders/scene.wgsl does.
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
