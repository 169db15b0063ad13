//! Pictures of contact states: one state at one pose (the whole scene around the moving part and
//! a close-up of its contacts), and the grid of a report's most frequent states, each at its
//! first representative sample's touch pose.

use super::render::{DrawResult, Figure, Format, render};
use super::sketch::{
    Mark, Polygon, draw_panel, fixed_polygons, mark_points, marks, moving_polygons, painter_order,
};
use super::view::{Camera, Viewport};
use crate::contact::{ContactState, parse_contact_label};
use crate::math::{Pose, Pt3};
use crate::report::{Report, StateReport};
use crate::sample::{CpuSampler, SampleOutcome};
use crate::task::Task;
use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The margin around what a panel shows (px).
const MARGIN: f64 = 14.0;

/// One contact state drawn at one pose: two panels side by side, the scene around the moving
/// part and a close-up of the contacts, each with the contacts highlighted.
#[derive(Clone, Debug)]
pub struct StatePicture {
    /// The scene panel's and the close-up's viewports, each `(size.0 / 2, size.1)` pixels.
    pub views: [Viewport; 2],
    polygons: Vec<Polygon>,
    marks: Vec<Mark>,
    size: (u32, u32),
}

impl StatePicture {
    /// `state` of `task` with the moving part at `pose`, in a picture of `size` pixels.
    pub fn new(task: &Task, state: &ContactState, pose: &Pose, size: (u32, u32)) -> Self {
        let camera = Camera::oblique(&task.motion.direction);
        let mut polygons = fixed_polygons(&task.scene, &camera);
        polygons.extend(moving_polygons(&task.scene, pose, &camera));
        painter_order(&mut polygons, &camera);
        let marks = marks(&task.scene, state, pose, task.contact.tolerance);
        let panel = ((size.0 / 2).max(1), size.1.max(1));
        let part: Vec<Pt3> = task
            .scene
            .moving
            .shape
            .vertices
            .iter()
            .map(|v| pose * v)
            .collect();
        let reach = radius(&part);
        // The scene: the part and as much again around it.
        let around = grown(&part, reach);
        let touched = mark_points(&marks);
        // The close-up: the contacts and a fifth of the part's size around them.
        let close = if touched.is_empty() {
            grown(&part, 0.0)
        } else {
            grown(&touched, 0.2 * reach)
        };
        StatePicture {
            views: [
                Viewport::fit(camera, around, panel, MARGIN),
                Viewport::fit(camera, close, panel, MARGIN),
            ],
            polygons,
            marks,
            size,
        }
    }

    /// Where `p` (world) is drawn in each panel, in the picture's pixels (the close-up's x
    /// offset by the scene panel's width).
    pub fn pixels(&self, p: &Pt3) -> [(f64, f64); 2] {
        let offset = self.views[0].size.0 as f64;
        let (a, b) = (self.views[0].pixel(p), self.views[1].pixel(p));
        [a, (b.0 + offset, b.1)]
    }

    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (left, right) = area.split_horizontally(self.views[0].size.0);
        draw_panel(&left, &self.views[0], &self.polygons, &self.marks)?;
        draw_panel(&right, &self.views[1], &self.polygons, &self.marks)
    }
}

impl Figure for StatePicture {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        self.draw_on(root)
    }
}

/// The distance of the farthest of `points` from their mean (m).
fn radius(points: &[Pt3]) -> f64 {
    let n = points.len().max(1) as f64;
    let c = points
        .iter()
        .fold(Pt3::origin().coords, |s, p| s + p.coords)
        / n;
    points
        .iter()
        .map(|p| (p.coords - c).norm())
        .fold(0.0, f64::max)
}

/// `points` and the corners of the box around them grown by `by` (m) along every axis.
fn grown(points: &[Pt3], by: f64) -> Vec<Pt3> {
    let mut lo = Pt3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = Pt3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let mut out = points.to_vec();
    for i in 0..8 {
        let pick = |k: usize, a: f64, b: f64| if i >> k & 1 == 0 { a - by } else { b + by };
        out.push(Pt3::new(
            pick(0, lo.x, hi.x),
            pick(1, lo.y, hi.y),
            pick(2, lo.z, hi.z),
        ));
    }
    out
}

/// The touch pose of sample `index` of the sampling run `seed` of `task`, and the state it
/// classifies into; an error when that sample does not touch.
pub fn touch_of_sample(task: &Task, seed: u32, index: u64) -> Result<(Pose, Option<ContactState>)> {
    let mut touches = touches_of_samples(task, seed, &[index])?;
    touches
        .pop()
        .ok_or_else(|| Error::Internal("one sample gave no touch".into()))
}

/// [`touch_of_sample`] for each of `indices`, with one sampler (one copy of the task and one
/// sweep set-up for all of them).
fn touches_of_samples(
    task: &Task,
    seed: u32,
    indices: &[u64],
) -> Result<Vec<(Pose, Option<ContactState>)>> {
    let mut run = task.clone();
    run.sampling.seed = seed;
    let sampler = CpuSampler::new(&run);
    let mut classifier = sampler.classifier();
    indices
        .iter()
        .map(|&index| match sampler.outcome(index, &mut classifier) {
            SampleOutcome::Touch { pose, state } => Ok((pose, state)),
            _ => Err(Error::bad_input(format!(
                "sample {index} of seed {seed} does not touch in task `{}`: the report is not a run of this task",
                task.name
            ))),
        })
        .collect()
}

/// The contact state a report's state names, from its labels.
pub fn state_of_report(task: &Task, s: &StateReport) -> Result<ContactState> {
    let ids = s
        .contacts
        .iter()
        .map(|c| {
            parse_contact_label(&task.scene, &c.to_string()).map_err(|e| {
                Error::bad_input(format!("state #{}: contact `{c}`: {e}", s.id.index()))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    ContactState::from_ids(ids).ok_or_else(|| {
        Error::bad_input(format!(
            "state #{} has more contacts than a state holds",
            s.id.index()
        ))
    })
}

/// A tile's width and height (px): a caption of three lines over the two panels.
const TILE: (u32, u32) = (560, 330);
const CAPTION: u32 = 66;
const COLUMNS: usize = 3;

/// Cuts `text` to `chars` characters, ending it with `…` when cut.
pub(super) fn cut(text: &str, chars: usize) -> String {
    if text.chars().count() <= chars {
        return text.to_string();
    }
    let mut s: String = text.chars().take(chars.saturating_sub(1)).collect();
    s.push('…');
    s
}

/// The three caption lines of a report's state: id, key, form and fraction; its contacts; its
/// command (a build report's), or what the rollouts chose.
fn caption(s: &StateReport) -> [String; 3] {
    let head = format!(
        "#{}  {}  {}  {:.2} %{}",
        s.id.index(),
        s.key,
        s.form,
        100.0 * s.fraction,
        if s.goal { "  goal" } else { "" }
    );
    let contacts: Vec<String> = s.contacts.iter().map(|c| c.to_string()).collect();
    let contacts = format!(
        "{} contact{}: {}",
        contacts.len(),
        if contacts.len() == 1 { "" } else { "s" },
        contacts.join(", ")
    );
    let command = match (&s.rollouts, &s.command) {
        (Some(r), _) => format!("rollouts: {} (success {:.3})", r.action, r.success),
        (None, Some(c)) => match s.next {
            Some(Some(n)) => format!("command: {c} → #{}", n.index()),
            _ => format!("command: {c}"),
        },
        (None, None) => "no command (a sampling report)".to_string(),
    };
    let width = (TILE.0 as usize - 16) / 7;
    [
        cut(&head, width),
        cut(&contacts, width),
        cut(&command, width),
    ]
}

/// The grid of a report's most frequent states.
struct StateGrid {
    title: String,
    tiles: Vec<([String; 3], StatePicture)>,
}

impl Figure for StateGrid {
    fn size(&self) -> (u32, u32) {
        let rows = self.tiles.len().div_ceil(COLUMNS).max(1) as u32;
        let columns = self.tiles.len().clamp(1, COLUMNS) as u32;
        (TILE.0 * columns, TILE.1 * rows + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 22))?;
        for (k, (lines, picture)) in self.tiles.iter().enumerate() {
            let (row, col) = ((k / COLUMNS) as u32, (k % COLUMNS) as u32);
            let x = (col * TILE.0) as i32;
            let y = (row * TILE.1) as i32;
            let tile = root.clone().shrink((x, y), TILE);
            for (i, line) in lines.iter().enumerate() {
                tile.draw(&Text::new(
                    line.clone(),
                    (8, 6 + 20 * i as i32),
                    ("sans-serif", if i == 0 { 15 } else { 13 }),
                ))?;
            }
            let body = tile.shrink((0, CAPTION), (TILE.0, TILE.1 - CAPTION));
            picture.draw_on(&body)?;
        }
        Ok(())
    }
}

/// The picture of `report`'s `top` most frequent states of `task` (the task it is a run of),
/// each at its first representative sample's touch pose, with its principal contacts
/// highlighted and a caption of its id, key, form, fraction, contacts and command.
///
/// Bad input: a report of another task, a state without representative samples, `top` of 0.
pub fn state_grid(task: &Task, report: &Report, top: usize, format: Format) -> Result<Vec<u8>> {
    if report.task_fingerprint != task.fingerprint {
        return Err(Error::bad_input(format!(
            "the report is not a run of `{}`: its task fingerprint is {}, the task's {}",
            task.file.display(),
            if report.task_fingerprint.is_empty() {
                "none"
            } else {
                &report.task_fingerprint
            },
            task.fingerprint
        )));
    }
    if top == 0 {
        return Err(Error::bad_input("--top 0: draw at least one state"));
    }
    if report.states.is_empty() {
        return Err(Error::bad_input("the report has no contact states to draw"));
    }
    let mut order: Vec<&StateReport> = report.states.iter().collect();
    order.sort_by(|a, b| b.count.cmp(&a.count).then(a.id.cmp(&b.id)));
    order.truncate(top);
    let panel = (TILE.0, TILE.1 - CAPTION);
    let indices = order
        .iter()
        .map(|s| {
            s.representatives.first().copied().ok_or_else(|| {
                Error::bad_input(format!(
                    "state #{} has no representative samples to draw it at: the report kept none (`sampling.keep`)",
                    s.id.index()
                ))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let touches = touches_of_samples(task, report.seed, &indices)?;
    let tiles = order
        .into_iter()
        .zip(touches)
        .map(|(s, (pose, _))| {
            let state = state_of_report(task, s)?;
            Ok((caption(s), StatePicture::new(task, &state, &pose, panel)))
        })
        .collect::<Result<Vec<_>>>()?;
    let shown = tiles.len();
    render(
        format,
        &StateGrid {
            title: format!(
                "{}: the {shown} most frequent of {} contact states, each at its first representative touch",
                task.name,
                report.states.len()
            ),
            tiles,
        },
    )
}
