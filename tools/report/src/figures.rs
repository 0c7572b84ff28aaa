//! Paper-style figures with plotters: time-series panels stacked in one figure, several
//! runs overlaid in each panel, the disturbance interval shaded; each figure written as
//! PNG and SVG.

use crate::series::Run;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One curve.
pub struct Line {
    /// The legend entry; empty: none.
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the run palette (one colour per run).
    pub color: usize,
    pub dashed: bool,
}

impl Line {
    pub fn new(label: &str, points: Vec<(f64, f64)>, color: usize, dashed: bool) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            dashed,
        }
    }
}

/// One panel: a quantity over time.
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub lines: Vec<Line>,
}

/// A panel's axes as a paper draws its counterpart figure: fixed ranges instead of the
/// data's (so a figure compares with the paper's at a glance, and runs of one experiment
/// with each other), the protocol's events as vertical broken lines (Ito 2017 Fig. 11: the
/// law switched on at 2 s, the board flattened at 10 s) and limits as horizontal dotted
/// lines (the foot's ends, ±0.06 m in Fig. 13).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Axes {
    /// The time range [s]; None: the data's.
    pub x: Option<(f64, f64)>,
    /// The value range; None: the data's.
    pub y: Option<(f64, f64)>,
    /// Times [s] of vertical broken lines.
    pub marks: Vec<f64>,
    /// Values of horizontal dotted lines.
    pub limits: Vec<f64>,
}

impl Axes {
    /// `panels` panels' axes over the time range `start` to `end` [s], the values' ranges
    /// the data's.
    pub fn over(start: f64, end: f64, panels: usize) -> Vec<Axes> {
        vec![
            Axes {
                x: Some((start, end)),
                ..Axes::default()
            };
            panels
        ]
    }
}

/// The range (largest minus smallest) of `v`; 0 when it is empty.
pub fn value_range(v: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

const PALETTE: [RGBColor; 10] = [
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
];

/// At most this many points per curve are drawn (every k-th sample, plus the last).
const MAX_POINTS: usize = 3000;

fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let k = points.len().div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<(f64, f64)> = points.iter().step_by(k).copied().collect();
    if let (Some(l), Some(o)) = (points.last(), out.last()) {
        if l != o {
            out.push(*l);
        }
    }
    out.retain(|p| p.0.is_finite() && p.1.is_finite());
    out
}

/// The drawn ranges: `axes`' where it fixes them, else the data's (over the fixed time
/// range, when only that is fixed).
fn axes_range(panel: &Panel, axes: &Axes) -> ((f64, f64), (f64, f64)) {
    let ((x0, x1), (y0, y1)) = range(panel, axes.x);
    (axes.x.unwrap_or((x0, x1)), axes.y.unwrap_or((y0, y1)))
}

/// The data's ranges over the points at times within `within` (all: None).
fn range(panel: &Panel, within: Option<(f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    let inside = |t: f64| within.is_none_or(|(a, b)| (a..=b).contains(&t));
    for l in &panel.lines {
        for &(a, b) in &l.points {
            if a.is_finite() && b.is_finite() && inside(a) {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        return ((0.0, 1.0), (-1.0, 1.0));
    }
    // A constant series gets a visible band around it instead of a degenerate axis.
    let pad = if y.1 - y.0 > 1e-9 {
        (y.1 - y.0) * 0.08
    } else {
        (y.0.abs() * 0.1).max(0.1)
    };
    ((x.0, x.1.max(x.0 + 1e-6)), (y.0 - pad, y.1 + pad))
}

fn err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::Figure {
        path: path.display().to_string(),
        message: format!("{e:?}"),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    axes: &[Axes],
    shade: &[(f64, f64)],
    path: &Path,
) -> Result<(), ReportError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err(path))?;
    let areas = root.split_evenly((panels.len(), 1));
    let free = Axes::default();
    for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
        let ax = axes.get(k).unwrap_or(&free);
        let ((x0, x1), (y0, y1)) = axes_range(panel, ax);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err(path))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.y_label.as_str())
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err(path))?;
        for &(a, b) in shade {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a.max(x0), y0), (b.min(x1), y1)],
                    RGBColor(200, 200, 200).mix(0.35).filled(),
                )))
                .map_err(err(path))?;
        }
        let grey = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(1);
        for &t in ax.marks.iter().filter(|t| (x0..=x1).contains(*t)) {
            chart
                .draw_series(DashedLineSeries::new([(t, y0), (t, y1)], 6, 4, grey))
                .map_err(err(path))?;
        }
        for &v in ax.limits.iter().filter(|v| (y0..=y1).contains(*v)) {
            chart
                .draw_series(DashedLineSeries::new([(x0, v), (x1, v)], 2, 3, grey))
                .map_err(err(path))?;
        }
        for line in &panel.lines {
            let color = PALETTE[line.color % PALETTE.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let mut pts = thin(&line.points);
            pts.retain(|p| (x0..=x1).contains(&p.0));
            let drawn = if line.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(pts, style))
            }
            .map_err(err(path))?;
            // A curve without a label (the second edge of a band) has no legend entry.
            // A dashed curve has a dashed legend sample, so desired and measured (or F_H and
            // F_T) of one run, which share its colour, are told apart in the legend too.
            if !line.label.is_empty() {
                // Two segments: 0-6 and 12-18 px when dashed, both 0-18 when solid.
                let (first, second) = if line.dashed { (6, 12) } else { (18, 0) };
                drawn.label(line.label.clone()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (first, 0)], style)
                        + PathElement::new(vec![(second, 0), (18, 0)], style)
                });
            }
        }
        // No legend box for a panel whose curves have no labels.
        if panel.lines.iter().any(|l| !l.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err(path))?;
        }
    }
    root.present().map_err(err(path))?;
    Ok(())
}

/// Writes `<stem>.png` and `<stem>.svg` with `panels` stacked, `shade` intervals shaded.
pub fn write(
    stem: &Path,
    panels: &[Panel],
    shade: &[(f64, f64)],
) -> Result<Vec<PathBuf>, ReportError> {
    write_with_axes(stem, panels, &[], shade)
}

/// [`write`] with panel `k` drawn on `axes[k]` (the data's ranges for a panel without).
pub fn write_with_axes(
    stem: &Path,
    panels: &[Panel],
    axes: &[Axes],
    shade: &[(f64, f64)],
) -> Result<Vec<PathBuf>, ReportError> {
    let size = (960, 280 * panels.len() as u32);
    let png = stem.with_extension("png");
    draw(
        BitMapBackend::new(&png, size).into_drawing_area(),
        panels,
        axes,
        shade,
        &png,
    )?;
    let svg = stem.with_extension("svg");
    draw(
        SVGBackend::new(&svg, size).into_drawing_area(),
        panels,
        axes,
        shade,
        &svg,
    )?;
    Ok(vec![png, svg])
}

/// The four panels of Ito's figures for `runs`: θ, CoP, F_H and F_T, ankle torque.
pub fn paper_panels(runs: &[Run]) -> Vec<Panel> {
    let line = |i: usize,
                r: &Run,
                name: &str,
                dashed: bool,
                f: &dyn Fn(&crate::series::TruthSample) -> f64| Line {
        label: if name.is_empty() {
            r.label.clone()
        } else {
            format!("{} {name}", r.label)
        },
        points: r.truth.iter().map(|s| (s.t, f(s))).collect(),
        color: i,
        dashed,
    };
    let each = |name: &str, f: &dyn Fn(&crate::series::TruthSample) -> f64| -> Vec<Line> {
        runs.iter()
            .enumerate()
            .map(|(i, r)| line(i, r, name, false, f))
            .collect()
    };
    let mut forces = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        forces.push(line(i, r, "F_H", false, &|s| s.heel));
        forces.push(line(i, r, "F_T", true, &|s| s.toe));
    }
    vec![
        Panel {
            title: "Body angle θ (grey: disturbance acting)".into(),
            y_label: "θ [rad]".into(),
            lines: each("", &|s| s.theta),
        },
        Panel {
            title: "Centre of pressure".into(),
            y_label: "CoP [m]".into(),
            lines: each("", &|s| s.cop),
        },
        Panel {
            title: "Heel and toe forces (F_T dashed)".into(),
            y_label: "force [N]".into(),
            lines: forces,
        },
        Panel {
            title: "Ankle torque command".into(),
            y_label: "τ [N m]".into(),
            lines: runs
                .iter()
                .enumerate()
                .map(|(i, r)| Line {
                    label: r.label.clone(),
                    points: r.torque.clone(),
                    color: i,
                    dashed: false,
                })
                .collect(),
        },
    ]
}
