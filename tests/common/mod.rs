//! Shared test helpers: small tasks written inline, the shipped tasks, the library pipeline
//! `sample → synthesise → map` that `comply build` runs, and the mesh, shard and property
//! tests' feature maps, GPU access and borderline checks.
#![allow(dead_code)]

use comply::contact::{ContactId, ContactLabel, ContactState};
use comply::geometry::{Feature, FeatureKind, Polyhedron, Scene, Side};
use comply::gpu::{AdapterChoice, Gpu, acquire};
use comply::map::{ComplianceMap, Overlap};
use comply::math::{Pose, Pt3};
use comply::solve::Synthesis;
use comply::{Backend, BuildOptions, SampleOptions, Task};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Cube side (m).
pub const A: f64 = 0.05;
/// Contact tolerance δ (m).
pub const DELTA: f64 = 0.0005;
/// Length scale L (m).
pub const L: f64 = 0.05;

/// A task with a moving cube of side `A` and the fixed parts in `fixed` (TOML `[[fixed]]`
/// tables, headers included), no uncertainty.
pub fn cube_task(fixed: &str) -> Task {
    let text = format!(
        r#"
name = "test"
[moving]
name = "cube"
shape = {{ box = [{A}, {A}, {A}] }}
pose = {{ position = [0.0, 0.0, 0.1] }}
{fixed}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.1
[uncertainty]
position = 0.0
orientation = 0.0
velocity = 0.0
force = 0.0
[contact]
tolerance = {DELTA}
applied_force = 10.0
length_scale = {L}
"#
    );
    Task::from_toml(&text, ".").expect("a valid test task")
}

/// A cube above a 1 m slab whose top face is z = 0.
pub fn cube_on_plane() -> Task {
    cube_task(
        r#"[[fixed]]
name = "plane"
shape = { box = [1.0, 1.0, 0.02] }
pose = { position = [0.0, 0.0, -0.01] }"#,
    )
}

/// A shipped task by file stem.
pub fn shipped(name: &str) -> Task {
    task(name)
}

/// The library's build on the CPU from the first `samples` samples.
pub fn build(task: &Task, samples: u64) -> (Synthesis, ComplianceMap, Overlap) {
    let sampling = SampleOptions {
        samples: Some(samples),
        backend: Backend::Cpu,
        ..Default::default()
    };
    let built = comply::build(
        task,
        &BuildOptions {
            sampling,
            ..Default::default()
        },
    )
    .expect("the task builds");
    let overlap = built.report.overlap.expect("a build reports its overlap");
    (built.synthesis, built.map, overlap)
}

pub const BIN: &str = env!("CARGO_BIN_EXE_comply");

/// Runs the comply binary with `args`, no standard input, and collects its output.
pub fn run(args: &[&str]) -> std::process::Output {
    std::process::Command::new(BIN)
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("the comply binary runs")
}

pub fn tasks_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tasks")
}

/// A shipped task by file stem.
pub fn task(name: &str) -> Task {
    Task::load(tasks_dir().join(format!("{name}.toml"))).expect("shipped tasks load")
}

/// A test that needs a wgpu adapter, listed by a GPU test target's `main` for [`gpu_main`].
pub type GpuTest = fn(&Gpu);

/// The shared wgpu adapter (lavapipe in CI), opened by the first test that runs, or why there is
/// none.
fn gpu() -> Result<&'static Gpu, &'static str> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    GPU.get_or_init(|| {
        let g = acquire(AdapterChoice::Any).map_err(|e| e.to_string())?;
        eprintln!("GPU tests on {} via {:?}", g.label(), g.info.backend);
        Ok(g)
    })
    .as_ref()
    .map_err(String::as_str)
}

/// The `main` of a GPU test target (`harness = false` in Cargo.toml): runs `tests`, named as
/// libtest names them, through libtest-mimic on one shared adapter. Without an adapter each is
/// reported *ignored*, with the reason; with `COMPLY_REQUIRE_GPU=1` each fails instead.
pub fn gpu_main(tests: &[(&'static str, GpuTest)]) -> std::process::ExitCode {
    use libtest_mimic::{Arguments, Completion, Trial};
    let required = std::env::var("COMPLY_REQUIRE_GPU").as_deref() == Ok("1");
    let trials = tests
        .iter()
        .map(|&(name, test)| {
            Trial::ignorable_test(name, move || match gpu() {
                Ok(g) => {
                    test(g);
                    Ok(Completion::Completed)
                }
                Err(why) if required => Err(format!("COMPLY_REQUIRE_GPU=1 but {why}").into()),
                Err(why) => Ok(Completion::ignored_with(why)),
            })
        })
        .collect();
    libtest_mimic::run(&Arguments::from_args(), trials).exit_code()
}

/// Feature indices of one polyhedron mapped to the geometrically same features of another (the
/// same vertex coordinates, face planes and edge end points, to `tol`).
pub struct FeatureMap {
    pub vertices: Vec<usize>,
    pub edges: Vec<usize>,
    pub faces: Vec<usize>,
}

pub fn feature_map(from: &Polyhedron, to: &Polyhedron, tol: f64) -> FeatureMap {
    assert_eq!(
        (from.vertices.len(), from.edges.len(), from.faces.len()),
        (to.vertices.len(), to.edges.len(), to.faces.len()),
        "the polyhedra have different feature counts"
    );
    let vertices: Vec<usize> = from
        .vertices
        .iter()
        .map(|v| {
            to.vertices
                .iter()
                .position(|w| (v - w).norm() <= tol)
                .expect("every vertex has a twin")
        })
        .collect();
    let edges = from
        .edges
        .iter()
        .map(|e| {
            let mut m = e.vertices.map(|v| vertices[v]);
            m.sort_unstable();
            to.edges
                .iter()
                .position(|f| f.vertices == m)
                .expect("every edge has a twin")
        })
        .collect();
    let faces = from
        .faces
        .iter()
        .map(|f| {
            to.faces
                .iter()
                .position(|g| {
                    (f.normal - g.normal).norm() <= 1e-9 && (f.offset - g.offset).abs() <= tol
                })
                .expect("every face has a twin")
        })
        .collect();
    FeatureMap {
        vertices,
        edges,
        faces,
    }
}

/// Maps the contact ids of a scene to those of a geometrically identical one: `moving` maps the
/// moving part's features, `pieces[i]` those of piece `i` (kept at the same index).
pub fn map_state(s: &ContactState, moving: &FeatureMap, pieces: &[FeatureMap]) -> ContactState {
    ContactState::from_ids(s.ids().map(|id| {
        let p = &pieces[id.piece()];
        let map = |m: &FeatureMap, f: Feature| match f.kind {
            FeatureKind::Vertex => m.vertices[f.index],
            FeatureKind::Edge => m.edges[f.index],
            FeatureKind::Face => m.faces[f.index],
            FeatureKind::Curved => unreachable!("the mapped scenes have no curved surfaces"),
        };
        ContactId::principal(
            id.principal_kind(),
            id.piece(),
            map(p, id.fixed_feature()),
            map(moving, id.moving_feature()),
        )
    }))
    .expect("as many contacts as before")
}

/// The feature maps of a scene onto a geometrically identical one with the same pieces in the
/// same order.
pub fn scene_map(from: &Scene, to: &Scene) -> (FeatureMap, Vec<FeatureMap>) {
    assert_eq!(from.pieces.len(), to.pieces.len());
    let moving = feature_map(
        from.polyhedron(Side::Moving),
        to.polyhedron(Side::Moving),
        1e-12,
    );
    let pieces = (0..from.pieces.len())
        .map(|i| feature_map(&from.pieces[i].world, &to.pieces[i].world, 1e-12))
        .collect();
    (moving, pieces)
}

/// A state's contacts as sorted label strings: the identity of a state across scenes whose
/// piece order or feature numbering differ.
pub fn label_set(scene: &Scene, s: &ContactState) -> Vec<String> {
    let mut v: Vec<String> = s
        .ids()
        .map(|id| ContactLabel::of(scene, id).to_string())
        .collect();
    v.sort();
    v
}

/// A disagreement is borderline when, at the CPU's touch pose, some feature pair sits within
/// `rel·δ` of a rule's threshold — a gap near ±δ, a point near a grown face boundary, an edge
/// closest point near its δ-margin (within `rel·δ/sin`, its conditioning), an edge pair near the
/// parallel threshold — or the two touch distances differ by more than `rel·δ`.
pub fn borderline(task: &Task, pose: &Pose, rel: f64) -> bool {
    let scene = &task.scene;
    let delta = task.contact.tolerance;
    let eps = rel * delta;
    let moving: Vec<Pt3> = scene
        .moving
        .shape
        .vertices
        .iter()
        .map(|v| pose * v)
        .collect();
    let near = |x: f64, t: f64| (x - t).abs() <= eps;
    for piece in &scene.pieces {
        for f in &piece.world.faces {
            for v in &moving {
                let gap = f.plane_distance(v);
                let side = f.outside(v);
                if (gap.abs() <= delta + eps && (near(gap.abs(), delta) || near(side, delta)))
                    || (near(gap.abs(), delta) && side <= delta + eps)
                {
                    return true;
                }
            }
        }
        for u in &piece.world.vertices {
            let ul = pose.inverse_transform_point(u);
            for f in &scene.moving.shape.faces {
                let gap = f.plane_distance(&ul);
                let side = f.outside(&ul);
                if (gap.abs() <= delta + eps && near(side, delta))
                    || (near(gap.abs(), delta) && side <= delta + eps)
                {
                    return true;
                }
            }
        }
        for e in &scene.moving.shape.edges {
            let (p1, q1) = (moving[e.vertices[0]], moving[e.vertices[1]]);
            for fe in &piece.world.edges {
                let (p2, q2) = (
                    piece.world.vertices[fe.vertices[0]],
                    piece.world.vertices[fe.vertices[1]],
                );
                let (d1, d2) = (q1 - p1, q2 - p2);
                let cross = d1.cross(&d2).norm() / (d1.norm() * d2.norm());
                if cross < 1e-4 {
                    continue;
                }
                let r = p1 - p2;
                let (a, b, ee) = (d1.dot(&d1), d1.dot(&d2), d2.dot(&d2));
                let (c, f) = (d1.dot(&r), d2.dot(&r));
                let den = a * ee - b * b;
                let (s, t) = ((b * f - c * ee) / den, (a * f - b * c) / den);
                let dist = ((p1 + d1 * s) - (p2 + d2 * t)).norm();
                let margins = [
                    s * d1.norm(),
                    (1.0 - s) * d1.norm(),
                    t * d2.norm(),
                    (1.0 - t) * d2.norm(),
                ];
                // Where the closest points sit along skew edges is ill-conditioned by 1/sin:
                // a lateral error ε moves them by ε/sin.
                let along = eps / cross;
                let near_margin = |m: f64| (m - delta).abs() <= along;
                if (dist <= delta + eps && margins.iter().any(|&m| near_margin(m)))
                    || (near(dist, delta) && margins.iter().all(|&m| m >= delta - along))
                    || (dist <= delta + eps && (cross - 1e-3).abs() <= rel * 1e-3)
                {
                    return true;
                }
            }
        }
    }
    false
}

/// The files of `fuzz/corpus/TARGET` (dot files left out), by name: the seeds the fuzz targets
/// start from, which the stable replays of `tests/cmap_file.rs` and `tests/report_corpus.rs` run.
pub fn fuzz_corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let path = e.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&path).unwrap())
        })
        .filter(|(name, _)| !name.starts_with('.'))
        .collect();
    files.sort();
    files
}

/// splitmix64: a reproducible stream of mutations for the corpus replays.
pub fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
