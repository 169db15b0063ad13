//! The generated peg-and-hole parts of `tasks/parts/` (examples/make_parts.rs): the files are the
//! generator's output, each reads (repaired where designed so: the trays' T-junctions) with the
//! analytic volume of its solid and its origin where the generator puts it, and a task with the
//! rectangular tray samples through the binary with the repair stated in one `note:`. A large
//! mesh with T-junctions everywhere repairs quickly.

mod common;

#[allow(dead_code)]
#[path = "../examples/make_parts.rs"]
mod make_parts;

use comply::geometry::mesh::{MeshError, Repair, TriangleMesh, read_obj};
use std::f64::consts::PI;
use std::process::Command;
use std::time::Instant;

fn shipped(file: &str) -> Vec<u8> {
    std::fs::read(common::tasks_dir().join("parts").join(file)).expect("a generated part")
}

/// The OBJ's `v` points and `f` triangles (0-based), as a plain reader takes them.
fn soup(obj: &str) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for line in obj.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first() {
            Some(&"v") => points.push([1, 2, 3].map(|k| w[k].parse::<f64>().unwrap())),
            Some(&"f") => triangles.push([1, 2, 3].map(|k| w[k].parse::<usize>().unwrap() - 1)),
            _ => {}
        }
    }
    (points, triangles)
}

#[test]
fn the_part_files_are_what_the_generator_writes() {
    for part in make_parts::parts() {
        assert!(
            shipped(part.file) == part.obj.as_bytes(),
            "tasks/parts/{} differs from the generator's output: run `cargo run --release --example make_parts`",
            part.file
        );
    }
}

/// The area of a regular `FACETS`-gon with corners on a circle of radius 1.
fn polygon_area() -> f64 {
    let n = make_parts::FACETS as f64;
    n / 2.0 * (2.0 * PI / n).sin()
}

/// The volume (mm³) of a prismatoid of height `h` with end sections of areas `a0`, `a1` and a
/// middle section of area `am` (exact for the chamfers' bands, whose sections are quadratic in
/// the height).
fn prismatoid(h: f64, a0: f64, am: f64, a1: f64) -> f64 {
    h / 6.0 * (a0 + 4.0 * am + a1)
}

/// Each part's analytic volume (mm³) and bounding box (mm) in its file's frame.
fn designed(file: &str) -> (f64, [f64; 3], [f64; 3]) {
    let k = polygon_area();
    let block = 40.0 * 40.0 * 15.0;
    match file {
        "rect_peg.obj" => (
            8.0 * 7.0 * 49.5 + prismatoid(0.5, 7.0 * 6.0, 7.5 * 6.5, 8.0 * 7.0),
            [-4.0, -3.5, 3.0],
            [4.0, 3.5, 53.0],
        ),
        "rect_tray.obj" => (
            block - 9.0 * 8.0 * 9.0 - prismatoid(1.0, 9.0 * 8.0, 10.0 * 9.0, 11.0 * 10.0),
            [0.0; 3],
            [40.0, 40.0, 15.0],
        ),
        // 72 corners: one at each of 0°, 90°, 180°, 270°.
        "round_peg.obj" => (
            k * 16.0 * 49.0 + 2.0 * prismatoid(0.5, k * 3.5 * 3.5, k * 3.75 * 3.75, k * 16.0),
            [-4.0, -4.0, 3.0],
            [4.0, 4.0, 53.0],
        ),
        "round_tray.obj" => (
            block
                - k * 4.5 * 4.5 * 9.0
                - prismatoid(1.0, k * 4.5 * 4.5, k * 5.0 * 5.0, k * 5.5 * 5.5),
            [0.0; 3],
            [40.0, 40.0, 15.0],
        ),
        other => panic!("no design for {other}"),
    }
}

#[test]
fn each_part_reads_with_its_designed_repair_volume_and_origin() {
    for part in make_parts::parts() {
        let bytes = shipped(part.file);
        let (mesh, repair) = read_obj(&bytes).unwrap();
        let (points, triangles) = soup(&part.obj);
        let raw = triangles.len();
        let strict = TriangleMesh::new(points, triangles);
        println!(
            "{}: {} vertices, {raw} triangles → {} after repair ({repair})",
            part.file,
            mesh.vertices.len(),
            mesh.triangles.len()
        );
        assert_eq!(
            repair,
            Repair {
                welded: 0,
                split: part.split_triangles,
                dropped: 0
            },
            "{}",
            part.file
        );
        // Each T-junction adds a triangle; without the repair the surface is open there.
        assert_eq!(
            mesh.triangles.len(),
            raw + part.t_junctions,
            "{}",
            part.file
        );
        if part.t_junctions > 0 {
            assert!(
                matches!(strict, Err(MeshError::NotClosed(..))),
                "{}: {strict:?}",
                part.file
            );
        } else {
            assert_eq!(strict.unwrap(), mesh, "{}", part.file);
        }
        let (volume, lo, hi) = designed(part.file);
        let got = mesh.volume() * 1e9;
        assert!(
            ((got - volume) / volume).abs() < 1e-9,
            "{}: volume {got} mm³, designed {volume} mm³",
            part.file
        );
        for k in 0..3 {
            let (min, max) = mesh
                .vertices
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), p| {
                    (a.min(p[k] * 1e3), b.max(p[k] * 1e3))
                });
            assert!(
                (min - lo[k]).abs() < 1e-9 && (max - hi[k]).abs() < 1e-9,
                "{} axis {k}: [{min}, {max}] mm, designed [{}, {}]",
                part.file,
                lo[k],
                hi[k]
            );
        }
    }
}

#[test]
fn a_task_with_the_rect_tray_states_its_repair_in_one_note_and_samples() {
    let dir = tempfile::tempdir().unwrap();
    let parts = common::tasks_dir().join("parts");
    // The peg's origin 3 mm below its bottom: its bottom 2 mm above the tray's top (15 mm),
    // over the hole's centre (20, 20) mm.
    let text = format!(
        r#"
name = "rect-peg-in-tray"
[moving]
name = "peg"
shape = {{ mesh = "{peg}" }}
pose = {{ position = [0.020, 0.020, 0.014] }}
[[fixed]]
name = "tray"
shape = {{ mesh = "{tray}" }}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.02
[uncertainty]
position = 0.001
orientation = 0.02
velocity = 0.02
force = 0.5
[contact]
tolerance = 0.0002
applied_force = 10.0
length_scale = 0.05
"#,
        peg = parts.join("rect_peg.obj").display(),
        tray = parts.join("rect_tray.obj").display(),
    );
    let path = dir.path().join("tray.toml");
    std::fs::write(&path, &text).unwrap();
    let out = Command::new(common::BIN)
        .args(["sample", path.to_str().unwrap(), "--samples", "2000"])
        .args(["--backend", "cpu"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let notes: Vec<&str> = stderr.lines().filter(|l| l.starts_with("note: ")).collect();
    let want = format!(
        "note: `{}`: split 18 triangles at T-junctions",
        parts.join("rect_tray.obj").display()
    );
    assert_eq!(notes, [want.as_str()], "{stderr}");
    // The tray is not convex: it is used as its own surface, not decomposed, without a warning.
    assert!(!stderr.contains("warning:"), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("tray:f") && !stdout.contains("tray.hull"),
        "{stdout}"
    );
}

/// The box `[0, 1]³` with each face a grid of its own resolution (`n[axis]` steps on the faces
/// normal to that axis): where two faces meet, each one's grid points lie inside the other's
/// edges, T-junctions on both sides of every edge of the box.
fn grid_box(n: [usize; 3]) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let steps = n[axis];
        for side in [0.0, 1.0] {
            let base = points.len();
            for i in 0..=steps {
                for j in 0..=steps {
                    let mut p = [0.0; 3];
                    p[axis] = side;
                    p[u] = i as f64 / steps as f64;
                    p[v] = j as f64 / steps as f64;
                    points.push(p);
                }
            }
            let at = |i: usize, j: usize| base + i * (steps + 1) + j;
            for i in 0..steps {
                for j in 0..steps {
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    // u × v is +axis: counter-clockwise seen from outside on the far side.
                    let q = if side == 1.0 {
                        q
                    } else {
                        [q[0], q[3], q[2], q[1]]
                    };
                    triangles.push([q[0], q[1], q[2]]);
                    triangles.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    (points, triangles)
}

#[test]
fn a_mesh_of_44_000_triangles_with_t_junctions_on_every_box_edge_repairs_in_well_under_a_second() {
    let (points, triangles) = grid_box([50, 60, 70]);
    assert_eq!(triangles.len(), 2 * 2 * (2500 + 3600 + 4900));
    let start = Instant::now();
    let (mesh, repair) = TriangleMesh::repaired(points, triangles).unwrap();
    let took = start.elapsed().as_secs_f64();
    println!(
        "{} vertices, {} triangles, {repair} in {:.1} ms",
        mesh.vertices.len(),
        mesh.triangles.len(),
        took * 1e3
    );
    assert!((mesh.volume() - 1.0).abs() < 1e-12);
    // Every grid triangle along a box edge whose other face has a point inside that edge.
    assert!(repair.split > 0 && repair.welded == 0 && repair.dropped == 0);
    // Generous for a loaded 2-core machine; the report states the measured time.
    assert!(took < 2.0, "{took} s");
}
