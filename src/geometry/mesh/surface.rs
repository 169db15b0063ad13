//! A closed, possibly non-convex mesh as a fixed part's own surface (docs/design.md §3): its
//! boundary features, found on the triangles as they are, with no convex decomposition.
//!
//! - A **face** is a maximal connected set of coplanar triangles (within [`FLATNESS`] of the
//!   extent): a planar region, which may be non-convex and have holes (a tray's top around a
//!   hole's mouth). Its triangles are kept as the face's cells, for the classifier's "vertex over
//!   the face" test.
//! - An **edge** is a maximal straight run of mesh edges between the same two faces where the
//!   surface is convex (the solid's dihedral angle below 180°). Concave edges (a hole's floor
//!   meeting its wall) are no features: a convex moving part touches there only with its own
//!   vertices or edges on the two faces, which the face contacts already name.
//! - A **vertex** (corner) is an end of an edge. A mesh vertex inside a face or part way along a
//!   straight edge (a T-junction's split, a triangulation's fan centre) is none.
//!
//! Labels are `f<i>`, `e<i>`, `v<i>`, in an order that depends on the geometry alone: corners by
//! their coordinates (x, then y, then z), edges by their corners' numbers, faces by their
//! area-weighted centroids (x, then y, then z).

use super::hull::merge_coplanar;
use super::{FLATNESS, MeshError, TriangleMesh};
use crate::geometry::polyhedron::{Edge, Face, Polyhedron};
use crate::math::{Pt3, Vec3};
use std::collections::{BTreeMap, HashMap};

/// Two mesh edges continue one straight edge when the sine of the angle between them is below
/// this.
const STRAIGHT: f64 = 1e-6;

/// The boundary features of `mesh` as a [`Polyhedron`] whose faces carry their triangles
/// ([`Face::cells`]). Errors when it has more features of one kind than a contact id numbers.
pub fn surface(mesh: &TriangleMesh) -> Result<Polyhedron, MeshError> {
    let v = &mesh.vertices;
    let t = &mesh.triangles;
    let tol = FLATNESS * mesh.extent();
    let cross = |tri: &[u32; 3]| {
        let [a, b, c] = tri.map(|i| v[i as usize]);
        (b - a).cross(&(c - a))
    };
    let twin: HashMap<(u32, u32), usize> = t
        .iter()
        .enumerate()
        .flat_map(|(i, tri)| (0..3).map(move |k| ((tri[k], tri[(k + 1) % 3]), i)))
        .collect();
    let neighbour = |i: usize, k: usize| -> Result<usize, MeshError> {
        let (a, b) = (t[i][k], t[i][(k + 1) % 3]);
        twin.get(&(b, a)).copied().ok_or_else(|| {
            let at = |x: u32| [v[x as usize].x, v[x as usize].y, v[x as usize].z];
            MeshError::NotClosed(at(a), at(b))
        })
    };

    // Faces: coplanar regions, grown as a hull's faces are.
    let region = merge_coplanar(v, t, tol)?;
    let regions = region.iter().max().map_or(0, |&r| r + 1);
    let area: Vec<f64> = t.iter().map(|tri| cross(tri).norm()).collect();

    // The faces' planes: area-weighted normals, through their area-weighted centroids.
    let mut weighted = vec![Vec3::zeros(); regions];
    let mut centroid = vec![Vec3::zeros(); regions];
    let mut total = vec![0.0; regions];
    for (i, tri) in t.iter().enumerate() {
        let r = region[i];
        weighted[r] += cross(tri);
        let c: Vec3 = tri.iter().map(|&k| v[k as usize].coords).sum::<Vec3>() / 3.0;
        centroid[r] += c * area[i];
        total[r] += area[i];
    }
    let normal: Vec<Vec3> = weighted.iter().map(|w| w.normalize()).collect();
    let centroid: Vec<Vec3> = centroid.iter().zip(&total).map(|(c, a)| c / *a).collect();

    // Convex mesh edges between two faces, by the faces' pair (lower first), as vertex pairs.
    let mut sharp: BTreeMap<[usize; 2], Vec<[u32; 2]>> = BTreeMap::new();
    let mut regions_at: Vec<Vec<usize>> = vec![Vec::new(); v.len()];
    for (i, tri) in t.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let r = &mut regions_at[a as usize];
            if !r.contains(&region[i]) {
                r.push(region[i]);
            }
            let j = neighbour(i, k)?;
            if region[j] == region[i] || a > b {
                continue;
            }
            // Convex where the neighbour's far vertex lies below this triangle's plane.
            let far = t[j]
                .iter()
                .copied()
                .find(|&x| x != a && x != b)
                .unwrap_or(a);
            let n = cross(tri) / area[i];
            if n.dot(&(v[far as usize] - v[a as usize])) < -tol {
                let pair = [region[i].min(region[j]), region[i].max(region[j])];
                sharp.entry(pair).or_default().push([a, b]);
            }
        }
    }

    // Straight runs of each pair's mesh edges: a run goes on through a vertex that only its two
    // faces meet, with exactly two of the pair's edges there, in line.
    let mut runs: Vec<([u32; 2], [usize; 2])> = Vec::new();
    for (&pair, list) in &sharp {
        let mut at: HashMap<u32, Vec<usize>> = HashMap::new();
        for (e, &[a, b]) in list.iter().enumerate() {
            at.entry(a).or_default().push(e);
            at.entry(b).or_default().push(e);
        }
        let direction = |e: usize| (v[list[e][1] as usize] - v[list[e][0] as usize]).normalize();
        let passes = |x: u32, e: usize| -> Option<usize> {
            let here = &at[&x];
            if here.len() != 2 || regions_at[x as usize].len() != 2 {
                return None;
            }
            let other = if here[0] == e { here[1] } else { here[0] };
            (direction(e).cross(&direction(other)).norm() < STRAIGHT).then_some(other)
        };
        let mut used = vec![false; list.len()];
        for start in 0..list.len() {
            if used[start] {
                continue;
            }
            used[start] = true;
            let mut ends = list[start];
            for end in &mut ends {
                let mut e = start;
                while let Some(next) = passes(*end, e) {
                    if used[next] {
                        break;
                    }
                    used[next] = true;
                    let [a, b] = list[next];
                    *end = if a == *end { b } else { a };
                    e = next;
                }
            }
            runs.push((ends, pair));
        }
    }

    // Corners in coordinate order, edges by corner numbers, faces by centroid.
    let mut corners: Vec<u32> = runs.iter().flat_map(|(ends, _)| *ends).collect();
    corners.sort_unstable();
    corners.dedup();
    let key = |p: &Vec3| [p.x, p.y, p.z];
    let lexicographic = |a: [f64; 3], b: [f64; 3]| {
        a[0].total_cmp(&b[0])
            .then(a[1].total_cmp(&b[1]))
            .then(a[2].total_cmp(&b[2]))
    };
    corners.sort_by(|&a, &b| lexicographic(key(&v[a as usize].coords), key(&v[b as usize].coords)));
    let mut face_order: Vec<usize> = (0..regions).collect();
    face_order.sort_by(|&a, &b| {
        lexicographic(key(&centroid[a]), key(&centroid[b]))
            .then(lexicographic(key(&normal[a]), key(&normal[b])))
    });
    let mut face_number = vec![0; regions];
    for (i, &r) in face_order.iter().enumerate() {
        face_number[r] = i;
    }
    let corner_number: HashMap<u32, usize> =
        corners.iter().enumerate().map(|(i, &c)| (c, i)).collect();
    let mut edges: Vec<Edge> = runs
        .iter()
        .map(|([a, b], [r0, r1])| {
            let (a, b) = (corner_number[a], corner_number[b]);
            let (f0, f1) = (face_number[*r0], face_number[*r1]);
            Edge {
                vertices: [a.min(b), a.max(b)],
                faces: [f0.min(f1), f0.max(f1)],
            }
        })
        .collect();
    edges.sort_by_key(|e| (e.vertices, e.faces));
    let most = corners.len().max(edges.len()).max(regions);
    if most > Polyhedron::MAX_FEATURES {
        return Err(MeshError::Hull(format!(
            "the surface has {most} features of one kind; at most {} are supported",
            Polyhedron::MAX_FEATURES
        )));
    }

    let mut cells: Vec<Vec<[Pt3; 3]>> = vec![Vec::new(); regions];
    for (i, tri) in t.iter().enumerate() {
        cells[face_number[region[i]]].push(tri.map(|k| v[k as usize]));
    }
    let mut face_corners: Vec<Vec<usize>> = vec![Vec::new(); regions];
    for e in &edges {
        for f in e.faces {
            face_corners[f].extend(e.vertices);
        }
    }
    let faces = face_order
        .iter()
        .zip(cells)
        .zip(face_corners)
        .map(|((&r, cells), mut vertices)| {
            vertices.sort_unstable();
            vertices.dedup();
            Face {
                vertices,
                normal: normal[r],
                offset: normal[r].dot(&centroid[r]),
                side_normals: Vec::new(),
                side_offsets: Vec::new(),
                cells,
            }
        })
        .collect::<Vec<_>>();
    let number = |prefix: &str, n: usize| (0..n).map(|i| format!("{prefix}{i}")).collect();
    Ok(Polyhedron {
        vertices: corners.iter().map(|&c| v[c as usize]).collect(),
        edge_labels: number("e", edges.len()),
        edges,
        face_labels: number("f", faces.len()),
        faces,
        vertex_labels: number("v", corners.len()),
        curved: crate::geometry::Curved::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 × 40 × 15 mm block with a 10 × 10 × 10 mm blind hole in the middle of its top, in
    /// metres, each planar quad split into two triangles.
    fn blind_hole() -> TriangleMesh {
        let (w, h, a, b, d) = (0.04, 0.015, 0.015, 0.025, 0.005);
        let mut p: Vec<[f64; 3]> = Vec::new();
        let mut tris: Vec<[usize; 3]> = Vec::new();
        let mut quad = |q: [[f64; 3]; 4], p: &mut Vec<[f64; 3]>| {
            let i = p.len();
            p.extend(q);
            tris.push([i, i + 1, i + 2]);
            tris.push([i, i + 2, i + 3]);
        };
        // Outer sides and bottom.
        quad([[0., 0., 0.], [0., w, 0.], [w, w, 0.], [w, 0., 0.]], &mut p);
        quad([[0., 0., 0.], [w, 0., 0.], [w, 0., h], [0., 0., h]], &mut p);
        quad([[w, 0., 0.], [w, w, 0.], [w, w, h], [w, 0., h]], &mut p);
        quad([[w, w, 0.], [0., w, 0.], [0., w, h], [w, w, h]], &mut p);
        quad([[0., w, 0.], [0., 0., 0.], [0., 0., h], [0., w, h]], &mut p);
        // The top around the mouth, as four quads.
        quad([[0., 0., h], [w, 0., h], [b, a, h], [a, a, h]], &mut p);
        quad([[w, 0., h], [w, w, h], [b, b, h], [b, a, h]], &mut p);
        quad([[w, w, h], [0., w, h], [a, b, h], [b, b, h]], &mut p);
        quad([[0., w, h], [0., 0., h], [a, a, h], [a, b, h]], &mut p);
        // The hole's walls, facing in, and its floor.
        quad([[a, a, h], [b, a, h], [b, a, d], [a, a, d]], &mut p);
        quad([[b, a, h], [b, b, h], [b, b, d], [b, a, d]], &mut p);
        quad([[b, b, h], [a, b, h], [a, b, d], [b, b, d]], &mut p);
        quad([[a, b, h], [a, a, h], [a, a, d], [a, b, d]], &mut p);
        quad([[a, a, d], [b, a, d], [b, b, d], [a, b, d]], &mut p);
        TriangleMesh::new(p, tris).unwrap()
    }

    #[test]
    fn a_blind_hole_keeps_its_floor_walls_and_rim() {
        let s = surface(&blind_hole()).unwrap();
        // Bottom, four outer sides, the top with its hole, four walls, the floor.
        assert_eq!(s.faces.len(), 11);
        // Convex edges: the outer box's 12 and the mouth's 4; the floor's 4 and the walls' 4
        // vertical corners are concave.
        assert_eq!(s.edges.len(), 16);
        assert_eq!(s.vertices.len(), 12);
        let floor = s
            .faces
            .iter()
            .find(|f| (f.normal - Vec3::z()).norm() < 1e-12 && (f.offset - 0.005).abs() < 1e-12)
            .unwrap();
        assert!(
            floor.vertices.is_empty(),
            "the floor meets only concave edges"
        );
        assert!(floor.covers(&Pt3::new(0.02, 0.02, 0.005), 0.0));
        let top = s
            .faces
            .iter()
            .find(|f| (f.normal - Vec3::z()).norm() < 1e-12 && (f.offset - 0.015).abs() < 1e-12)
            .unwrap();
        assert_eq!(top.vertices.len(), 8);
        // Over the hole is not over the top, not even grown by 1 mm; over its rim is.
        assert!(!top.covers(&Pt3::new(0.02, 0.02, 0.015), 0.001));
        assert!(!top.covers(&Pt3::new(0.0165, 0.02, 0.015), 0.001));
        assert!(top.covers(&Pt3::new(0.0145, 0.02, 0.015), 0.001));
        assert!(top.covers(&Pt3::new(0.0155, 0.02, 0.015), 0.001));
        assert!((s.volume() - (0.04 * 0.04 * 0.015 - 0.01 * 0.01 * 0.01)).abs() < 1e-15);
    }

    #[test]
    fn labels_do_not_depend_on_the_triangles_order() {
        let mesh = blind_hole();
        let mut turned = mesh.clone();
        turned.triangles.reverse();
        for t in &mut turned.triangles {
            t.rotate_left(1);
        }
        let (a, b) = (surface(&mesh).unwrap(), surface(&turned).unwrap());
        assert_eq!(a.vertices, b.vertices);
        assert_eq!(a.edges, b.edges);
        assert_eq!(a.face_labels, b.face_labels);
        for (f, g) in a.faces.iter().zip(&b.faces) {
            assert!((f.normal - g.normal).norm() < 1e-12 && (f.offset - g.offset).abs() < 1e-12);
            assert_eq!((&f.vertices, f.cells.len()), (&g.vertices, g.cells.len()));
        }
    }
}
