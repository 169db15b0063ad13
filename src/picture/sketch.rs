//! The parts as shaded polygons drawn far to near (the painter's algorithm), and a contact
//! state's principal contacts drawn over them: a point for a vertex contact, a thick line for an
//! edge contact, a shaded patch for a face contact.
//!
//! Convex pieces and the moving part are drawn by their faces, each facing the eye. A fixed
//! surface (a non-convex mesh used as it is) is drawn by its faces' triangles, each at its own
//! depth: the painter's order is then approximate where triangles of one surface overlap in the
//! picture (a hole's far wall behind its near rim), which the oblique view keeps rare. Beyond
//! [`MAX_TRIANGLES`] facing triangles the smallest in the picture are left out.

use super::render::DrawResult;
use super::view::{Camera, Viewport};
use crate::contact::{ContactId, ContactKind, ContactState, closest_points};
use crate::geometry::{Feature, FeatureKind, Polyhedron, Scene};
use crate::math::{Pose, Pt3, Vec3};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The most fixed-surface triangles drawn in one picture.
pub const MAX_TRIANGLES: usize = 5000;

/// The fixed pieces' colours, in turn.
const FIXED: [RGBColor; 3] = [
    RGBColor(176, 176, 170),
    RGBColor(150, 156, 150),
    RGBColor(196, 190, 178),
];
/// The moving part's colour.
const MOVING: RGBColor = RGBColor(110, 152, 212);
/// The contacts' colour.
pub const HIGHLIGHT: RGBColor = RGBColor(222, 28, 28);

/// One planar polygon of a part, world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// Its corners in order around it.
    pub points: Vec<Pt3>,
    /// Its outward unit normal.
    pub normal: Vec3,
    /// Its colour before shading.
    pub colour: RGBColor,
    /// Whether its sides are drawn (a whole face's are; a surface triangle's are not, so a
    /// face's triangulation does not show).
    pub outline: bool,
}

/// A principal contact as drawn, world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Mark {
    /// A vertex contact, or where two edges cross.
    Point(Pt3),
    /// An edge contact.
    Segment(Pt3, Pt3),
    /// A face contact: the moving part's face.
    Patch(Vec<Pt3>),
    /// A contact on a curved surface or an edge chain: each of its facets or edges.
    Many(Vec<Mark>),
}

fn polygon_of(poly: &Polyhedron, face: usize, pose: Option<&Pose>, colour: RGBColor) -> Polygon {
    let f = &poly.faces[face];
    let place = |p: &Pt3| pose.map_or(*p, |q| q * p);
    Polygon {
        points: f
            .vertices
            .iter()
            .map(|&v| place(&poly.vertices[v]))
            .collect(),
        normal: pose.map_or(f.normal, |q| q.rotation * f.normal),
        colour,
        outline: true,
    }
}

/// The fixed pieces' polygons that face the eye: convex faces whole, surface faces by triangle
/// (at most [`MAX_TRIANGLES`], the largest in the picture kept); faces inside the fixed solid
/// are left out.
pub fn fixed_polygons(scene: &Scene, camera: &Camera) -> Vec<Polygon> {
    let mut out = Vec::new();
    let mut cells = Vec::new();
    for (i, piece) in scene.pieces.iter().enumerate() {
        let colour = FIXED[i % FIXED.len()];
        for (fi, face) in piece.world.faces.iter().enumerate() {
            if piece.hidden.get(fi).copied().unwrap_or(false) || !camera.sees(&face.normal) {
                continue;
            }
            if face.cells.is_empty() {
                out.push(polygon_of(&piece.world, fi, None, colour));
            } else {
                cells.extend(face.cells.iter().map(|c| Polygon {
                    points: c.to_vec(),
                    normal: face.normal,
                    colour,
                    outline: false,
                }));
            }
        }
    }
    if cells.len() > MAX_TRIANGLES {
        let area = |p: &Polygon| {
            let [a, b, c] = [0, 1, 2].map(|k| camera.screen(&p.points[k]));
            ((b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)).abs()
        };
        cells.sort_by(|a, b| area(b).total_cmp(&area(a)));
        cells.truncate(MAX_TRIANGLES);
    }
    out.extend(cells);
    out
}

/// The moving part's polygons at `pose` that face the eye.
pub fn moving_polygons(scene: &Scene, pose: &Pose, camera: &Camera) -> Vec<Polygon> {
    let shape = &scene.moving.shape;
    (0..shape.faces.len())
        .map(|f| polygon_of(shape, f, Some(pose), MOVING))
        .filter(|p| camera.sees(&p.normal))
        .collect()
}

/// Sorts `polygons` far to near: by the depth of their centroids.
pub fn painter_order(polygons: &mut [Polygon], camera: &Camera) {
    let depth = |p: &Polygon| {
        p.points.iter().map(|x| camera.depth(x)).sum::<f64>() / p.points.len().max(1) as f64
    };
    polygons.sort_by(|a, b| depth(a).total_cmp(&depth(b)));
}

fn feature_mark(poly: &Polyhedron, feature: Feature, pose: Option<&Pose>) -> Mark {
    let place = |v: usize| pose.map_or(poly.vertices[v], |q| q * poly.vertices[v]);
    match feature.kind {
        FeatureKind::Vertex => Mark::Point(place(feature.index)),
        FeatureKind::Edge if feature.index >= poly.edges.len() => Mark::Many(
            poly.curved.chains[feature.index - poly.edges.len()]
                .iter()
                .map(|&e| {
                    let [a, b] = poly.edges[e].vertices;
                    Mark::Segment(place(a), place(b))
                })
                .collect(),
        ),
        FeatureKind::Edge => {
            let [a, b] = poly.edges[feature.index].vertices;
            Mark::Segment(place(a), place(b))
        }
        FeatureKind::Face => face_patch(poly, feature.index, &place),
        FeatureKind::Curved => Mark::Many(
            poly.curved.surfaces[feature.index]
                .iter()
                .map(|&f| face_patch(poly, f, &place))
                .collect(),
        ),
    }
}

fn face_patch(poly: &Polyhedron, face: usize, place: &impl Fn(usize) -> Pt3) -> Mark {
    Mark::Patch(
        poly.faces[face]
            .vertices
            .iter()
            .map(|&v| place(v))
            .collect(),
    )
}

/// How principal contact `id` is drawn with the moving part at `pose`: its lower-dimensional
/// feature (the moving vertex, edge or face on a fixed face; the fixed vertex or edge on a
/// moving face); a face–face contact is the moving part's face, and an edge–edge contact the
/// point where the edges come closest; a contact on a curved surface or an edge chain, the marks
/// of its elementary contacts within `delta` (m) at `pose`.
pub fn mark(scene: &Scene, id: ContactId, pose: &Pose, delta: f64) -> Mark {
    let moving = &scene.moving.shape;
    let fixed = &scene.pieces[id.piece()].world;
    match id.kind() {
        ContactKind::FixedFaceMovingVertex => feature_mark(moving, id.moving_feature(), Some(pose)),
        ContactKind::MovingFaceFixedVertex => match id.fixed_feature().kind {
            FeatureKind::Face => feature_mark(moving, id.moving_feature(), Some(pose)),
            _ => feature_mark(fixed, id.fixed_feature(), None),
        },
        // On a curved surface or an edge chain: where it touches, the pose's own elementary
        // contacts that make it up (a whole rim drawn would hide which side of it is loaded).
        ContactKind::Lifted => Mark::Many(
            crate::contact::elementary_of(scene, id, pose, delta, crate::contact::Expansion::Own)
                .into_iter()
                .map(|e| mark(scene, e, pose, delta))
                .collect(),
        ),
        ContactKind::EdgeEdge => {
            let [a, b] = moving.edges[id.moving_feature().index].vertices;
            let [c, d] = fixed.edges[id.fixed_feature().index].vertices;
            let (p, q) = closest_points(
                pose * moving.vertices[a],
                pose * moving.vertices[b],
                fixed.vertices[c],
                fixed.vertices[d],
            );
            Mark::Point(Pt3::from((p.coords + q.coords) / 2.0))
        }
    }
}

/// The marks of every principal contact of `state` at `pose`, contact tolerance `delta` (m).
pub fn marks(scene: &Scene, state: &ContactState, pose: &Pose, delta: f64) -> Vec<Mark> {
    state.ids().map(|id| mark(scene, id, pose, delta)).collect()
}

/// The points a close-up of `marks` must show.
pub fn mark_points(marks: &[Mark]) -> Vec<Pt3> {
    marks
        .iter()
        .flat_map(|m| match m {
            Mark::Point(p) => vec![*p],
            Mark::Segment(a, b) => vec![*a, *b],
            Mark::Patch(ps) => ps.clone(),
            Mark::Many(ms) => mark_points(ms),
        })
        .collect()
}

fn shade(colour: RGBColor, normal: &Vec3, camera: &Camera) -> RGBColor {
    let light = (camera.toward * 0.6 + camera.up * 0.7 + camera.right * 0.25).normalize();
    let k = 0.62 + 0.38 * normal.dot(&light).max(0.0);
    let c = |x: u8| (x as f64 * k).round().clamp(0.0, 255.0) as u8;
    RGBColor(c(colour.0), c(colour.1), c(colour.2))
}

/// `points` (px) clipped to the rectangle `[0, w] × [0, h]` (Sutherland–Hodgman).
fn clip(points: Vec<(f64, f64)>, (w, h): (f64, f64)) -> Vec<(f64, f64)> {
    let planes: [(f64, f64, f64); 4] = [
        (1.0, 0.0, 0.0),
        (-1.0, 0.0, -w),
        (0.0, 1.0, 0.0),
        (0.0, -1.0, -h),
    ];
    let mut out = points;
    for (a, b, c) in planes {
        let inside = |p: &(f64, f64)| a * p.0 + b * p.1 >= c;
        let input = std::mem::take(&mut out);
        for (i, p) in input.iter().enumerate() {
            let q = &input[(i + 1) % input.len()];
            let (pin, qin) = (inside(p), inside(q));
            if pin {
                out.push(*p);
            }
            if pin != qin {
                let (dp, dq) = (a * p.0 + b * p.1 - c, a * q.0 + b * q.1 - c);
                let t = dp / (dp - dq);
                out.push((p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t));
            }
        }
    }
    out
}

/// The segment `a b` (px) clipped to `[0, w] × [0, h]` (Liang–Barsky), if any of it is inside.
pub fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (w, h): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0), (dx, w - a.0), (-dy, a.1), (dy, h - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + dx * t0, a.1 + dy * t0),
        (a.0 + dx * t1, a.1 + dy * t1),
    ))
}

fn px(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// A clipped polygon's pixel path, with repeated corners dropped, and whether it is wide enough
/// to fill: plotters' scan-line fill of a polygon under a pixel wide, its corners rounded to
/// whole pixels, can spill along a scan line, so such a sliver (a face seen edge-on) is drawn by
/// its outline alone.
fn pixel_path(points: &[(f64, f64)]) -> (Vec<(i32, i32)>, bool) {
    let mut path: Vec<(i32, i32)> = points.iter().copied().map(px).collect();
    path.dedup();
    while path.len() > 1 && path.first() == path.last() {
        path.pop();
    }
    let n = points.len();
    let (mut area, mut perimeter) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        area += a.0 * b.1 - b.0 * a.1;
        perimeter += ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    }
    // Twice the area over the perimeter is about a sliver's width.
    let wide = path.len() >= 3 && area.abs() >= 0.5 * perimeter;
    (path, wide)
}

/// Draws the closed loop `path` side by side: plotters joins a thick polyline's sides with
/// unlimited mitres, which spike far out at a sliver's sharp corners.
fn draw_loop<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    path: &[(i32, i32)],
    style: ShapeStyle,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for (i, &a) in path.iter().enumerate() {
        let b = path[(i + 1) % path.len()];
        area.draw(&PathElement::new(vec![a, b], style))?;
    }
    Ok(())
}

/// Draws one contact mark on `area` through `view`, clipped to `size` (px).
fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &Viewport,
    m: &Mark,
    size: (f64, f64),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    match m {
        Mark::Patch(ps) => {
            let pts = clip(ps.iter().map(|x| view.pixel(x)).collect(), size);
            let (path, wide) = pixel_path(&pts);
            if !path.is_empty() {
                if wide {
                    area.draw(&plotters::element::Polygon::new(
                        path.clone(),
                        HIGHLIGHT.mix(0.5).filled(),
                    ))?;
                }
                draw_loop(area, &path, HIGHLIGHT.stroke_width(3))?;
            }
        }
        Mark::Segment(a, b) => {
            if let Some((a, b)) = clip_segment(view.pixel(a), view.pixel(b), size) {
                area.draw(&PathElement::new(
                    vec![px(a), px(b)],
                    HIGHLIGHT.stroke_width(5),
                ))?;
            }
        }
        Mark::Many(ms) => {
            for m in ms {
                draw_mark(area, view, m, size)?;
            }
        }
        Mark::Point(p) => {
            let q = view.pixel(p);
            if (0.0..=size.0).contains(&q.0) && (0.0..=size.1).contains(&q.1) {
                area.draw(&Circle::new(px(q), 6, HIGHLIGHT.filled()))?;
                area.draw(&Circle::new(px(q), 6, WHITE.stroke_width(1)))?;
            }
        }
    }
    Ok(())
}

/// Draws `polygons` (already in painter's order) and then `marks` on `area` through `view`,
/// everything clipped to the area, with a thin frame around it.
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &Viewport,
    polygons: &[Polygon],
    marks: &[Mark],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let size = (view.size.0 as f64, view.size.1 as f64);
    for p in polygons {
        let pts = clip(p.points.iter().map(|x| view.pixel(x)).collect(), size);
        if pts.len() < 3 {
            continue;
        }
        let colour = shade(p.colour, &p.normal, &view.camera);
        let (path, wide) = pixel_path(&pts);
        if path.is_empty() {
            continue;
        }
        if wide {
            area.draw(&plotters::element::Polygon::new(
                path.clone(),
                colour.filled(),
            ))?;
        }
        let edge = if p.outline {
            RGBColor(60, 60, 60).stroke_width(1)
        } else {
            colour.stroke_width(1)
        };
        let mut closed = path;
        closed.push(closed[0]);
        area.draw(&PathElement::new(closed, edge))?;
    }
    for m in marks {
        draw_mark(area, view, m, size)?;
    }
    let (w, h) = (view.size.0 as i32 - 1, view.size.1 as i32 - 1);
    area.draw(&PathElement::new(
        vec![(0, 0), (w, 0), (w, h), (0, h), (0, 0)],
        RGBColor(200, 200, 200).stroke_width(1),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_what_is_inside() {
        let square = vec![(-10.0, -10.0), (50.0, -10.0), (50.0, 50.0), (-10.0, 50.0)];
        let c = clip(square, (20.0, 30.0));
        for p in &c {
            assert!(
                (0.0..=20.0).contains(&p.0) && (0.0..=30.0).contains(&p.1),
                "{p:?}"
            );
        }
        assert_eq!(c.len(), 4);
        assert!(clip(vec![(30.0, 0.0), (40.0, 0.0), (40.0, 10.0)], (20.0, 30.0)).is_empty());
        let s = clip_segment((-10.0, 5.0), (30.0, 5.0), (20.0, 30.0)).unwrap();
        assert_eq!(s, ((0.0, 5.0), (20.0, 5.0)));
        assert!(clip_segment((-10.0, -5.0), (30.0, -5.0), (20.0, 30.0)).is_none());
    }
}
