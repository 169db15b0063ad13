//! The compact identity of an elementary contact: one `u32`, the same on the CPU and the GPU.

use crate::geometry::{Feature, FeatureKind, Side};

/// The kind of an elementary contact, named by which part owns which feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ContactKind {
    /// `SV`: a face of the fixed piece and a vertex of the moving part.
    FixedFaceMovingVertex = 0,
    /// `SV`: a face of the moving part and a vertex of the fixed piece.
    MovingFaceFixedVertex = 1,
    /// `EE`: an edge of each.
    EdgeEdge = 2,
}

/// An elementary contact by its features, packed into 32 bits:
/// `kind (2) | fixed piece (6) | fixed feature (12) | moving feature (12)`, high to low.
/// Sorting ids sorts contacts canonically; a contact state is a sorted set of ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ContactId(pub u32);

impl ContactId {
    /// Packs a contact. `piece` is the fixed piece's index in
    /// [`Scene::pieces`](crate::geometry::Scene::pieces); `fixed` and `moving` number the fixed
    /// piece's and the moving part's feature among their polyhedron's features of the kind
    /// `kind` gives that side (for `FixedFaceMovingVertex`: a face of the piece, a vertex of the
    /// moving part). They must fit their bits (`piece < 64`, features `< 4096`, checked in debug
    /// builds only); a loaded task guarantees it
    /// ([`Scene::MAX_PIECES`](crate::geometry::Scene::MAX_PIECES),
    /// [`Polyhedron::MAX_FEATURES`](crate::geometry::Polyhedron::MAX_FEATURES)).
    pub fn new(kind: ContactKind, piece: usize, fixed: usize, moving: usize) -> Self {
        debug_assert!(piece < 64 && fixed < 4096 && moving < 4096);
        ContactId((kind as u32) << 30 | (piece as u32) << 24 | (fixed as u32) << 12 | moving as u32)
    }

    /// The kind, from the top two bits.
    pub fn kind(self) -> ContactKind {
        match self.0 >> 30 {
            0 => ContactKind::FixedFaceMovingVertex,
            1 => ContactKind::MovingFaceFixedVertex,
            _ => ContactKind::EdgeEdge,
        }
    }

    /// The fixed piece's index in [`Scene::pieces`](crate::geometry::Scene::pieces).
    pub fn piece(self) -> usize {
        (self.0 >> 24 & 0x3f) as usize
    }

    /// The fixed piece's feature.
    pub fn fixed_feature(self) -> Feature {
        let kind = match self.kind() {
            ContactKind::FixedFaceMovingVertex => FeatureKind::Face,
            ContactKind::MovingFaceFixedVertex => FeatureKind::Vertex,
            ContactKind::EdgeEdge => FeatureKind::Edge,
        };
        Feature {
            kind,
            index: (self.0 >> 12 & 0xfff) as usize,
        }
    }

    /// The moving part's feature.
    pub fn moving_feature(self) -> Feature {
        let kind = match self.kind() {
            ContactKind::FixedFaceMovingVertex => FeatureKind::Vertex,
            ContactKind::MovingFaceFixedVertex => FeatureKind::Face,
            ContactKind::EdgeEdge => FeatureKind::Edge,
        };
        Feature {
            kind,
            index: (self.0 & 0xfff) as usize,
        }
    }

    /// The fixed piece as a [`Side`], for [`Scene::label`](crate::geometry::Scene::label) and
    /// [`Scene::polyhedron`](crate::geometry::Scene::polyhedron).
    pub fn fixed_side(self) -> Side {
        Side::Fixed(self.piece())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_their_fields() {
        for kind in [
            ContactKind::FixedFaceMovingVertex,
            ContactKind::MovingFaceFixedVertex,
            ContactKind::EdgeEdge,
        ] {
            let id = ContactId::new(kind, 63, 4095, 17);
            assert_eq!(id.kind(), kind);
            assert_eq!(id.piece(), 63);
            assert_eq!(id.fixed_feature().index, 4095);
            assert_eq!(id.moving_feature().index, 17);
        }
    }
}
