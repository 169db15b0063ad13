//! The mesh tasks on the GPU against the CPU: the mesh block-tracking task gives the box task's
//! states under the mesh labels, a decomposed fixed mesh and a mesh peg sample alike on both
//! backends, and a scene too heavy for lavapipe is refused there.

use crate::common::{map_state, scene_map, task};
use crate::mesh_support::{Outcome, cpu_outcomes, disagreements, part};
use comply::gpu::{Gpu, GpuOutcome, GpuSampler};
use comply::sample::{CpuSampler, SampleRange};
use comply::task::Task;

pub fn the_mesh_task_gives_the_box_tasks_states_under_mesh_labels_on_the_gpu(g: &Gpu) {
    let (mesh, boxes) = (task("mesh_block_tracking"), task("block_tracking"));
    let (moving, pieces) = scene_map(&mesh.scene, &boxes.scene);
    let range = SampleRange::first(100_000);
    let sampler = GpuSampler::new(&g.device, &g.queue, &mesh).unwrap();
    let got: Vec<(Outcome, Option<f64>)> = sampler
        .outcomes(range)
        .unwrap()
        .into_iter()
        .map(|o| match o {
            GpuOutcome::State { state, s } => (
                Outcome::State(map_state(&state, &moving, &pieces)),
                Some(s as f64),
            ),
            GpuOutcome::Overflow { s, .. } => (Outcome::Overflow, Some(s as f64)),
            GpuOutcome::Missed => (Outcome::Missed, None),
            GpuOutcome::StartOverlap => (Outcome::StartOverlap, None),
        })
        .collect();
    let want = cpu_outcomes(&boxes, range);
    let d = disagreements(&boxes, &want, &got, range, "gpu");
    println!("gpu ({}): {d} of {} samples differ", g.label(), range.len());
    assert!(d as f64 <= 1e-3 * range.len() as f64, "{d} disagreements");
    // And the aggregated histogram: the same states as the CPU's, counts within the
    // disagreements.
    let gh = sampler.run(range, 1 << 22, |_| {}).unwrap();
    let ch = CpuSampler::new(&mesh).run(range, 1 << 18, |_| {});
    let mut a: Vec<_> = gh.states.keys().collect();
    let mut b: Vec<_> = ch.states.keys().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
    for (s, c) in &ch.states {
        assert!(c.count.abs_diff(gh.states[s].count) as usize <= d.max(1));
    }
}

/// A peg over `slot.obj`, with the peg's shape from `shape`; the slot decomposed into convex
/// pieces (`decompose = "vhacd"`, δ = 2 mm, which VHACD's pieces 1.74 mm out of the slot need)
/// or, with `decompose` empty, used as its own surface (δ = 0.5 mm).
fn slot_task(dir: &std::path::Path, shape: &str, z: f64, decompose: &str) -> Task {
    let tolerance = if decompose.is_empty() { 0.0005 } else { 0.002 };
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    for f in ["slot.obj", "peg.obj"] {
        std::fs::write(dir.join("parts").join(f), part(f)).unwrap();
    }
    let text = format!(
        r#"name = "peg-over-slot"
[moving]
name = "peg"
shape = {shape}
pose = {{ position = [0.0, 0.0, {z}], rotation = [0.0, 0.0, 0.3] }}
[[fixed]]
name = "slot"
shape = {{ mesh = "parts/slot.obj", units = "mm"{decompose} }}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.04
[uncertainty]
position = 0.003
orientation = 0.08
velocity = 0.05
force = 0.5
[contact]
tolerance = {tolerance}
applied_force = 10.0
length_scale = 0.05
"#
    );
    comply::task::parse(&dir.join("slot.toml"), &text).unwrap()
}

pub fn a_decomposed_fixed_mesh_and_a_mesh_peg_sample_alike_on_both_backends(g: &Gpu) {
    slot_samples_alike(g, ", decompose = \"vhacd\"", |t| {
        assert!(t.scene.pieces.len() >= 3);
        assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    });
}

pub fn a_fixed_mesh_used_as_its_surface_samples_alike_on_both_backends(g: &Gpu) {
    slot_samples_alike(g, "", |t| {
        assert_eq!(t.scene.pieces.len(), 1);
        assert!(t.scene.pieces[0].primitive.is_surface());
    });
}

/// Two pegs over the slot (its shape table ending in `decompose`), each task checked by `check`,
/// sample alike on both backends. The peg as an OBJ hull (generic GPU loops on both sides),
/// wider than the slot, lands on the shoulders and the slot's edges (and, decomposed, the
/// pieces' shared faces); an 18 mm box peg, turned, drops into the 20 mm slot and touches its
/// walls and floor.
fn slot_samples_alike(g: &Gpu, decompose: &str, check: impl Fn(&Task)) {
    let dir = tempfile::tempdir().unwrap();
    let pegs = [
        ("{ mesh = \"parts/peg.obj\", units = \"mm\" }", 0.070),
        ("{ box = [0.018, 0.018, 0.05] }", 0.042),
    ];
    for (shape, z) in pegs {
        let t = slot_task(dir.path(), shape, z, decompose);
        check(&t);
        let range = SampleRange::first(30_000);
        let got = gpu_outcomes(g, &t, range);
        let want = cpu_outcomes(&t, range);
        let touched = want.iter().filter(|(_, p)| p.is_some()).count();
        assert!(
            touched > range.len() as usize / 2,
            "{shape}: {touched} touches"
        );
        let d = disagreements(&t, &want, &got, range, shape);
        println!(
            "slot{decompose}, peg {shape}: {d} of {} samples differ",
            range.len()
        );
        assert!(
            d as f64 <= 1e-3 * range.len() as f64,
            "{shape}: {d} disagreements"
        );
    }
}

/// The GPU's outcome of every sample in `range`, as `mesh_support::cpu_outcomes` gives the CPU's.
fn gpu_outcomes(g: &Gpu, t: &Task, range: SampleRange) -> Vec<(Outcome, Option<f64>)> {
    as_outcomes(
        GpuSampler::new(&g.device, &g.queue, t)
            .unwrap()
            .outcomes(range)
            .unwrap(),
    )
}

/// GPU outcomes as `mesh_support::cpu_outcomes` gives the CPU's: the state (or overflow) and the
/// touch distance.
fn as_outcomes(outcomes: Vec<GpuOutcome>) -> Vec<(Outcome, Option<f64>)> {
    outcomes
        .into_iter()
        .map(|o| match o {
            GpuOutcome::State { state, s } => (Outcome::State(state), Some(s as f64)),
            GpuOutcome::Overflow { s, .. } => (Outcome::Overflow, Some(s as f64)),
            GpuOutcome::Missed => (Outcome::Missed, None),
            GpuOutcome::StartOverlap => (Outcome::StartOverlap, None),
        })
        .collect()
}

/// A 64-sided prism (a tessellated cylinder, 18 mm across, 50 mm long) as OBJ, in mm.
fn cylinder_obj() -> Vec<u8> {
    prism_obj(64, 9.0, 25.0)
}

/// An `n`-sided prism of radius `r` about the z axis from `-half` to `half` as OBJ (units as
/// given), its caps single faces.
fn prism_obj(n: usize, r: f64, half: f64) -> Vec<u8> {
    let mut s = String::new();
    for z in [-half, half] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            s += &format!("v {} {} {z}\n", r * a.cos(), r * a.sin());
        }
    }
    for i in 0..n {
        let j = (i + 1) % n;
        s += &format!("f {} {} {} {}\n", i + 1, j + 1, n + j + 1, n + i + 1);
    }
    s += &format!(
        "f {}\n",
        (1..=n)
            .rev()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    s += &format!(
        "f {}\n",
        (n + 1..=2 * n)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    s.into_bytes()
}

/// A 24-sided peg (12 mm across) dropped, tilted, onto a 24-sided boss (20 mm across): both
/// sides are 15° facets, one curved surface each (docs/design.md §3), so the states name the
/// rims and the sides (`CE`, `EC`, `FE` on a chain) and the GPU must lift them as the CPU does.
pub fn curved_parts_sample_alike_on_both_backends(g: &Gpu) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("parts")).unwrap();
    std::fs::write(dir.path().join("parts/peg.obj"), prism_obj(24, 6.0, 15.0)).unwrap();
    std::fs::write(dir.path().join("parts/boss.obj"), prism_obj(24, 10.0, 10.0)).unwrap();
    let text = r#"name = "round-peg-on-boss"
[moving]
name = "peg"
shape = { mesh = "parts/peg.obj", units = "mm" }
pose = { position = [0.004, 0.0, 0.030] }
[[fixed]]
name = "boss"
shape = { mesh = "parts/boss.obj", units = "mm" }
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.03
[uncertainty]
position = 0.006
orientation = 0.3
velocity = 0.05
force = 0.5
[contact]
tolerance = 0.0002
applied_force = 10.0
length_scale = 0.02
"#;
    let t = comply::task::parse(&dir.path().join("boss.toml"), text).unwrap();
    assert_eq!(t.scene.moving.shape.curved.surfaces.len(), 1);
    assert_eq!(t.scene.pieces[0].world.curved.surfaces.len(), 1);
    let range = SampleRange::first(20_000);
    let got = gpu_outcomes(g, &t, range);
    let want = cpu_outcomes(&t, range);
    let lifted = want
        .iter()
        .filter(|(o, _)| match o {
            Outcome::State(s) => s
                .ids()
                .any(|id| id.kind() == comply::contact::ContactKind::Lifted),
            _ => false,
        })
        .count();
    assert!(
        lifted > range.len() as usize / 4,
        "{lifted} samples on curved features"
    );
    assert!(!want.iter().any(|(o, _)| matches!(o, Outcome::Overflow)));
    let d = disagreements(&t, &want, &got, range, "round peg on boss");
    println!(
        "round peg on boss: {d} of {} samples differ, {lifted} on curved features",
        range.len()
    );
    assert!(d as f64 <= 1e-3 * range.len() as f64, "{d} disagreements");
}

pub fn a_scene_too_heavy_for_lavapipe_is_refused_there_and_agrees_elsewhere(g: &Gpu) {
    // llvmpipe ends every shader after 65 535 loop iterations in all; a tessellated cylinder over
    // four decomposed pieces needs more per sample, and was silently mis-swept before this check
    // (the fourth piece's sweep cut short: 1 in 3 samples wrong).
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("parts")).unwrap();
    std::fs::write(dir.path().join("parts/cylinder.obj"), cylinder_obj()).unwrap();
    let t = slot_task(
        dir.path(),
        "{ mesh = \"parts/cylinder.obj\", units = \"mm\" }",
        0.042,
        ", decompose = \"vhacd\"",
    );
    let m = &t.scene.moving.shape;
    assert_eq!(
        (m.vertices.len(), m.edges.len(), m.faces.len()),
        (128, 192, 66)
    );
    let bound = comply::gpu::GpuScene::new(&t).unwrap().loop_bound;
    assert!(bound > comply::gpu::LLVMPIPE_LOOP_LIMIT, "{bound}");
    match GpuSampler::new(&g.device, &g.queue, &t) {
        Err(comply::gpu::GpuError::Unsupported(why)) => {
            assert!(
                g.info.name.contains("llvmpipe"),
                "refused on {}: {why}",
                g.label()
            );
            assert!(
                why.contains("65535") && why.contains("CPU backend"),
                "{why}"
            );
        }
        Err(e) => panic!("{e}"),
        Ok(sampler) => {
            assert!(!g.info.name.contains("llvmpipe"));
            let range = SampleRange::first(20_000);
            let got = as_outcomes(sampler.outcomes(range).unwrap());
            let want = cpu_outcomes(&t, range);
            let d = disagreements(&t, &want, &got, range, "cylinder");
            assert!(d as f64 <= 1e-3 * range.len() as f64, "{d} disagreements");
        }
    }
    // The shipped tasks stay far below the limit.
    for name in [
        "block_tracking",
        "peg_in_hole",
        "box_in_corner",
        "mesh_block_tracking",
    ] {
        let b = comply::gpu::GpuScene::new(&task(name)).unwrap().loop_bound;
        assert!(b < comply::gpu::LLVMPIPE_LOOP_LIMIT / 8, "{name}: {b}");
    }
}
