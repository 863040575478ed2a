//! The subcommands of `cl-suite` on one task (a module of the binary): `train`, `eval` and `compare`, what `cl-bench
//! train`, `eval` and `compare` are on the paper's arm, on any task of the registry.
//!
//! ```text
//! cl-suite train --task T [--learner NAME | --config FILE] [--name NAME] [--quick] [--iterations N] [--runs N]
//!                [--seed S] [--evaluations K] [--out DIR] [--checkpoint-every N] [--resume] [--stop-after N] [--force]
//! cl-suite eval --task T RULES [--json FILE]
//! cl-suite compare --task T [--quick] [--out DIR] [--shard I/N] [--merge DIR]... [--check]
//! ```

use std::path::PathBuf;

use bench_base::BenchError;
use cl_suite::train::{LearnerChoice, TrainReport, TrainRequest, learner_from_toml, read_rules};
use cl_suite::{Plan, SuiteTask, comparison, registry};
use cl_sweep::grid::Shard;

/// The subcommands' names.
pub const SUBCOMMANDS: [&str; 3] = ["train", "eval", "compare"];

/// The subcommands' usage.
pub const USAGE: &str = "usage: cl-suite train --task T [--learner NAME | --config FILE] [--name NAME] [--quick] [--iterations N] [--runs N] [--seed S] [--evaluations K] [--out DIR] [--checkpoint-every N] [--resume] [--stop-after N] [--force]
       cl-suite eval --task T RULES [--json FILE]
       cl-suite compare --task T [--quick] [--out DIR] [--shard I/N] [--merge DIR]... [--check]";

/// The subcommands' help.
pub const HELP: &str = "train: one learner on one task through the harness's protocol; runs/<name>-<k>.json, the rule file runs/<name>-<k>.rules.json (CL) and train.json in --out
  --task T             the task (the list closes `cl-suite --help`)
  --learner NAME       one of the task's learners: cl-recommended, cl-tuned, q-tuned (where its table fits), sarsa-tuned (default cl-tuned)
  --config FILE        a CL configuration of one's own: a TOML file with a [learner] table (as `cl-bench config` prints it)
  --name NAME          the runs' name (default: the learner's, or `custom` with --config)
  --quick              the task's quick budget (the quick suite's) instead of its full one
  --iterations N       training periods per run (default: the task's budget)
  --runs N             independent runs under the master seed (default 1: run 0 is the suite's cell of that seed)
  --seed S             the master seed (default 2028, the suite's first)
  --evaluations K      evaluations on the task's fixed case per run (default 4)
  --out DIR            the output directory (default target/suite-train/<task>-<name>)
  --checkpoint-every N save each run's checkpoint every N periods (default 0: never)
  --resume             keep the runs an interrupted invocation with the same arguments finished, continue the others
  --stop-after N       stop every run after N periods, its checkpoint saved (continue with --resume)
  --force              write into a non-empty directory cl-suite did not write
eval: a rule file's greedy policy on the task's test and tuning cases, beside the task's baseline and reference
  --json FILE          also write the scores as JSON
compare: every method of the suite on one task into its own directory (cells in <out>/<task>/cells/), comparison.json and COMPARISON.md
  --quick              the quick plan (the quick suite's budgets and master seeds)
  --out DIR            the output directory (default target/suite-compare/<task>, target/suite-compare-quick/<task> with --quick)
  --shard I/N          run shard I of N of the task's grid only; no report
  --merge DIR          merge this shard directory (repeatable) into the report in --out, running nothing
  --check              run from scratch and compare with the task's section of docs/results/suite/{full,quick}/suite.json";

/// The command-line arguments after the subcommand's name, read flag by flag.
struct Flags<'a> {
    it: std::slice::Iter<'a, String>,
}

impl<'a> Flags<'a> {
    fn value(&mut self, flag: &str) -> Result<&'a str, String> {
        self.it
            .next()
            .map(String::as_str)
            .ok_or_else(|| format!("{flag} needs a value"))
    }

    fn number<N: std::str::FromStr>(&mut self, flag: &str) -> Result<N, String> {
        let v = self.value(flag)?;
        v.parse()
            .map_err(|_| format!("{flag} {v:?}: a non-negative integer"))
    }
}

/// Runs the subcommand `name` with `args`; `Err(Usage)` for a command line it refuses.
pub fn run(name: &str, args: &[String]) -> Result<(), Failure> {
    match name {
        "train" => train(args),
        "eval" => eval(args),
        "compare" => compare(args),
        other => Err(Failure::Usage(format!("unknown subcommand `{other}`"))),
    }
}

/// Why a subcommand failed: its command line (exit code 2) or its run.
pub enum Failure {
    /// A refused command line.
    Usage(String),
    /// The run's error.
    Run(BenchError),
}

impl From<BenchError> for Failure {
    fn from(e: BenchError) -> Self {
        Self::Run(e)
    }
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Self::Usage(message)
    }
}

/// The registry's task `name`, or an error listing the valid names.
fn task(name: Option<&str>) -> Result<Box<dyn SuiteTask>, Failure> {
    let all = registry();
    let known: Vec<&str> = all.iter().map(|t| t.name()).collect();
    let Some(name) = name else {
        return Err(Failure::Usage(format!(
            "--task is required: one of {}",
            known.join(", ")
        )));
    };
    let known = known.join(", ");
    all.into_iter()
        .find(|t| t.name() == name)
        .ok_or_else(|| Failure::Run(BenchError::config("task", name, format!("one of {known}"))))
}

/// Refuses a `--name` that is not a short, plain file-name part.
fn check_name(name: &str) -> Result<(), String> {
    let plain = name
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || b"_-.".contains(&b));
    if name.is_empty() || name.len() > 64 || !plain || name.starts_with('.') {
        return Err(format!(
            "--name {name:?}: 1 to 64 letters, digits, `_`, `-` or `.`, not starting with `.`"
        ));
    }
    Ok(())
}

/// The parsed flags of `train`.
#[derive(Default)]
struct TrainFlags {
    task: Option<String>,
    learner: Option<String>,
    config: Option<PathBuf>,
    name: Option<String>,
    quick: bool,
    iterations: Option<u64>,
    runs: Option<usize>,
    seed: Option<u64>,
    evaluations: Option<u64>,
    out: Option<PathBuf>,
    checkpoint_every: u64,
    resume: bool,
    stop_after: Option<u64>,
    force: bool,
}

fn parse_train(args: &[String]) -> Result<TrainFlags, String> {
    let mut f = TrainFlags::default();
    let mut flags = Flags { it: args.iter() };
    while let Some(arg) = flags.it.next() {
        match arg.as_str() {
            "--task" => f.task = Some(flags.value(arg)?.into()),
            "--learner" => f.learner = Some(flags.value(arg)?.into()),
            "--config" => f.config = Some(flags.value(arg)?.into()),
            "--name" => f.name = Some(flags.value(arg)?.into()),
            "--quick" => f.quick = true,
            "--iterations" => f.iterations = Some(flags.number(arg)?),
            "--runs" => f.runs = Some(flags.number(arg)?),
            "--seed" => f.seed = Some(flags.number(arg)?),
            "--evaluations" => f.evaluations = Some(flags.number(arg)?),
            "--out" => f.out = Some(flags.value(arg)?.into()),
            "--checkpoint-every" => f.checkpoint_every = flags.number(arg)?,
            "--resume" => f.resume = true,
            "--stop-after" => f.stop_after = Some(flags.number(arg)?),
            "--force" => f.force = true,
            other => return Err(format!("unknown argument `{other}` of train\n{USAGE}")),
        }
    }
    if f.learner.is_some() && f.config.is_some() {
        return Err("--learner and --config both name the learner: give one".into());
    }
    if f.stop_after == Some(0) {
        return Err("--stop-after must be at least 1".into());
    }
    Ok(f)
}

fn train(args: &[String]) -> Result<(), Failure> {
    let f = parse_train(args)?;
    let task = task(f.task.as_deref())?;
    let learner = match &f.config {
        Some(path) => {
            let (config, ignored) = learner_from_toml(&bench_base::read_text(path)?, path)
                .map_err(|e| {
                    BenchError::invalid(
                        path,
                        format!(
                            "not a learner configuration: {}",
                            bench_base::error::chain(&e)
                        ),
                    )
                })?;
            if !ignored.is_empty() {
                eprintln!(
                    "{}: its [{}] not used: the task is --task's, the protocol the flags'",
                    path.display(),
                    ignored.join("], [")
                );
            }
            LearnerChoice::Config(Box::new(config))
        }
        None => LearnerChoice::Named(f.learner.clone().unwrap_or_else(|| "cl-tuned".into())),
    };
    let name = f.name.clone().unwrap_or_else(|| match &learner {
        LearnerChoice::Named(n) => n.clone(),
        LearnerChoice::Config(_) => "custom".into(),
    });
    check_name(&name)?;
    let budget = task.budget();
    let request = TrainRequest {
        learner,
        out: f.out.clone().unwrap_or_else(|| {
            PathBuf::from("target/suite-train").join(format!("{}-{name}", task.name()))
        }),
        name,
        runs: f.runs.unwrap_or(1),
        iterations: f
            .iterations
            .unwrap_or(if f.quick { budget.quick } else { budget.full }),
        evaluations: f.evaluations.unwrap_or(4),
        seed: f.seed.unwrap_or(Plan::new(false).seeds[0]),
        checkpoint_every: f.checkpoint_every,
        resume: f.resume,
        stop_after: f.stop_after,
        force: f.force,
    };
    let report = task.train(&request)?;
    print_train(&request, &report);
    if !report.failed.is_empty() {
        return Err(Failure::Run(BenchError::invalid(
            request.out.join("runs"),
            format!(
                "{} run(s) failed (their *.failed.json name the iteration and the state)",
                report.failed.len()
            ),
        )));
    }
    Ok(())
}

/// The summary of a training on the standard output.
fn print_train(request: &TrainRequest, report: &TrainReport) {
    if !report.stopped.is_empty() {
        out!(
            "{} run(s) stopped at --stop-after with their checkpoints saved in {}; continue with: {}",
            report.stopped.len(),
            request.out.join("runs").display(),
            resume_command()
        );
        return;
    }
    out!(
        "{}: {} (the simple baseline, normalised 0) test cost {}, {} (the model-based reference, normalised 1) {}",
        report.task,
        report.simple.name,
        cl_suite::markdown::cost(report.simple.mean_test),
        report.reference.name,
        cl_suite::markdown::cost(report.reference.mean_test),
    );
    for r in &report.runs {
        out!(
            "{}-{}: test cost {} (normalised {:.3}), tuning cost {}{}",
            report.name,
            r.run,
            cl_suite::markdown::cost(r.mean_test),
            r.normalised,
            cl_suite::markdown::cost(r.mean_tuning),
            r.rules.as_ref().map_or(String::new(), |p| format!(
                ", rules in {}",
                request.out.join(p).display()
            ))
        );
    }
    out!("wrote {}", request.out.join("train.json").display());
}

/// This invocation's command line with `--resume` added and any `--stop-after` removed: how to continue it.
fn resume_command() -> String {
    let mut out = vec!["cl-suite".to_string()];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--stop-after" {
            args.next();
        } else {
            out.push(a);
        }
    }
    if !out.iter().any(|a| a == "--resume") {
        out.push("--resume".into());
    }
    out.join(" ")
}

fn eval(args: &[String]) -> Result<(), Failure> {
    let (mut name, mut rules, mut json) = (None, None, None);
    let mut flags = Flags { it: args.iter() };
    while let Some(arg) = flags.it.next() {
        match arg.as_str() {
            "--task" => name = Some(flags.value(arg)?),
            "--json" => json = Some(PathBuf::from(flags.value(arg)?)),
            a if !a.starts_with("--") && rules.is_none() => rules = Some(PathBuf::from(a)),
            other => {
                return Err(Failure::Usage(format!(
                    "unknown argument `{other}` of eval\n{USAGE}"
                )));
            }
        }
    }
    let Some(rules) = rules else {
        return Err(Failure::Usage(format!("eval needs a rule file\n{USAGE}")));
    };
    let task = task(name)?;
    let learner = read_rules(&rules)?;
    if task.problem()? != *learner.problem() {
        let own: Vec<&str> = registry()
            .into_iter()
            .filter(|t| t.problem().is_ok_and(|p| p == *learner.problem()))
            .map(|t| t.name())
            .collect();
        let learned_on = if own.is_empty() {
            "no task of the suite".to_string()
        } else {
            own.join(", ")
        };
        return Err(Failure::Run(BenchError::invalid(
            &rules,
            format!(
                "rules learned on {learned_on}, not on {}: their detectors or actions differ",
                task.name()
            ),
        )));
    }
    let report = task.eval(learner, &rules)?;
    out!(
        "{} on {}: {} rules, test cost {} (normalised {:.3}: {} {} = 0, {} {} = 1), tuning cost {}",
        rules.display(),
        report.task,
        report.rules,
        cl_suite::markdown::cost(report.mean_test),
        report.normalised,
        report.simple.name,
        cl_suite::markdown::cost(report.simple.mean_test),
        report.reference.name,
        cl_suite::markdown::cost(report.reference.mean_test),
        cl_suite::markdown::cost(report.mean_tuning),
    );
    if let Some(path) = json {
        bench_base::write_json(&path, &report)?;
        out!("wrote {}", path.display());
    }
    Ok(())
}

fn compare(args: &[String]) -> Result<(), Failure> {
    let (mut name, mut quick, mut out, mut shard, mut merge, mut check) =
        (None, false, None, None, Vec::new(), false);
    let mut flags = Flags { it: args.iter() };
    while let Some(arg) = flags.it.next() {
        match arg.as_str() {
            "--task" => name = Some(flags.value(arg)?),
            "--quick" => quick = true,
            "--out" => out = Some(PathBuf::from(flags.value(arg)?)),
            "--shard" => shard = Some(Shard::parse(flags.value(arg)?).map_err(|e| e.to_string())?),
            "--merge" => merge.push(PathBuf::from(flags.value(arg)?)),
            "--check" => check = true,
            other => {
                return Err(Failure::Usage(format!(
                    "unknown argument `{other}` of compare\n{USAGE}"
                )));
            }
        }
    }
    if shard.is_some() && (check || !merge.is_empty()) {
        return Err(Failure::Usage(
            "--shard runs cells only: merge the shards with --merge, then --check".into(),
        ));
    }
    let task = task(name)?;
    let plan = Plan::new(quick);
    let kind = if quick { "quick" } else { "full" };
    let out = out.unwrap_or_else(|| {
        PathBuf::from(if quick {
            "target/suite-compare-quick"
        } else {
            "target/suite-compare"
        })
        .join(task.name())
    });
    let report = if merge.is_empty() {
        let cells = out.join(task.name());
        if check && cells.exists() {
            // A checked comparison is computed afresh, never from cells an older build left.
            std::fs::remove_dir_all(&cells).map_err(|e| BenchError::io(&cells, e))?;
        }
        let shard = shard.unwrap_or(Shard::ALL);
        match comparison::run(task.as_ref(), &plan, shard, &out)? {
            Some(report) => report,
            None => {
                out!(
                    "shard {}/{} of {}'s grid in {}: merge the shards with `--merge DIR` for each",
                    shard.index,
                    shard.count,
                    task.name(),
                    out.display()
                );
                return Ok(());
            }
        }
    } else {
        comparison::merge(task.as_ref(), &plan, &merge)?
    };
    for f in comparison::write(&out, &report)? {
        out!("wrote {}", f.display());
    }
    if check {
        let golden = PathBuf::from("docs/results/suite")
            .join(kind)
            .join("suite.json");
        comparison::check(&report, &golden)?;
        out!(
            "{}'s {kind} comparison matches its section of {}",
            task.name(),
            golden.display()
        );
    }
    Ok(())
}
