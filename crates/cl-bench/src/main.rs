//! The `cl-bench` command: the paper's reproduction and the tools for one's own experiments.

mod compare_cmd;
mod perf;
mod progress;
mod stdout;
mod sweep_cmd;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use crate::stdout::{say, say_raw};

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use arm_task::config::{BenchConfig, ProtocolConfig};
use arm_task::error::BenchError;
use arm_task::limits::{
    MAX_MASTER_SEEDS, MAX_NAME_LEN, MAX_THREADS, THREADS_PER_CORE, count_in, max_threads,
};
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::preset::Preset;
use arm_task::task::Task;
use arm_task::training::evaluate_learner;
use arm_task::{read_text, write_json};
use cl_core::Learner;
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_experiment::protocol::{CheckpointInterval, RunOptions, run_protocol};
use cl_experiment::report::{LearnerReport, Report};
use cl_experiment::reproduce::{ReproduceSpec, reproduce_with};
use cl_report::write_outputs;
use perf::{PerfConfig, measure};
use progress::Progress;

#[derive(Parser)]
#[command(
    name = "cl-bench",
    version,
    about = "Reproduce Agostini & Celaya (2005) and run your own CL experiments on the DC-motor arm."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the paper's experiment (PID baseline, both learner configurations) and write the report, figures and CSV files.
    Reproduce(ReproduceArgs),
    /// Train a learner from a TOML configuration (the embedded default is the paper's task and protocol).
    Train(TrainArgs),
    /// Evaluate a saved rule set on the evaluation reference.
    Eval(EvalArgs),
    /// Tune the PID on the arm with Ziegler–Nichols' second method and print K_u, T_u and the gains.
    TunePid(ConfigArg),
    /// Print the default configuration as TOML.
    Config(ConfigCmd),
    /// Run a grid of learner configurations × master seeds (or one shard of it), one result file per cell.
    Sweep(sweep_cmd::SweepArgs),
    /// Merge the output directories of a sweep's shards into one sweep report.
    Merge(sweep_cmd::MergeArgs),
    /// Collect sweeps into the rule-economy Pareto data (rules against the test-set ratio) and draw its figure.
    Pareto(sweep_cmd::ParetoArgs),
    /// Compare every method (ZN PID, CL, tabular Q-learning, SARSA(λ), fixed and external methods) on the test references.
    Compare(compare_cmd::CompareArgs),
    /// Score the learning baselines' hyper-parameter grid on the tuning references and print the table.
    TuneBaselines(compare_cmd::TuneBaselinesArgs),
    /// Measure the performance targets (plant period, training iteration and its ratio, learner step at 1×/10×/100× the paper's rule count, evaluation) and print one table.
    Bench(BenchArgs),
}

#[derive(Args)]
struct ReproduceArgs {
    /// The reduced protocol (4 runs × 20 000 iterations), for CI and a first look.
    #[arg(long)]
    quick: bool,
    #[command(flatten)]
    protocol: ProtocolFlags,
    /// Run the protocol under K master seeds (the seed, seed + 1, …); the held-out figures pool all their runs.
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// Output directory.
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Compare report.json (timing fields aside) with the committed golden copy and fail on a difference.
    #[arg(long)]
    check: bool,
    /// Write the outputs as the new golden copy (docs/results/quick/ or docs/results/full/).
    #[arg(long)]
    bless: bool,
    /// The golden directory (default: docs/results/quick or docs/results/full in the workspace).
    #[arg(long)]
    golden: Option<PathBuf>,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    checkpoints: RunsArgs,
}

/// `--runs`, `--iterations` and `--seed`, declared once for `reproduce`, `train` and `compare`: each overrides the
/// command's protocol (`reproduce`: 10 runs of 50 000 iterations, 4 of 20 000 with `--quick`; `compare`: 10 of
/// 50 000, 3 of 10 000 with `--quick`; `train`: the configuration's `protocol` section).
#[derive(Args, Clone, Copy)]
pub(crate) struct ProtocolFlags {
    /// Training runs (default: the command's protocol; reproduce: 10, or 4 with --quick; compare: 10, or 3 with --quick; train: the configuration's protocol.runs).
    #[arg(long)]
    pub(crate) runs: Option<usize>,
    /// Iterations per run (default: the command's protocol; reproduce: 50 000, or 20 000 with --quick; compare: 50 000 at 1× budget, or 10 000 with --quick; train: the configuration's protocol.iterations).
    #[arg(long)]
    pub(crate) iterations: Option<u64>,
    /// Master seed of every run's seeds (default: the protocol's, 2005).
    #[arg(long)]
    pub(crate) seed: Option<u64>,
}

/// The checkpoint and resume options of `reproduce` and `train`, for the runs in `<out>/runs/`.
#[derive(Args)]
struct RunsArgs {
    /// Save each run's checkpoint every N iterations in <out>/runs/ (default 0: never; finished runs are kept either way); it does not change the results.
    #[arg(long, default_value_t = 0)]
    checkpoint_every: u64,
    /// Keep the runs an earlier, interrupted invocation with the same arguments finished, and continue the others from their checkpoints.
    #[arg(long)]
    resume: bool,
    /// Stop every run after N iterations, saving its checkpoint (to train in slices; continue with --resume).
    #[arg(long)]
    stop_after: Option<u64>,
    /// Write into a non-empty output directory that cl-bench did not write (its files of the same names are replaced).
    #[arg(long)]
    force: bool,
}

impl RunsArgs {
    /// The run options (checked first), and the output directory claimed for `invocation` (see [`OutputDir::open`]):
    /// locked, its stale temporaries and the earlier invocation's run files removed unless resuming.
    fn prepare(
        &self,
        keep_rules: bool,
        out: &Path,
        invocation: &Invocation,
    ) -> Result<(RunOptions, OutputDir)> {
        let options = run_options(
            keep_rules,
            self.checkpoint_every,
            self.stop_after,
            self.resume,
        )?;
        let mode = OpenMode {
            resume: self.resume,
            force: self.force,
        };
        Ok((options, OutputDir::open(out, mode, invocation)?))
    }
}

#[derive(Args)]
struct ConfigArg {
    /// A TOML configuration (see `cl-bench config`); default: the embedded one.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// `--learner`: one of the presets of [`Preset::ALL`], by its command-line name.
fn preset_parser() -> impl clap::builder::TypedValueParser<Value = Preset> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        Preset::ALL.map(|p| PossibleValue::new(p.flag_name()).help(p.summary())),
    )
    .try_map(|name| name.parse::<Preset>())
}

#[derive(Args)]
struct TrainArgs {
    /// A TOML configuration (see `cl-bench config`); default: the embedded one.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Train a named preset: its learner, on its own task unless --config gives one (the command says which task it trains on).
    #[arg(long, value_parser = preset_parser())]
    learner: Option<Preset>,
    #[command(flatten)]
    protocol: ProtocolFlags,
    /// Output directory (train.json, runs/<name>-<k>.json and the rule sets runs/<name>-<k>.rules.json).
    #[arg(long, default_value = "target/train")]
    out: PathBuf,
    /// Name of the configuration in the outputs.
    #[arg(long, default_value = "train")]
    name: String,
    #[command(flatten)]
    checkpoints: RunsArgs,
}

#[derive(Args)]
struct EvalArgs {
    /// A rule set saved by `train` (runs/<name>-<k>.rules.json).
    rules: PathBuf,
    /// The TOML configuration whose task to evaluate on; default: the embedded one.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Write the evaluation trace as JSON here.
    #[arg(long)]
    trace: Option<PathBuf>,
}

#[derive(Args)]
struct ConfigCmd {
    /// Which preset (its learner and its task) to put in the printed configuration.
    #[arg(long, value_parser = preset_parser(), default_value = "recommended")]
    learner: Preset,
}

#[derive(Args)]
struct BenchArgs {
    /// A shorter measurement (smaller rule sets, fewer batches), for a first look.
    #[arg(long)]
    quick: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    ignore_file_size_signal();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Makes a write past the file-size limit (`ulimit -f`) fail with an error (EFBIG) that is reported,
/// instead of the default action of SIGXFSZ, which kills the process without a message.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    {
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        if let Err(e) = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, flag) {
            eprintln!(
                "warning: cannot handle SIGXFSZ ({e}); a write past the file-size limit stops the process"
            );
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    check_thread_env(std::env::var_os(THREADS_ENV).as_deref())?;
    match cli.command {
        Command::Reproduce(a) => cmd_reproduce(a),
        Command::Train(a) => cmd_train(a),
        Command::Eval(a) => cmd_eval(a),
        Command::TunePid(a) => cmd_tune_pid(a),
        Command::Config(a) => {
            say_raw!("{}", a.learner.bench_config().to_toml()?);
            Ok(())
        }
        Command::Bench(a) => cmd_bench(a),
        Command::Sweep(a) => {
            let pool = pool(a.threads())?;
            sweep_cmd::cmd_sweep(a, pool)
        }
        Command::Merge(a) => sweep_cmd::cmd_merge(a),
        Command::Pareto(a) => sweep_cmd::cmd_pareto(a),
        Command::Compare(a) => {
            let pool = pool(a.threads())?;
            compare_cmd::cmd_compare(a, pool, &workspace_root())
        }
        Command::TuneBaselines(a) => {
            let pool = pool(a.threads())?;
            compare_cmd::cmd_tune_baselines(a, pool)
        }
    }
}

/// `train --learner P`: P's learner, and P's task unless the configuration came from a file; says which task it is.
fn apply_preset(cfg: &mut BenchConfig, p: Preset, from_file: bool) {
    cfg.learner = p.learner();
    if !from_file {
        cfg.task = p.task();
        eprintln!(
            "task: {}, the one the preset `{}` was chosen on",
            p.task_description(),
            p.flag_name()
        );
    } else if cfg.task != p.task() {
        eprintln!(
            "task: the configuration's, not {} that the preset `{}` was chosen on",
            p.task_description(),
            p.flag_name()
        );
    }
}

/// Where a configuration came from, for error messages.
fn config_source(path: Option<&Path>) -> String {
    path.map_or("in the embedded configuration".into(), |p| {
        format!("in {}", p.display())
    })
}

fn load_config(path: Option<&Path>) -> Result<BenchConfig> {
    match path {
        None => Ok(BenchConfig::paper()),
        Some(p) => {
            let text = read_text(p)?;
            BenchConfig::from_toml(&text).with_context(|| format!("in {}", p.display()))
        }
    }
}

/// The workspace root: the directory two levels above this crate's manifest when it exists, else the current directory.
fn workspace_root() -> PathBuf {
    let compiled = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if compiled.join("docs").is_dir() {
        compiled.canonicalize().unwrap_or(compiled)
    } else {
        PathBuf::from(".")
    }
}

/// The environment variable that sets the worker count of `rayon`'s pools when `--threads` is not given.
const THREADS_ENV: &str = "RAYON_NUM_THREADS";

/// Refuses a [`THREADS_ENV`] outside the bounds of `--threads` (1..=[`max_threads`]), before any command touches a file;
/// an empty value is unset.
fn check_thread_env(value: Option<&std::ffi::OsStr>) -> Result<()> {
    let Some(value) = value.map(std::ffi::OsStr::to_string_lossy) else {
        return Ok(());
    };
    let max = max_threads();
    match value.trim().parse::<usize>() {
        _ if value.trim().is_empty() => Ok(()),
        Ok(n) if (1..=max).contains(&n) => Ok(()),
        _ => bail!(
            "{THREADS_ENV}={value:?}: an integer in 1..={max} ({THREADS_PER_CORE} per available core, at most {MAX_THREADS}), like --threads; unset it to use every core"
        ),
    }
}

/// The worker pool of `--threads`, refused outside 1..=[`max_threads`] before any thread or file is made.
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        let max = max_threads();
        if !(1..=max).contains(&n) {
            bail!(
                "--threads {n}: an integer in 1..={max} ({THREADS_PER_CORE} per available core, at most {MAX_THREADS})"
            );
        }
        b = b.num_threads(n);
    }
    b.build().context("cannot start the worker threads")
}

/// Checks the protocol after `--runs` and `--iterations`, naming the flag that set a refused value.
fn validate_protocol(
    protocol: &ProtocolConfig,
    runs: Option<usize>,
    iterations: Option<u64>,
) -> Result<()> {
    protocol
        .validate()
        .map_err(|e| flag_context(e, runs, iterations))
}

/// Adds the flag to an error about a field that `--runs` or `--iterations` set.
fn flag_context(e: BenchError, runs: Option<usize>, iterations: Option<u64>) -> anyhow::Error {
    let flag = match &e {
        BenchError::Config { field, .. } if field == "protocol.runs" && runs.is_some() => "--runs",
        BenchError::Config { field, .. }
            if iterations.is_some()
                && [
                    "protocol.iterations",
                    "protocol.reward_window",
                    "protocol.checkpoint_every",
                ]
                .contains(&field.as_str()) =>
        {
            "--iterations"
        }
        _ => return e.into(),
    };
    anyhow::Error::new(e).context(format!("the value set by {flag} is refused"))
}

/// Refuses a `--name` that is not a short, plain file-name part.
fn check_name(name: &str) -> Result<()> {
    let plain = name
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || b"_-.".contains(&b));
    if name.is_empty() || name.len() > MAX_NAME_LEN || !plain || name.starts_with('.') {
        bail!(
            "--name {name:?}: 1 to {MAX_NAME_LEN} letters, digits, `_`, `-` or `.`, not starting with `.`"
        );
    }
    Ok(())
}

/// The environment variable through which a launcher (`cargo xtask reproduce`) tells `cl-bench` the command that
/// ran it: its value stands for `cl-bench <subcommand>` in the hint [`resume_command`] prints.
const INVOKED_AS: &str = "CL_BENCH_INVOKED_AS";

/// The command line of this invocation with `--resume` added and any `--stop-after` removed: how to continue it.
/// It starts with `cl-bench <subcommand>`, or with [`INVOKED_AS`]'s value where a launcher set it.
fn resume_command() -> String {
    let mut args = std::env::args().skip(1);
    let mut out = match std::env::var(INVOKED_AS) {
        Ok(launcher) if !launcher.trim().is_empty() => {
            args.next();
            vec![launcher.trim().to_string()]
        }
        _ => vec!["cl-bench".to_string()],
    };
    while let Some(a) = args.next() {
        if a == "--stop-after" {
            args.next();
        } else if !a.starts_with("--stop-after=") {
            out.push(a);
        }
    }
    if !out.iter().any(|a| a == "--resume") {
        out.push("--resume".into());
    }
    out.join(" ")
}

/// Applies `--runs`, `--iterations` and `--seed` to `protocol` (the reward window no longer than the run).
fn override_protocol(
    protocol: &mut ProtocolConfig,
    runs: Option<usize>,
    iterations: Option<u64>,
    seed: Option<u64>,
) {
    if let Some(r) = runs {
        protocol.runs = r;
    }
    if let Some(i) = iterations {
        protocol.iterations = i;
        protocol.reward_window = protocol.reward_window.min(i);
    }
    if let Some(s) = seed {
        protocol.seed = s;
    }
}

fn run_options(
    keep_rules: bool,
    checkpoint_every: u64,
    stop_after: Option<u64>,
    resume: bool,
) -> Result<RunOptions> {
    if stop_after == Some(0) {
        bail!("--stop-after must be at least 1");
    }
    Ok(RunOptions {
        keep_rules,
        checkpoints: CheckpointInterval::every(checkpoint_every),
        stop_after,
        resume,
    })
}

fn cmd_reproduce(a: ReproduceArgs) -> Result<()> {
    let started = Instant::now();
    if a.check && a.bless {
        bail!("--check and --bless exclude each other");
    }
    let spec = reproduce_spec(&a)?;
    let pool = pool(a.threads)?;
    let (options, out_dir) = a
        .checkpoints
        .prepare(false, &a.out, &reproduce_invocation(&spec))?;
    let runs_dir = out_dir.runs().to_path_buf();
    announce_reproduce(&spec, a.quick, &runs_dir);
    let progress = Progress::new(Some(runs_dir), None);
    let rep = pool
        .install(|| reproduce_with(&spec, options, &progress))
        .with_context(|| {
            format!(
                "the finished runs are kept; continue with: {}",
                resume_command()
            )
        })?;
    let stopped: usize = rep.outcomes.iter().map(|o| o.stopped.len()).sum();
    if stopped > 0 {
        say!(
            "{stopped} run(s) stopped at --stop-after with their checkpoints saved; continue with: {}",
            resume_command()
        );
        return Ok(());
    }
    let files = write_outputs(&a.out, &rep)?;
    let r = &rep.report;
    print_reproduction(r, spec.protocol.runs);
    say!(
        "outputs in {} ({} files: report.json, REPORT.md, figures, CSV; runs/ holds each run)",
        a.out.display(),
        files.len()
    );
    let failure = golden_step(&a, &files, r)?;
    say!("took {:.1} s", started.elapsed().as_secs_f64());
    let failed: usize = r.learners.iter().map(|l| l.failed.len()).sum();
    if let Some(f) = failure {
        bail!(f);
    }
    if failed > 0 {
        bail!(
            "{failed} run(s) failed (see REPORT.md and {}/runs/*.failed.json); the other results are written; after a fix, `--resume` keeps the finished runs",
            a.out.display()
        );
    }
    Ok(())
}

/// The reproduction the command line asks for: the paper's (or the quick) protocol with the overrides, validated.
fn reproduce_spec(a: &ReproduceArgs) -> Result<ReproduceSpec> {
    let mut spec = ReproduceSpec::new(a.quick);
    let f = a.protocol;
    override_protocol(&mut spec.protocol, f.runs, f.iterations, f.seed);
    validate_protocol(&spec.protocol, f.runs, f.iterations)?;
    count_in("--seeds", a.seeds as u64, 1, MAX_MASTER_SEEDS as u64)?;
    spec.master_seeds = a.seeds;
    Ok(spec)
}

/// The record of a reproduction that `--resume` compares with the one in the output directory.
fn reproduce_invocation(spec: &ReproduceSpec) -> Invocation {
    let learners: Vec<_> = spec.learners.iter().map(|(n, l)| (n, l)).collect();
    Invocation::new(
        "reproduce",
        spec.learners.iter().map(|(n, _)| n.to_string()).collect(),
        spec.protocol.runs,
        serde_json::json!({"task": spec.task, "protocol": spec.protocol, "learners": learners, "master_seeds": spec.master_seeds}),
    )
}

/// Tells what is about to run and how to continue it if it is interrupted.
fn announce_reproduce(spec: &ReproduceSpec, quick: bool, runs_dir: &Path) {
    let p = &spec.protocol;
    eprintln!(
        "cl-bench reproduce: {} runs × {} iterations for `cl` and `cl_paper`{}, master seed {}",
        p.runs,
        p.iterations,
        if quick { " (quick protocol)" } else { "" },
        p.seed
    );
    eprintln!(
        "finished runs and checkpoints go to {}; if this is interrupted, continue with: {}",
        runs_dir.display(),
        resume_command()
    );
}

/// Prints the PID, each learner's figures on the evaluation reference and its held-out set summaries.
fn print_reproduction(r: &Report, runs: usize) {
    say!(
        "PID (Ziegler–Nichols): K_u = {:.2} V/rad, T_u = {:.4} s, MSE = {:.3e} rad²",
        r.pid.ku,
        r.pid.tu,
        r.pid.mse
    );
    for lr in &r.learners {
        say!(
            "{:<8} mean MSE {:.3e} rad² ({:.2} × PID), best {:.3e} ({:.2} ×), last 3 checkpoints {:.2} ×, {:.0} rules, {} of {} runs finished",
            lr.name,
            lr.mse_mean,
            lr.ratio_mean,
            lr.mse_best,
            lr.ratio_best,
            lr.ratio_last3,
            lr.rules_mean,
            lr.runs.len(),
            runs
        );
    }
    for lr in &r.learners {
        for set in &lr.sets {
            if let Some(sm) = &set.summary {
                say!(
                    "{:<8} {} set ({} references, {} runs): IQM {:.2} × PID [{:.2}, {:.2}], P(better than PID) {:.2} [{:.2}, {:.2}], worst {:.2} ×",
                    lr.name,
                    set.set.as_str(),
                    set.reference_seeds.len(),
                    set.rows.len(),
                    sm.iqm.point,
                    sm.iqm.interval.lower,
                    sm.iqm.interval.upper,
                    sm.probability_of_improvement.point,
                    sm.probability_of_improvement.interval.lower,
                    sm.probability_of_improvement.interval.upper,
                    sm.worst.value
                );
            }
        }
    }
}

/// `--bless` and `--check`: returns the golden mismatch, if any, so that the caller reports it after the timing line.
fn golden_step(a: &ReproduceArgs, files: &[PathBuf], r: &Report) -> Result<Option<BenchError>> {
    let mode = if a.quick { "quick" } else { "full" };
    let golden_dir = a
        .golden
        .clone()
        .unwrap_or_else(|| workspace_root().join("docs/results").join(mode));
    if a.bless {
        cl_report::bless(files, &golden_dir)?;
        say!(
            "blessed: the golden copy in {} is now this run's outputs",
            golden_dir.display()
        );
    }
    if !a.check {
        return Ok(None);
    }
    match cl_report::check(r, &golden_dir, a.quick) {
        Ok(path) => {
            say!(
                "check: report.json matches {} (timing fields aside)",
                path.display()
            );
            Ok(None)
        }
        Err(e @ BenchError::GoldenMismatch(_)) => Ok(Some(e)),
        Err(e @ BenchError::Io { .. }) => Err(anyhow::Error::new(e).context(format!(
            "no golden copy to check against; create it with `cargo xtask reproduce{} --bless`",
            if a.quick { " --quick" } else { "" }
        ))),
        Err(e) => Err(e.into()),
    }
}

fn cmd_train(a: TrainArgs) -> Result<()> {
    let started = Instant::now();
    let mut cfg = load_config(a.config.as_deref())?;
    if let Some(p) = a.learner {
        apply_preset(&mut cfg, p, a.config.is_some());
    }
    let f = a.protocol;
    override_protocol(&mut cfg.protocol, f.runs, f.iterations, f.seed);
    cfg.validate()
        .map_err(|e| flag_context(e, f.runs, f.iterations))
        .with_context(|| config_source(a.config.as_deref()))?;
    check_name(&a.name)?;
    let task = Task::new(cfg.task.clone())?;
    let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
    let pid_eval = pid_baseline::evaluate(&task, pid.gains)?;
    let invocation = Invocation::new(
        "train",
        vec![a.name.clone()],
        cfg.protocol.runs,
        serde_json::json!({"config": cfg, "name": a.name}),
    );
    let (options, out_dir) = a.checkpoints.prepare(true, &a.out, &invocation)?;
    let runs_dir = out_dir.runs().to_path_buf();
    eprintln!(
        "finished runs and checkpoints go to {}; if this is interrupted, continue with: {}",
        runs_dir.display(),
        resume_command()
    );
    let mut progress = Progress::new(Some(runs_dir), None);
    progress.set_pid_mse(pid_eval.mse);
    let outcome = run_protocol(
        &task,
        &a.name,
        &cfg.learner,
        &cfg.protocol,
        options,
        &progress,
    );
    if !outcome.stopped.is_empty() {
        say!(
            "{} run(s) stopped at --stop-after with their checkpoints saved; continue with: {}",
            outcome.stopped.len(),
            resume_command()
        );
        return Ok(());
    }
    let report = LearnerReport::summarize(
        &a.name,
        cfg.learner.clone(),
        outcome.runs.iter().map(|r| r.summary.clone()).collect(),
        outcome.failed.clone(),
        pid_eval.mse,
        cfg.protocol.acceptable_factor,
    );
    let out = serde_json::json!({
        "format": "cl-bench/train",
        "version": 1,
        "config": cfg,
        "situations_total": task.situations_total(),
        "pid": pid.report(&pid_eval),
        "result": report,
        "wall_seconds": started.elapsed().as_secs_f64(),
    });
    write_json(&a.out.join("train.json"), &out)?;
    say!("PID MSE {:.3e} rad²", pid_eval.mse);
    if outcome.runs.is_empty() {
        bail!(
            "no run finished: all {} run(s) failed (see {}/runs/*.failed.json); train.json lists them",
            report.failed.len(),
            a.out.display()
        );
    }
    say!(
        "{}: mean MSE {:.3e} rad² ({:.2} × PID), best {:.3e} ({:.2} ×), {:.0} rules",
        a.name,
        report.mse_mean,
        report.ratio_mean,
        report.mse_best,
        report.ratio_best,
        report.rules_mean
    );
    say!("outputs in {} (train.json, runs/)", a.out.display());
    say!("took {:.1} s", started.elapsed().as_secs_f64());
    if !report.failed.is_empty() {
        bail!("{} run(s) failed", report.failed.len());
    }
    Ok(())
}

fn cmd_eval(a: EvalArgs) -> Result<()> {
    let cfg = load_config(a.config.as_deref())?;
    let task = Task::new(cfg.task)?;
    let text = read_text(&a.rules)?;
    let learner = Learner::from_json(&text)
        .map_err(|e| BenchError::format(&a.rules, "not a rule file of this build", e))?;
    if learner.problem() != task.problem() {
        bail!(
            "{}: the rule set was learned on another problem (detectors or actions differ from the configuration's)",
            a.rules.display()
        );
    }
    let ev = evaluate_learner(&task, &learner)?;
    let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
    let pid_eval = pid_baseline::evaluate(&task, pid.gains)?;
    say!(
        "MSE {:.3e} rad² on the evaluation reference ({:.2} × the PID's {:.3e}), max |e| {:.3} rad, {} rules",
        ev.mse,
        ev.mse / pid_eval.mse,
        pid_eval.mse,
        ev.max_abs_error,
        learner.rules_total()
    );
    if let Some(p) = a.trace {
        write_json(&p, &ev)?;
        say!("trace in {}", p.display());
    }
    Ok(())
}

fn cmd_tune_pid(a: ConfigArg) -> Result<()> {
    let cfg = load_config(a.config.as_deref())?;
    let task = Task::new(cfg.task)?;
    let t = PidTuningConfig::default();
    let b = pid_baseline::tune(&task, &t)?;
    let ev = pid_baseline::evaluate(&task, b.gains)?;
    let u = &b.ultimate;
    say!(
        "ultimate-gain experiment: P loop at {} s, ±{} V, set-point {} rad from rest at {} rad",
        task.config().control_period,
        task.config().voltage_limit,
        t.setpoint,
        t.start_angle
    );
    say!("K_u = {:.3} ± {:.3} V/rad", u.ku, u.ku_uncertainty);
    say!(
        "T_u = {:.4} ± {:.4} s ({} half-cycles, {} experiments)",
        u.tu,
        u.tu_uncertainty,
        u.half_cycles,
        u.experiments
    );
    say!(
        "Ziegler–Nichols classic PID: K_p = {:.3} V/rad, T_i = {:.4} s, T_d = {:.4} s",
        b.gains.kp,
        b.gains.ti,
        b.gains.td
    );
    say!(
        "MSE on the evaluation reference: {:.4e} rad² (max |e| {:.3} rad)",
        ev.mse,
        ev.max_abs_error
    );
    Ok(())
}

fn cmd_bench(a: BenchArgs) -> Result<()> {
    let config = if a.quick {
        PerfConfig::quick()
    } else {
        PerfConfig::full()
    };
    let started = Instant::now();
    let table = measure(&config)?;
    say!("{table}");
    say!(
        "took {:.1} s; figures and method: docs/performance.md",
        started.elapsed().as_secs_f64()
    );
    if !table.all_pass() {
        say!("some targets are not met on this machine (rows marked **no**)");
    }
    Ok(())
}
