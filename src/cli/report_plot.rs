//! `comply plot R.json --out F.svg|png [--dot G.dot]`: a report in one figure — each state's
//! force signature (a build report's representative contact wrenches, with the sensor ball
//! around each), the samples per state, and the distinct states found against the samples
//! drawn — and the transition graph drawn by Graphviz beside it when `dot` is on PATH; and
//! `--states S.svg|png --task T [--top N]`: the most frequent states drawn on the parts
//! ([`comply::picture::state_grid`]). Every picture asked for is written, or none.

use super::plot::{DrawResult, Figure, Format, check_extension, render};

use comply::report::{Report, StateReport};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("figure").required(true).multiple(true).args(["out", "states"])))]
pub struct PlotArgs {
    /// A report written by `comply build --report` (or `comply sample --report`, which lacks
    /// the force signatures); or campaign reports of `comply simulate --report` of one task and
    /// seed, drawn as the trials succeeded within a time budget, one curve each.
    #[arg(required = true, num_args = 1..)]
    report: Vec<PathBuf>,
    /// Write the figure here (.svg or .png).
    #[arg(long)]
    out: Option<PathBuf>,
    /// A transition graph written by `comply build --dot`, drawn with Graphviz into the figure's
    /// name with `-graph` [default: the report's name with `.dot`, when that file exists].
    #[arg(long, requires = "out")]
    dot: Option<PathBuf>,
    /// Draw the most frequent states on the parts here (.svg or .png): each at its first
    /// representative touch, its principal contacts highlighted (needs `--task`).
    #[arg(long, requires = "task")]
    states: Option<PathBuf>,
    /// How many states `--states` draws, the most frequent first.
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u64).range(1..=100))]
    top: u64,
    /// The task file the report is a run of: `--states` draws its parts.
    #[arg(long)]
    task: Option<PathBuf>,
}

pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    let first = &args.report[0];
    let bytes = comply::input::read_bounded(first, comply::input::MAX_REPORT_BYTES, "a report")
        .map_err(|e| {
            comply::Error::bad_input(format!("cannot read the report `{}`: {e}", first.display()))
        })?;
    let is_campaign = serde_json::from_slice::<serde_json::Value>(&bytes)
        .ok()
        .and_then(|v| v.get("format")?.as_str().map(|f| f == comply::sim::FORMAT))
        .unwrap_or(false);
    if is_campaign || args.report.len() > 1 {
        return campaigns(&args);
    }
    let format = args.out.as_deref().map(check_extension).transpose()?;
    let states_format = args.states.as_deref().map(check_extension).transpose()?;
    let report_path = first.as_path();
    let dot = args.out.as_ref().and(args.dot.clone().or_else(|| {
        let beside = report_path.with_extension("dot");
        beside.is_file().then_some(beside)
    }));
    let graph_out = match (&dot, &args.out, format) {
        (Some(_), Some(out), Some(f)) => Some(graph_path(out, f)),
        _ => None,
    };
    let inputs: Vec<(&str, &Path)> = std::iter::once(("the report", report_path))
        .chain(dot.as_deref().map(|d| ("the graph", d)))
        .chain(args.task.as_deref().map(|t| ("--task", t)))
        .collect();
    let outputs: Vec<(&str, &Path)> = [
        ("--out", args.out.as_deref()),
        ("the drawn graph", graph_out.as_deref()),
        ("--states", args.states.as_deref()),
    ]
    .into_iter()
    .filter_map(|(what, p)| Some((what, p?)))
    .collect();
    super::check_distinct(&inputs, &outputs)?;
    for (_, path) in &outputs {
        super::check_writable(path)?;
    }
    let report = comply::Report::from_json(&bytes, &report_path.display().to_string())?;
    let mut files: Vec<(&Path, Vec<u8>, &str)> = Vec::new();
    if let (Some(out), Some(format)) = (&args.out, format) {
        // Read here, bounded, and handed to Graphviz on its stdin: `dot` given `/dev/zero` or a
        // FIFO would read or wait without end.
        let graph_text = match &dot {
            Some(d) => Some(
                comply::input::read_bounded(d, comply::input::MAX_REPORT_BYTES, "a graph")
                    .map_err(|e| {
                        comply::Error::bad_input(format!(
                            "cannot read the graph `{}`: {e}",
                            d.display()
                        ))
                    })?,
            ),
            None => None,
        };
        files.push((out, report_figure(report_path, &report, format)?, "plot"));
        if let (Some(d), Some(g)) = (&dot, &graph_out)
            && let Some(bytes) = graphviz(d, graph_text.as_deref().unwrap_or_default(), g, format)?
        {
            files.push((g, bytes, "graph"));
        }
    }
    if let (Some(path), Some(format), Some(task)) = (&args.states, states_format, &args.task) {
        let task = super::load_task(task)?;
        let picture = comply::picture::state_grid(&task, &report, args.top as usize, format)
            .map_err(|e| anyhow::Error::new(e).context(format!("`{}`", report_path.display())))?;
        files.push((path, picture, "states"));
    }
    let borrowed: Vec<(&Path, &[u8])> = files.iter().map(|(p, b, _)| (*p, b.as_slice())).collect();
    comply::output::write_all_atomic(&borrowed).map_err(comply::Error::from)?;
    for (path, _, what) in &files {
        say!("{what}: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `plot S1.json S2.json … --out F`: campaign reports as trials succeeded within a time budget.
fn campaigns(args: &PlotArgs) -> anyhow::Result<ExitCode> {
    if args.states.is_some() || args.dot.is_some() {
        return Err(super::bad_flag(
            "--states and --dot draw one sampling or build report; campaign reports (comply-sim/1) are drawn with --out alone",
        ));
    }
    let Some(out) = &args.out else {
        return Err(super::bad_flag(
            "campaign reports are drawn into --out F.svg|png",
        ));
    };
    let format = check_extension(out)?;
    let inputs: Vec<(&str, &Path)> = args
        .report
        .iter()
        .map(|p| ("a report", p.as_path()))
        .collect();
    super::check_distinct(&inputs, &[("--out", out.as_path())])?;
    super::check_writable(out)?;
    let reports = args
        .report
        .iter()
        .map(|p| {
            let name = p.display().to_string();
            let bytes = comply::input::read_bounded(p, comply::input::MAX_REPORT_BYTES, "a report")
                .map_err(|e| {
                    comply::Error::bad_input(format!("cannot read the report `{name}`: {e}"))
                })?;
            Ok((
                name.clone(),
                comply::sim::SimReport::from_json(&bytes, &name)?,
            ))
        })
        .collect::<Result<Vec<_>, comply::Error>>()?;
    let figure = super::success_plot::success_figure(&reports)?;
    let picture = render(format, &figure)?;
    comply::output::write_all_atomic(&[(out.as_path(), picture.as_slice())])
        .map_err(comply::Error::from)?;
    say!("plot: {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The report's figure: force signatures, samples per state and distinct states found.
fn report_figure(path: &Path, report: &Report, format: Format) -> anyhow::Result<Vec<u8>> {
    let figure = ReportFigure::new(report).map_err(|why| {
        comply::Error::bad_input(format!(
            "`{}` is a damaged {} report: {why}",
            path.display(),
            comply::report::FORMAT
        ))
    })?;
    if report.states.iter().all(|s| s.count == 0) {
        return Err(comply::Error::bad_input(format!(
            "`{}` holds no sampled state (no sample touched anything), so there is nothing to draw",
            path.display()
        ))
        .into());
    }
    if figure.scatter.is_none() {
        eprintln!(
            "note: `{}` holds no representative wrenches, so the figure has no force-signature panels: they need a report of `comply build --report`{}",
            path.display(),
            if report.map.is_some() {
                " from this version of comply (rebuild the map)"
            } else {
                ""
            }
        );
    }
    Ok(render(format, &figure)?)
}

/// `F.svg` → `F-graph.svg` (and likewise for PNG), in the figure's folder.
fn graph_path(out: &Path, format: Format) -> PathBuf {
    let stem = out.file_stem().unwrap_or_default().to_string_lossy();
    out.with_file_name(format!("{stem}-graph.{}", format.extension()))
}

/// The graph `text` (read from `dot`) drawn by Graphviz `dot` in `format`; `None`, with a note,
/// when `dot` is not on PATH.
fn graphviz(
    dot: &Path,
    text: &[u8],
    out: &Path,
    format: Format,
) -> anyhow::Result<Option<Vec<u8>>> {
    let ran = std::process::Command::new("dot")
        .arg(format!("-T{}", format.extension()))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            // Written from a thread so that a large graph cannot deadlock against `dot`'s output.
            let mut stdin = child.stdin.take();
            let text = text.to_vec();
            let feed = std::thread::spawn(move || {
                use std::io::Write;
                stdin.as_mut().map(|s| s.write_all(&text))
            });
            let output = child.wait_with_output();
            let _ = feed.join();
            output
        });
    match ran {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!(
                "note: Graphviz `dot` is not on PATH, so the graph `{}` is not drawn (install Graphviz, then `dot -T{} {} -o {}`)",
                dot.display(),
                format.extension(),
                dot.display(),
                out.display()
            );
            Ok(None)
        }
        Err(e) => Err(anyhow::anyhow!("running Graphviz `dot`: {e}")),
        Ok(o) if !o.status.success() => {
            let why = String::from_utf8_lossy(&o.stderr);
            Err(comply::Error::bad_input(format!(
                "`{}`: Graphviz `dot` cannot draw it: {}",
                dot.display(),
                why.lines().next().unwrap_or("it failed").trim()
            ))
            .into())
        }
        Ok(o) => Ok(Some(o.stdout)),
    }
}

/// Tableau's ten colours, then ten darker ones of d3's `category20b`; states cycle through them
/// in report order.
pub(super) const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(57, 59, 121),
    RGBColor(99, 121, 57),
    RGBColor(140, 109, 49),
    RGBColor(132, 60, 57),
    RGBColor(123, 65, 115),
    RGBColor(82, 84, 163),
    RGBColor(140, 162, 82),
    RGBColor(189, 158, 57),
    RGBColor(173, 73, 74),
    RGBColor(165, 81, 148),
];

fn colour(position: usize) -> RGBColor {
    PALETTE[position % PALETTE.len()]
}

/// Most states the bar chart and the legend list; the rest are counted in a caption.
const MAX_LISTED: usize = 40;
const MAX_LEGEND: usize = 24;
/// Radius of a representative's dot (px).
const DOT: u32 = 3;

/// The force signatures of a build report, scaled.
struct Scatter {
    /// The sensor ball's radius (scaled N).
    radius: f64,
    /// Per state with representative wrenches: its position in the report and its
    /// representatives' scaled contact wrenches `[f; m/L]` (N).
    states: Vec<(usize, Vec<[f64; 6]>)>,
}

struct ReportFigure<'a> {
    report: &'a Report,
    scatter: Option<Scatter>,
}

/// The largest scaled wrench component or sensor radius (N) a figure draws: far beyond any force
/// a robot senses, and small enough that the axes stay finite.
const MAX_DRAWN: f64 = 1e9;

impl<'a> ReportFigure<'a> {
    /// The figure of `report`; refuses (with why) wrenches or a sensor radius no map holds,
    /// which could not be drawn on finite axes.
    fn new(report: &'a Report) -> Result<Self, String> {
        let length = report
            .map
            .as_ref()
            .and_then(|m| m.length_scale)
            .filter(|l| *l > 0.0);
        let radius = report.map.as_ref().map_or(0.0, |m| m.sensor_radius);
        if !(0.0..=MAX_DRAWN).contains(&radius) {
            return Err(format!(
                "its sensor radius {radius:e} is not a radius a map holds"
            ));
        }
        let Some(l) = length else {
            return Ok(ReportFigure {
                report,
                scatter: None,
            });
        };
        let mut states = Vec::new();
        for (k, s) in report.states.iter().enumerate() {
            let Some(w) = s.representative_wrenches.as_ref().filter(|w| !w.is_empty()) else {
                continue;
            };
            let mut points = Vec::with_capacity(w.len());
            for r in w {
                let mut p = r.wrench;
                p[3..].iter_mut().for_each(|m| *m /= l);
                if p.iter().any(|x| !x.is_finite() || x.abs() > MAX_DRAWN) {
                    return Err(format!(
                        "state {}'s representative {} has a contact wrench beyond {MAX_DRAWN:e} scaled N",
                        s.id, r.index
                    ));
                }
                points.push(p);
            }
            states.push((k, points));
        }
        let scatter = (!states.is_empty()).then_some(Scatter { radius, states });
        Ok(ReportFigure { report, scatter })
    }
}

/// A state's name in the bar chart: `id form`, and `goal` for the goal.
fn bar_label(s: &StateReport) -> String {
    format!("{} {}{}", s.id, s.form, if s.goal { " goal" } else { "" })
}

/// A state's line in the legend.
fn legend_label(s: &StateReport) -> String {
    format!(
        "state {} {}{}: {} samples",
        s.id,
        s.form,
        if s.goal { ", goal" } else { "" },
        s.count
    )
}

const TOP: u32 = 520;
const BOTTOM: u32 = 520;
const TITLE: u32 = 44;

impl Figure for ReportFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let rows = if self.scatter.is_some() {
            TOP + BOTTOM
        } else {
            BOTTOM
        };
        (1560, rows + TITLE)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let r = self.report;
        root.fill(&WHITE)?;
        let observed = r.states.iter().filter(|s| s.count > 0).count();
        let mut title = format!(
            "{}: {} samples, seed {}, {observed} distinct states",
            r.task, r.samples, r.seed
        );
        if let Some(m) = &r.map {
            title += &format!(", map of {} entries", m.entries);
        }
        let root = root.titled(&title, ("sans-serif", 24))?;
        let bottom = match &self.scatter {
            Some(scatter) => {
                let (top, bottom) = root.split_vertically(TOP);
                let (panels, legend) = top.split_horizontally(3 * 420);
                let pairs = [
                    ((0, 2), ("fx (N)", "fz (N)")),
                    ((1, 2), ("fy (N)", "fz (N)")),
                    ((3, 4), ("mx / L (N)", "my / L (N)")),
                ];
                for (panel, (axes, names)) in panels.split_evenly((1, 3)).iter().zip(pairs) {
                    scatter_panel(panel, scatter, axes, names)?;
                }
                draw_legend(&legend, r, scatter)?;
                bottom
            }
            None => root,
        };
        let (bars, curve) = bottom.split_horizontally(900);
        counts_panel(&bars, r)?;
        discovery_panel(&curve, r)?;
        Ok(())
    }
}

/// Components `axes` of every representative's scaled contact wrench, each state a colour, with
/// the sensor ball's section (a circle of the sensor radius) around each; equal scales on both
/// axes, so the balls are round.
fn scatter_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scatter: &Scatter,
    (i, j): (usize, usize),
    (x_name, y_name): (&str, &str),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    const MARGIN: u32 = 10;
    const X_LABELS: u32 = 40;
    const Y_LABELS: u32 = 56;
    const CAPTION: u32 = 30;
    let r = scatter.radius;
    let all = scatter.states.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in all {
        x0 = x0.min(p[i] - r);
        x1 = x1.max(p[i] + r);
        y0 = y0.min(p[j] - r);
        y1 = y1.max(p[j] + r);
    }
    let (w, h) = area.dim_in_pixel();
    let w = w.saturating_sub(Y_LABELS + 2 * MARGIN).max(1) as f64;
    let h = h.saturating_sub(X_LABELS + CAPTION + 2 * MARGIN).max(1) as f64;
    let per_px = ((x1 - x0) / w).max((y1 - y0) / h).max(1e-9) * 1.1;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hw, hh) = (per_px * w / 2.0, per_px * h / 2.0);
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .caption(format!("{y_name} against {x_name}"), ("sans-serif", 17))
        .build_cartesian_2d((cx - hw)..(cx + hw), (cy - hh)..(cy + hh))?;
    chart
        .configure_mesh()
        .x_desc(x_name)
        .y_desc(y_name)
        .label_style(("sans-serif", 12))
        .x_labels(6)
        .y_labels(6)
        .draw()?;
    for (k, points) in &scatter.states {
        let c = colour(*k);
        if r > 0.0 {
            // One circle per (r/4)-square of centres: the union looks the same, the file stays small.
            let mut seen = HashSet::new();
            let centres: Vec<(f64, f64)> = points
                .iter()
                .map(|p| (p[i], p[j]))
                .filter(|(x, y)| {
                    seen.insert(((x / r * 4.0).round() as i64, (y / r * 4.0).round() as i64))
                })
                .collect();
            chart.draw_series(centres.into_iter().map(|(x, y)| {
                PathElement::new(
                    (0..=40)
                        .map(|t| {
                            let a = t as f64 / 40.0 * std::f64::consts::TAU;
                            (x + r * a.cos(), y + r * a.sin())
                        })
                        .collect::<Vec<_>>(),
                    c.mix(0.35),
                )
            }))?;
        }
        // One dot per pixel: representatives closer than that look the same.
        let mut seen = HashSet::new();
        chart.draw_series(
            points
                .iter()
                .filter(|p| {
                    seen.insert((
                        (p[i] / per_px).round() as i64,
                        (p[j] / per_px).round() as i64,
                    ))
                })
                .map(|p| Circle::new((p[i], p[j]), DOT, c.filled())),
        )?;
    }
    Ok(())
}

/// Each state's colour and name, beside the scatter panels.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    report: &Report,
    scatter: &Scatter,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let text = ("sans-serif", 14).into_font();
    let mut y = 44;
    area.draw(&Text::new(
        format!("circles: sensor ball, radius {} scaled N", scatter.radius),
        (8, 16),
        text.clone(),
    ))?;
    for (k, _) in scatter.states.iter().take(MAX_LEGEND) {
        let s = &report.states[*k];
        area.draw(&Rectangle::new(
            [(8, y - 5), (20, y + 7)],
            colour(*k).filled(),
        ))?;
        area.draw(&Text::new(legend_label(s), (28, y - 6), text.clone()))?;
        y += 19;
    }
    if scatter.states.len() > MAX_LEGEND {
        area.draw(&Text::new(
            format!(
                "… and {} more states (colours repeat)",
                scatter.states.len() - MAX_LEGEND
            ),
            (8, y - 6),
            text,
        ))?;
    }
    Ok(())
}

/// An axis label: whole numbers without a fraction.
fn whole(x: f64) -> String {
    if x >= 1.0 && x.fract() == 0.0 {
        format!("{x:.0}")
    } else {
        format!("{x}")
    }
}

/// Samples per state, most frequent at the top, on a log axis.
fn counts_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, report: &Report) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let reached: Vec<(usize, &StateReport)> = report
        .states
        .iter()
        .enumerate()
        .filter(|(_, s)| s.count > 0)
        .collect();
    let shown = &reached[..reached.len().min(MAX_LISTED)];
    let caption = if reached.len() > shown.len() {
        format!(
            "samples per state: the {} most frequent of {}",
            shown.len(),
            reached.len()
        )
    } else {
        "samples per state".to_string()
    };
    let Some(max) = shown.iter().map(|(_, s)| s.count).max() else {
        area.draw(&Text::new(
            "no sample reached a state",
            (40, 40),
            ("sans-serif", 18),
        ))?;
        return Ok(());
    };
    let n = shown.len();
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(130)
        .caption(caption, ("sans-serif", 17))
        .build_cartesian_2d(
            (0.8f64..max as f64 * 2.0).log_scale(),
            (0..n).into_segmented(),
        )?;
    let label_size = if n > 24 { 9 } else { 12 };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc("samples (log)")
        .x_label_formatter(&|x| whole(*x))
        .y_labels(n)
        .y_label_style(("sans-serif", label_size))
        .x_label_style(("sans-serif", 12))
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(row) if *row < n => bar_label(shown[n - 1 - row].1),
            _ => String::new(),
        })
        .draw()?;
    chart.draw_series(shown.iter().enumerate().map(|(rank, (k, s))| {
        let row = n - 1 - rank;
        let mut bar = Rectangle::new(
            [
                (0.8, SegmentValue::Exact(row)),
                (s.count as f64, SegmentValue::Exact(row + 1)),
            ],
            colour(*k).filled(),
        );
        bar.set_margin(2, 2, 0, 0);
        bar
    }))?;
    Ok(())
}

/// Distinct states against samples drawn: a state counts from its smallest sample index (its
/// first representative) on.
fn discovery_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, report: &Report) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut firsts: Vec<u64> = report
        .states
        .iter()
        .filter(|s| s.count > 0)
        .filter_map(|s| s.representatives.first().map(|i| i + 1))
        .collect();
    firsts.sort_unstable();
    let end = report
        .ranges
        .last()
        .map_or(report.samples, |r| r[1])
        .max(firsts.last().copied().unwrap_or(1))
        .max(2) as f64;
    let m = firsts.len();
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .caption(
            format!("distinct states against samples: {m} in {}", report.samples),
            ("sans-serif", 17),
        )
        .build_cartesian_2d((1f64..end).log_scale(), 0f64..(m.max(1) as f64 * 1.08))?;
    chart
        .configure_mesh()
        .x_desc("samples drawn (log)")
        .y_desc("distinct states")
        .x_label_formatter(&|x| whole(*x))
        .y_label_formatter(&|y| whole(*y))
        .label_style(("sans-serif", 12))
        .draw()?;
    let mut steps = vec![(1.0, 0.0)];
    for (k, &x) in firsts.iter().enumerate() {
        steps.push((x as f64, k as f64));
        steps.push((x as f64, (k + 1) as f64));
    }
    steps.push((end, m as f64));
    chart.draw_series(LineSeries::new(steps, PALETTE[0].stroke_width(2)))?;
    Ok(())
}
