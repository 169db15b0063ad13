//! Axis-aligned bounding boxes: the conservative culls of classification and of the sweep.

use crate::math::Pt3;

/// An axis-aligned box in world coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The lowest corner: the smallest x, y and z (m); `+∞` in each for the empty box.
    pub min: Pt3,
    /// The highest corner: the largest x, y and z (m); `−∞` in each for the empty box.
    pub max: Pt3,
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::include`].
    pub fn empty() -> Self {
        Aabb {
            min: Pt3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
            max: Pt3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }

    /// The smallest box holding every point; [`Aabb::empty`] for none.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Pt3>) -> Self {
        points.into_iter().fold(Self::empty(), |b, p| b.include(p))
    }

    /// The smallest box holding this one and `p`.
    pub fn include(self, p: &Pt3) -> Self {
        Aabb {
            min: self.min.inf(p),
            max: self.max.sup(p),
        }
    }

    /// The smallest box holding both.
    pub fn union(self, other: &Aabb) -> Self {
        Aabb {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// Whether `p` lies in the box grown by `margin` (m).
    pub fn contains(&self, p: &Pt3, margin: f64) -> bool {
        (0..3).all(|k| self.min[k] - margin <= p[k] && p[k] <= self.max[k] + margin)
    }

    /// Whether the two boxes, each grown by `margin` (m), overlap.
    pub fn overlaps(&self, other: &Aabb, margin: f64) -> bool {
        (0..3).all(|k| self.min[k] - margin <= other.max[k] && other.min[k] - margin <= self.max[k])
    }
}
