//! A trial's motion as an animation: the parts every few control periods, the principal
//! contacts of the state at that period highlighted, and the sensed force as an arrow at the
//! reference point, with the time, the state and the sensed wrench written above.

use super::render::{AnimationFormat, DrawResult, Figure, render_frames};
use super::sketch::{
    HIGHLIGHT, Mark, Polygon, clip_segment, draw_panel, fixed_polygons, mark_points, marks,
    moving_polygons, painter_order,
};
use super::states::cut;
use super::view::{Camera, Viewport};
use crate::contact::ContactLabel;
use crate::math::{Pt3, Vec3, pose_from};
use crate::sim::{TraceRow, TrialResult};
use crate::task::Task;
use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The most frames an animation has.
pub const MAX_FRAMES: usize = 200;
/// The largest animation file (bytes): the frames are thinned until it fits.
pub const MAX_BYTES: usize = 5 << 20;
/// A frame is drawn every this many control periods at least.
const MIN_STRIDE: usize = 3;
/// How long each frame is shown (ms).
const DELAY_MS: u32 = 60;
/// A frame's width and height (px), the text above its two panels (the whole motion's scene and
/// a close-up that follows the contacts), and the panels' margin.
const FRAME: (u32, u32) = (960, 480);
const TEXT: u32 = 70;
const MARGIN: f64 = 16.0;
/// The force arrow's colour.
const ARROW: RGBColor = RGBColor(20, 140, 60);

struct Frame {
    lines: [String; 3],
    /// The scene, the same in every frame, and the close-up around this frame's contacts.
    views: [Viewport; 2],
    polygons: Vec<Polygon>,
    marks: Vec<Mark>,
    arrow: Option<(Pt3, Pt3)>,
}

impl Figure for Frame {
    fn size(&self) -> (u32, u32) {
        FRAME
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        for (i, line) in self.lines.iter().enumerate() {
            root.draw(&Text::new(
                line.clone(),
                (10, 6 + 21 * i as i32),
                ("sans-serif", if i == 0 { 17 } else { 14 }),
            ))?;
        }
        let (_, picture) = root.split_vertically(TEXT);
        let (scene, close) = picture.split_horizontally(self.views[0].size.0);
        draw_panel(&scene, &self.views[0], &self.polygons, &self.marks)?;
        draw_panel(&close, &self.views[1], &self.polygons, &self.marks)?;
        let view = &self.views[0];
        let room = (view.size.0 as f64, view.size.1 as f64);
        if let Some((a, b)) = self.arrow
            && let Some((p, q)) = clip_segment(view.pixel(&a), view.pixel(&b), room)
        {
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let len = (dx * dx + dy * dy).sqrt();
            let px = |x: (f64, f64)| (x.0.round() as i32, x.1.round() as i32);
            scene.draw(&PathElement::new(vec![px(p), px(q)], ARROW.stroke_width(3)))?;
            if len > 4.0 {
                let (ux, uy) = (dx / len, dy / len);
                let head = 10.0f64.min(len / 2.0);
                for s in [1.0, -1.0] {
                    let side = (
                        q.0 - head * (ux - 0.5 * s * uy),
                        q.1 - head * (uy + 0.5 * s * ux),
                    );
                    scene.draw(&PathElement::new(
                        vec![px(q), px(side)],
                        ARROW.stroke_width(3),
                    ))?;
                }
            }
        }
        Ok(())
    }
}

fn state_text(task: &Task, row: &TraceRow) -> String {
    if row.state.is_empty() {
        return "free space".to_string();
    }
    let labels: Vec<String> = row
        .state
        .ids()
        .map(|id| ContactLabel::of(&task.scene, id).to_string())
        .collect();
    labels.join(", ")
}

/// The rows drawn, one every `stride` periods and the last.
fn picked(rows: usize, stride: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..rows).step_by(stride.max(1)).collect();
    if out.last() != Some(&(rows - 1)) {
        out.push(rows - 1);
    }
    out
}

fn frames(task: &Task, trial: &TrialResult, index: u64, stride: usize) -> Vec<Frame> {
    let rows = &trial.trace;
    let camera = Camera::oblique(&task.motion.direction);
    let fixed = fixed_polygons(&task.scene, &camera);
    let shape = &task.scene.moving.shape;
    let pick = picked(rows.len(), stride);
    let poses: Vec<_> = pick
        .iter()
        .map(|&i| pose_from(rows[i].position, rows[i].rotation))
        .collect();
    let reach = {
        let c = shape.centroid();
        shape
            .vertices
            .iter()
            .map(|v| (v - c).norm())
            .fold(0.0, f64::max)
    };
    let mut shown: Vec<Pt3> = Vec::new();
    for pose in &poses {
        shown.extend(shape.vertices.iter().map(|v| pose * v));
    }
    // Room below and around the part's path for what it meets.
    let grow = 0.4 * reach;
    let extra: Vec<Pt3> = shown
        .iter()
        .flat_map(|p| {
            [
                Vec3::x(),
                -Vec3::x(),
                Vec3::y(),
                -Vec3::y(),
                Vec3::z(),
                -Vec3::z(),
            ]
            .map(|d| p + d * grow)
        })
        .collect();
    shown.extend(extra);
    let panel = (FRAME.0 / 2, FRAME.1 - TEXT);
    let view = Viewport::fit(camera, shown, panel, MARGIN);
    // The close-up: a cube a third of the part's size across, at one scale in every frame.
    let span = 0.35 * reach;
    let close_scale = Viewport::fit(
        camera,
        [
            Pt3::origin(),
            Pt3::new(span, span, span),
            Pt3::new(-span, -span, -span),
        ],
        panel,
        MARGIN,
    )
    .scale;
    let outcome = match (&trial.outcome, trial.time_to_goal) {
        (Ok(()), Some(t)) => format!("goal at {t:.2} s"),
        (Ok(()), None) => "succeeded".to_string(),
        (Err(f), _) => format!("failed: {}", f.key()),
    };
    let width = (FRAME.0 as usize - 20) / 8;
    pick.iter()
        .zip(poses)
        .map(|(&i, pose)| {
            let row = &rows[i];
            let mut polygons = fixed.clone();
            polygons.extend(moving_polygons(&task.scene, &pose, &camera));
            painter_order(&mut polygons, &camera);
            let f = Vec3::new(row.sensed[0], row.sensed[1], row.sensed[2]);
            let m = Vec3::new(row.sensed[3], row.sensed[4], row.sensed[5]);
            let from = Pt3::from(row.position);
            let arrow = (f.norm() > 1e-9)
                .then(|| (from, from + f * (1.2 * reach / task.sim.f_ref.max(1e-9))));
            let last = i + 1 == rows.len();
            let marks = marks(&task.scene, &row.state, &pose, task.contact.tolerance);
            // Centred on the contacts, or in free space on the part's corner that leads along
            // the approach.
            let touched = mark_points(&marks);
            let focus = if touched.is_empty() {
                shape
                    .vertices
                    .iter()
                    .map(|v| pose * v)
                    .max_by(|a, b| {
                        a.coords
                            .dot(&task.motion.direction)
                            .total_cmp(&b.coords.dot(&task.motion.direction))
                    })
                    .unwrap_or_else(|| Pt3::from(row.position))
            } else {
                Pt3::from(touched.iter().map(|p| p.coords).sum::<Vec3>() / touched.len() as f64)
            };
            let close = Viewport {
                camera,
                scale: close_scale,
                centre: camera.screen(&focus),
                size: panel,
            };
            Frame {
                lines: [
                    format!(
                        "{}: trial {index}, t = {:.2} s{}",
                        task.name,
                        row.t,
                        if last {
                            format!(" ({outcome})")
                        } else {
                            String::new()
                        }
                    ),
                    cut(&format!("state: {}", state_text(task, row)), width),
                    format!(
                        "sensed f = ({:.2}, {:.2}, {:.2}) N, m = ({:.3}, {:.3}, {:.3}) N·m",
                        f.x, f.y, f.z, m.x, m.y, m.z
                    ),
                ],
                views: [view, close],
                polygons,
                marks,
                arrow,
            }
        })
        .collect()
}

/// Trial `index` of `task` (`trial`, recorded with its trace) as an animation: a frame every
/// few control periods (at least 3, at most [`MAX_FRAMES`] frames, thinned further until the
/// file is at most [`MAX_BYTES`]), each shown 60 ms, looping.
pub fn trial_animation(
    task: &Task,
    trial: &TrialResult,
    index: u64,
    format: AnimationFormat,
) -> Result<Vec<u8>> {
    if trial.trace.is_empty() {
        return Err(Error::Internal(format!(
            "trial {index} was run without its trace: nothing to animate"
        )));
    }
    let mut stride = MIN_STRIDE.max(trial.trace.len().div_ceil(MAX_FRAMES));
    loop {
        let f = frames(task, trial, index, stride);
        let keep = [HIGHLIGHT, ARROW, WHITE, BLACK].map(|c| [c.0, c.1, c.2]);
        let bytes = render_frames(format, &f, DELAY_MS, &keep)?;
        if bytes.len() <= MAX_BYTES {
            return Ok(bytes);
        }
        if f.len() <= 2 {
            return Err(Error::Internal(format!(
                "the animation of trial {index} is {} bytes at {} frames, over {MAX_BYTES}",
                bytes.len(),
                f.len()
            )));
        }
        stride *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::picked;

    #[test]
    fn frames_are_every_stride_and_the_last() {
        assert_eq!(picked(10, 3), vec![0, 3, 6, 9]);
        assert_eq!(picked(11, 3), vec![0, 3, 6, 9, 10]);
        assert_eq!(picked(1, 3), vec![0]);
        assert!(picked(1000, 5).len() <= 201);
    }
}
