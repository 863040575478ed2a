//! The command line: the subcommands and their flags (each flag declared once, in the group that owns it).

use super::*;

#[derive(Parser)]
#[command(
    name = "cl-bench",
    version,
    about = "Reproduce Agostini & Celaya (2005) and run your own CL experiments on the DC-motor arm."
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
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
pub(crate) struct ReproduceArgs {
    /// The reduced protocol (4 runs × 20 000 iterations), for CI and a first look.
    #[arg(long)]
    pub(crate) quick: bool,
    #[command(flatten)]
    pub(crate) protocol: ProtocolFlags,
    /// Run the protocol under K master seeds (the seed, seed + 1, …); the held-out figures pool all their runs.
    #[arg(long, default_value_t = 1)]
    pub(crate) seeds: usize,
    /// Output directory.
    #[arg(long, default_value = "target/reproduce")]
    pub(crate) out: PathBuf,
    /// Compare report.json (timing fields aside) with the committed golden copy and fail on a difference.
    #[arg(long)]
    pub(crate) check: bool,
    /// Write the outputs as the new golden copy (docs/results/quick/ or docs/results/full/).
    #[arg(long)]
    pub(crate) bless: bool,
    /// The golden directory (default: docs/results/quick or docs/results/full in the workspace).
    #[arg(long)]
    pub(crate) golden: Option<PathBuf>,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    #[command(flatten)]
    pub(crate) checkpoints: RunsArgs,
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
pub(crate) struct RunsArgs {
    /// Save each run's checkpoint every N iterations in <out>/runs/ (default 0: never; finished runs are kept either way); it does not change the results.
    #[arg(long, default_value_t = 0)]
    pub(crate) checkpoint_every: u64,
    /// Keep the runs an earlier, interrupted invocation with the same arguments finished, and continue the others from their checkpoints.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Stop every run after N iterations, saving its checkpoint (to train in slices; continue with --resume).
    #[arg(long)]
    pub(crate) stop_after: Option<u64>,
    /// Write into a non-empty output directory that cl-bench did not write (its files of the same names are replaced).
    #[arg(long)]
    pub(crate) force: bool,
}

impl RunsArgs {
    /// The run options (checked first), and the output directory claimed for `invocation` (see [`OutputDir::open`]):
    /// locked, its stale temporaries and the earlier invocation's run files removed unless resuming.
    pub(crate) fn prepare(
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
pub(crate) struct ConfigArg {
    /// A TOML configuration (see `cl-bench config`); default: the embedded one.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
}

/// `--learner`: one of the presets of [`Preset::ALL`], by its command-line name.
pub(crate) fn preset_parser() -> impl clap::builder::TypedValueParser<Value = Preset> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        Preset::ALL.map(|p| PossibleValue::new(p.flag_name()).help(p.summary())),
    )
    .try_map(|name| name.parse::<Preset>())
}

#[derive(Args)]
pub(crate) struct TrainArgs {
    /// A TOML configuration (see `cl-bench config`); default: the embedded one.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// Train a named preset: its learner, on its own task unless --config gives one (the command says which task it trains on).
    #[arg(long, value_parser = preset_parser())]
    pub(crate) learner: Option<Preset>,
    #[command(flatten)]
    pub(crate) protocol: ProtocolFlags,
    /// Output directory (train.json, runs/<name>-<k>.json and the rule sets runs/<name>-<k>.rules.json).
    #[arg(long, default_value = "target/train")]
    pub(crate) out: PathBuf,
    /// Name of the configuration in the outputs.
    #[arg(long, default_value = "train")]
    pub(crate) name: String,
    #[command(flatten)]
    pub(crate) checkpoints: RunsArgs,
}

#[derive(Args)]
pub(crate) struct EvalArgs {
    /// A rule set saved by `train` (runs/<name>-<k>.rules.json).
    pub(crate) rules: PathBuf,
    /// The TOML configuration whose task to evaluate on; default: the embedded one.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// Write the evaluation trace as JSON here.
    #[arg(long)]
    pub(crate) trace: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct ConfigCmd {
    /// Which preset (its learner and its task) to put in the printed configuration.
    #[arg(long, value_parser = preset_parser(), default_value = "recommended")]
    pub(crate) learner: Preset,
}

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// A shorter measurement (smaller rule sets, fewer batches), for a first look.
    #[arg(long)]
    pub(crate) quick: bool,
}
