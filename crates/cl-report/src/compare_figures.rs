//! The comparison's figures: every learner's test-set curve with its interval band, and the errors of the ZN PID,
//! the best CL run, the best baseline and the bound on the first test reference.

use std::path::{Path, PathBuf};

use eval_stats::Estimate;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::{DrawResult, FAMILY, PID_COLOR, legend, render};
use arm_task::task::Evaluation;
use bench_base::error::BenchError;

use cl_compare::CL;
use cl_compare::ZN_PID;
use cl_compare::{Comparison, MethodResult, Origin};

/// Colours of the series, in order: the Okabe–Ito palette without its yellow, then five more, so that the
/// comparison's learners and external methods each have their own.
const COLORS: [RGBColor; 12] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(120, 120, 120),
    RGBColor(170, 20, 120),
    RGBColor(0, 100, 100),
    RGBColor(110, 60, 10),
    RGBColor(150, 150, 0),
    RGBColor(40, 40, 40),
];

/// Colours of the fixed controllers' dashed lines, darker than the learners'.
const FIXED_COLORS: [RGBColor; 6] = [
    RGBColor(140, 20, 20),
    RGBColor(20, 100, 40),
    RGBColor(30, 30, 130),
    RGBColor(130, 80, 20),
    RGBColor(100, 30, 120),
    RGBColor(90, 90, 20),
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// The x and y extents of the curves (positive, for log axes).
fn extent(c: &Comparison) -> ((f64, f64), (f64, f64)) {
    let (mut x, mut y) = ((f64::INFINITY, 0.0f64), (1.0f64, 1.0f64));
    for m in c.methods.iter().filter(|m| m.curve.is_none()) {
        if let Some(v) = m.test.summary.as_ref().map(|s| s.iqm.point)
            && v.is_finite()
            && v > 0.0
        {
            y = (y.0.min(v), y.1.max(v));
        }
    }
    for curve in c.methods.iter().filter_map(|m| m.curve.as_ref()) {
        for (i, e) in curve.iter().map(|p| (p.iteration, &p.iqm)) {
            x = (x.0.min(i as f64), x.1.max(i as f64));
            for v in [e.interval.lower, e.interval.upper, e.point] {
                if v.is_finite() && v > 0.0 {
                    y = (y.0.min(v), y.1.max(v));
                }
            }
        }
    }
    if !(x.0.is_finite() && x.1 > x.0) {
        x = (1.0, 10.0);
    }
    ((x.0 * 0.9, x.1 * 1.1), (y.0 * 0.8, y.1 * 1.25))
}

/// One entry of the curves figure's legend: its label, colour, and whether its line is dashed.
struct Entry {
    label: String,
    color: RGBColor,
    dashed: bool,
}

/// The legend's columns and the height of one of its rows, in pixels.
const LEGEND_COLUMNS: usize = 2;
const LEGEND_ROW: i32 = 20;

fn curves_draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &Comparison) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let entries = curve_entries(c);
    let rows = entries.len().div_ceil(LEGEND_COLUMNS) as i32;
    let (height, width) = (root.dim_in_pixel().1 as i32, root.dim_in_pixel().0 as i32);
    let (plot, below) = root.split_vertically(height - rows * LEGEND_ROW - 20);
    let ((x0, x1), (y0, y1)) = extent(c);
    let mut chart = ChartBuilder::on(&plot)
        .caption(
            "Test-set IQM of the MSE ratio to the ZN PID during training",
            (FAMILY, 20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("training iterations")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc("IQM of MSE / ZN PID MSE (shaded: 95 % interval)")
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    let learners = c
        .methods
        .iter()
        .filter_map(|m| m.curve.as_ref())
        .zip(&entries);
    for (curve, entry) in learners {
        let pts: Vec<(f64, &Estimate)> =
            curve.iter().map(|p| (p.iteration as f64, &p.iqm)).collect();
        let mut band: Vec<(f64, f64)> = pts
            .iter()
            .map(|&(x, e)| (x, e.interval.upper.max(y0)))
            .collect();
        band.extend(
            pts.iter()
                .rev()
                .map(|&(x, e)| (x, e.interval.lower.max(y0))),
        );
        let col = entry.color;
        chart.draw_series(std::iter::once(Polygon::new(band, col.mix(0.15).filled())))?;
        chart.draw_series(LineSeries::new(
            pts.iter().map(|&(x, e)| (x, e.point.max(y0))),
            col.stroke_width(2),
        ))?;
    }
    for (iqm, entry) in fixed_levels(c)
        .into_iter()
        .zip(entries.iter().filter(|e| e.dashed))
    {
        chart.draw_series(DashedLineSeries::new(
            [(x0, iqm), (x1, iqm)],
            8,
            6,
            entry.color.stroke_width(2),
        ))?;
    }
    chart.draw_series(LineSeries::new(
        [(x0, 1.0), (x1, 1.0)],
        PID_COLOR.stroke_width(1),
    ))?;
    legend_below(&below, &entries, width)?;
    root.present()?;
    Ok(())
}

/// The legend's entries, in drawing order: the learners' curves, the fixed methods' levels, the ZN PID's ratio 1.
fn curve_entries(c: &Comparison) -> Vec<Entry> {
    let mut entries: Vec<Entry> = c
        .methods
        .iter()
        .filter(|m| m.curve.is_some())
        .enumerate()
        .map(|(i, m)| Entry {
            label: m.label.clone(),
            color: color(i),
            dashed: false,
        })
        .collect();
    let fixed = c
        .methods
        .iter()
        .filter(|m| m.curve.is_none() && m.name != ZN_PID && fixed_level(m).is_some());
    entries.extend(fixed.enumerate().map(|(i, m)| Entry {
        label: m.label.clone(),
        color: FIXED_COLORS[i % FIXED_COLORS.len()],
        dashed: true,
    }));
    entries.push(Entry {
        label: "ZN PID (ratio 1)".into(),
        color: PID_COLOR,
        dashed: false,
    });
    entries
}

/// The test-set IQM of a fixed method, drawn as a level line.
fn fixed_level(m: &MethodResult) -> Option<f64> {
    m.test.summary.as_ref().map(|s| s.iqm.point)
}

/// The levels of the fixed methods other than the ZN PID, in the order of [`curve_entries`].
fn fixed_levels(c: &Comparison) -> Vec<f64> {
    c.methods
        .iter()
        .filter(|m| m.curve.is_none() && m.name != ZN_PID)
        .filter_map(fixed_level)
        .collect()
}

/// Draws `entries` in columns in the area below the chart, so that no label covers a curve.
fn legend_below<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    width: i32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let rows = entries.len().div_ceil(LEGEND_COLUMNS);
    let column = (width - 100) / LEGEND_COLUMNS as i32;
    for (i, e) in entries.iter().enumerate() {
        let x = 85 + (i / rows) as i32 * column;
        let y = 5 + (i % rows) as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        let line = [(x, y), (x + 28, y)];
        if e.dashed {
            area.draw(&PathElement::new(
                vec![line[0], (x + 10, y)],
                e.color.stroke_width(2),
            ))?;
            area.draw(&PathElement::new(
                vec![(x + 18, y), line[1]],
                e.color.stroke_width(2),
            ))?;
        } else {
            area.draw(&PathElement::new(line.to_vec(), e.color.stroke_width(2)))?;
        }
        area.draw(&Text::new(e.label.clone(), (x + 36, y - 8), (FAMILY, 15)))?;
    }
    Ok(())
}

/// Draws every learner's test-set IQM curve with its band, fixed methods as dashed lines, to `<base>.svg` and `.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub(super) fn curves_figure(base: &Path, c: &Comparison) -> Result<Vec<PathBuf>, BenchError> {
    render(
        base,
        |root| curves_draw(root, c),
        |root| curves_draw(root, c),
    )
}

/// The methods of the figure of one reference: the ZN PID, CL, the best learning baseline of the harness (lowest
/// IQM) and the bound, each with its trace.
fn reference_series<'a>(
    c: &'a Comparison,
    traces: &'a [(String, Evaluation)],
) -> Vec<(&'a MethodResult, &'a Evaluation)> {
    let trace = |name: &str| traces.iter().find(|(n, _)| n == name).map(|(_, e)| e);
    let iqm = |m: &MethodResult| {
        m.test
            .summary
            .as_ref()
            .map_or(f64::INFINITY, |s| s.iqm.point)
    };
    let best_baseline = c
        .methods
        .iter()
        .filter(|m| m.curve.is_some() && !m.name.starts_with(CL) && m.origin == Origin::Harness)
        .min_by(|a, b| iqm(a).total_cmp(&iqm(b)));
    let names = [
        Some(ZN_PID),
        Some(CL),
        best_baseline.map(|m| m.name.as_str()),
        c.bound.as_deref(),
    ];
    names
        .into_iter()
        .flatten()
        .filter_map(|n| Some((c.method(n)?, trace(n)?)))
        .collect()
}

fn reference_draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &Comparison,
    series: &[(&MethodResult, &Evaluation)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let t1 = series
        .iter()
        .filter_map(|(_, e)| e.trace.last())
        .map(|r| r.time)
        .fold(1.0, f64::max);
    let e_max = series
        .iter()
        .flat_map(|(_, e)| e.trace.iter().map(|r| r.error.abs()))
        .fold(0.01, f64::max);
    let seed = c.test_reference_seeds.first().copied().unwrap_or_default();
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Position error on test reference {seed}"),
            (FAMILY, 20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t1, -e_max * 1.05..e_max * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("time, s")
        .y_desc("e_θ, rad")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, (m, e)) in series.iter().enumerate() {
        let col = if m.name == ZN_PID {
            PID_COLOR
        } else {
            color(i)
        };
        let label = if m.curve.is_some() {
            format!("{}, best run (MSE {:.2e})", m.label, e.mse)
        } else {
            format!("{} (MSE {:.2e})", m.label, e.mse)
        };
        chart
            .draw_series(LineSeries::new(
                e.trace.iter().map(|r| (r.time, r.error)),
                col.stroke_width(1),
            ))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

/// Draws the errors of the ZN PID, the best CL run, the best baseline's best run and the bound on the first test
/// reference to `<base>.svg` and `.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub(super) fn reference_figure(
    base: &Path,
    c: &Comparison,
    traces: &[(String, Evaluation)],
) -> Result<Vec<PathBuf>, BenchError> {
    let series = reference_series(c, traces);
    render(
        base,
        |root| reference_draw(root, c, &series),
        |root| reference_draw(root, c, &series),
    )
}
