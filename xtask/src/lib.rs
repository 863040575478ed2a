//! The commands of `cargo xtask`, and the repository checks they share with the test suite.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

pub mod tidy;

/// A `cargo xtask` command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Regenerate the paper's tables and figures (`cl-bench reproduce`).
    Reproduce,
    /// Compare every method on the test references (`cl-bench compare`).
    Compare,
    /// Run the benchmarks that carry the project's performance targets (`cl-bench bench`).
    Bench,
    /// Check the architecture invariants: dependency direction and crate manifests.
    Tidy,
    /// Run `cargo package` on every crate that depends on no other project crate.
    Package,
    /// Draw the rule-economy Pareto figure from its committed data, or collect the data from sweeps first
    /// (`cl-bench pareto`).
    Pareto,
}

/// The committed data of the Pareto figure.
pub const PARETO_DATA: &str = "docs/results/pareto/pareto.json";
/// The Pareto figure, without its extension.
pub const PARETO_FIGURE: &str = "docs/results/pareto/pareto";

impl Command {
    /// Every command with its one-line description, in the order `cargo xtask` lists them.
    pub const ALL: [(Command, &'static str, &'static str); 6] = [
        (
            Command::Reproduce,
            "reproduce",
            "regenerate the paper's tables and figures (options: --quick --runs N --iterations N --seed S --seeds K --out DIR --check --bless)",
        ),
        (
            Command::Compare,
            "compare",
            "compare ZN PID, CL, tabular Q-learning, SARSA(λ) and the other methods on the test references (options: --quick --runs N --iterations N --seed S --external FILE --out DIR --check --bless)",
        ),
        (
            Command::Bench,
            "bench",
            "run the benchmarks behind the performance targets and print one table",
        ),
        (
            Command::Tidy,
            "tidy",
            "check the dependency direction and the crate manifests (docs/architecture.md)",
        ),
        (
            Command::Package,
            "package",
            "run `cargo package` on each leaf crate (those with no project dependency)",
        ),
        (
            Command::Pareto,
            "pareto",
            "draw docs/results/pareto/pareto.svg from its committed data (options: --sweep DIR, repeatable, collects the data from sweep outputs first)",
        ),
    ];

    /// The command called `name`, if any.
    pub fn parse(name: &str) -> Option<Command> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| *n == name)
            .map(|(c, _, _)| *c)
    }

    /// Runs the command from the workspace root `root`, with the arguments after its name.
    ///
    /// # Errors
    ///
    /// When the command it drives fails, or a check finds a violation.
    pub fn run(self, root: &Path, args: &[String]) -> Result<()> {
        match self {
            Command::Reproduce => cl_bench(root, &["reproduce"], args),
            Command::Compare => cl_bench(root, &["compare"], args),
            Command::Bench => cl_bench(root, &["bench"], args),
            Command::Tidy => {
                let violations = tidy::check(root)?;
                if violations.is_empty() {
                    println!(
                        "tidy: dependency direction and manifests are as docs/architecture.md says"
                    );
                    Ok(())
                } else {
                    for v in &violations {
                        eprintln!("tidy: {v}");
                    }
                    bail!("{} architecture violation(s)", violations.len())
                }
            }
            Command::Package => {
                let mut command = vec!["package", "--quiet"];
                for krate in tidy::PACKAGED_CRATES {
                    command.extend(["-p", krate]);
                }
                cargo(root, &command, args)
            }
            Command::Pareto => cl_bench(
                root,
                &["pareto", "--data", PARETO_DATA, "--figure", PARETO_FIGURE],
                args,
            ),
        }
    }
}

/// The text `cargo xtask` prints with no command.
pub fn usage() -> String {
    let mut s = String::from("usage: cargo xtask <command> [options]\n\ncommands:\n");
    for (_, name, help) in Command::ALL {
        s.push_str(&format!("  {name:<10} {help}\n"));
    }
    s
}

/// The workspace root: the parent of this crate's manifest directory.
pub fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// `cargo run --release --quiet -p cl-bench -- <command…> <extra…>` from `root`.
fn cl_bench(root: &Path, command: &[&str], extra: &[String]) -> Result<()> {
    let mut fixed = vec!["run", "--release", "--quiet", "-p", "cl-bench", "--"];
    fixed.extend_from_slice(command);
    cargo(root, &fixed, extra)
}

fn cargo(root: &Path, fixed: &[&str], extra: &[String]) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let status = std::process::Command::new(&cargo)
        .current_dir(root)
        .args(fixed)
        .args(extra)
        .status()
        .with_context(|| format!("could not start `{cargo}`"))?;
    if !status.success() {
        bail!("`cargo {}` failed ({status})", fixed.join(" "));
    }
    Ok(())
}
