//! `cl-bench compare`: the command-line side of [`cl_compare`].

use crate::ProtocolFlags;
use crate::stdout::say;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use arm_task::limits::{MAX_ITERATIONS, MAX_RUNS};
use bench_base::error::BenchError;
use bench_base::read_text;
use cl_compare::{
    CompareSpec, ExternalMethod, FixedMethod, Saving, compare_in, comparison_without_timing, tuning,
};
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_report::write_comparison;

/// The arguments of `cl-bench compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The reduced comparison (3 runs × 10 000 iterations, five checkpoints), for CI and a first look.
    #[arg(long)]
    quick: bool,
    /// Add the long row: CL at 20 × the budget (some minutes of CPU more).
    #[arg(long)]
    long: bool,
    #[command(flatten)]
    protocol: ProtocolFlags,
    /// A method trained outside the harness (format cl-control/external-method/1); repeatable.
    /// Default (not with --quick, whose budget they do not share): every *.json in docs/results/deep-rl/ of the workspace, if any.
    #[arg(long)]
    external: Vec<PathBuf>,
    /// Read no external method, not even the default ones.
    #[arg(long, conflicts_with = "external")]
    no_external: bool,
    /// Output directory.
    #[arg(long, default_value = "target/compare")]
    out: PathBuf,
    /// Compare comparison.json (timing fields aside) with the committed golden copy and fail on a difference.
    #[arg(long)]
    check: bool,
    /// Write the outputs as the new golden copy (docs/results/compare/quick/ or docs/results/compare/full/).
    #[arg(long)]
    bless: bool,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Write into a non-empty output directory that cl-bench did not write.
    #[arg(long)]
    force: bool,
    /// Keep the runs an earlier, interrupted comparison with the same arguments finished in <out>/runs/, and
    /// continue the others from their checkpoints.
    #[arg(long)]
    resume: bool,
    /// Stop every learner run at its first checkpoint at or after N iterations, saving it (continue with --resume).
    #[arg(long)]
    stop_after: Option<u64>,
}

impl CompareArgs {
    /// `--threads`.
    pub fn threads(&self) -> Option<usize> {
        self.threads
    }
}

/// The arguments of `cl-bench tune-baselines`.
#[derive(Args)]
pub struct TuneBaselinesArgs {
    /// Runs per candidate.
    #[arg(long, default_value_t = 10)]
    runs: usize,
    /// Iterations per run (default: the comparison's budget, 50 000).
    #[arg(long)]
    iterations: Option<u64>,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

impl TuneBaselinesArgs {
    /// `--threads`.
    pub fn threads(&self) -> Option<usize> {
        self.threads
    }
}

/// `value` if it lies in 1..=`max`, else an error naming `flag`.
fn in_range<T: PartialOrd + From<u8> + std::fmt::Display + Copy>(
    flag: &str,
    value: T,
    max: T,
) -> Result<T> {
    if !(T::from(1)..=max).contains(&value) {
        bail!("{flag} {value}: an integer in 1..={max}");
    }
    Ok(value)
}

/// `cl-bench tune-baselines`: scores the baselines' grid on the tuning references and prints a Markdown table.
pub fn cmd_tune_baselines(a: TuneBaselinesArgs, pool: rayon::ThreadPool) -> Result<()> {
    let mut spec = CompareSpec::new(false);
    let runs = in_range("--runs", a.runs, MAX_RUNS)?;
    if let Some(i) = a.iterations {
        spec.iterations = in_range("--iterations", i, MAX_ITERATIONS)?;
    }
    let grid = tuning::grid();
    let scored = pool.install(|| tuning::score(&spec, &grid, runs))?;
    say!(
        "{} runs × {} iterations per candidate, master seed {}, scored on the tuning references\n",
        a.runs,
        spec.iterations,
        tuning::TUNING_SEED
    );
    say!("| candidate | IQM of the tuning-set ratio to the ZN PID [95 %] | mean | failed runs |");
    say!("|---|---|---|---|");
    for c in scored {
        let iqm = c.iqm.map_or("–".into(), |e| {
            format!(
                "{:.3} [{:.3}, {:.3}]",
                e.point, e.interval.lower, e.interval.upper
            )
        });
        let mean = c.mean.map_or("–".into(), |m| format!("{m:.3}"));
        say!("| {} | {iqm} | {mean} | {} |", c.name, c.failed);
    }
    Ok(())
}

/// The external method files: `--external`, or the workspace's committed ones (none for `--quick`).
fn external_files(a: &CompareArgs, root: &Path) -> Result<Vec<PathBuf>> {
    if a.no_external {
        return Ok(Vec::new());
    }
    if !a.external.is_empty() {
        return Ok(a.external.clone());
    }
    if a.quick {
        return Ok(Vec::new());
    }
    let dir = root.join("docs/results/deep-rl");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// The comparison the flags ask for.
fn compare_spec(a: &CompareArgs) -> Result<CompareSpec> {
    let mut spec = CompareSpec::new(a.quick);
    if a.long {
        spec = spec.with_long();
    }
    if let Some(r) = a.protocol.runs {
        spec.runs = in_range("--runs", r, MAX_RUNS)?;
    }
    if let Some(i) = a.protocol.iterations {
        spec.iterations = in_range("--iterations", i, MAX_ITERATIONS)?;
    }
    if let Some(s) = a.protocol.seed {
        spec.seed = s;
    }
    if a.stop_after == Some(0) {
        bail!("--stop-after 0: an iteration count of at least 1");
    }
    Ok(spec)
}

/// The external methods, read and recorded by their path from the workspace's root when they are in it, so the
/// report does not depend on where the checkout is.
fn read_externals(a: &CompareArgs, root: &Path) -> Result<Vec<ExternalMethod>> {
    let methods = external_files(a, root)?
        .iter()
        .map(|p| {
            ExternalMethod::read(p).map(|mut m| {
                if let Ok(rel) = p.strip_prefix(root) {
                    m.file = rel.display().to_string();
                }
                m
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(methods)
}

/// Claims `--out` for this comparison (locked; the earlier comparison's run files removed unless `--resume`, which
/// needs the same comparison), and where its runs are kept.
fn claim(
    a: &CompareArgs,
    spec: &CompareSpec,
    externals: &[ExternalMethod],
) -> Result<(OutputDir, Saving)> {
    let files: Vec<&str> = externals.iter().map(|m| m.file.as_str()).collect();
    let invocation = Invocation::new(
        "compare",
        spec.learners.iter().map(|m| m.name.clone()).collect(),
        spec.runs,
        serde_json::json!({ "compare": spec.identity(), "external": files }),
    );
    let mode = OpenMode {
        resume: a.resume,
        force: a.force,
    };
    let dir = OutputDir::open(&a.out, mode, &invocation)?;
    let saving = Saving {
        dir: dir.runs().to_path_buf(),
        stop_after: a.stop_after,
    };
    Ok((dir, saving))
}

/// `cl-bench compare`.
pub fn cmd_compare(a: CompareArgs, pool: rayon::ThreadPool, root: &Path) -> Result<()> {
    let spec = compare_spec(&a)?;
    let externals = read_externals(&a, root)?;
    let (_dir, saving) = claim(&a, &spec, &externals)?;
    let fixed: Vec<&dyn FixedMethod> = Vec::new();
    eprintln!(
        "cl-bench compare: {} learners × {} runs, {} fixed method(s), {} external, into {}",
        spec.learners.len(),
        spec.runs,
        spec.fixed.len() + fixed.len() + 1,
        externals.len(),
        a.out.display()
    );
    eprintln!(
        "finished runs and checkpoints go to {}; if this is interrupted, continue with: {}",
        saving.dir.display(),
        crate::resume_command()
    );
    let outcome = match pool.install(|| compare_in(&spec, &fixed, &externals, Some(&saving))) {
        Err(BenchError::Stopped { .. }) => {
            say!(
                "runs stopped at --stop-after with their checkpoints saved; continue with: {}",
                crate::resume_command()
            );
            return Ok(());
        }
        other => other.with_context(|| {
            format!(
                "the finished runs are kept; continue with: {}",
                crate::resume_command()
            )
        })?,
    };
    write_comparison(&a.out, &outcome)?;
    say!("{}", outcome.comparison.headline.text);
    say!(
        "comparison: {} in {:.1} s",
        a.out.join("COMPARISON.md").display(),
        outcome.comparison.wall_seconds
    );
    let golden = root
        .join("docs/results/compare")
        .join(if a.quick { "quick" } else { "full" });
    if a.bless {
        write_comparison(&golden, &outcome)?;
        say!("blessed: {}", golden.display());
    }
    if a.check {
        check_golden(&golden, &a.out, &outcome.comparison)?;
    }
    Ok(())
}

/// Fails, naming the golden copy `path` and both versions, unless the `kept` comparison is of version `writes`.
fn same_version(kept: &serde_json::Value, path: &Path, writes: u32) -> Result<()> {
    let found = kept.get("version").and_then(serde_json::Value::as_u64);
    if found != Some(u64::from(writes)) {
        let found = found.map_or_else(|| "no version".to_string(), |v| format!("version {v}"));
        bail!(
            "the golden copy {} is a comparison of {found}, but this build writes version {writes}: bless the new version with --bless once its numbers are shown unchanged",
            path.display()
        );
    }
    Ok(())
}

/// `--check`: fails unless `comparison` equals the golden `comparison.json` in `golden`, timing fields aside.
fn check_golden(golden: &Path, out: &Path, comparison: &cl_compare::Comparison) -> Result<()> {
    let path = golden.join("comparison.json");
    let text = read_text(&path)?;
    let kept: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("in {}", path.display()))?;
    same_version(&kept, &path, comparison.version)?;
    let now = serde_json::to_value(comparison)?;
    if comparison_without_timing(kept) != comparison_without_timing(now) {
        bail!(
            "comparison.json differs from the golden copy {} (timing fields aside): compare {} with it, and re-bless with --bless if the change is intended",
            path.display(),
            out.join("comparison.json").display()
        );
    }
    say!(
        "check: comparison.json matches {} (timing fields aside)",
        path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_golden_comparison_of_another_version_is_refused_naming_both_versions() {
        let path = Path::new("docs/results/compare/comparison.json");
        for (kept, found) in [
            (serde_json::json!({"version": 2}), "version 2"),
            (serde_json::json!({}), "no version"),
        ] {
            let e = same_version(&kept, path, 3).unwrap_err().to_string();
            assert!(
                e.contains(&path.display().to_string())
                    && e.contains(found)
                    && e.contains("writes version 3"),
                "{e}"
            );
        }
        assert!(same_version(&serde_json::json!({"version": 3}), path, 3).is_ok());
    }
}
