//! The figures, as SVG and PNG, drawn with `plotters` and the embedded DejaVu Sans font (no system font is needed).
//!
//! - Figure 2: the evaluation reference, and the position error of the PID and of the best CL run over it.
//! - Figure 3: the average reward per iteration over training, mean across runs with the min–max range shaded.
//! - The checkpoint curve: evaluation MSE at each checkpoint, mean across runs with the min–max range shaded, and the PID's MSE.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use bench_base::error::BenchError;
use bench_base::write_atomic;
use eval_stats::Profile;

use cl_experiment::checkpoint_bands::CurvePoint;
use cl_experiment::stats::Spread;

/// DejaVu Sans, embedded (licence: `assets/DejaVuSans-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
pub(crate) const FAMILY: &str = "sans-serif";
const SIZE: (u32, u32) = (1000, 750);

fn ensure_font() -> Result<(), BenchError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let a = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok();
        let b = plotters::style::register_font(FAMILY, FontStyle::Bold, FONT).is_ok();
        a && b
    });
    if ok {
        Ok(())
    } else {
        Err(BenchError::Figure {
            path: PathBuf::from("assets/DejaVuSans.ttf"),
            source: "the embedded font was rejected".into(),
        })
    }
}

/// A time trace over the evaluation reference, for Figure 2.
#[derive(Clone, Debug, Default)]
pub struct Figure2Data {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Reference angle at each sample, rad.
    pub reference: Vec<f64>,
    /// Position error of the PID at each sample, rad.
    pub pid_error: Vec<f64>,
    /// MSE of the PID, rad².
    pub pid_mse: f64,
    /// Position error of the best CL run at each sample, rad.
    pub cl_error: Vec<f64>,
    /// MSE of the best CL run, rad².
    pub cl_mse: f64,
    /// Label of the CL curve (for example `CL (recommended), best of 10 runs`).
    pub cl_label: String,
}

/// One learner configuration's curve for Figure 3 or the checkpoint figure.
#[derive(Clone, Debug)]
pub struct Curve<'a, T> {
    /// Legend label.
    pub label: String,
    /// The points.
    pub points: &'a [T],
}

pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// Draws the series' legend at `position`, in the style the figures share.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn fig_err(path: &Path, source: Box<dyn std::error::Error + Send + Sync>) -> BenchError {
    BenchError::Figure {
        path: path.to_path_buf(),
        source,
    }
}

/// Renders `draw` to `<base>.svg` and `<base>.png`, each written atomically.
pub(crate) fn render(
    base: &Path,
    draw: impl Fn(DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult + Copy,
    draw_png: impl Fn(DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult,
) -> Result<Vec<PathBuf>, BenchError> {
    ensure_font()?;
    let svg_path = base.with_extension("svg");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        draw(root).map_err(|e| fig_err(&svg_path, e))?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = base.with_extension("png");
    let dir = png_path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, e))?;
    let stem = png_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{stem}.tmp-{}.png", std::process::id()));
    let drawn = {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        draw_png(root).map_err(|e| fig_err(&png_path, e))
    };
    let written = drawn
        .and_then(|()| std::fs::rename(&tmp, &png_path).map_err(|e| BenchError::io(&png_path, e)));
    if written.is_err() {
        // A failed drawing or write (a full disk) leaves no temporary behind.
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    Ok(vec![svg_path, png_path])
}

const CL_COLOR: RGBColor = RGBColor(0, 90, 181);
const PAPER_COLOR: RGBColor = RGBColor(220, 50, 32);
pub(crate) const PID_COLOR: RGBColor = RGBColor(40, 40, 40);

pub(crate) fn series_color(i: usize) -> RGBColor {
    [
        CL_COLOR,
        PAPER_COLOR,
        RGBColor(0, 150, 60),
        RGBColor(150, 80, 180),
    ][i % 4]
}

fn figure2_draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, d: &Figure2Data) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(50);
    title.draw_text(
        "Figure 2: reference trajectory and position errors (evaluation reference)",
        &TextStyle::from((FAMILY, 22).into_font()).color(&BLACK),
        (20, 15),
    )?;
    let panels = body.split_evenly((3, 1));
    let t_max = d.time.last().copied().unwrap_or(1.0).max(1.0);
    let e_max = d
        .pid_error
        .iter()
        .chain(d.cl_error.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(0.02)
        * 1.1;
    let r_max = d
        .reference
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(0.1)
        * 1.15;
    let panel_specs: [(&str, &[f64], f64, RGBColor, String); 3] = [
        (
            "θ_r (rad)",
            &d.reference,
            r_max,
            BLACK,
            "Reference trajectory".to_string(),
        ),
        (
            "e_θ (rad)",
            &d.pid_error,
            e_max,
            PID_COLOR,
            format!("PID control error, MSE = {:.3e} rad²", d.pid_mse),
        ),
        (
            "e_θ (rad)",
            &d.cl_error,
            e_max,
            CL_COLOR,
            format!("{}: control error, MSE = {:.3e} rad²", d.cl_label, d.cl_mse),
        ),
    ];
    for (area, (ylabel, ys, ymax, color, caption)) in panels.iter().zip(panel_specs) {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FAMILY, 18))
            .margin(8)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, -ymax..ymax)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{:.1}", if v.abs() < 1e-9 { 0.0 } else { *v }))
            .y_desc(ylabel)
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        chart.draw_series(LineSeries::new(
            d.time.iter().copied().zip(ys.iter().copied()),
            color.stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// Draws Figure 2 to `<base>.svg` and `<base>.png`; returns the files written.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub fn figure2(base: &Path, data: &Figure2Data) -> Result<Vec<PathBuf>, BenchError> {
    render(
        base,
        |root| figure2_draw(root, data),
        |root| figure2_draw(root, data),
    )
}

fn band_range(curves: &[Curve<'_, Spread>]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in curves {
        for s in c.points {
            if s.min.is_finite() {
                lo = lo.min(s.min);
            }
            if s.max.is_finite() {
                hi = hi.max(s.max);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() || lo >= hi {
        return (-2.0, 0.0);
    }
    (lo - 0.05 * (hi - lo), hi.max(0.0) + 0.02)
}

fn figure3_draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    window: u64,
    curves: &[Curve<'_, Spread>],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let n = curves
        .iter()
        .map(|c| c.points.len())
        .max()
        .unwrap_or(1)
        .max(1);
    let x_max = (n as u64 * window) as f64;
    let (lo, hi) = band_range(curves);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Figure 3: average reward per iteration during training ({window}-iteration windows)"),
            (FAMILY, 20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("iterations (control periods of 50 ms)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(WHITE)
        .y_desc("reward −|e_θ| (rad)")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, c) in curves.iter().enumerate() {
        let color = series_color(i);
        let xs = |k: usize| (k as u64 * window) as f64 + 0.5 * window as f64;
        let mut band: Vec<(f64, f64)> = c
            .points
            .iter()
            .enumerate()
            .map(|(k, s)| (xs(k), s.max))
            .collect();
        band.extend(
            c.points
                .iter()
                .enumerate()
                .rev()
                .map(|(k, s)| (xs(k), s.min)),
        );
        chart.draw_series(std::iter::once(Polygon::new(
            band,
            color.mix(0.18).filled(),
        )))?;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().enumerate().map(|(k, s)| (xs(k), s.mean)),
                color.stroke_width(2),
            ))?
            .label(format!("{} (mean; shaded: min–max over runs)", c.label))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}

/// Draws Figure 3 to `<base>.svg` and `<base>.png`; `window` is the number of iterations per point.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub fn figure3(
    base: &Path,
    window: u64,
    curves: &[Curve<'_, Spread>],
) -> Result<Vec<PathBuf>, BenchError> {
    render(
        base,
        |root| figure3_draw(root, window, curves),
        |root| figure3_draw(root, window, curves),
    )
}

/// The checkpoint figure's extent: the last iteration, and the MSE axis (logarithmic) spanning every band and the PID
/// with a margin (a fixed span when the data give none).
fn checkpoints_extent(curves: &[Curve<'_, CurvePoint>], pid_mse: f64) -> (f64, f64, f64) {
    let x_max = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.iteration as f64))
        .fold(1.0f64, f64::max);
    let mut lo = pid_mse;
    let mut hi = pid_mse;
    for p in curves.iter().flat_map(|c| c.points) {
        for v in [p.iqm.interval.lower, p.mean.interval.lower, p.mean.point] {
            if v.is_finite() && v > 0.0 {
                lo = lo.min(v * pid_mse);
            }
        }
        for v in [p.iqm.interval.upper, p.mean.interval.upper, p.mean.point] {
            if v.is_finite() {
                hi = hi.max(v * pid_mse);
            }
        }
    }
    if lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo {
        (x_max, lo / 1.5, hi * 1.5)
    } else {
        (x_max, 1e-4, 1.0)
    }
}

fn checkpoints_draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[Curve<'_, CurvePoint>],
    pid_mse: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (x_max, lo, hi) = checkpoints_extent(curves, pid_mse);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Evaluation MSE at each checkpoint (greedy policy on the Figure 2 reference)",
            (FAMILY, 20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..x_max * 1.02, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("training iterations")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc("MSE of e_θ (rad²)")
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    let mse = |ratio: f64| (ratio * pid_mse).max(lo);
    for (i, c) in curves.iter().enumerate() {
        let color = series_color(i);
        let at = |p: &CurvePoint| p.iteration as f64;
        let mut band: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|p| (at(p), mse(p.iqm.interval.upper)))
            .collect();
        band.extend(
            c.points
                .iter()
                .rev()
                .map(|p| (at(p), mse(p.iqm.interval.lower))),
        );
        chart.draw_series(std::iter::once(Polygon::new(
            band,
            color.mix(0.18).filled(),
        )))?;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().map(|p| (at(p), mse(p.iqm.point))),
                color.stroke_width(2),
            ))?
            .label(format!(
                "{}: IQM over runs (shaded: 95 % bootstrap interval)",
                c.label
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(DashedLineSeries::new(
                c.points.iter().map(|p| (at(p), mse(p.mean.point))),
                6,
                4,
                color.stroke_width(1),
            ))?
            .label(format!("{}: mean over runs", c.label))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(1))
            });
    }
    chart
        .draw_series(LineSeries::new(
            [(0.0, pid_mse), (x_max * 1.02, pid_mse)],
            PID_COLOR.stroke_width(2),
        ))?
        .label(format!("Ziegler–Nichols PID, MSE = {pid_mse:.3e} rad²"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PID_COLOR.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

/// Draws the checkpoint curve to `<base>.svg` and `<base>.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub fn checkpoint_figure(
    base: &Path,
    curves: &[Curve<'_, CurvePoint>],
    pid_mse: f64,
) -> Result<Vec<PathBuf>, BenchError> {
    render(
        base,
        |root| checkpoints_draw(root, curves, pid_mse),
        |root| checkpoints_draw(root, curves, pid_mse),
    )
}

fn profile_draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve<'_, Profile>],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let taus = curves
        .iter()
        .flat_map(|c| c.points.iter().flat_map(|p| p.taus.iter()));
    let (lo, hi) = taus.fold((f64::INFINITY, 0.0f64), |(lo, hi), &t| {
        (lo.min(t), hi.max(t))
    });
    let (lo, hi) = if lo.is_finite() && lo > 0.0 && hi > lo {
        (lo, hi)
    } else {
        (0.125, 8.0)
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.02)?;
    chart
        .configure_mesh()
        .x_desc("τ: ratio of the learner's MSE to the PID's on the same reference")
        .x_labels(8)
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_desc("fraction of run–reference pairs with ratio ≤ τ")
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    for (i, c) in curves.iter().enumerate() {
        let color = series_color(i);
        for p in c.points {
            let pts = p.taus.iter().zip(&p.fractions);
            let mut band: Vec<(f64, f64)> =
                pts.clone().map(|(&t, f)| (t, f.interval.upper)).collect();
            band.extend(pts.clone().rev().map(|(&t, f)| (t, f.interval.lower)));
            chart.draw_series(std::iter::once(Polygon::new(
                band,
                color.mix(0.15).filled(),
            )))?;
            chart
                .draw_series(LineSeries::new(
                    pts.map(|(&t, f)| (t, f.point)),
                    color.stroke_width(2),
                ))?
                .label(format!("{} (shaded: 95 % interval)", c.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
    }
    chart
        .draw_series(LineSeries::new(
            [(1.0, 0.0), (1.0, 1.02)],
            PID_COLOR.stroke_width(1),
        ))?
        .label("τ = 1: as good as the PID")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PID_COLOR.stroke_width(1)));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}

/// Draws performance profiles (one curve per learner, with its interval band) to `<base>.svg` and `<base>.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub fn profile_figure(
    base: &Path,
    title: &str,
    curves: &[Curve<'_, Profile>],
) -> Result<Vec<PathBuf>, BenchError> {
    render(
        base,
        |root| profile_draw(root, title, curves),
        |root| profile_draw(root, title, curves),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PNG whose drawing fails after its temporary was written (as a full disk fails it) leaves no temporary in
    /// the directory, and the error names the figure.
    #[test]
    fn a_failed_png_leaves_no_temporary() {
        let dir_guard = tempfile::Builder::new()
            .prefix("cl-report-png-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        std::fs::create_dir_all(&dir).unwrap();
        let err = render(
            &dir.join("figure"),
            |root| {
                root.fill(&WHITE)?;
                Ok(())
            },
            |root| {
                root.fill(&WHITE)?;
                root.present()?;
                Err("the disk is full".into())
            },
        )
        .expect_err("the PNG fails");
        assert!(matches!(err, BenchError::Figure { .. }), "{err:?}");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect();
        assert!(left.is_empty(), "temporaries left: {left:?}");
    }
}
