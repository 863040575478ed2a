//! The `cl-bench` command: the paper's reproduction and the tools for one's own experiments.

mod cli;
mod compare_cmd;
mod perf;
mod perf_table;
mod progress;
mod reproduce_cmd;
mod stdout;
mod sweep_cmd;
mod train_cmd;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use crate::stdout::{say, say_raw};

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use arm_task::config::BenchConfig;
use arm_task::limits::{
    MAX_MASTER_SEEDS, MAX_NAME_LEN, MAX_THREADS, THREADS_PER_CORE, count_in, max_threads,
};
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::preset::Preset;
use arm_task::task::Task;
use arm_task::training::evaluate_learner;
use bench_base::ProtocolConfig;
use bench_base::error::BenchError;
use bench_base::{read_text, write_json};
use cl_core::Learner;
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_experiment::protocol::{CheckpointInterval, RunOptions, run_protocol};
use cl_experiment::report::{LearnerReport, Report};
use cl_experiment::reproduce::{ReproduceSpec, reproduce_with};
use cl_report::write_outputs;
use perf::{PerfConfig, measure};
use progress::Progress;

use cli::*;
use reproduce_cmd::cmd_reproduce;
use train_cmd::{cmd_bench, cmd_eval, cmd_train, cmd_tune_pid};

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
pub(crate) fn ignore_file_size_signal() {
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

pub(crate) fn run(cli: Cli) -> Result<()> {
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
pub(crate) fn apply_preset(cfg: &mut BenchConfig, p: Preset, from_file: bool) {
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
pub(crate) fn config_source(path: Option<&Path>) -> String {
    path.map_or("in the embedded configuration".into(), |p| {
        format!("in {}", p.display())
    })
}

pub(crate) fn load_config(path: Option<&Path>) -> Result<BenchConfig> {
    match path {
        None => Ok(BenchConfig::paper()),
        Some(p) => {
            let text = read_text(p)?;
            BenchConfig::from_toml(&text).with_context(|| format!("in {}", p.display()))
        }
    }
}

/// The workspace root: the directory two levels above this crate's manifest when it exists, else the current directory.
pub(crate) fn workspace_root() -> PathBuf {
    let compiled = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if compiled.join("docs").is_dir() {
        compiled.canonicalize().unwrap_or(compiled)
    } else {
        PathBuf::from(".")
    }
}

/// The environment variable that sets the worker count of `rayon`'s pools when `--threads` is not given.
pub(crate) const THREADS_ENV: &str = "RAYON_NUM_THREADS";

/// Refuses a [`THREADS_ENV`] outside the bounds of `--threads` (1..=[`max_threads`]), before any command touches a file;
/// an empty value is unset.
pub(crate) fn check_thread_env(value: Option<&std::ffi::OsStr>) -> Result<()> {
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
pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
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
pub(crate) fn validate_protocol(
    protocol: &ProtocolConfig,
    runs: Option<usize>,
    iterations: Option<u64>,
) -> Result<()> {
    protocol
        .validate()
        .map_err(|e| flag_context(e, runs, iterations))
}

/// Adds the flag to an error about a field that `--runs` or `--iterations` set.
pub(crate) fn flag_context(
    e: BenchError,
    runs: Option<usize>,
    iterations: Option<u64>,
) -> anyhow::Error {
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
pub(crate) fn check_name(name: &str) -> Result<()> {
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
pub(crate) const INVOKED_AS: &str = "CL_BENCH_INVOKED_AS";

/// The command line of this invocation with `--resume` added and any `--stop-after` removed: how to continue it.
/// It starts with `cl-bench <subcommand>`, or with [`INVOKED_AS`]'s value where a launcher set it.
pub(crate) fn resume_command() -> String {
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
pub(crate) fn override_protocol(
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

pub(crate) fn run_options(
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
