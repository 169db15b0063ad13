//! Pictures with plotters: a trial's sensed wrench against time (the paper's Figure 5), as SVG
//! or PNG by the file's extension. Text uses the embedded DejaVu Sans, so no system fonts are
//! needed.

use super::BadInput;
use comply::sim::TrialResult;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Pictures are SVG or PNG.
pub fn check_extension(path: &Path) -> Result<(), BadInput> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg" | "png") => Ok(()),
        _ => Err(BadInput(format!(
            "`{}`: a plot is written as .svg or .png",
            path.display()
        ))),
    }
}

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| ())
            .expect("DejaVu Sans is a valid font");
    });
}

/// fx, fy, fz (N) and mx, my, mz (N·m) of the trial against time, one panel each.
pub fn wrench_plot(path: &Path, trial: &TrialResult, title: &str) -> anyhow::Result<()> {
    check_extension(path)?;
    fonts();
    // Draw into a temporary file beside the target, then rename: never half a picture.
    let tmp = path.with_extension(format!(
        "tmp.{}",
        path.extension().and_then(|e| e.to_str()).unwrap_or("svg")
    ));
    let size = (1200, 900);
    let drawn = if path.extension().and_then(|e| e.to_str()) == Some("png") {
        draw(
            BitMapBackend::new(&tmp, size).into_drawing_area(),
            trial,
            title,
        )
    } else {
        draw(
            SVGBackend::new(&tmp, size).into_drawing_area(),
            trial,
            title,
        )
    };
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        anyhow::bail!("drawing {}: {e}", path.display());
    }
    std::fs::rename(&tmp, path).map_err(|e| comply::output::OutputError {
        path: path.to_path_buf(),
        error: e,
    })?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    trial: &TrialResult,
    title: &str,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("{title}: sensed wrench, trial 0"),
        ("sans-serif", 24),
    )?;
    let panels = root.split_evenly((3, 2));
    let names = [
        "fx (N)",
        "mx (N·m)",
        "fy (N)",
        "my (N·m)",
        "fz (N)",
        "mz (N·m)",
    ];
    // Panels run row by row: forces on the left, moments on the right.
    let components = [0, 3, 1, 4, 2, 5];
    let t_end = trial.trace.last().map_or(1.0, |r| r.t).max(1e-3);
    for ((panel, name), k) in panels.iter().zip(names).zip(components) {
        let values: Vec<(f64, f64)> = trial.trace.iter().map(|r| (r.t, r.sensed[k])).collect();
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
    root.present()?;
    Ok(())
}
