//! The convex hull of a point set as a labelled [`Polyhedron`] (docs/design.md §3): parry's
//! triangulated hull, with coplanar triangles merged into one planar convex face and the points
//! that are no corner (inside a face, or on a straight edge) dropped, so that a box read from a
//! mesh has 8 vertices, 12 edges and 6 faces whatever its triangulation.
//!
//! Labels are `v<i>`, `e<i>`, `f<i>`, numbered in an order that depends on the hull's geometry
//! alone (not on parry's algorithm, the file's triangulation or its format), so they are stable
//! for a given file:
//! - vertices by their coordinates in the part's frame, lexicographically: by x, then y, then z;
//! - edges by their two vertex numbers, the lower first: `(lower, higher)` lexicographically;
//! - faces by their vertex numbers sorted ascending, compared lexicographically.

use super::MeshError;
use crate::geometry::Polyhedron;
use crate::math::{Pt3, Vec3};
use parry3d_f64::math::Vector as PVec;
use std::collections::{HashMap, HashSet, VecDeque};

/// Hull triangles whose vertices lie within `FLATNESS × extent` of a face's plane join that face
/// (extent: the hull's largest bounding-box side). Generous against the f32 rounding of STL
/// coordinates (~6e-8), far below the angle between facets of any tessellated curve a CAD
/// exporter writes.
pub const FLATNESS: f64 = 1e-6;

/// A mesh whose convex hull is larger in volume by at most this fraction is convex.
pub const CONVEX_TOLERANCE: f64 = 1e-6;

/// The convex hull of `points` with merged planar faces and mesh labels.
pub fn convex_hull(points: &[Pt3]) -> Result<Polyhedron, MeshError> {
    if points.len() < 4 {
        return Err(MeshError::ZeroVolume);
    }
    let input: Vec<PVec> = points.iter().map(|p| PVec::new(p.x, p.y, p.z)).collect();
    let (hv, ht) = parry3d_f64::transformation::try_convex_hull(&input)
        .map_err(|e| MeshError::Hull(format!("{e:?}")))?;
    let hv: Vec<Pt3> = hv.iter().map(|v| Pt3::new(v.x, v.y, v.z)).collect();
    let extent = extent(&hv);
    let hull_volume: f64 = ht
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| hv[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    if hull_volume.is_nan() || hull_volume <= 1e-12 * extent.powi(3) {
        return Err(MeshError::ZeroVolume);
    }
    let tol = FLATNESS * extent;
    let regions = merge_coplanar(&hv, &ht, tol)?;
    let loops = face_loops(&ht, &regions)?;
    build(&hv, loops, 2.0 * tol)
}

fn extent(points: &[Pt3]) -> f64 {
    let (lo, hi) = points.iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
    );
    (hi - lo).max()
}

/// The region (merged planar face) of every triangle of a closed, consistently oriented set —
/// a hull, or a mesh used as its own surface (`surface.rs`): grown from the largest triangles
/// first across shared edges, a neighbour joining when its three vertices lie within `tol` of
/// the seed triangle's plane and it faces the same way. Regions are numbered from 0 in the order
/// they are grown.
pub(super) fn merge_coplanar(v: &[Pt3], t: &[[u32; 3]], tol: f64) -> Result<Vec<usize>, MeshError> {
    let mut twin: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, tri) in t.iter().enumerate() {
        for k in 0..3 {
            if twin.insert((tri[k], tri[(k + 1) % 3]), i).is_some() {
                return Err(MeshError::Hull(
                    "an edge is run twice by the triangles".into(),
                ));
            }
        }
    }
    let cross = |tri: &[u32; 3]| {
        let [a, b, c] = tri.map(|i| v[i as usize]);
        (b - a).cross(&(c - a))
    };
    let mut order: Vec<usize> = (0..t.len()).collect();
    let area: Vec<f64> = t.iter().map(|tri| cross(tri).norm()).collect();
    order.sort_by(|&a, &b| area[b].total_cmp(&area[a]).then(a.cmp(&b)));
    let mut region = vec![usize::MAX; t.len()];
    let mut next = 0;
    for &seed in &order {
        if region[seed] != usize::MAX {
            continue;
        }
        let n = cross(&t[seed]).normalize();
        let offset = n.dot(&v[t[seed][0] as usize].coords);
        let on_plane = |tri: &[u32; 3]| {
            tri.iter()
                .all(|&i| (n.dot(&v[i as usize].coords) - offset).abs() <= tol)
                && cross(tri).dot(&n) >= 0.0
        };
        region[seed] = next;
        let mut queue = VecDeque::from([seed]);
        while let Some(i) = queue.pop_front() {
            for k in 0..3 {
                let (a, b) = (t[i][k], t[i][(k + 1) % 3]);
                let j = *twin
                    .get(&(b, a))
                    .ok_or_else(|| MeshError::Hull("the triangles are not closed".into()))?;
                if region[j] == usize::MAX && on_plane(&t[j]) {
                    region[j] = next;
                    queue.push_back(j);
                }
            }
        }
        next += 1;
    }
    Ok(region)
}

/// Each region's boundary as one counter-clockwise loop of hull-vertex indices, with the
/// vertices that are no corner of the solid (met by fewer than three regions) left out.
fn face_loops(t: &[[u32; 3]], region: &[usize]) -> Result<Vec<Vec<u32>>, MeshError> {
    let owner: HashMap<(u32, u32), usize> = t
        .iter()
        .enumerate()
        .flat_map(|(i, tri)| (0..3).map(move |k| ((tri[k], tri[(k + 1) % 3]), i)))
        .collect();
    let regions = region.iter().max().map_or(0, |&r| r + 1);
    let mut around: HashMap<u32, HashSet<usize>> = HashMap::new();
    let mut next: Vec<HashMap<u32, u32>> = vec![HashMap::new(); regions];
    for (i, tri) in t.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            around.entry(a).or_default().insert(region[i]);
            if region[owner[&(b, a)]] != region[i] && next[region[i]].insert(a, b).is_some() {
                return Err(MeshError::Hull(
                    "a merged face is not a simple polygon".into(),
                ));
            }
        }
    }
    let corner = |v: u32| around[&v].len() >= 3;
    let mut loops = Vec::with_capacity(regions);
    for (r, nx) in next.iter().enumerate() {
        let start = *nx
            .keys()
            .min()
            .ok_or_else(|| MeshError::Hull(format!("merged face {r} has no boundary")))?;
        let mut l = vec![start];
        let mut at = nx[&start];
        while at != start {
            if l.len() > nx.len() {
                return Err(MeshError::Hull(
                    "a merged face is not a simple polygon".into(),
                ));
            }
            l.push(at);
            at = *nx
                .get(&at)
                .ok_or_else(|| MeshError::Hull("a merged face boundary is open".into()))?;
        }
        if l.len() != nx.len() {
            return Err(MeshError::Hull(
                "a merged face has more than one boundary".into(),
            ));
        }
        l.retain(|&v| corner(v));
        if l.len() < 3 {
            return Err(MeshError::Hull(format!(
                "merged face {r} has fewer than 3 corners"
            )));
        }
        loops.push(l);
    }
    Ok(loops)
}

/// Numbers the corners and faces in the documented order and builds the polyhedron.
fn build(hv: &[Pt3], loops: Vec<Vec<u32>>, flatness: f64) -> Result<Polyhedron, MeshError> {
    let mut corners: Vec<u32> = loops.iter().flatten().copied().collect();
    corners.sort_unstable();
    corners.dedup();
    let key = |p: &Pt3| [p.x, p.y, p.z];
    corners.sort_by(|&a, &b| {
        let (pa, pb) = (key(&hv[a as usize]), key(&hv[b as usize]));
        pa[0]
            .total_cmp(&pb[0])
            .then(pa[1].total_cmp(&pb[1]))
            .then(pa[2].total_cmp(&pb[2]))
    });
    let number: HashMap<u32, usize> = corners.iter().enumerate().map(|(i, &c)| (c, i)).collect();
    let vertices: Vec<Pt3> = corners.iter().map(|&c| hv[c as usize]).collect();
    let mut loops: Vec<Vec<usize>> = loops
        .into_iter()
        .map(|l| {
            let mut l: Vec<usize> = l.iter().map(|c| number[c]).collect();
            let first = (0..l.len()).min_by_key(|&i| l[i]).unwrap_or(0);
            l.rotate_left(first);
            l
        })
        .collect();
    loops.sort_by_cached_key(|l| {
        let mut s = l.clone();
        s.sort_unstable();
        s
    });
    let mut edges: Vec<[usize; 2]> = loops
        .iter()
        .flat_map(|l| (0..l.len()).map(|j| (l[j], l[(j + 1) % l.len()])))
        .map(|(a, b)| [a.min(b), a.max(b)])
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let edge_number: HashMap<[usize; 2], usize> =
        edges.iter().enumerate().map(|(i, &e)| (e, i)).collect();
    let vertex_labels = (0..vertices.len()).map(|i| format!("v{i}")).collect();
    let face_labels = (0..loops.len()).map(|i| format!("f{i}")).collect();
    Polyhedron::from_faces_within(
        vertices,
        loops,
        vertex_labels,
        face_labels,
        |e| format!("e{}", edge_number[&e]),
        flatness,
    )
    .map_err(|e| MeshError::Hull(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::box_polyhedron;

    fn box_points(half: [f64; 3], extra: &[[f64; 3]]) -> Vec<Pt3> {
        let mut p: Vec<Pt3> = (0..8)
            .map(|i| {
                Pt3::from(Vec3::from_fn(|k, _| {
                    if i >> k & 1 == 1 { half[k] } else { -half[k] }
                }))
            })
            .collect();
        p.extend(extra.iter().map(|e| Pt3::new(e[0], e[1], e[2])));
        p
    }

    #[test]
    fn a_box_hull_has_8_vertices_12_edges_6_faces_even_with_points_on_its_faces_and_edges() {
        let half = [0.015, 0.0175, 0.05];
        // The centre of the +z face, a point on the edge y = −, z = −, and an interior point.
        let extra = [
            [0.0, 0.0, 0.05],
            [0.003, -0.0175, -0.05],
            [0.001, 0.002, 0.003],
        ];
        let h = convex_hull(&box_points(half, &extra)).unwrap();
        assert_eq!((h.vertices.len(), h.edges.len(), h.faces.len()), (8, 12, 6));
        let b = box_polyhedron([0.03, 0.035, 0.1]).unwrap();
        assert!((h.volume() - b.volume()).abs() < 1e-15);
        for f in &h.faces {
            assert_eq!(f.vertices.len(), 4);
            assert!(b.faces.iter().any(|g| (g.normal - f.normal).norm() < 1e-12));
        }
    }

    #[test]
    fn labels_follow_the_geometric_order() {
        let h = convex_hull(&box_points([1.0, 2.0, 3.0], &[])).unwrap();
        assert_eq!(h.vertices[0], Pt3::new(-1.0, -2.0, -3.0));
        assert_eq!(h.vertices[7], Pt3::new(1.0, 2.0, 3.0));
        assert!(
            h.vertices
                .windows(2)
                .all(|w| (w[0].x, w[0].y, w[0].z) < (w[1].x, w[1].y, w[1].z))
        );
        assert_eq!(h.vertex_labels[3], "v3");
        assert_eq!(h.edges[0].vertices, [0, 1]);
        assert_eq!(h.edge_labels[0], "e0");
        // f0 is the face holding v0, v1, v2, v3: x = −1.
        let mut f0 = h.faces[0].vertices.clone();
        f0.sort_unstable();
        assert_eq!(f0, vec![0, 1, 2, 3]);
        assert!((h.faces[0].normal + Vec3::x()).norm() < 1e-12);
    }

    #[test]
    fn the_order_does_not_depend_on_the_order_of_the_points() {
        let mut p = box_points([1.0, 2.0, 3.0], &[[0.0, 0.0, 3.0], [0.5, 0.5, 0.5]]);
        let a = convex_hull(&p).unwrap();
        p.reverse();
        p.rotate_left(3);
        assert_eq!(convex_hull(&p).unwrap(), a);
    }

    #[test]
    fn a_tilted_box_with_f32_noise_still_merges_its_faces() {
        let r = nalgebra::Rotation3::from_scaled_axis(Vec3::new(0.3, -0.5, 0.7));
        let p: Vec<Pt3> = box_points([0.01, 0.02, 0.03], &[])
            .iter()
            .map(|p| (r * p).map(|c| c as f32 as f64))
            .collect();
        let h = convex_hull(&p).unwrap();
        assert_eq!((h.vertices.len(), h.edges.len(), h.faces.len()), (8, 12, 6));
    }

    #[test]
    fn a_flat_point_set_has_no_volume() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ]
        .map(|c| Pt3::new(c[0], c[1], c[2]));
        assert_eq!(convex_hull(&p), Err(MeshError::ZeroVolume));
    }

    #[test]
    fn a_prism_keeps_its_triangles_and_rectangles() {
        let mut p = Vec::new();
        for z in [0.0, 1.0] {
            p.extend([[0.0, 0.0, z], [1.0, 0.0, z], [0.0, 1.0, z]]);
        }
        let h = convex_hull(
            &p.iter()
                .map(|c| Pt3::new(c[0], c[1], c[2]))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert_eq!((h.vertices.len(), h.edges.len(), h.faces.len()), (6, 9, 5));
    }
}
