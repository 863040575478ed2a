//! The Pareto figure of [`cl_sweep::pareto`]: two panels (test-set IQM and mean ratio to the PID) against the mean
//! number of rules, on log scales.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::{DrawResult, FAMILY, render, series_color};
use bench_base::error::BenchError;
use cl_sweep::pareto::{ParetoData, SetFigures, front};

const NAMED: RGBColor = RGBColor(0, 90, 181);
const VARIANT: RGBColor = RGBColor(90, 90, 90);
const PAPER: RGBColor = RGBColor(220, 50, 32);
const SCREEN: RGBColor = RGBColor(170, 170, 170);
/// Points with fewer master seeds are screens: drawn small and unlabelled, and left out of the front.
const FRONT_MIN_SEEDS: usize = 5;

/// Which figure of a set a panel plots.
type Pick = fn(&SetFigures) -> &eval_stats::Estimate;

/// Renders the figure of `data` to `<base>.svg` and `<base>.png`.
pub(crate) fn render_front(base: &Path, data: &ParetoData) -> Result<Vec<PathBuf>, BenchError> {
    render(base, |root| draw(root, data), |root| draw(root, data))
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, data: &ParetoData) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(
        "Rules against the ratio to the PID's MSE, test set (95 % intervals)",
        (FAMILY, 20),
    )?;
    let panels = root.split_evenly((1, 2));
    let pick: [(&str, Pick); 2] = [("IQM", |f| &f.iqm), ("mean", |f| &f.mean)];
    for (area, (what, stat)) in panels.iter().zip(pick) {
        panel(area, data, what, stat)?;
    }
    root.present()?;
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ParetoData,
    what: &str,
    stat: Pick,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (paper_rules, paper_ratio) = data.paper;
    let xs = data
        .points
        .iter()
        .map(|p| p.rules_mean)
        .chain([paper_rules]);
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let ys = data.points.iter().flat_map(|p| {
        let e = stat(&p.test);
        [e.interval.lower, e.interval.upper, e.point]
    });
    let (y_lo, y_hi) = ys
        .chain([paper_ratio, 1.0])
        .filter(|y| *y > 0.0 && y.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(
            ((x_lo * 0.8)..(x_hi * 1.6)).log_scale(),
            ((y_lo * 0.85)..(y_hi * 1.2)).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("mean rules after training")
        .y_desc(format!("{what} of the ratios to the PID"))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_labels(14)
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(TRANSPARENT)
        .draw()?;
    // The PID's level.
    chart.draw_series(LineSeries::new(
        [(x_lo * 0.8, 1.0), (x_hi * 1.6, 1.0)],
        BLACK.mix(0.4).stroke_width(1),
    ))?;
    draw_points(&mut chart, data, stat)?;
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (paper_rules, paper_ratio),
            8,
            PAPER.filled(),
        )))?
        .label(format!(
            "the paper ({paper_rules:.0} rules, {paper_ratio} ×, one reference)"
        ))
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, PAPER.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The chart of one panel: rules and ratio, both on log scales.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// The points of `data` on one panel: the front of those with enough master seeds, the screens small and unlabelled,
/// every other point with its interval and its name.
fn draw_points<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    data: &ParetoData,
    stat: Pick,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let full: Vec<&cl_sweep::pareto::ParetoPoint> = data
        .points
        .iter()
        .filter(|p| p.master_seeds.len() >= FRONT_MIN_SEEDS)
        .collect();
    let pts: Vec<(f64, f64)> = full
        .iter()
        .map(|p| (p.rules_mean, stat(&p.test).point))
        .collect();
    let on_front = front(&pts);
    chart
        .draw_series(LineSeries::new(
            on_front.iter().map(|&i| pts[i]),
            series_color(2).stroke_width(2),
        ))?
        .label(format!(
            "front of the configurations with >= {FRONT_MIN_SEEDS} master seeds"
        ))
        .legend(|(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], series_color(2).stroke_width(2))
        });
    let screens = data
        .points
        .iter()
        .filter(|p| p.master_seeds.len() < FRONT_MIN_SEEDS);
    chart
        .draw_series(
            screens.map(|p| Circle::new((p.rules_mean, stat(&p.test).point), 2, SCREEN.filled())),
        )?
        .label("screens (2-3 master seeds)")
        .legend(|(x, y)| Circle::new((x + 10, y), 2, SCREEN.filled()));
    for p in full {
        let e = stat(&p.test);
        let named = matches!(p.name.as_str(), "recommended" | "compact" | "paper");
        let color = if named { NAMED } else { VARIANT };
        chart.draw_series(std::iter::once(PathElement::new(
            vec![
                (p.rules_mean, e.interval.lower),
                (p.rules_mean, e.interval.upper),
            ],
            color.stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(Circle::new(
            (p.rules_mean, e.point),
            if named { 5 } else { 3 },
            color.filled(),
        )))?;
        let font = (FAMILY, if named { 13 } else { 11 })
            .into_font()
            .color(&color);
        chart.draw_series(std::iter::once(
            EmptyElement::at((p.rules_mean, e.point)) + Text::new(p.name.clone(), (6, -5), font),
        ))?;
    }
    Ok(())
}
