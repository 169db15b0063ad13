//! Elementary contacts as text: `face / vertex` for `SV`, `edge x edge` for `EE` (docs/design.md §10),
//! and as report entries (docs/design.md §11).

use super::id::{ContactId, ContactKind};
use crate::geometry::{FeatureKind, LabelError, Scene, Side};
use serde::{Deserialize, Serialize};

/// An elementary contact by feature labels, as the report writes it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum ContactLabel {
    /// A face and a vertex touching (`face / vertex`); either part may own the face.
    SV {
        /// The face's full label `part:feature`, e.g. `block:+z`.
        face: String,
        /// The vertex's full label `part:feature`, of the other part.
        vertex: String,
    },
    /// Two edges crossing (`edge x edge`), the moving part's edge first.
    EE {
        /// The full labels `part:feature`: the moving part's edge, then the fixed piece's.
        edges: [String; 2],
    },
}

impl ContactLabel {
    /// The labels of contact `id` in `scene`. Panics if `id` names a piece or feature that
    /// `scene` does not have.
    pub fn of(scene: &Scene, id: ContactId) -> Self {
        let fixed = scene.label(id.fixed_side(), id.fixed_feature());
        let moving = scene.label(Side::Moving, id.moving_feature());
        match id.kind() {
            ContactKind::FixedFaceMovingVertex => ContactLabel::SV {
                face: fixed,
                vertex: moving,
            },
            ContactKind::MovingFaceFixedVertex => ContactLabel::SV {
                face: moving,
                vertex: fixed,
            },
            ContactKind::EdgeEdge => ContactLabel::EE {
                edges: [moving, fixed],
            },
        }
    }
}

impl std::fmt::Display for ContactLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContactLabel::SV { face, vertex } => write!(f, "{face} / {vertex}"),
            ContactLabel::EE { edges: [a, b] } => write!(f, "{a} x {b}"),
        }
    }
}

/// Why a contact's text names no contact of the scene ([`parse_contact_label`]).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelledContactError {
    /// The text (held here) has neither ` / ` nor ` x `, spaces included.
    #[error("`{0}` is neither `face / vertex` nor `edge x edge`")]
    Malformed(String),
    /// A `part:feature` label on either side names no part or no feature of the scene.
    #[error(transparent)]
    Label(#[from] LabelError),
    /// Both features belong to the moving part, or both to fixed pieces; holds the text.
    #[error("`{0}`: one feature must belong to the moving part and the other to a fixed part")]
    SameSide(String),
    /// A label names a feature of the wrong kind for its place: no face before ` / `, no vertex
    /// after it, or no edge beside ` x `.
    #[error("`{text}`: expected {expected}, but `{label}` is a {}", kind_name(*found))]
    WrongKind {
        /// The whole contact text.
        text: String,
        /// The offending label, trimmed.
        label: String,
        /// What belongs in its place, as the message words it ("a face before ` / `").
        expected: &'static str,
        /// The kind of feature the label does name.
        found: FeatureKind,
    },
}

fn kind_name(k: FeatureKind) -> &'static str {
    match k {
        FeatureKind::Vertex => "vertex",
        FeatureKind::Edge => "edge",
        FeatureKind::Face => "face",
    }
}

/// Parses `face / vertex` (either part may own the face) or `edge x edge` (either order).
pub fn parse_contact_label(scene: &Scene, text: &str) -> Result<ContactId, LabelledContactError> {
    let (a, b, is_sv) = if let Some((a, b)) = text.split_once(" / ") {
        (a, b, true)
    } else if let Some((a, b)) = text.split_once(" x ") {
        (a, b, false)
    } else {
        return Err(LabelledContactError::Malformed(text.to_string()));
    };
    let (fa, fb) = (scene.resolve(a)?, scene.resolve(b)?);
    let want = |label: &str, f: crate::geometry::ResolvedFeature, kind, expected| {
        if f.feature.kind == kind {
            Ok(())
        } else {
            Err(LabelledContactError::WrongKind {
                text: text.to_string(),
                label: label.trim().to_string(),
                expected,
                found: f.feature.kind,
            })
        }
    };
    if is_sv {
        want(a, fa, FeatureKind::Face, "a face before ` / `")?;
        want(b, fb, FeatureKind::Vertex, "a vertex after ` / `")?;
    } else {
        want(a, fa, FeatureKind::Edge, "an edge on each side of ` x `")?;
        want(b, fb, FeatureKind::Edge, "an edge on each side of ` x `")?;
    }
    let (moving, fixed, moving_first) = match (fa.side, fb.side) {
        (Side::Moving, Side::Fixed(p)) => (fa.feature, (p, fb.feature), true),
        (Side::Fixed(p), Side::Moving) => (fb.feature, (p, fa.feature), false),
        _ => return Err(LabelledContactError::SameSide(text.to_string())),
    };
    let kind = match (is_sv, moving_first) {
        (false, _) => ContactKind::EdgeEdge,
        (true, true) => ContactKind::MovingFaceFixedVertex,
        (true, false) => ContactKind::FixedFaceMovingVertex,
    };
    Ok(ContactId::new(kind, fixed.0, fixed.1.index, moving.index))
}
