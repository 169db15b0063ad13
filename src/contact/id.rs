//! The compact identity of an elementary contact: one `u32`, the same on the CPU and the GPU.

use crate::geometry::{Feature, FeatureKind, Side};

/// The kind of an elementary contact, named by which part owns which feature. A principal
/// contact ([`PrincipalKind`]) keeps the kind of the elementary contacts it groups: a fixed face
/// with moving features is `FixedFaceMovingVertex`, a moving face with fixed features
/// `MovingFaceFixedVertex`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ContactKind {
    /// `SV`: a face of the fixed piece and a vertex of the moving part.
    FixedFaceMovingVertex = 0,
    /// `SV`: a face of the moving part and a vertex of the fixed piece.
    MovingFaceFixedVertex = 1,
    /// `EE`: an edge of each.
    EdgeEdge = 2,
    /// A principal contact on a curved surface or an edge chain of either part
    /// ([`Curved`](crate::geometry::Curved)): both feature fields carry their dimension.
    Lifted = 3,
}

/// A principal contact's kind (docs/design.md §4), fixed part's element first: `FF` a fixed face
/// on a moving face, `FE` a fixed face under a moving edge, `FV` a fixed face under a moving
/// vertex, `EF` and `VF` a fixed edge or vertex on a moving face, `EE` two crossing edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PrincipalKind {
    /// A fixed face and a moving vertex: the paper's (S,V).
    FV,
    /// A fixed face and a moving edge: (S,E).
    FE,
    /// A fixed face and a moving face: (S,S).
    FF,
    /// A fixed vertex and a moving face: (V,S).
    VF,
    /// A fixed edge and a moving face: (E,S).
    EF,
    /// Two crossing edges: (E,E).
    EE,
    /// A fixed face and a moving curved surface.
    FC,
    /// A fixed curved surface and a moving vertex.
    CV,
    /// A fixed curved surface and a moving edge.
    CE,
    /// A fixed curved surface and a moving face.
    CF,
    /// Two curved surfaces.
    CC,
    /// A fixed vertex and a moving curved surface.
    VC,
    /// A fixed edge and a moving curved surface.
    EC,
}

impl PrincipalKind {
    /// The two-letter name the report writes.
    pub fn name(self) -> &'static str {
        match self {
            PrincipalKind::FV => "FV",
            PrincipalKind::FE => "FE",
            PrincipalKind::FF => "FF",
            PrincipalKind::VF => "VF",
            PrincipalKind::EF => "EF",
            PrincipalKind::EE => "EE",
            PrincipalKind::FC => "FC",
            PrincipalKind::CV => "CV",
            PrincipalKind::CE => "CE",
            PrincipalKind::CF => "CF",
            PrincipalKind::CC => "CC",
            PrincipalKind::VC => "VC",
            PrincipalKind::EC => "EC",
        }
    }

    /// The kind a two-letter name names.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "FV" => PrincipalKind::FV,
            "FE" => PrincipalKind::FE,
            "FF" => PrincipalKind::FF,
            "VF" => PrincipalKind::VF,
            "EF" => PrincipalKind::EF,
            "EE" => PrincipalKind::EE,
            "FC" => PrincipalKind::FC,
            "CV" => PrincipalKind::CV,
            "CE" => PrincipalKind::CE,
            "CF" => PrincipalKind::CF,
            "CC" => PrincipalKind::CC,
            "VC" => PrincipalKind::VC,
            "EC" => PrincipalKind::EC,
            _ => return None,
        })
    }

    /// The kind by the fixed and the moving feature's kinds; `None` for pairs that make no
    /// principal contact (a vertex or an edge against a vertex or a crossing-less edge).
    pub fn of(fixed: FeatureKind, moving: FeatureKind) -> Option<Self> {
        use FeatureKind::{Curved, Edge, Face, Vertex};
        Some(match (fixed, moving) {
            (Face, Curved) => PrincipalKind::FC,
            (Curved, Vertex) => PrincipalKind::CV,
            (Curved, Edge) => PrincipalKind::CE,
            (Curved, Face) => PrincipalKind::CF,
            (Curved, Curved) => PrincipalKind::CC,
            (Vertex, Curved) => PrincipalKind::VC,
            (Edge, Curved) => PrincipalKind::EC,
            (Face, Vertex) => PrincipalKind::FV,
            (Face, Edge) => PrincipalKind::FE,
            (Face, Face) => PrincipalKind::FF,
            (Vertex, Face) => PrincipalKind::VF,
            (Edge, Face) => PrincipalKind::EF,
            (Edge, Edge) => PrincipalKind::EE,
            _ => return None,
        })
    }
}

/// Bits of a contact's 12-bit feature field that number the feature where the kind leaves the
/// feature's dimension open (the moving feature of a fixed face, the fixed feature of a moving
/// face); the two bits above hold its dimension (0 vertex, 1 edge, 2 face, 3 curved surface, in
/// a [`ContactKind::Lifted`] id on both sides). An elementary
/// contact's dimension bits are zero, so its id is the same as before principal contacts.
pub const ELEMENT_BITS: u32 = 10;

const ELEMENT_MASK: u32 = (1 << ELEMENT_BITS) - 1;

fn dimension(kind: FeatureKind) -> u32 {
    match kind {
        FeatureKind::Vertex => 0,
        FeatureKind::Edge => 1,
        FeatureKind::Face => 2,
        FeatureKind::Curved => 3,
    }
}

fn element(field: u32) -> Feature {
    let kind = match field >> ELEMENT_BITS {
        0 => FeatureKind::Vertex,
        1 => FeatureKind::Edge,
        2 => FeatureKind::Face,
        _ => FeatureKind::Curved,
    };
    Feature {
        kind,
        index: (field & ELEMENT_MASK) as usize,
    }
}

/// The fixed and the moving feature kinds of a curved principal kind.
fn curved_sides(kind: PrincipalKind) -> (FeatureKind, FeatureKind) {
    use FeatureKind::{Curved, Edge, Face, Vertex};
    match kind {
        PrincipalKind::FC => (Face, Curved),
        PrincipalKind::CV => (Curved, Vertex),
        PrincipalKind::CE => (Curved, Edge),
        PrincipalKind::CF => (Curved, Face),
        PrincipalKind::VC => (Vertex, Curved),
        PrincipalKind::EC => (Edge, Curved),
        _ => (Curved, Curved),
    }
}

/// A contact by its features, packed into 32 bits:
/// `kind (2) | fixed piece (6) | fixed feature (12) | moving feature (12)`, high to low. The
/// feature field beside a face is `dimension (2) | index (10)` ([`ELEMENT_BITS`]), so that one id
/// names an elementary contact (`SV`, `EE`) or a principal one (`FE`, `FF`, `EF`, …).
/// Sorting ids sorts contacts canonically; a contact state is a sorted set of ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ContactId(pub u32);

impl ContactId {
    /// Packs an elementary contact. `piece` is the fixed piece's index in
    /// [`Scene::pieces`](crate::geometry::Scene::pieces); `fixed` and `moving` number the fixed
    /// piece's and the moving part's feature among their polyhedron's features of the kind
    /// `kind` gives that side (for `FixedFaceMovingVertex`: a face of the piece, a vertex of the
    /// moving part). They must fit their bits (`piece < 64`, features `< 1024`, checked in debug
    /// builds only); a loaded task guarantees it
    /// ([`Scene::MAX_PIECES`](crate::geometry::Scene::MAX_PIECES),
    /// [`Polyhedron::MAX_FEATURES`](crate::geometry::Polyhedron::MAX_FEATURES)).
    pub fn new(kind: ContactKind, piece: usize, fixed: usize, moving: usize) -> Self {
        debug_assert!(piece < 64 && fixed < 4096 && moving < 4096);
        ContactId((kind as u32) << 30 | (piece as u32) << 24 | (fixed as u32) << 12 | moving as u32)
    }

    /// Packs a principal contact of `kind` between the fixed piece's feature numbered `fixed`
    /// and the moving part's numbered `moving`, each among its polyhedron's features of the
    /// kind's dimension. `FV`, `VF` and `EE` are the elementary ids.
    pub fn principal(kind: PrincipalKind, piece: usize, fixed: usize, moving: usize) -> Self {
        debug_assert!(fixed < 1 << ELEMENT_BITS || kind == PrincipalKind::FV);
        let dim = |k: FeatureKind, i: usize| dimension(k) << ELEMENT_BITS | i as u32;
        let (contact, f, m) = match kind {
            PrincipalKind::FV => (
                ContactKind::FixedFaceMovingVertex,
                fixed as u32,
                moving as u32,
            ),
            PrincipalKind::FE => (
                ContactKind::FixedFaceMovingVertex,
                fixed as u32,
                dim(FeatureKind::Edge, moving),
            ),
            PrincipalKind::FF => (
                ContactKind::FixedFaceMovingVertex,
                fixed as u32,
                dim(FeatureKind::Face, moving),
            ),
            PrincipalKind::VF => (
                ContactKind::MovingFaceFixedVertex,
                fixed as u32,
                moving as u32,
            ),
            PrincipalKind::EF => (
                ContactKind::MovingFaceFixedVertex,
                dim(FeatureKind::Edge, fixed),
                moving as u32,
            ),
            PrincipalKind::EE => (ContactKind::EdgeEdge, fixed as u32, moving as u32),
            curved => {
                let (f, m) = curved_sides(curved);
                return Self::lifted(
                    piece,
                    Feature {
                        kind: f,
                        index: fixed,
                    },
                    Feature {
                        kind: m,
                        index: moving,
                    },
                );
            }
        };
        ContactId((contact as u32) << 30 | (piece as u32) << 24 | (f & 0xfff) << 12 | (m & 0xfff))
    }

    /// Packs a [`ContactKind::Lifted`] contact between the fixed piece's feature `fixed` and the
    /// moving part's `moving`, each numbered among its polyhedron's features of its kind (an
    /// edge chain after the edges). The canonical id of a pair one of whose features is a curved
    /// surface or a chain; [`Scene::contact`](crate::geometry::Scene::contact) picks the
    /// encoding.
    pub fn lifted(piece: usize, fixed: Feature, moving: Feature) -> Self {
        debug_assert!(fixed.index < 1 << ELEMENT_BITS && moving.index < 1 << ELEMENT_BITS);
        let field = |f: Feature| dimension(f.kind) << ELEMENT_BITS | f.index as u32;
        ContactId(
            (ContactKind::Lifted as u32) << 30
                | (piece as u32) << 24
                | (field(fixed) & 0xfff) << 12
                | (field(moving) & 0xfff),
        )
    }

    /// The kind, from the top two bits: which part's face, if either, the contact rests on.
    pub fn kind(self) -> ContactKind {
        match self.0 >> 30 {
            0 => ContactKind::FixedFaceMovingVertex,
            1 => ContactKind::MovingFaceFixedVertex,
            2 => ContactKind::EdgeEdge,
            _ => ContactKind::Lifted,
        }
    }

    /// The principal kind, from the two features' kinds.
    pub fn principal_kind(self) -> PrincipalKind {
        #[allow(
            clippy::expect_used,
            reason = "every packed id pairs a face with a vertex, edge or face, or two edges"
        )]
        PrincipalKind::of(self.fixed_feature().kind, self.moving_feature().kind)
            .expect("a packed id names a principal pair")
    }

    /// Whether the id is an elementary contact (`SV` or `EE`): one point.
    pub fn is_elementary(self) -> bool {
        self.kind() != ContactKind::Lifted
            && matches!(
                self.principal_kind(),
                PrincipalKind::FV | PrincipalKind::VF | PrincipalKind::EE
            )
    }

    /// The fixed piece's index in [`Scene::pieces`](crate::geometry::Scene::pieces).
    pub fn piece(self) -> usize {
        (self.0 >> 24 & 0x3f) as usize
    }

    /// The fixed piece's feature.
    pub fn fixed_feature(self) -> Feature {
        let field = self.0 >> 12 & 0xfff;
        match self.kind() {
            ContactKind::FixedFaceMovingVertex => Feature {
                kind: FeatureKind::Face,
                index: field as usize,
            },
            ContactKind::MovingFaceFixedVertex | ContactKind::Lifted => element(field),
            ContactKind::EdgeEdge => Feature {
                kind: FeatureKind::Edge,
                index: field as usize,
            },
        }
    }

    /// The moving part's feature.
    pub fn moving_feature(self) -> Feature {
        let field = self.0 & 0xfff;
        match self.kind() {
            ContactKind::FixedFaceMovingVertex | ContactKind::Lifted => element(field),
            ContactKind::MovingFaceFixedVertex => Feature {
                kind: FeatureKind::Face,
                index: field as usize,
            },
            ContactKind::EdgeEdge => Feature {
                kind: FeatureKind::Edge,
                index: field as usize,
            },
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
            let id = ContactId::new(kind, 63, 1023, 17);
            assert_eq!(id.kind(), kind);
            assert_eq!(id.piece(), 63);
            assert_eq!(id.fixed_feature().index, 1023);
            assert_eq!(id.moving_feature().index, 17);
            assert!(id.is_elementary());
        }
    }

    #[test]
    fn principal_ids_round_trip_their_kinds_and_features() {
        for kind in [
            PrincipalKind::FV,
            PrincipalKind::FE,
            PrincipalKind::FF,
            PrincipalKind::VF,
            PrincipalKind::EF,
            PrincipalKind::EE,
            PrincipalKind::FC,
            PrincipalKind::CV,
            PrincipalKind::CE,
            PrincipalKind::CF,
            PrincipalKind::CC,
            PrincipalKind::VC,
            PrincipalKind::EC,
        ] {
            let id = ContactId::principal(kind, 5, 1000, 1023);
            assert_eq!(id.principal_kind(), kind);
            assert_eq!(id.piece(), 5);
            assert_eq!(id.fixed_feature().index, 1000);
            assert_eq!(id.moving_feature().index, 1023);
            assert_eq!(PrincipalKind::from_name(kind.name()), Some(kind));
        }
        // The elementary kinds pack as before.
        assert_eq!(
            ContactId::principal(PrincipalKind::FV, 1, 2, 3),
            ContactId::new(ContactKind::FixedFaceMovingVertex, 1, 2, 3)
        );
        assert_eq!(
            ContactId::principal(PrincipalKind::VF, 1, 2, 3),
            ContactId::new(ContactKind::MovingFaceFixedVertex, 1, 2, 3)
        );
    }
}
