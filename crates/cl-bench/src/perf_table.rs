//! The rows of the performance table of `cl-bench bench` and its Markdown form.

use std::fmt;

/// A target: the figure must not exceed `value`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The largest passing figure, in the row's unit.
    pub value: f64,
}

/// One row of a [`PerfTable`].
#[derive(Clone, Debug, PartialEq)]
pub struct PerfRow {
    /// What was measured.
    pub what: String,
    /// The figure: the fastest batch's cost per item, or a ratio of two such figures.
    pub figure: f64,
    /// The median batch's cost per item in the same unit (the load shows in its distance to `figure`); `None` for ratios.
    pub median: Option<f64>,
    /// The unit of `figure`: `ns`, `µs`, `ms` or `×`.
    pub unit: &'static str,
    /// The target, if the figure has one.
    pub target: Option<Target>,
}

impl PerfRow {
    /// Whether the row meets its target (`None` without a target).
    pub fn pass(&self) -> Option<bool> {
        self.target.map(|t| self.figure <= t.value)
    }
}

/// The result of [`measure`]: rows in a fixed order, printable as a Markdown table with `Display`.
#[derive(Clone, Debug, PartialEq)]
pub struct PerfTable {
    /// The rows.
    pub rows: Vec<PerfRow>,
    /// How the figures were taken (one line, printed under the table).
    pub method: String,
}

impl PerfTable {
    /// Whether every row with a target meets it.
    pub fn all_pass(&self) -> bool {
        self.rows.iter().all(|r| r.pass() != Some(false))
    }
}

/// A figure with three significant digits or more.
fn fmt_figure(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

impl fmt::Display for PerfTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "| what | figure | median batch | target | pass |")?;
        writeln!(f, "|---|---|---|---|---|")?;
        for r in &self.rows {
            let median = r
                .median
                .map_or_else(|| "".into(), |m| format!("{} {}", fmt_figure(m), r.unit));
            let target = r.target.map_or_else(
                || "".into(),
                |t| format!("≤ {} {}", fmt_figure(t.value), r.unit),
            );
            let pass = match r.pass() {
                Some(true) => "yes",
                Some(false) => "**no**",
                None => "",
            };
            writeln!(
                f,
                "| {} | {} {} | {median} | {target} | {pass} |",
                r.what,
                fmt_figure(r.figure),
                r.unit
            )?;
        }
        writeln!(f)?;
        write!(f, "{}", self.method)
    }
}
