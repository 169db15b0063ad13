//! Contacts as text — `face / other` where either part's face rests on the other's vertex, edge
//! or face, `edge x edge` for two crossing edges (docs/design.md §10) — and as report entries
//! (`{"kind": "FE", "fixed": …, "moving": …}`, docs/design.md §11).

use super::id::ContactId;
use crate::geometry::{FeatureKind, LabelError, Scene, Side};
use serde::{Deserialize, Serialize};

/// A principal contact by its kind and feature labels, as the report writes it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContactLabel {
    /// `FF`, `FE`, `FV`, `EF`, `VF`, `EE`, or with a curved surface `C` in place of a face
    /// (`CF`, `CE`, `FC`, …), the fixed part's element first.
    pub kind: String,
    /// The fixed piece's feature, `part:feature` (e.g. `block:+z`).
    pub fixed: String,
    /// The moving part's feature, `part:feature`.
    pub moving: String,
}

impl ContactLabel {
    /// The labels of contact `id` in `scene`. Panics if `id` names a piece or feature that
    /// `scene` does not have.
    pub fn of(scene: &Scene, id: ContactId) -> Self {
        ContactLabel {
            kind: id.principal_kind().name().to_string(),
            fixed: scene.label(id.fixed_side(), id.fixed_feature()),
            moving: scene.label(Side::Moving, id.moving_feature()),
        }
    }
}

/// The contact's text: the face first (the fixed part's when both are faces), then the other
/// feature, ` / ` between; two edges the moving part's first, ` x ` between.
impl std::fmt::Display for ContactLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (fixed, moving) = (&self.fixed, &self.moving);
        match self.kind.as_str() {
            "EE" => write!(f, "{moving} x {fixed}"),
            "VF" | "EF" | "VC" | "EC" => write!(f, "{moving} / {fixed}"),
            _ => write!(f, "{fixed} / {moving}"),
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
    #[error("`{text}`: expected {expected}, but `{label}` is {}", kind_name(*found))]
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
        FeatureKind::Vertex => "a vertex",
        FeatureKind::Edge => "an edge",
        FeatureKind::Face => "a face",
        FeatureKind::Curved => "a curved surface",
    }
}

/// Parses `face / other` (either part may own the face; the other feature is a vertex, an edge
/// or a face of the other part) or `edge x edge` (either order).
pub fn parse_contact_label(scene: &Scene, text: &str) -> Result<ContactId, LabelledContactError> {
    let (a, b, on_face) = if let Some((a, b)) = text.split_once(" / ") {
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
    if on_face {
        if fa.feature.kind != FeatureKind::Curved {
            want(a, fa, FeatureKind::Face, "a face before ` / `")?;
        }
    } else {
        want(a, fa, FeatureKind::Edge, "an edge on each side of ` x `")?;
        want(b, fb, FeatureKind::Edge, "an edge on each side of ` x `")?;
    }
    let (moving, (piece, fixed)) = match (fa.side, fb.side) {
        (Side::Moving, Side::Fixed(p)) => (fa.feature, (p, fb.feature)),
        (Side::Fixed(p), Side::Moving) => (fb.feature, (p, fa.feature)),
        _ => return Err(LabelledContactError::SameSide(text.to_string())),
    };
    #[allow(
        clippy::expect_used,
        reason = "one side is a face or a curved surface, or both are edges (lifted to edges or \
                  surfaces), so the pair is a principal kind"
    )]
    Ok(scene
        .contact(piece, fixed, moving)
        .expect("a face or two edges"))
}
