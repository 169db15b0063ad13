//! Writes the peg-and-hole parts of `tasks/parts/` as CAD exporters and simulator asset packs
//! ship them: closed OBJ meshes in metres, origins off the parts, and T-junctions where an
//! exporter would leave them. `cargo run --release --example make_parts [FOLDER]` (default
//! `tasks/parts`); deterministic, so re-running it gives the same bytes (tests/parts.rs checks
//! the files in the repository against it).
//!
//! All four are designed in millimetres and written in metres (coordinates divided by 1000,
//! rounded to 12 decimals, a picometre):
//!
//! - `rect_peg.obj`: 8 × 7 × 50 mm (x × y × z), the four bottom edges chamfered 0.5 mm at 45°;
//!   centred on the z axis, its bottom face at z = 3 mm (the origin 3 mm below it).
//! - `rect_tray.obj`: a 40 × 40 × 15 mm block with the origin at a bottom corner and a blind
//!   hole 9 × 8 mm (0.5 mm clearance on each side of the peg), 10 mm deep, centred at
//!   (20, 20), its mouth chamfered 1 mm at 45°. Triangulated with 26 T-junctions in 18
//!   triangles: the top face is a 4 × 4 grid of strips whose vertices land on the midpoints of
//!   the mouth's edges and along the outer edges, the bottom face a fan with vertices at the
//!   outer edges' midpoints, the hole's ±y walls are split at mid-depth (z = 9.5 mm) with a
//!   vertex at the middle of their bottom edge, while the ±x walls, the chamfer, the floor and
//!   the outer walls are two triangles each.
//! - `round_peg.obj`: a 72-sided prism, corners on a circle of 8 mm diameter, 50 mm long, both
//!   ends chamfered 0.5 mm at 45°; the origin on its axis 3 mm below its bottom face.
//! - `round_tray.obj`: the 40 × 40 × 15 mm block with a blind 72-sided hole of 9 mm diameter
//!   (0.5 mm clearance), 10 mm deep, centred at (20, 20), its mouth chamfered 1 mm; the origin
//!   at a bottom corner. The top face is strips from the mouth out to the square, whose 68
//!   points on the outer edges are T-junctions of the outer walls (4 triangles, 17 each).

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Facets around a round part.
pub const FACETS: usize = 72;

/// A generated part file.
pub struct Part {
    /// The file name, e.g. `rect_tray.obj`.
    pub file: &'static str,
    /// The OBJ text.
    pub obj: String,
    /// The vertices lying inside another triangle's edge, as designed.
    pub t_junctions: usize,
    /// The triangles with such vertices on their edges, as designed.
    pub split_triangles: usize,
}

/// Points (mm) and triangles, counter-clockwise from outside; equal points are one vertex.
#[derive(Default)]
struct Mesh {
    points: Vec<[f64; 3]>,
    index: HashMap<[u64; 3], usize>,
    triangles: Vec<[usize; 3]>,
}

impl Mesh {
    fn vertex(&mut self, p: [f64; 3]) -> usize {
        let p = p.map(|c| c + 0.0);
        let n = self.points.len();
        let i = *self.index.entry(p.map(f64::to_bits)).or_insert(n);
        if i == n {
            self.points.push(p);
        }
        i
    }

    /// The convex polygon `ring` (corners in order either way, no three on a line) as a fan
    /// from its first corner, wound so that its normal points along `outward`.
    fn polygon(&mut self, ring: &[[f64; 3]], outward: [f64; 3]) {
        let mut ids: Vec<usize> = ring.iter().map(|&p| self.vertex(p)).collect();
        if dot(newell(ring), outward) < 0.0 {
            ids.reverse();
        }
        for k in 1..ids.len() - 1 {
            self.triangles.push([ids[0], ids[k], ids[k + 1]]);
        }
    }

    /// The polygon `ring` (which may have points on its sides) as a fan from `centre`, a point
    /// inside it, wound so that its normal points along `outward`.
    fn fan(&mut self, centre: [f64; 3], ring: &[[f64; 3]], outward: [f64; 3]) {
        let c = self.vertex(centre);
        let mut ids: Vec<usize> = ring.iter().map(|&p| self.vertex(p)).collect();
        if dot(newell(ring), outward) < 0.0 {
            ids.reverse();
        }
        for k in 0..ids.len() {
            self.triangles.push([c, ids[k], ids[(k + 1) % ids.len()]]);
        }
    }

    /// The polygon `apex`, `chain…` (convex, points on its sides allowed except next to
    /// `apex`) as a fan from `apex`, wound so that its normal points along `outward`.
    fn open_fan(&mut self, apex: [f64; 3], chain: &[[f64; 3]], outward: [f64; 3]) {
        let a = self.vertex(apex);
        let ring: Vec<[f64; 3]> = std::iter::once(apex).chain(chain.iter().copied()).collect();
        let mut ids: Vec<usize> = chain.iter().map(|&p| self.vertex(p)).collect();
        if dot(newell(&ring), outward) < 0.0 {
            ids.reverse();
        }
        for w in ids.windows(2) {
            self.triangles.push([a, w[0], w[1]]);
        }
    }

    /// The OBJ text: `comment` lines, then the vertices in metres and the faces.
    fn obj(&self, name: &str, comment: &[&str]) -> String {
        let mut s = format!(
            "# {name}.obj, written by `cargo run --release --example make_parts`: do not edit\n"
        );
        for line in comment {
            s += &format!("# {line}\n");
        }
        s += &format!(
            "# {} vertices, {} triangles; metres\no {name}\n",
            self.points.len(),
            self.triangles.len()
        );
        for p in &self.points {
            let [x, y, z] = p.map(metres);
            s += &format!("v {x} {y} {z}\n");
        }
        for t in &self.triangles {
            s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        s
    }
}

/// Millimetres as metres, rounded to 12 decimals, without trailing zeros: `14.5` → `0.0145`.
fn metres(mm: f64) -> String {
    let s = format!("{:.12}", mm / 1000.0);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".into(),
        s => s.into(),
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The polygon's area vector (Newell): its normal by the right-hand rule, twice its area long.
fn newell(ring: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for (k, a) in ring.iter().enumerate() {
        let b = ring[(k + 1) % ring.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

/// The 45°-chamfered rectangular peg: half-sizes `hx`, `hy`, from `z0` up `length`, chamfer `c`
/// on the bottom edges.
fn rect_peg() -> Part {
    let (hx, hy, z0, length, c) = (4.0, 3.5, 3.0, 50.0, 0.5);
    let ring = |h: [f64; 2], z: f64| {
        [
            [-h[0], -h[1], z],
            [h[0], -h[1], z],
            [h[0], h[1], z],
            [-h[0], h[1], z],
        ]
    };
    let bottom = ring([hx - c, hy - c], z0);
    let shoulder = ring([hx, hy], z0 + c);
    let top = ring([hx, hy], z0 + length);
    let mut m = Mesh::default();
    m.polygon(&bottom, [0.0, 0.0, -1.0]);
    m.polygon(&top, [0.0, 0.0, 1.0]);
    let sides = [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]];
    for k in 0..4 {
        let j = (k + 1) % 4;
        let s = sides[k];
        m.polygon(
            &[bottom[k], bottom[j], shoulder[j], shoulder[k]],
            [s[0], s[1], -1.0],
        );
        m.polygon(
            &[shoulder[k], shoulder[j], top[j], top[k]],
            [s[0], s[1], 0.0],
        );
    }
    Part {
        file: "rect_peg.obj",
        obj: m.obj(
            "rect_peg",
            &[
                "8 x 7 x 50 mm peg, bottom edges chamfered 0.5 mm; origin on its axis 3 mm below its bottom face",
            ],
        ),
        t_junctions: 0,
        split_triangles: 0,
    }
}

/// The tray block's size (mm) and hole: side, height, hole depth, mouth chamfer.
const SIDE: f64 = 40.0;
const HEIGHT: f64 = 15.0;
const DEPTH: f64 = 10.0;
const MOUTH: f64 = 1.0;

/// The block's outer walls (corners only) and, when `fanned`, its bottom as a fan through the
/// outer edges' midpoints (else two triangles).
fn outer_walls_and_bottom(m: &mut Mesh, fanned: bool) {
    let corner = |k: usize, z: f64| {
        let c = [[0.0, 0.0], [SIDE, 0.0], [SIDE, SIDE], [0.0, SIDE]][k % 4];
        [c[0], c[1], z]
    };
    let outward = [
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
    ];
    for (k, &out) in outward.iter().enumerate() {
        m.polygon(
            &[
                corner(k, 0.0),
                corner(k + 1, 0.0),
                corner(k + 1, HEIGHT),
                corner(k, HEIGHT),
            ],
            out,
        );
    }
    let down = [0.0, 0.0, -1.0];
    if fanned {
        let mid = SIDE / 2.0;
        let ring: Vec<[f64; 3]> = (0..4)
            .flat_map(|k| {
                let (a, b) = (corner(k, 0.0), corner(k + 1, 0.0));
                [a, [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, 0.0]]
            })
            .collect();
        m.fan([mid, mid, 0.0], &ring, down);
    } else {
        m.polygon(&[0, 1, 2, 3].map(|k| corner(k, 0.0)), down);
    }
}

/// The tray with the chamfered rectangular hole, with T-junctions (see the module's comment).
fn rect_tray() -> Part {
    let (hx, hy) = (4.5, 4.0);
    let c = SIDE / 2.0;
    let (top, mouth, floor) = (HEIGHT, HEIGHT - MOUTH, HEIGHT - DEPTH);
    let mid_depth = (mouth + floor) / 2.0;
    let mut m = Mesh::default();
    // Top face: the grid of lines through the mouth's corners and midpoints, less the mouth.
    let xs = [0.0, c - hx - MOUTH, c, c + hx + MOUTH, SIDE];
    let ys = [0.0, c - hy - MOUTH, c, c + hy + MOUTH, SIDE];
    for i in 0..4 {
        for j in 0..4 {
            if (1..3).contains(&i) && (1..3).contains(&j) {
                continue;
            }
            let (x0, x1, y0, y1) = (xs[i], xs[i + 1], ys[j], ys[j + 1]);
            m.polygon(
                &[[x0, y0, top], [x1, y0, top], [x1, y1, top], [x0, y1, top]],
                [0.0, 0.0, 1.0],
            );
        }
    }
    outer_walls_and_bottom(&mut m, true);
    // The hole's corners at height z, grown by g: −x−y, +x−y, +x+y, −x+y.
    let at = |g: f64, z: f64| {
        [
            [c - hx - g, c - hy - g, z],
            [c + hx + g, c - hy - g, z],
            [c + hx + g, c + hy + g, z],
            [c - hx - g, c + hy + g, z],
        ]
    };
    let (lip, rim, middle, bottom) = (
        at(MOUTH, top),
        at(0.0, mouth),
        at(0.0, mid_depth),
        at(0.0, floor),
    );
    // Into the hole from each side: −y, +x, +y, −x (the solid's outward normals).
    let inward = [[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]];
    for k in 0..4 {
        let j = (k + 1) % 4;
        let n = inward[k];
        m.polygon(&[lip[k], lip[j], rim[j], rim[k]], [n[0], n[1], 1.0]);
        let out = [n[0], n[1], 0.0];
        if k % 2 == 0 {
            // ±y walls: two rows, the lower one fanned from its bottom edge's midpoint.
            m.polygon(&[rim[k], rim[j], middle[j], middle[k]], out);
            let b = [
                (bottom[k][0] + bottom[j][0]) / 2.0,
                bottom[k][1],
                bottom[k][2],
            ];
            m.open_fan(b, &[bottom[j], middle[j], middle[k], bottom[k]], out);
        } else {
            m.polygon(&[rim[k], rim[j], bottom[j], bottom[k]], out);
        }
    }
    m.polygon(&bottom, [0.0, 0.0, 1.0]);
    Part {
        file: "rect_tray.obj",
        obj: m.obj(
            "rect_tray",
            &[
                "40 x 40 x 15 mm tray, blind hole 9 x 8 mm, 10 mm deep, mouth chamfered 1 mm; origin at a bottom corner",
                "T-junctions as exporters leave them: 26 vertices lie inside edges of 18 triangles",
            ],
        ),
        t_junctions: 26,
        split_triangles: 18,
    }
}

/// Corner `i` of a regular `FACETS`-gon of radius `r` around (`cx`, `cy`) at height `z`, at
/// angle `2π i / FACETS` from +x.
fn on_circle(r: f64, i: usize, (cx, cy): (f64, f64), z: f64) -> [f64; 3] {
    let a = 2.0 * PI * (i % FACETS) as f64 / FACETS as f64;
    [cx + r * a.cos(), cy + r * a.sin(), z]
}

/// The 72-sided peg, chamfered at both ends.
fn round_peg() -> Part {
    let (r, z0, length, c) = (4.0, 3.0, 50.0, 0.5);
    let o = (0.0, 0.0);
    let rings = [
        (r - c, z0),
        (r, z0 + c),
        (r, z0 + length - c),
        (r - c, z0 + length),
    ];
    let mut m = Mesh::default();
    let ring = |(r, z): (f64, f64)| -> Vec<[f64; 3]> {
        (0..FACETS).map(|i| on_circle(r, i, o, z)).collect()
    };
    m.fan([0.0, 0.0, z0], &ring(rings[0]), [0.0, 0.0, -1.0]);
    m.fan([0.0, 0.0, z0 + length], &ring(rings[3]), [0.0, 0.0, 1.0]);
    for w in rings.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        for i in 0..FACETS {
            // Every band's facets face away from the axis (the chamfers up or down too).
            let a = 2.0 * PI * (i as f64 + 0.5) / FACETS as f64;
            let out = [a.cos(), a.sin(), 0.0];
            m.polygon(
                &[
                    on_circle(lo.0, i, o, lo.1),
                    on_circle(lo.0, i + 1, o, lo.1),
                    on_circle(hi.0, i + 1, o, hi.1),
                    on_circle(hi.0, i, o, hi.1),
                ],
                out,
            );
        }
    }
    Part {
        file: "round_peg.obj",
        obj: m.obj(
            "round_peg",
            &[
                "72-sided peg, 8 mm across its corners, 50 mm long, ends chamfered 0.5 mm; origin on its axis 3 mm below its bottom face",
            ],
        ),
        t_junctions: 0,
        split_triangles: 0,
    }
}

/// Where the ray from the block's centre through corner `i` of the hole meets the block's side,
/// at height `z`: on a side's line exactly (corners at `i ≡ 9 mod 18`, 45° and so on).
fn on_square(i: usize, z: f64) -> [f64; 3] {
    let h = SIDE / 2.0;
    let a = 2.0 * PI * (i % FACETS) as f64 / FACETS as f64;
    // Sides +x, +y, −x, −y, each from its first corner (`k` = 0) counter-clockwise.
    let j = (i + FACETS / 8) % FACETS;
    let (side, k) = (j / (FACETS / 4), j % (FACETS / 4));
    let [x, y] = match (side, k) {
        (s, 0) => [[h, -h], [h, h], [-h, h], [-h, -h]][s],
        (0, _) => [h, h * a.tan()],
        (1, _) => [h / a.tan(), h],
        (2, _) => [-h, -h * a.tan()],
        _ => [-h / a.tan(), -h],
    };
    [h + x, h + y, z]
}

/// The tray with the chamfered round hole.
fn round_tray() -> Part {
    let (r, c) = (4.5, SIDE / 2.0);
    let centre = (c, c);
    let (top, mouth, floor) = (HEIGHT, HEIGHT - MOUTH, HEIGHT - DEPTH);
    let mut m = Mesh::default();
    let rings = [(r + MOUTH, top), (r, mouth), (r, floor)];
    for i in 0..FACETS {
        let a = 2.0 * PI * (i as f64 + 0.5) / FACETS as f64;
        let (ca, sa) = (-a.cos(), -a.sin());
        m.polygon(
            &[
                on_circle(rings[0].0, i, centre, top),
                on_square(i, top),
                on_square(i + 1, top),
                on_circle(rings[0].0, i + 1, centre, top),
            ],
            [0.0, 0.0, 1.0],
        );
        for (w, up) in rings.windows(2).zip([1.0, 0.0]) {
            let (hi, lo) = (w[0], w[1]);
            m.polygon(
                &[
                    on_circle(hi.0, i, centre, hi.1),
                    on_circle(hi.0, i + 1, centre, hi.1),
                    on_circle(lo.0, i + 1, centre, lo.1),
                    on_circle(lo.0, i, centre, lo.1),
                ],
                [ca, sa, up],
            );
        }
    }
    let floor_ring: Vec<[f64; 3]> = (0..FACETS)
        .map(|i| on_circle(r, i, centre, floor))
        .collect();
    m.fan([c, c, floor], &floor_ring, [0.0, 0.0, 1.0]);
    outer_walls_and_bottom(&mut m, false);
    Part {
        file: "round_tray.obj",
        obj: m.obj(
            "round_tray",
            &[
                "40 x 40 x 15 mm tray, blind 72-sided hole 9 mm across its corners, 10 mm deep, mouth chamfered 1 mm; origin at a bottom corner",
                "T-junctions as exporters leave them: 68 vertices lie inside the top edges of the outer walls' 4 upper triangles",
            ],
        ),
        t_junctions: 68,
        split_triangles: 4,
    }
}

/// Every part, in file-name order.
pub fn parts() -> Vec<Part> {
    vec![rect_peg(), rect_tray(), round_peg(), round_tray()]
}

fn main() -> std::io::Result<()> {
    let folder = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "tasks/parts".into()),
    );
    for part in parts() {
        let path = folder.join(part.file);
        std::fs::write(&path, &part.obj)?;
        println!(
            "{}: {} bytes, {} T-junctions in {} triangles",
            path.display(),
            part.obj.len(),
            part.t_junctions,
            part.split_triangles
        );
    }
    Ok(())
}
