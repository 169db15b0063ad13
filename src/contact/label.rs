//! Elementary contacts as text: `face / vertex` for `SV`, `edge x edge` for `EE` (DESIGN §10),
//! and as report entries (DESIGN §11).

use super::id::{ContactId, ContactKind};
use crate::geometry::{FeatureKind, LabelError, Scene, Side};
use serde::{Deserialize, Serialize};

/// An elementary contact by feature labels, as the report writes it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum ContactLabel {
    SV {
        face: String,
        vertex: String,
    },
    /// The moving part's edge first.
    EE {
        edges: [String; 2],
    },
}

impl ContactLabel {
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

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelledContactError {
    #[error("`{0}` is neither `face / vertex` nor `edge x edge`")]
    Malformed(String),
    #[error(transparent)]
    Label(#[from] LabelError),
    #[error("`{0}`: one feature must belong to the moving part and the other to a fixed part")]
    SameSide(String),
    #[error("`{text}`: expected {expected}, but `{label}` is a {}", kind_name(*found))]
    WrongKind {
        text: String,
        label: String,
        expected: &'static str,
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
