//! The benchmark suite's one figure: per method, the IQM of the normalised score with its interval (top left), the
//! probability-of-improvement matrix (top right) and the score distributions with their bands (bottom).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::{DrawResult, FAMILY, legend, render};
use bench_base::BenchError;
use eval_stats::{Estimate, ImprovementMatrix, Profile};

/// What the suite's figure shows: its methods and their statistics across tasks, on normalised scores (0 = a task's
/// simple baseline, 1 = its model-based reference, higher is better).
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteFigure {
    /// The figure's title.
    pub title: String,
    /// The methods, in the figure's order.
    pub methods: Vec<String>,
    /// Each method's IQM over tasks × runs, with its interval.
    pub iqm: Vec<Estimate>,
    /// The probability of improvement of each method (row) over each other (column).
    pub improvement: ImprovementMatrix,
    /// Each method's score distribution: the fraction of run–task pairs above each τ, with its band.
    pub distributions: Vec<Profile>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(90, 90, 90),
    RGBColor(20, 20, 20),
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 150, 60),
    RGBColor(150, 80, 180),
    RGBColor(230, 150, 0),
    RGBColor(0, 170, 190),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Renders `figure` to `<base>.svg` and `<base>.png`.
pub(crate) fn render_suite(base: &Path, figure: &SuiteFigure) -> Result<Vec<PathBuf>, BenchError> {
    render(base, |root| draw(root, figure), |root| draw(root, figure))
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &SuiteFigure) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(&f.title, (FAMILY, 17))?;
    let (top, bottom) = root.split_vertically(360);
    let (left, right) = top.split_horizontally(470);
    iqm_panel(&left, f)?;
    improvement_panel(&right, f)?;
    distribution_panel(&bottom, f)?;
    root.present()?;
    Ok(())
}

fn iqm_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &SuiteFigure) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let values = f
        .iqm
        .iter()
        .flat_map(|e| [e.point, e.interval.lower, e.interval.upper]);
    let (lo, hi) = values.fold((0.0f64, 1.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let pad = 0.05 * (hi - lo);
    let n = f.methods.len();
    let mut chart = ChartBuilder::on(area)
        .caption("IQM of the normalised score (95 % intervals)", (FAMILY, 15))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(150)
        .build_cartesian_2d((lo - pad)..(hi + pad), -0.5..(n as f64 - 0.5))?;
    let names = f.methods.clone();
    chart
        .configure_mesh()
        .y_labels(n)
        .y_label_formatter(&move |y| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 {
                names.get(n - 1 - i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .disable_y_mesh()
        .light_line_style(WHITE)
        .x_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FAMILY, 12))
        .draw()?;
    for x in [0.0, 1.0] {
        chart.draw_series(LineSeries::new(
            [(x, -0.5), (x, n as f64 - 0.5)],
            BLACK.mix(0.4).stroke_width(1),
        ))?;
    }
    for (i, e) in f.iqm.iter().enumerate() {
        let y = (n - 1 - i) as f64;
        let c = color(i);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(e.interval.lower, y - 0.25), (e.interval.upper, y + 0.25)],
            c.mix(0.35).filled(),
        )))?;
        chart.draw_series(std::iter::once(Circle::new((e.point, y), 4, c.filled())))?;
    }
    Ok(())
}

fn improvement_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &SuiteFigure,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let n = f.methods.len();
    let area = area.margin(10, 10, 10, 10);
    let (caption, body) = area.split_vertically(30);
    caption.draw_text(
        "P(row's run scores higher than column's), averaged over tasks",
        &TextStyle::from((FAMILY, 14).into_font()).color(&BLACK),
        (5, 5),
    )?;
    let (w, h) = body.dim_in_pixel();
    let label = 24i32;
    let cell = ((w as i32 - label) / n.max(1) as i32).min((h as i32 - label) / n.max(1) as i32);
    let text = TextStyle::from((FAMILY, 11).into_font()).color(&BLACK);
    for (i, row) in f.improvement.matrix.iter().enumerate() {
        for (k, e) in row.iter().enumerate() {
            let (x, y) = (label + k as i32 * cell, label + i as i32 * cell);
            // Blue where the row wins, red where it loses.
            let p = e.point.clamp(0.0, 1.0);
            let shade = RGBColor(
                (255.0 * (1.0 - (p - 0.5).max(0.0) * 1.6)) as u8,
                (255.0 * (1.0 - (p - 0.5).abs() * 1.2)) as u8,
                (255.0 * (1.0 - (0.5 - p).max(0.0) * 1.6)) as u8,
            );
            body.draw(&Rectangle::new(
                [(x, y), (x + cell - 1, y + cell - 1)],
                shade.filled(),
            ))?;
            body.draw_text(&format!("{:.2}", e.point), &text, (x + 4, y + cell / 2 - 6))?;
        }
        body.draw_text(
            &format!("{}", i + 1),
            &text,
            (4, label + i as i32 * cell + cell / 2 - 6),
        )?;
        body.draw_text(
            &format!("{}", i + 1),
            &text,
            (label + i as i32 * cell + cell / 2 - 4, 6),
        )?;
    }
    Ok(())
}

fn distribution_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &SuiteFigure,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let taus = f
        .distributions
        .first()
        .map(|p| p.taus.clone())
        .unwrap_or_default();
    let (lo, hi) = (
        taus.first().copied().unwrap_or(0.0),
        taus.last().copied().unwrap_or(1.0),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(
            "Score distributions: fraction of run–task pairs with a normalised score above τ (shaded: 95 % bands)",
            (FAMILY, 15),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, 0.0..1.02)?;
    chart
        .configure_mesh()
        .x_desc("τ (normalised score: 0 = simple baseline, 1 = model-based reference)")
        .y_desc("fraction above τ")
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .draw()?;
    for (i, (p, name)) in f.distributions.iter().zip(&f.methods).enumerate() {
        let c = color(i);
        let pts = p.taus.iter().zip(&p.fractions);
        let mut band: Vec<(f64, f64)> = pts.clone().map(|(&t, e)| (t, e.interval.upper)).collect();
        band.extend(pts.clone().rev().map(|(&t, e)| (t, e.interval.lower)));
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.12).filled())))?;
        chart
            .draw_series(LineSeries::new(
                pts.map(|(&t, e)| (t, e.point)),
                c.stroke_width(2),
            ))?
            .label(format!("{}: {name}", i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    Ok(())
}
