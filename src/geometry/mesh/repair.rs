//! Repairing a triangle soup as CAD exporters and asset packs write it, before the closed-manifold
//! check: near-duplicate vertices welded, degenerate triangles dropped, T-junctions split.
//!
//! Every tolerance is [`REPAIR_TOLERANCE`] times the diagonal of the bounding box of the points
//! the triangles use, so a repair does not depend on the file's units. A repair moves no vertex
//! by more than that tolerance and leaves the surface where it was: a weld keeps the first
//! point's coordinates, a dropped triangle has no area to speak of, and a split triangle is
//! replaced by triangles covering it exactly.

use super::{MeshError, TriangleMesh, check_coordinates, repeats_a_vertex, weld_exactly};
use crate::math::{Pt3, Vec3};
use rustc_hash::{FxHashMap, FxHashSet};
use std::fmt;
use std::ops::Range;

/// The repair tolerance, relative to the bounding-box diagonal `D` of the mesh: points closer
/// than `1e-6 D` are one vertex, a triangle whose corners are all within `1e-6 D` of one line is
/// degenerate, and a vertex within `1e-6 D` of another triangle's edge (and farther than that
/// from its ends) lies on it. For a 50 mm part that is 50 nm: above the rounding of `f32` STL
/// coordinates near the part (about `6e-8` of their magnitude), far below any feature of a
/// machined part and below the contact tolerance of any task.
pub const REPAIR_TOLERANCE: f64 = 1e-6;

/// What [`TriangleMesh::repaired`] changed; all zero for a mesh that needed nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Repair {
    /// Distinct points merged into another point within the tolerance (exactly equal points,
    /// which every STL file repeats, are not counted).
    pub welded: usize,
    /// Triangles split because vertices of other triangles lie on their edges (T-junctions).
    pub split: usize,
    /// Triangles dropped as degenerate: repeating a vertex once points are welded, or with no
    /// area (corners on one line within the tolerance).
    pub dropped: usize,
}

impl Repair {
    /// Whether nothing was repaired.
    pub fn is_none(&self) -> bool {
        *self == Repair::default()
    }
}

/// `welded 12 vertices, split 40 triangles at T-junctions, dropped 3 degenerate triangles`,
/// naming only what happened; `nothing repaired` when nothing did.
impl fmt::Display for Repair {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut parts = Vec::new();
        if self.welded > 0 {
            parts.push(format!(
                "welded {}",
                plural(self.welded, "vertex", "vertices")
            ));
        }
        if self.split > 0 {
            parts.push(format!(
                "split {} at T-junctions",
                plural(self.split, "triangle", "triangles")
            ));
        }
        if self.dropped > 0 {
            parts.push(format!(
                "dropped {}",
                plural(self.dropped, "degenerate triangle", "degenerate triangles")
            ));
        }
        if parts.is_empty() {
            return f.write_str("nothing repaired");
        }
        f.write_str(&parts.join(", "))
    }
}

impl TriangleMesh {
    /// Repairs a triangle soup, then checks it as [`TriangleMesh::new`] does. In order: exactly
    /// equal points are welded; points within the tolerance of an earlier kept point are welded
    /// to it (its coordinates kept); triangles that then repeat a vertex or whose corners lie on
    /// one line are dropped; and every triangle with vertices of other triangles on its edges is
    /// split there, in order along each edge, so that neighbours share whole edges. Only edges
    /// that border one triangle, and vertices at their ends, are considered for a split: a shared
    /// edge is never split. The tolerance is [`REPAIR_TOLERANCE`] × the bounding-box diagonal, in
    /// the points' own units.
    ///
    /// A surface still open after the repair is [`MeshError::NotClosed`], naming an edge of the
    /// hole; the other errors are those of [`TriangleMesh::new`].
    pub fn repaired(
        points: Vec<[f64; 3]>,
        triangles: Vec<[usize; 3]>,
    ) -> Result<(TriangleMesh, Repair), MeshError> {
        check_coordinates(&points, &triangles)?;
        let (vertices, tris) = weld_exactly(&points, &triangles);
        let tolerance = REPAIR_TOLERANCE * diagonal(&vertices);
        let (vertices, remap, welded) = weld_near(vertices, tolerance);
        let mut kept = Vec::with_capacity(tris.len());
        for t in tris {
            let t = t.map(|v| remap[v as usize]);
            if !repeats_a_vertex(t) && !flat(&vertices, t, tolerance) {
                kept.push(t);
            }
        }
        let dropped = triangles.len() - kept.len();
        let (kept, split) = split_t_junctions(&vertices, kept, tolerance);
        let (vertices, kept) = used_in_order(&vertices, kept);
        let mesh = TriangleMesh::closed(vertices, kept)?;
        Ok((
            mesh,
            Repair {
                welded,
                split,
                dropped,
            },
        ))
    }
}

/// The diagonal of the points' bounding box (0 for no point).
fn diagonal(points: &[Pt3]) -> f64 {
    let Some(first) = points.first() else {
        return 0.0;
    };
    let (lo, hi) = points
        .iter()
        .fold((first.coords, first.coords), |(lo, hi), p| {
            (lo.inf(&p.coords), hi.sup(&p.coords))
        });
    (hi - lo).norm()
}

/// A uniform grid of cell size `h` over points, each point in the cell holding it.
struct Grid {
    h: f64,
    cells: FxHashMap<[i64; 3], Vec<u32>>,
}

impl Grid {
    fn new(h: f64) -> Self {
        Grid {
            h,
            cells: FxHashMap::default(),
        }
    }

    /// The cell holding `p`; coordinates far beyond `i64` saturate (all such points then share
    /// cells, which is slow but still right).
    fn cell(&self, p: &Pt3) -> [i64; 3] {
        [p.x, p.y, p.z].map(|c| (c / self.h).floor() as i64)
    }

    fn insert(&mut self, p: &Pt3, id: u32) {
        self.cells.entry(self.cell(p)).or_default().push(id);
    }

    /// The ids in the 27 cells around `p`'s: every point within `h` of `p` on each axis.
    fn near(&self, p: &Pt3, out: &mut Vec<u32>) {
        let c = self.cell(p);
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    if let Some(ids) = self.cells.get(&key) {
                        out.extend_from_slice(ids);
                    }
                }
            }
        }
    }
}

/// Welds each point to the earliest kept point within `tolerance` of it, if any: the kept points,
/// each input point's index among them, and how many points were welded.
fn weld_near(points: Vec<Pt3>, tolerance: f64) -> (Vec<Pt3>, Vec<u32>, usize) {
    if tolerance <= 0.0 {
        let n = points.len() as u32;
        return (points, (0..n).collect(), 0);
    }
    let mut grid = Grid::new(tolerance);
    let mut kept: Vec<Pt3> = Vec::with_capacity(points.len());
    let mut remap = Vec::with_capacity(points.len());
    let mut near = Vec::new();
    for p in &points {
        near.clear();
        grid.near(p, &mut near);
        let to = near
            .iter()
            .copied()
            .filter(|&k| (kept[k as usize] - p).norm() <= tolerance)
            .min();
        match to {
            Some(k) => remap.push(k),
            None => {
                let k = kept.len() as u32;
                grid.insert(p, k);
                kept.push(*p);
                remap.push(k);
            }
        }
    }
    let welded = points.len() - kept.len();
    (kept, remap, welded)
}

/// Whether the triangle's corners lie within `tolerance` of one line: the corner opposite its
/// longest edge is that close to the edge's line (a zero-area triangle, for tolerance 0).
fn flat(vertices: &[Pt3], t: [u32; 3], tolerance: f64) -> bool {
    let p = t.map(|v| vertices[v as usize]);
    let (k, edge) = (0..3)
        .map(|k| (k, p[(k + 1) % 3] - p[k]))
        .max_by(|a, b| a.1.norm_squared().total_cmp(&b.1.norm_squared()))
        .unwrap_or((0, Vec3::zeros()));
    let apex = p[(k + 2) % 3] - p[k];
    let length = edge.norm();
    edge.cross(&apex).norm() <= tolerance * length
}

/// Splits every triangle whose edges bordering no other triangle have vertices on them (within
/// `tolerance` of the edge, and farther than that from its ends), in order along each edge: the
/// triangles, each split one replaced in place by its pieces, and how many were split.
fn split_t_junctions(
    vertices: &[Pt3],
    triangles: Vec<[u32; 3]>,
    tolerance: f64,
) -> (Vec<[u32; 3]>, usize) {
    let directed: FxHashSet<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .collect();
    // (triangle, edge k from corner k to corner k + 1) with no triangle running it backwards.
    let open: Vec<(usize, usize)> = triangles
        .iter()
        .enumerate()
        .flat_map(|(i, t)| (0..3).map(move |k| (i, k, t[k], t[(k + 1) % 3])))
        .filter(|&(_, _, a, b)| !directed.contains(&(b, a)))
        .map(|(i, k, _, _)| (i, k))
        .collect();
    if open.is_empty() {
        return (triangles, 0);
    }
    let ends = |&(i, k): &(usize, usize)| {
        let t = triangles[i];
        (t[k], t[(k + 1) % 3])
    };
    let mut candidates: Vec<u32> = open
        .iter()
        .flat_map(|e| {
            let (a, b) = ends(e);
            [a, b]
        })
        .collect();
    candidates.sort_unstable();
    candidates.dedup();
    // Cells at least as large as the mean open edge, so an edge is sampled at a few points; and
    // at least twice the tolerance, so that a vertex within it of the edge is in the 27 cells
    // around the nearest sample (at most h/2 + tolerance ≤ h away on each axis).
    let mean = open
        .iter()
        .map(|e| {
            let (a, b) = ends(e);
            (vertices[b as usize] - vertices[a as usize]).norm()
        })
        .sum::<f64>()
        / open.len() as f64;
    let mut grid = Grid::new(mean.max(2.0 * tolerance));
    for &v in &candidates {
        grid.insert(&vertices[v as usize], v);
    }
    let mut on_edges: FxHashMap<usize, [Vec<u32>; 3]> = FxHashMap::default();
    let mut near = Vec::new();
    for &(i, k) in &open {
        let t = triangles[i];
        let (a, b) = (vertices[t[k] as usize], vertices[t[(k + 1) % 3] as usize]);
        let edge = b - a;
        let length = edge.norm();
        if length <= 2.0 * tolerance {
            continue;
        }
        let steps = (length / grid.h).ceil().min(u32::MAX as f64) as u32;
        near.clear();
        for s in 0..=steps {
            grid.near(&(a + edge * (s as f64 / steps as f64)), &mut near);
        }
        near.sort_unstable();
        near.dedup();
        let mut on: Vec<(f64, u32)> = near
            .iter()
            .copied()
            .filter(|v| !t.contains(v))
            .filter_map(|v| {
                let w = vertices[v as usize] - a;
                let along = w.dot(&edge) / length;
                let off = (w - edge * (along / length)).norm();
                let inside = along > tolerance && along < length - tolerance;
                (inside && off <= tolerance).then_some((along, v))
            })
            .collect();
        if on.is_empty() {
            continue;
        }
        on.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        on_edges.entry(i).or_default()[k] = on.into_iter().map(|(_, v)| v).collect();
    }
    let split = on_edges.len();
    let mut out = Vec::with_capacity(triangles.len() + 2 * split);
    for (i, t) in triangles.into_iter().enumerate() {
        match on_edges.remove(&i) {
            Some(on) => split_triangle(t, &on, &mut out),
            None => out.push(t),
        }
    }
    (out, split)
}

/// Appends the pieces of triangle `t` with the vertices `on[k]` on its edge from corner `k` to
/// corner `k + 1`, in order along it: each split at a vertex `x` on the edge `p0 → p1` makes
/// `(p0, x, p2)` and `(x, p1, p2)`, both wound as `t`, so the vertices on an edge become a fan
/// from the opposite corner. No recursion: an edge may carry any number of vertices.
fn split_triangle(t: [u32; 3], on: &[Vec<u32>; 3], out: &mut Vec<[u32; 3]>) {
    // For each edge of a piece: the edge of `t` it lies on and the range of that edge's
    // vertices on it (empty for an edge inside `t`).
    type Run = (usize, Range<usize>);
    let whole: [Run; 3] = [0, 1, 2].map(|k| (k, 0..on[k].len()));
    let mut work = vec![(t, whole)];
    while let Some((t, runs)) = work.pop() {
        let Some(k) = (0..3).find(|&k| !runs[k].1.is_empty()) else {
            out.push(t);
            continue;
        };
        let [(e0, r0), r1, r2] = [0, 1, 2].map(|j| runs[(k + j) % 3].clone());
        let (p0, p1, p2) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let x = on[e0][r0.start];
        let inner: Run = (0, 0..0);
        // Pushed second so that it is split first: the pieces come out in order from p0.
        work.push(([x, p1, p2], [(e0, r0.start + 1..r0.end), r1, inner.clone()]));
        work.push(([p0, x, p2], [inner.clone(), inner, r2]));
    }
}

/// The vertices the triangles use, in order of first use, and the triangles renumbered.
fn used_in_order(vertices: &[Pt3], triangles: Vec<[u32; 3]>) -> (Vec<Pt3>, Vec<[u32; 3]>) {
    let mut remap = vec![u32::MAX; vertices.len()];
    let mut used = Vec::new();
    let triangles = triangles
        .into_iter()
        .map(|t| {
            t.map(|v| {
                if remap[v as usize] == u32::MAX {
                    remap[v as usize] = used.len() as u32;
                    used.push(vertices[v as usize]);
                }
                remap[v as usize]
            })
        })
        .collect();
    (used, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::mesh::tests::cube;

    /// The unit cube with its top face (+z) fanned from points on its edge `x = 1, z = 1`
    /// (`ys` along it), which the +x face's triangle `(1, 7, 5)` does not have: T-junctions.
    fn cube_with_top_fan(ys: &[f64]) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let (mut p, t) = cube();
        // Drop the top face's two triangles (quad [4, 5, 7, 6]).
        let mut t: Vec<[usize; 3]> = t.into_iter().filter(|t| t[0] != 4).collect();
        let first = p.len();
        p.extend(ys.iter().map(|&y| [1.0, y, 1.0]));
        // The top's boundary from 5 to 7 runs through the new points; fan it from corner 4.
        let mut along: Vec<usize> = (first..first + ys.len()).collect();
        along.sort_by(|&a, &b| p[a][1].total_cmp(&p[b][1]));
        let ring: Vec<usize> = [5].into_iter().chain(along).chain([7, 6]).collect();
        for w in ring.windows(2) {
            t.push([4, w[0], w[1]]);
        }
        (p, t)
    }

    #[test]
    fn a_t_junction_is_split_and_the_volume_is_kept() {
        let (p, t) = cube_with_top_fan(&[0.5]);
        let strict = TriangleMesh::new(p.clone(), t.clone());
        assert!(
            matches!(strict, Err(MeshError::NotClosed(..))),
            "{strict:?}"
        );
        let (m, r) = TriangleMesh::repaired(p, t).unwrap();
        assert_eq!(
            r,
            Repair {
                welded: 0,
                split: 1,
                dropped: 0
            }
        );
        // 9 cube triangles, the fan of 3, and (1, 7, 5) in two.
        assert_eq!((m.vertices.len(), m.triangles.len()), (9, 14));
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn several_t_vertices_on_one_edge_are_split_in_order() {
        // Points listed out of order in the file: the split sorts them along the edge.
        let (p, t) = cube_with_top_fan(&[0.75, 0.25, 0.5]);
        let (m, r) = TriangleMesh::repaired(p, t).unwrap();
        assert_eq!((r.split, r.welded, r.dropped), (1, 0, 0));
        // 9 cube triangles, the fan of 5, and (1, 7, 5) in four.
        assert_eq!((m.vertices.len(), m.triangles.len()), (11, 9 + 5 + 4));
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn near_duplicate_vertices_are_welded() {
        let (mut p, mut t) = cube();
        p.push([1e-12, 0.0, -1e-12]);
        t[0][0] = 8;
        assert!(TriangleMesh::new(p.clone(), t.clone()).is_err());
        let (m, r) = TriangleMesh::repaired(p, t).unwrap();
        assert_eq!((r.welded, r.split, r.dropped), (1, 0, 0));
        assert_eq!(m.vertices.len(), 8);
        // The point used first (by triangle 0) keeps its coordinates; the corner is welded to it.
        assert_eq!(m.vertices[0], Pt3::new(1e-12, 0.0, -1e-12));
        assert!(!m.vertices.contains(&Pt3::origin()));
        assert!((m.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_zero_area_sliver_is_dropped_and_its_t_junction_split() {
        // The sliver (7, m, 5) along the top's edge closes the fan's T-junction on its own
        // (`new` accepts it); its middle corner is 1e-9 off the edge.
        let (mut p, mut t) = cube_with_top_fan(&[0.5]);
        p[8][0] += 1e-9;
        t.push([7, 8, 5]);
        assert!(TriangleMesh::new(p.clone(), t.clone()).is_ok());
        let (m, r) = TriangleMesh::repaired(p, t).unwrap();
        assert_eq!((r.welded, r.split, r.dropped), (0, 1, 1));
        assert_eq!(m.triangles.len(), 14);
        assert!((m.volume() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_real_hole_is_still_refused_naming_its_edge() {
        let (p, t) = cube();
        // t[0] is (0, 2, 3): its corners bound the hole.
        let hole = [p[0], p[2], p[3]];
        match TriangleMesh::repaired(p, t[1..].to_vec()) {
            Err(MeshError::NotClosed(a, b)) => {
                assert!(
                    a != b && hole.contains(&a) && hole.contains(&b),
                    "{a:?} {b:?}"
                )
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_clean_mesh_needs_nothing_and_is_what_new_makes() {
        let (p, t) = cube();
        let (m, r) = TriangleMesh::repaired(p.clone(), t.clone()).unwrap();
        assert!(r.is_none());
        assert_eq!(r.to_string(), "nothing repaired");
        assert_eq!(m, TriangleMesh::new(p, t).unwrap());
    }

    #[test]
    fn the_summary_names_only_what_happened() {
        let r = Repair {
            welded: 12,
            split: 40,
            dropped: 3,
        };
        assert_eq!(
            r.to_string(),
            "welded 12 vertices, split 40 triangles at T-junctions, dropped 3 degenerate triangles"
        );
        let one = Repair {
            welded: 0,
            split: 1,
            dropped: 1,
        };
        assert_eq!(
            one.to_string(),
            "split 1 triangle at T-junctions, dropped 1 degenerate triangle"
        );
    }
}
