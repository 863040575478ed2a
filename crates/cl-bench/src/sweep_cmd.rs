//! `cl-bench sweep`, `cl-bench merge` and `cl-bench pareto`: the command-line side of [`cl_sweep::sweep`] and
//! [`cl_sweep::pareto`].

use crate::stdout::say;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::progress::Progress;
use bench_base::read_text;
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_report::write_sweep_report;
use cl_sweep::pareto;
use cl_sweep::sweep::{Shard, SweepSpec};
use cl_sweep::sweep_run::{merge_dirs, run_shard};

/// The arguments of `cl-bench sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The sweep specification (TOML: protocol, runs, iterations, seeds, [[learners]]; see docs/reproduction.md).
    #[arg(long)]
    spec: PathBuf,
    /// Output directory: the specification, one file per cell in cells/, and (for the whole sweep) the report.
    #[arg(long)]
    out: PathBuf,
    /// Run only shard I of N (0-based: 0 <= I < N); default: SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT when set, else the whole sweep.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Write into a non-empty output directory that cl-bench did not write.
    #[arg(long)]
    force: bool,
}

impl SweepArgs {
    /// `--threads`.
    pub fn threads(&self) -> Option<usize> {
        self.threads
    }
}

/// The arguments of `cl-bench merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The output directories of the shards.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the sweep report (report.json, REPORT.md, profile.svg).
    #[arg(long)]
    out: PathBuf,
    /// Write into a non-empty output directory that cl-bench did not write.
    #[arg(long)]
    force: bool,
}

/// Says which task the sweep runs every learner on, and which learners' presets were chosen on another.
fn say_task(spec: &SweepSpec) -> Result<()> {
    let task = spec.task()?;
    if spec.task.is_empty() {
        eprintln!("task: the paper's task (TaskConfig::paper), for every learner");
    } else {
        eprintln!(
            "task: the paper's task with the specification's [task] fields, for every learner"
        );
    }
    for l in spec.learners.iter().filter(|l| l.preset.task() != task) {
        eprintln!(
            "note: learner `{}` starts from the preset `{}`, chosen on {}; this sweep runs it on the sweep's task",
            l.name,
            l.preset.flag_name(),
            l.preset.task_description()
        );
    }
    Ok(())
}

/// `cl-bench sweep`.
pub fn cmd_sweep(a: SweepArgs, pool: rayon::ThreadPool) -> Result<()> {
    let text = read_text(&a.spec)?;
    let spec = SweepSpec::from_toml(&text).with_context(|| format!("in {}", a.spec.display()))?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_slurm(|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    let cells = spec.cells()?;
    let mine = cells.iter().filter(|c| shard.runs(c.index)).count();
    eprintln!(
        "cl-bench sweep: shard {}/{}: {mine} of {} cells into {}",
        shard.index,
        shard.count,
        cells.len(),
        a.out.display()
    );
    say_task(&spec)?;
    let progress = Progress::new(None, None);
    let files = pool.install(|| run_shard(&spec, shard, &a.out, a.force, &progress))?;
    say!(
        "{} cell file(s) in {}",
        files.len(),
        a.out.join("cells").display()
    );
    if shard == Shard::ALL {
        let report = merge_dirs(std::slice::from_ref(&a.out))?;
        let written = write_sweep_report(&a.out, &report)?;
        say!(
            "sweep report: {} files in {}",
            written.len(),
            a.out.display()
        );
    } else {
        say!("merge the shards with: cl-bench merge DIR... --out DIR");
    }
    Ok(())
}

/// `cl-bench merge`.
pub fn cmd_merge(a: MergeArgs) -> Result<()> {
    let report = merge_dirs(&a.dirs)?;
    let invocation = Invocation::new(
        "merge",
        Vec::new(),
        0,
        serde_json::json!({ "merge": serde_json::to_value(&report.spec)? }),
    );
    let _dir = OutputDir::open(
        &a.out,
        OpenMode {
            resume: false,
            force: a.force,
        },
        &invocation,
    )?;
    let written = write_sweep_report(&a.out, &report)?;
    say!(
        "merged {} director(ies): {} files in {}",
        a.dirs.len(),
        written.len(),
        a.out.display()
    );
    Ok(())
}

/// The arguments of `cl-bench pareto`.
#[derive(Args)]
pub struct ParetoArgs {
    /// The Pareto data file (JSON): written from the sweeps when `--sweep` is given, read otherwise.
    #[arg(long)]
    data: PathBuf,
    /// The figure's path without its extension (`.svg` and `.png` are written).
    #[arg(long)]
    figure: PathBuf,
    /// A sweep output directory to collect (repeatable; a learner name met again replaces the earlier one).
    #[arg(long = "sweep")]
    sweeps: Vec<PathBuf>,
}

/// `cl-bench pareto`.
pub fn cmd_pareto(a: ParetoArgs) -> Result<()> {
    let data = if a.sweeps.is_empty() {
        pareto::read_data(&a.data)?
    } else {
        let data = pareto::collect(&a.sweeps)?;
        pareto::write_data(&a.data, &data)?;
        say!("{} learners into {}", data.points.len(), a.data.display());
        data
    };
    for p in cl_report::draw_pareto(&a.figure, &data)? {
        say!("wrote {}", p.display());
    }
    Ok(())
}
