//! A trial's sensed wrench against time (the paper's Figure 5), drawn with the library's
//! picture set-up ([`comply::picture`]): SVG or PNG by the file's extension.

use comply::contact::ContactKind;
use comply::math::{Pt3, Vec3};
pub use comply::picture::{DrawResult, Figure, Format, check_extension, render};
use comply::sim::{TraceRow, TrialResult};
use comply::task::Task;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// fx, fy, fz (N) and mx, my, mz (N·m) of the trial against time, one panel each: the picture's
/// bytes for `path`'s format (SVG or PNG). Draws trial `index`'s sensed wrench against time, for a goal of face–vertex contacts along
/// one line the moment about that line, and the contact state (numbered as first met).
pub fn wrench_plot(
    path: &Path,
    trial: &TrialResult,
    index: u64,
    task: &Task,
) -> anyhow::Result<Vec<u8>> {
    render(
        check_extension(path)?,
        &WrenchFigure {
            trial,
            index,
            title: &task.name,
            line: trial
                .trace
                .iter()
                .map(|r| moment_about_goal_line(task, r))
                .collect(),
            states: numbered(trial),
        },
    )
    .map_err(Into::into)
}

/// The sensed moment about the line through the goal's first two face–vertex contacts' moving
/// vertices at the row's pose (N·m, about the line's direction from the first vertex to the
/// second): zero when the contact force passes through that line, as in line contact. None
/// when the goal's vertices are not on one line (a face goal has no line of contact).
fn moment_about_goal_line(task: &Task, row: &TraceRow) -> Option<f64> {
    let goal = task.goal.as_ref()?;
    let vertices: Vec<Pt3> = goal
        .ids()
        .filter(|id| id.kind() == ContactKind::FixedFaceMovingVertex)
        .flat_map(|id| {
            task.scene
                .moving
                .shape
                .feature_vertices(id.moving_feature())
        })
        .map(|v| task.scene.moving.shape.vertices[v])
        .collect();
    let (a, b) = (*vertices.first()?, *vertices.get(1)?);
    let along = (b - a).try_normalize(1e-12)?;
    if vertices
        .iter()
        .any(|v| (v - a).cross(&along).norm() > 1e-9 * (1.0 + (v - a).norm()))
    {
        return None;
    }
    let pose = comply::math::pose_from(row.position, row.rotation);
    let (a, b) = (pose * a, pose * b);
    let axis = (b - a).try_normalize(1e-12)?;
    let f: Vec3 = row.sensed.fixed_rows::<3>(0).into();
    let m: Vec3 = row.sensed.fixed_rows::<3>(3).into();
    // The moment about point a: m − (a − p) × f, p the reference point.
    let r = a - Pt3::from(row.position);
    Some((m - r.cross(&f)).dot(&axis))
}

/// Each row's contact state, numbered 0, 1, … in the order the trial first met them (free
/// space included).
fn numbered(trial: &TrialResult) -> Vec<usize> {
    let mut seen = Vec::new();
    trial
        .trace
        .iter()
        .map(|r| match seen.iter().position(|s| *s == r.state) {
            Some(i) => i,
            None => {
                seen.push(r.state);
                seen.len() - 1
            }
        })
        .collect()
}

struct WrenchFigure<'a> {
    trial: &'a TrialResult,
    index: u64,
    title: &'a str,
    line: Vec<Option<f64>>,
    states: Vec<usize>,
}

impl Figure for WrenchFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 1160)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let trial = self.trial;
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("{}: sensed wrench, trial {}", self.title, self.index),
            ("sans-serif", 24),
        )?;
        let panels = root.split_evenly((4, 2));
        let t_end = trial.trace.last().map_or(1.0, |r| r.t).max(1e-3);
        // Panels run row by row: forces on the left, moments on the right, then the moment
        // about the goal's line of contact.
        let mut series: Vec<(&str, Vec<(f64, f64)>)> = [
            "fx (N)",
            "mx (N·m)",
            "fy (N)",
            "my (N·m)",
            "fz (N)",
            "mz (N·m)",
        ]
        .into_iter()
        .zip([0, 3, 1, 4, 2, 5])
        .map(|(name, k)| {
            (
                name,
                trial.trace.iter().map(|r| (r.t, r.sensed[k])).collect(),
            )
        })
        .collect();
        if self.line.iter().all(Option::is_some) && !self.line.is_empty() {
            series.push((
                "moment about the goal's line of contact (N·m)",
                trial
                    .trace
                    .iter()
                    .zip(&self.line)
                    .map(|(r, m)| (r.t, m.unwrap_or(0.0)))
                    .collect(),
            ));
        }
        series.push((
            "contact state (numbered as first met)",
            trial
                .trace
                .iter()
                .zip(&self.states)
                .map(|(r, &k)| (r.t, k as f64))
                .collect(),
        ));
        for (panel, (name, values)) in panels.iter().zip(series) {
            let (lo, hi) = values
                .iter()
                .fold((0.0f64, 0.0f64), |(lo, hi), &(_, v)| (lo.min(v), hi.max(v)));
            let pad = ((hi - lo) * 0.1).max(1e-3);
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(60)
                .caption(name, ("sans-serif", 18))
                .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .label_style(("sans-serif", 13))
                .draw()?;
            chart.draw_series(LineSeries::new(values, &BLUE))?;
            if let Some(tg) = trial.time_to_goal {
                chart.draw_series(LineSeries::new(
                    [(tg, lo - pad), (tg, hi + pad)],
                    RED.mix(0.5),
                ))?;
            }
        }
        Ok(())
    }
}
