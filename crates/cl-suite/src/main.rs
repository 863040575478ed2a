//! `cl-suite`, the suite's command (`cargo xtask suite` runs it).
//!
//! ```text
//! cl-suite [--quick] [--tune] [--task NAME] [--shard I/N] [--out DIR] [--merge DIR]... [--check] [--bless]
//! ```
//!
//! - Without `--shard` it runs every cell into `--out` (default `target/suite`, `target/suite-quick` with
//!   `--quick`), keeping the cells already finished there and resuming running ones, then merges them and writes
//!   the report there.
//! - `--shard I/N` runs only shard `I` of `N` of every task's grid (a Slurm array task: `--shard` may also come from
//!   `SLURM_ARRAY_TASK_ID` / `SLURM_ARRAY_TASK_COUNT`, as for `cl-bench sweep`), and writes no report.
//! - `--merge DIR` (repeatable) merges those shard directories into the report in `--out`, running nothing.
//! - `--check` and `--bless` run from scratch (they first remove the tasks' cell directories under `--out`);
//!   `--check` compares the report with the committed one, `docs/results/suite/{full,quick}/suite.json`, and
//!   `--bless` copies the report there.
//! - `--tune` runs the tuning pass instead (`cl_suite::tune`: every learner family's grid of settings on each task's
//!   tuning cases, under the tuning master seeds; default `--out` `target/suite-tune`), shardable and merged the same
//!   way; its golden copy is `docs/results/suite/tuning/tuning.json` (full budgets only).
//! - `--task NAME` (repeatable) runs and reports only those tasks (not with `--check` or `--bless`).

/// Prints a line on the standard output, ignoring a closed pipe (`cl-suite --help | head`) instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;

use bench_base::BenchError;
use cl_suite::{Plan, SuiteTask, output, registry, tune};
use cl_sweep::grid::Shard;

/// The parsed command line.
#[derive(Default)]
struct Args {
    quick: bool,
    shard: Option<Shard>,
    out: Option<PathBuf>,
    merge: Vec<PathBuf>,
    check: bool,
    bless: bool,
    tune: bool,
    tasks: Vec<String>,
}

const USAGE: &str = "usage: cl-suite [--quick] [--tune] [--task NAME]... [--shard I/N] [--out DIR] [--merge DIR]... [--check] [--bless]";

const HELP: &str = "  --quick        the quick suite (CI): shorter runs, two master seeds
  --shard I/N    run shard I of N of every task's grid only (or from SLURM_ARRAY_TASK_ID/COUNT); no report
  --out DIR      the output directory (default target/suite, target/suite-quick with --quick)
  --merge DIR    merge this shard directory (repeatable) into the report in --out, running nothing
  --check        run from scratch and compare the report with docs/results/suite/{full,quick}/suite.json
  --bless        copy the report into docs/results/suite/{full,quick}/
  --tune         the tuning pass: each learner family's settings on the tuning cases (docs/results/suite/tuning/)
  --task NAME    only this task (repeatable; not with --check or --bless)";

fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{flag} needs a value"))
        };
        match arg.as_str() {
            "--quick" => a.quick = true,
            "--check" => a.check = true,
            "--bless" => a.bless = true,
            "--tune" => a.tune = true,
            "--task" => a.tasks.push(value("--task")?),
            "--shard" => {
                let v = value("--shard")?;
                a.shard = Some(Shard::parse(&v).map_err(|e| e.to_string())?);
            }
            "--out" => a.out = Some(PathBuf::from(value("--out")?)),
            "--merge" => a.merge.push(PathBuf::from(value("--merge")?)),
            other => return Err(format!("unknown argument `{other}`\n{USAGE}")),
        }
    }
    if a.shard.is_some() && (a.check || a.bless || !a.merge.is_empty()) {
        return Err(
            "--shard runs cells only: merge the shards with --merge, then --check or --bless"
                .into(),
        );
    }
    if !a.tasks.is_empty() && (a.check || a.bless) {
        return Err("--check and --bless cover every task: drop --task".into());
    }
    if a.tune && a.quick && (a.check || a.bless) {
        return Err("the tuning pass's golden copy is the full one's: drop --quick".into());
    }
    Ok(a)
}

/// The registry's tasks' names.
fn tasks_list() -> String {
    registry()
        .iter()
        .map(|t| t.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The registry's tasks, or those of `names` (all known).
fn tasks(names: &[String]) -> Result<Vec<Box<dyn SuiteTask>>, BenchError> {
    let all = registry();
    if names.is_empty() {
        return Ok(all);
    }
    let known: Vec<&str> = all.iter().map(|t| t.name()).collect();
    if let Some(n) = names.iter().find(|n| !known.contains(&n.as_str())) {
        return Err(BenchError::config(
            "task",
            n,
            format!("one of {}", known.join(", ")),
        ));
    }
    Ok(all
        .into_iter()
        .filter(|t| names.iter().any(|n| n == t.name()))
        .collect())
}

fn run(a: Args) -> Result<(), BenchError> {
    let plan = if a.tune {
        Plan::tuning(a.quick)
    } else {
        Plan::new(a.quick)
    };
    let tasks = tasks(&a.tasks)?;
    let kind = match (a.tune, a.quick) {
        (true, _) => "tuning",
        (false, true) => "quick",
        (false, false) => "full",
    };
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(match (a.tune, a.quick) {
            (true, true) => "target/suite-tune-quick",
            (true, false) => "target/suite-tune",
            (false, true) => "target/suite-quick",
            (false, false) => "target/suite",
        })
    });
    let shard = match a.shard {
        Some(s) => Some(s),
        None => Shard::from_slurm(|k| std::env::var(k).ok())?,
    };
    if shard.is_some_and(|s| s != Shard::ALL) && (a.check || a.bless || !a.merge.is_empty()) {
        return Err(BenchError::config(
            "shard",
            "from SLURM_ARRAY_TASK_ID",
            "no --check, --bless or --merge in a shard's run: merge the shards in a run of their own",
        ));
    }
    if a.merge.is_empty() {
        // A checked or blessed report is computed afresh, never from cells an older build left.
        if a.check || a.bless {
            for t in &tasks {
                let dir = out.join(t.name());
                if dir.exists() {
                    std::fs::remove_dir_all(&dir).map_err(|e| BenchError::io(&dir, e))?;
                }
            }
        }
        let shard_all = shard.unwrap_or(Shard::ALL);
        let files = if a.tune {
            tune::run_shard(&tasks, &plan, shard_all, &out)?
        } else {
            output::run_shard(&tasks, &plan, shard_all, &out)?
        };
        out!("{} cells in {}", files.len(), out.display());
        if shard.is_some_and(|s| s != Shard::ALL) {
            out!("a shard writes no report: merge the shards with `--merge DIR` for each");
            return Ok(());
        }
    }
    let dirs = if a.merge.is_empty() {
        vec![out.clone()]
    } else {
        a.merge.clone()
    };
    let (files, json) = if a.tune {
        let report = tune::merge(&tasks, &plan, &dirs)?;
        (tune::write(&out, &report)?, "tuning.json")
    } else {
        let report = output::merge(&tasks, &plan, &dirs)?;
        (output::write(&out, &report)?, "suite.json")
    };
    for f in &files {
        out!("wrote {}", f.display());
    }
    let golden = PathBuf::from("docs/results/suite").join(kind);
    if a.check {
        output::check_file(&out.join(json), &golden.join(json))?;
        out!("the {kind} suite matches {}", golden.display());
    }
    if a.bless {
        output::bless(&files, &golden)?;
        out!("blessed {}", golden.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(sub) = args
        .first()
        .filter(|a| cli::SUBCOMMANDS.contains(&a.as_str()))
    {
        if args[1..].iter().any(|a| a == "-h" || a == "--help") {
            out!("{}\n\n{}", cli::USAGE, cli::HELP);
            return ExitCode::SUCCESS;
        }
        return match cli::run(sub, &args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(cli::Failure::Usage(message)) => {
                eprintln!("{message}");
                ExitCode::from(2)
            }
            Err(cli::Failure::Run(e)) => report(&e),
        };
    }
    if args.iter().any(|a| a == "-h" || a == "--help") {
        out!(
            "{USAGE}\n{}\n\n{HELP}\n\n{}\n\ntasks: {}",
            cli::USAGE,
            cli::HELP,
            tasks_list()
        );
        return ExitCode::SUCCESS;
    }
    let args = match parse(&args) {
        Ok(a) => a,
        Err(message) => {
            eprintln!("{message}");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => report(&e),
    }
}

/// Prints `e` with its sources on the standard error; the failure's exit code.
fn report(e: &BenchError) -> ExitCode {
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    eprintln!("error: {message}");
    ExitCode::FAILURE
}
