//! The contact form of a state — `(S,S)`, `(S,E)`, `(S,V)`, `(E,E)`, `(E,V)`, `(V,V)` — derived
//! from its labels alone, so that it is a function of the state.
//!
//! The contacts with one fixed piece make one principal contact of the paper's reading (a
//! state's principal contacts stand as their corner points here, [`points_of`]). On each side, every contact
//! point lies in a feature of that part: a vertex point in its vertex, a point on a face in the
//! face, an `EE` point in its edge. A point that touches several faces of one part (a vertex of
//! the other part within δ of two faces) lies in their intersection. The side's element is the
//! smallest feature containing all its points: a vertex `V`, an edge `E` or a face `S` (`S` also
//! when no single feature does). The form writes the higher-dimensional element first; several
//! principal contacts are joined by `+`, highest first.

use super::id::{ContactId, ContactKind};
use super::principal::points_of;
use super::state::ContactState;
use crate::geometry::{Feature, FeatureKind, Polyhedron, Scene, Side};
use std::collections::BTreeMap;

/// Where a contact point sits: keyed by the feature pair that makes it a single point.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum PointKey {
    MovingVertex(usize),
    FixedVertex(usize),
    Edges(usize, usize),
}

fn point_key(id: ContactId) -> PointKey {
    match id.kind() {
        ContactKind::FixedFaceMovingVertex => PointKey::MovingVertex(id.moving_feature().index),
        ContactKind::MovingFaceFixedVertex => PointKey::FixedVertex(id.fixed_feature().index),
        ContactKind::EdgeEdge => {
            PointKey::Edges(id.moving_feature().index, id.fixed_feature().index)
        }
        ContactKind::Lifted => unreachable!("points_of gives elementary contacts"),
    }
}

/// The dimension (0, 1, 2) of the smallest feature of `poly` that holds every point, given each
/// point's features on this side.
fn element_dimension(poly: &Polyhedron, points: &BTreeMap<PointKey, Vec<Feature>>) -> u8 {
    let mut union: Vec<usize> = Vec::new();
    for features in points.values() {
        let mut locus = poly.feature_vertices(features[0]);
        for f in &features[1..] {
            let vs = poly.feature_vertices(*f);
            locus.retain(|v| vs.contains(v));
        }
        if locus.is_empty() {
            locus = features
                .iter()
                .flat_map(|f| poly.feature_vertices(*f))
                .collect();
        }
        union.extend(locus);
    }
    union.sort_unstable();
    union.dedup();
    // A surface's face may have no corners at all (a blind hole's floor, bounded by concave
    // edges only): its points are on a face.
    if union.is_empty() {
        return 2;
    }
    match poly.smallest_feature_containing(&union).map(|f| f.kind) {
        Some(FeatureKind::Vertex) => 0,
        Some(FeatureKind::Edge) => 1,
        _ => 2,
    }
}

/// The form string of a state, e.g. `(S,E)` or `(S,S)+(S,S)+(S,S)`; empty for free space.
pub fn form(scene: &Scene, state: &ContactState) -> String {
    let mut by_piece: BTreeMap<usize, Vec<ContactId>> = BTreeMap::new();
    for id in state.ids().flat_map(|id| points_of(scene, id)) {
        by_piece.entry(id.piece()).or_default().push(id);
    }
    let mut parts: Vec<(u8, u8)> = by_piece
        .into_iter()
        .map(|(piece, ids)| {
            let mut fixed: BTreeMap<PointKey, Vec<Feature>> = BTreeMap::new();
            let mut moving: BTreeMap<PointKey, Vec<Feature>> = BTreeMap::new();
            for id in ids {
                fixed
                    .entry(point_key(id))
                    .or_default()
                    .push(id.fixed_feature());
                moving
                    .entry(point_key(id))
                    .or_default()
                    .push(id.moving_feature());
            }
            let f = element_dimension(scene.polyhedron(Side::Fixed(piece)), &fixed);
            let m = element_dimension(scene.polyhedron(Side::Moving), &moving);
            (f.max(m), f.min(m))
        })
        .collect();
    parts.sort_unstable_by(|a, b| b.cmp(a));
    let letter = |d: u8| ['V', 'E', 'S'][d as usize];
    parts
        .iter()
        .map(|&(a, b)| format!("({},{})", letter(a), letter(b)))
        .collect::<Vec<_>>()
        .join("+")
}
