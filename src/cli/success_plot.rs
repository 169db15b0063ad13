//! `comply plot S1.json S2.json … --out F.svg|png`: campaign reports (`comply-sim/1`) of one
//! task on the same seed, each controller's fraction of trials succeeded within a time budget
//! `t` against `t`, on one figure.

use super::plot::{DrawResult, Figure};
use super::report_plot::PALETTE;
use comply::sim::SimReport;
use plotters::coord::Shift;
use plotters::prelude::*;

pub struct SuccessFigure {
    title: String,
    /// Each report's legend and its curve: `(t, fraction succeeded by t)` at every success.
    curves: Vec<(String, Vec<(f64, f64)>)>,
    t_end: f64,
}

/// The figure of `reports` (named as given, for errors): all of one task, seed and trial count,
/// else bad input naming the first that differs.
pub fn success_figure(reports: &[(String, SimReport)]) -> Result<SuccessFigure, comply::Error> {
    let Some((first_name, first)) = reports.first() else {
        return Err(comply::Error::bad_input("no campaign report to draw"));
    };
    for (name, r) in &reports[1..] {
        if (r.task.as_str(), r.seed, r.trials) != (first.task.as_str(), first.seed, first.trials) {
            return Err(comply::Error::bad_input(format!(
                "`{name}` is {} trials of `{}` on seed {}, `{first_name}` {} of `{}` on seed {}: compare campaigns of one task on the same seeds",
                r.trials, r.task, r.seed, first.trials, first.task, first.seed
            )));
        }
    }
    let mut t_end: f64 = 0.0;
    let curves = reports
        .iter()
        .map(|(_, r)| {
            let mut times: Vec<f64> = r.success_times_s.iter().flatten().copied().collect();
            times.sort_by(f64::total_cmp);
            t_end = t_end.max(times.last().copied().unwrap_or(0.0));
            let n = r.trials.max(1) as f64;
            let mut points = vec![(0.0, 0.0)];
            for (i, t) in times.iter().enumerate() {
                points.push((*t, i as f64 / n));
                points.push((*t, (i + 1) as f64 / n));
            }
            let who = if r.controller == "map" {
                let file = std::path::Path::new(&r.map)
                    .file_name()
                    .map_or(r.map.clone(), |f| f.to_string_lossy().into_owned());
                format!("map {file}")
            } else {
                r.controller.clone()
            };
            let median = r
                .time_to_goal_s
                .median
                .map_or("–".to_string(), |m| format!("{m:.2} s"));
            (
                format!(
                    "{who}: {:.1} % (median time to goal {median})",
                    100.0 * r.success_rate
                ),
                points,
            )
        })
        .collect::<Vec<_>>();
    let t_end = (t_end * 1.05).max(1.0);
    let curves = curves
        .into_iter()
        .map(|(name, mut p)| {
            let last = p.last().map_or(0.0, |q| q.1);
            p.push((t_end, last));
            (name, p)
        })
        .collect();
    Ok(SuccessFigure {
        title: format!(
            "{}: trials succeeded within a time budget ({} trials, seed {})",
            first.task, first.trials, first.seed
        ),
        curves,
        t_end,
    })
}

impl Figure for SuccessFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(&self.title, ("sans-serif", 20))
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..self.t_end, 0.0..100.0)?;
        chart
            .configure_mesh()
            .x_desc("time budget t (s)")
            .y_desc("trials succeeded by t (%)")
            .label_style(("sans-serif", 14))
            .draw()?;
        for (k, (name, points)) in self.curves.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|&(t, f)| (t, 100.0 * f)),
                    colour.stroke_width(2),
                ))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}
