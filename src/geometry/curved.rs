//! Curved surfaces and curved edge chains of a tessellated part (docs/design.md §3).
//!
//! A 72-sided peg is 72 side facets, 72 edges between them and a ring of 72 vertices at each
//! end; a person sees one cylindrical side, one rim and no corners. Here the facets that meet
//! at dihedral angles below the crease angle become one *curved surface* `c<i>`; the sharp edges
//! that border one, between the same two regions and connected, become one *edge chain*
//! (numbered after the polyhedron's own edges, `e<n + i>`); an edge between two facets of one
//! surface is part of that surface, and a vertex is part of the surface all its edges lie in, or
//! of the chain that its only two sharp edges belong to. [`Curved::lift`] maps every primitive
//! feature to the feature a person names, so that contact states are the same however finely
//! the part was tessellated. A part with no facets meeting below the crease angle (every box,
//! every shipped rectangular part) has no curved features, and every feature lifts to itself.

use super::polyhedron::{Feature, FeatureKind, Polyhedron};
use std::collections::HashMap;

/// The default crease angle (rad), 20°: facets meeting at a smaller dihedral angle belong to one
/// curved surface (a 72-gon's 5°, a 36-gon's 10°), larger ones are edges (a 45° chamfer, a
/// 12-gon's 30°).
pub const DEFAULT_CREASE_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// A polyhedron's curved surfaces and edge chains, and the feature each primitive one lifts to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curved {
    /// Each curved surface's faces, ascending; surfaces ordered by their lowest face.
    pub surfaces: Vec<Vec<usize>>,
    /// Each chain's edges, ascending; chains ordered by their lowest edge. Chain `i` is the
    /// polyhedron's edge feature number `edges.len() + i`.
    pub chains: Vec<Vec<usize>>,
    /// By face: the feature it lifts to (itself, or its surface).
    pub face_lift: Vec<Feature>,
    /// By edge: itself, its surface (an edge between two facets of it) or its chain.
    pub edge_lift: Vec<Feature>,
    /// By vertex: itself, its surface, or its chain.
    pub vertex_lift: Vec<Feature>,
}

/// Union–find root of `i`, with path halving.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (root(parent, a), root(parent, b));
    if ra != rb {
        parent[ra.max(rb)] = ra.min(rb);
    }
}

/// Connected groups of `items` (ascending within, ordered by their lowest) where `linked(a, b)`
/// joins two.
fn groups(items: &[usize], linked: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..items.len()).collect();
    for i in 0..items.len() {
        for j in i + 1..items.len() {
            if linked(items[i], items[j]) {
                union(&mut parent, i, j);
            }
        }
    }
    let mut by_root: Vec<Vec<usize>> = vec![Vec::new(); items.len()];
    for (i, &item) in items.iter().enumerate() {
        let r = root(&mut parent, i);
        by_root[r].push(item);
    }
    let mut out: Vec<Vec<usize>> = by_root.into_iter().filter(|g| !g.is_empty()).collect();
    for g in &mut out {
        g.sort_unstable();
    }
    out.sort_unstable_by_key(|g| g[0]);
    out
}

/// Pairs of faces that share a mesh edge: the polyhedron's edges, and for a fixed surface's
/// planar regions the sides of their triangles that two regions share (a bore's facets meet at
/// concave edges, which are no edge features).
fn face_neighbours(poly: &Polyhedron) -> Vec<[usize; 2]> {
    let mut pairs: Vec<[usize; 2]> = poly.edges.iter().map(|e| e.faces).collect();
    type Key = [[u64; 3]; 2];
    let bits = |p: &crate::math::Pt3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut sides: HashMap<Key, Vec<usize>> = HashMap::new();
    for (fi, f) in poly.faces.iter().enumerate() {
        for cell in &f.cells {
            for k in 0..3 {
                let (a, b) = (bits(&cell[k]), bits(&cell[(k + 1) % 3]));
                let key = if a <= b { [a, b] } else { [b, a] };
                let list = sides.entry(key).or_default();
                if !list.contains(&fi) {
                    list.push(fi);
                }
            }
        }
    }
    for list in sides.values() {
        for (i, &a) in list.iter().enumerate() {
            for &b in &list[i + 1..] {
                pairs.push([a.min(b), a.max(b)]);
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

impl Curved {
    /// The curved features of `poly` with crease angle `crease` (rad): facets whose normals differ
    /// by less than it across a shared mesh edge are one surface.
    pub fn find(poly: &Polyhedron, crease: f64) -> Curved {
        let cos = crease.cos();
        let n_faces = poly.faces.len();
        let mut parent: Vec<usize> = (0..n_faces).collect();
        let mut any = false;
        for [a, b] in face_neighbours(poly) {
            if a != b && poly.faces[a].normal.dot(&poly.faces[b].normal) > cos {
                union(&mut parent, a, b);
                any = true;
            }
        }
        if !any {
            return Curved::default();
        }
        let all: Vec<usize> = (0..n_faces).collect();
        let roots: Vec<usize> = all.iter().map(|&f| root(&mut parent, f)).collect();
        let surfaces: Vec<Vec<usize>> = groups(&all, |a, b| roots[a] == roots[b])
            .into_iter()
            .filter(|g| g.len() > 1)
            .collect();
        let mut surface_of: Vec<Option<usize>> = vec![None; n_faces];
        for (s, faces) in surfaces.iter().enumerate() {
            for &f in faces {
                surface_of[f] = Some(s);
            }
        }
        let curved = |s: usize| Feature {
            kind: FeatureKind::Curved,
            index: s,
        };
        let face_lift = (0..n_faces)
            .map(|f| match surface_of[f] {
                Some(s) => curved(s),
                None => Feature {
                    kind: FeatureKind::Face,
                    index: f,
                },
            })
            .collect();
        // A face's region: its surface, or the face itself (numbered after the surfaces).
        let region = |f: usize| surface_of[f].unwrap_or(surfaces.len() + f);
        let mut edge_lift: Vec<Feature> = (0..poly.edges.len())
            .map(|index| Feature {
                kind: FeatureKind::Edge,
                index,
            })
            .collect();
        let mut bordering: HashMap<[usize; 2], Vec<usize>> = HashMap::new();
        for (e, edge) in poly.edges.iter().enumerate() {
            let [f0, f1] = edge.faces;
            match (surface_of[f0], surface_of[f1]) {
                (Some(a), Some(b)) if a == b => edge_lift[e] = curved(a),
                (None, None) => {}
                _ => {
                    let (r0, r1) = (region(f0), region(f1));
                    bordering
                        .entry([r0.min(r1), r0.max(r1)])
                        .or_default()
                        .push(e);
                }
            }
        }
        let mut chains: Vec<Vec<usize>> = bordering
            .into_values()
            .flat_map(|edges| {
                groups(&edges, |a, b| {
                    let (va, vb) = (poly.edges[a].vertices, poly.edges[b].vertices);
                    va.iter().any(|v| vb.contains(v))
                })
            })
            .collect();
        chains.sort_unstable_by_key(|c| c[0]);
        let n_edges = poly.edges.len();
        for (c, edges) in chains.iter().enumerate() {
            for &e in edges {
                edge_lift[e] = Feature {
                    kind: FeatureKind::Edge,
                    index: n_edges + c,
                };
            }
        }
        let mut incident: Vec<Vec<usize>> = vec![Vec::new(); poly.vertices.len()];
        for (e, edge) in poly.edges.iter().enumerate() {
            for &v in &edge.vertices {
                incident[v].push(e);
            }
        }
        let vertex_lift = (0..poly.vertices.len())
            .map(|v| {
                let own = Feature {
                    kind: FeatureKind::Vertex,
                    index: v,
                };
                let lifts: Vec<Feature> = incident[v].iter().map(|&e| edge_lift[e]).collect();
                let Some(first) = lifts.first() else {
                    return own;
                };
                if lifts.iter().all(|l| l == first) && first.kind == FeatureKind::Curved {
                    return *first;
                }
                let sharp: Vec<&Feature> = lifts
                    .iter()
                    .filter(|l| l.kind != FeatureKind::Curved)
                    .collect();
                match sharp[..] {
                    [a, b] if a == b && a.index >= n_edges => *a,
                    _ => own,
                }
            })
            .collect();
        Curved {
            surfaces,
            chains,
            face_lift,
            edge_lift,
            vertex_lift,
        }
    }

    /// Whether the polyhedron has no curved surface (and so no chain): every feature is its own.
    pub fn is_empty(&self) -> bool {
        self.surfaces.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::mesh::convex_hull;
    use crate::math::Pt3;

    /// A `sides`-gon prism of radius 4 mm, 10 mm long, its ends chamfered by `chamfer` (m; 0 for
    /// none), as the convex hull of its rings.
    fn prism(sides: usize, chamfer: f64) -> Polyhedron {
        let (r, h) = (0.004, 0.010);
        let mut rings = vec![(r, 0.0), (r, h)];
        if chamfer > 0.0 {
            rings = vec![
                (r - chamfer, 0.0),
                (r, chamfer),
                (r, h - chamfer),
                (r - chamfer, h),
            ];
        }
        let points: Vec<Pt3> = rings
            .iter()
            .flat_map(|&(radius, z)| {
                (0..sides).map(move |k| {
                    let a = std::f64::consts::TAU * k as f64 / sides as f64;
                    Pt3::new(radius * a.cos(), radius * a.sin(), z)
                })
            })
            .collect();
        convex_hull(&points).unwrap()
    }

    #[test]
    fn a_72_gon_peg_is_caps_two_cones_a_side_and_four_rims() {
        let p = prism(72, 0.0005);
        let c = Curved::find(&p, DEFAULT_CREASE_ANGLE);
        // The side and the two chamfer cones; the caps stay faces.
        assert_eq!(c.surfaces.len(), 3);
        let mut sizes: Vec<usize> = c.surfaces.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, vec![72, 72, 72]);
        // Cap–cone and cone–side rims at each end, each a closed ring of 72 edges.
        assert_eq!(c.chains.len(), 4);
        assert!(c.chains.iter().all(|ch| ch.len() == 72));
        // No vertex is a corner: every one lies on a rim.
        assert!(c.vertex_lift.iter().all(|l| l.kind == FeatureKind::Edge));
        assert!(c.vertex_lift.iter().all(|l| l.index >= p.edges.len()));
        // Every edge is part of a surface or a rim.
        assert!(
            c.edge_lift
                .iter()
                .all(|l| l.kind == FeatureKind::Curved || l.index >= p.edges.len())
        );
    }

    #[test]
    fn a_12_gon_and_a_box_have_no_curved_features() {
        assert!(Curved::find(&prism(12, 0.0), DEFAULT_CREASE_ANGLE).is_empty());
        let cube = crate::geometry::box_polyhedron([0.01, 0.01, 0.01]).unwrap();
        assert!(Curved::find(&cube, DEFAULT_CREASE_ANGLE).is_empty());
        // At a crease angle above 30°, the 12-gon's side is one surface.
        let c = Curved::find(&prism(12, 0.0), 35f64.to_radians());
        assert_eq!(c.surfaces.len(), 1);
        assert_eq!(c.chains.len(), 2);
    }
}
