//! The fixed oblique view every picture uses: an orthographic camera whose picture's up is
//! against the approach, and the map from world points to pixels that fits a set of points into
//! a panel.

use crate::math::{Pt3, Vec3};

/// Azimuth of the eye about the up axis, from the first axis across the approach (rad).
const AZIMUTH: f64 = -0.95;
/// Elevation of the eye above the plane across the approach (rad).
const ELEVATION: f64 = 0.5;

/// An orthographic camera: three orthonormal world directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The picture's x axis (to the right).
    pub right: Vec3,
    /// The picture's y axis (up).
    pub up: Vec3,
    /// From the scene toward the eye: a larger `toward · p` is nearer.
    pub toward: Vec3,
}

impl Camera {
    /// The oblique view of a task whose approach is `approach` (unit, world): up is `−approach`,
    /// and the eye looks down on the plane across it from 0.5 rad above it, at an azimuth of
    /// −0.95 rad from its first axis.
    pub fn oblique(approach: &Vec3) -> Camera {
        let up = -approach.try_normalize(1e-12).unwrap_or_else(|| -Vec3::z());
        let axes = [Vec3::x(), Vec3::y(), Vec3::z()];
        let least = axes
            .iter()
            .min_by(|a, b| a.dot(&up).abs().total_cmp(&b.dot(&up).abs()))
            .copied()
            .unwrap_or_else(Vec3::x);
        let e1 = (least - up * least.dot(&up)).normalize();
        let e2 = up.cross(&e1);
        let toward =
            (e1 * AZIMUTH.cos() + e2 * AZIMUTH.sin()) * ELEVATION.cos() + up * ELEVATION.sin();
        let right = up.cross(&toward).normalize();
        Camera {
            right,
            up: toward.cross(&right),
            toward,
        }
    }

    /// `p` in the picture plane (m): right, up.
    pub fn screen(&self, p: &Pt3) -> (f64, f64) {
        (self.right.dot(&p.coords), self.up.dot(&p.coords))
    }

    /// How near `p` is to the eye (m): larger is nearer.
    pub fn depth(&self, p: &Pt3) -> f64 {
        self.toward.dot(&p.coords)
    }

    /// Whether a face of outward normal `n` faces the eye.
    pub fn sees(&self, n: &Vec3) -> bool {
        n.dot(&self.toward) > 1e-9
    }
}

/// World points to pixels of one panel: the camera, a scale and a centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// The view.
    pub camera: Camera,
    /// Pixels per metre.
    pub scale: f64,
    /// The picture-plane point (m) drawn at the panel's centre.
    pub centre: (f64, f64),
    /// The panel's width and height (px).
    pub size: (u32, u32),
}

impl Viewport {
    /// The viewport of `size` pixels that shows every one of `points` with `margin` pixels to
    /// spare on each side, at one scale for both axes (a single point, or none, is shown 1 mm
    /// across).
    pub fn fit(
        camera: Camera,
        points: impl IntoIterator<Item = Pt3>,
        size: (u32, u32),
        margin: f64,
    ) -> Viewport {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in points {
            let (x, y) = camera.screen(&p);
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        if !(lo.0.is_finite() && hi.0.is_finite()) {
            lo = (0.0, 0.0);
            hi = (0.0, 0.0);
        }
        let span = ((hi.0 - lo.0).max(1e-3), (hi.1 - lo.1).max(1e-3));
        let room = (
            (size.0 as f64 - 2.0 * margin).max(1.0),
            (size.1 as f64 - 2.0 * margin).max(1.0),
        );
        Viewport {
            camera,
            scale: (room.0 / span.0).min(room.1 / span.1),
            centre: ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0),
            size,
        }
    }

    /// The pixel where `p` is drawn: x to the right, y down, from the panel's top left corner.
    pub fn pixel(&self, p: &Pt3) -> (f64, f64) {
        let (x, y) = self.camera.screen(p);
        (
            self.size.0 as f64 / 2.0 + (x - self.centre.0) * self.scale,
            self.size.1 as f64 / 2.0 - (y - self.centre.1) * self.scale,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_is_orthonormal_and_up_is_against_the_approach() {
        for d in [
            -Vec3::z(),
            Vec3::new(1.0, -1.0, -1.0).normalize(),
            Vec3::x(),
        ] {
            let c = Camera::oblique(&d);
            assert!((c.up.dot(&-d)) > 0.8, "{d:?}: up {:?}", c.up);
            for (a, b) in [(c.right, c.up), (c.up, c.toward), (c.toward, c.right)] {
                assert!(a.dot(&b).abs() < 1e-12);
                assert!((a.norm() - 1.0).abs() < 1e-12);
            }
            assert!(c.right.cross(&c.up).dot(&c.toward) > 0.999, "right-handed");
        }
    }

    #[test]
    fn fit_shows_every_point_inside_the_margin() {
        let c = Camera::oblique(&-Vec3::z());
        let points = [
            Pt3::new(0.0, 0.0, 0.0),
            Pt3::new(0.1, 0.0, 0.0),
            Pt3::new(0.0, 0.05, 0.02),
        ];
        let v = Viewport::fit(c, points, (200, 100), 10.0);
        for p in &points {
            let (x, y) = v.pixel(p);
            assert!((10.0 - 1e-9..=190.0 + 1e-9).contains(&x), "{x}");
            assert!((10.0 - 1e-9..=90.0 + 1e-9).contains(&y), "{y}");
        }
        // A point higher up (against the approach) is higher in the picture: a smaller y.
        assert!(v.pixel(&Pt3::new(0.0, 0.0, 0.01)).1 < v.pixel(&Pt3::origin()).1);
    }
}
