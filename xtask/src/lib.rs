//! The commands of `cargo xtask`, and the repository checks they share with the test suite.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

pub mod features;
pub mod package;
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
    /// Package every publishable crate and run the publishing dry run on them, in dependency order.
    Package,
    /// Draw the rule-economy Pareto figure from its committed data, or collect the data from sweeps first
    /// (`cl-bench pareto`).
    Pareto,
    /// Run the benchmark suite: every method on every registered task (`cl-suite`).
    Suite,
}

/// The committed data of the Pareto figure.
pub const PARETO_DATA: &str = "docs/results/pareto/pareto.json";
/// The Pareto figure, without its extension.
pub const PARETO_FIGURE: &str = "docs/results/pareto/pareto";

impl Command {
    /// Every command with its one-line description, in the order `cargo xtask` lists them.
    pub const ALL: [(Command, &'static str, &'static str); 7] = [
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
            "package every publishable crate and run `cargo publish --workspace --dry-run` (options: --allow-dirty --no-verify)",
        ),
        (
            Command::Pareto,
            "pareto",
            "draw docs/results/pareto/pareto.svg from its committed data (options: --sweep DIR, repeatable, collects the data from sweep outputs first)",
        ),
        (
            Command::Suite,
            "suite",
            "run the benchmark suite on every registered task and report it across tasks (options: --quick --tune --task NAME --shard I/N --out DIR --merge DIR --check --bless); `suite train|eval|compare --task T` on one task",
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
            _ if wants_help(args) => self.help(root),
            Command::Reproduce => cl_bench_as(root, "reproduce", &quick_out(args)),
            Command::Compare => cl_bench_as(root, "compare", args),
            Command::Bench => cl_bench_as(root, "bench", args),
            Command::Tidy => {
                let mut violations = tidy::check(root)?;
                violations.extend(features::feature_drift(root)?);
                if violations.is_empty() {
                    println!(
                        "tidy: dependency direction and manifests are as docs/architecture.md says; \
                         the release build of `cargo xtask` resolves features as `cargo test --workspace` does"
                    );
                    Ok(())
                } else {
                    for v in &violations {
                        eprintln!("tidy: {v}");
                    }
                    bail!("{} architecture violation(s)", violations.len())
                }
            }
            Command::Package => package::run(root, args),
            Command::Pareto => cl_bench(
                root,
                &["pareto", "--data", PARETO_DATA, "--figure", PARETO_FIGURE],
                args,
            ),
            Command::Suite => run_binary(root, "cl-suite", &[], args, None),
        }
    }
}

/// Whether `args` ask for the usage (`-h` or `--help` before any `--`).
fn wants_help(args: &[String]) -> bool {
    args.iter()
        .take_while(|a| *a != "--")
        .any(|a| a == "-h" || a == "--help")
}

/// The default output directory of `cargo xtask reproduce --quick`, apart from the full reproduction's
/// `target/reproduce`, so that a quick run never replaces a full one's outputs.
pub const QUICK_OUT: &str = "target/reproduce-quick";

/// `args` with `--out target/reproduce-quick` added when they ask for `--quick` without an `--out`.
pub fn quick_out(args: &[String]) -> Vec<String> {
    let mut out = args.to_vec();
    let quick = args.iter().any(|a| a == "--quick");
    let has_out = args.iter().any(|a| a == "--out" || a.starts_with("--out="));
    if quick && !has_out {
        out.extend(["--out".to_owned(), QUICK_OUT.to_owned()]);
    }
    out
}

impl Command {
    /// The command's name and description.
    fn describe(self) -> (&'static str, &'static str) {
        Self::ALL
            .iter()
            .find(|(c, _, _)| *c == self)
            .map(|(_, n, d)| (*n, *d))
            .unwrap_or(("?", ""))
    }

    /// Prints the command's own usage; for a command of `cl-bench`, followed by its options.
    fn help(self, root: &Path) -> Result<()> {
        let (name, description) = self.describe();
        match self {
            Command::Package => print!("{}", package::USAGE),
            Command::Tidy => println!(
                "usage: cargo xtask tidy

{description}"
            ),
            Command::Suite => {
                println!("usage: cargo xtask suite [options]\n\n{description}\n");
                let text = binary_output(root, "cl-suite", &["--help"]).unwrap_or_default();
                print!("{text}");
            }
            Command::Reproduce | Command::Compare | Command::Bench | Command::Pareto => {
                println!(
                    "usage: cargo xtask {name} [options]

{description}"
                );
                if self == Command::Reproduce {
                    println!(
                        "Outputs go to target/reproduce, with --quick to {QUICK_OUT}, unless --out says otherwise."
                    );
                }
                println!(
                    "
The options are those of `cl-bench {name}` (building it first if needed):
"
                );
                let text = binary_output(root, "cl-bench", &[name, "--help"])?;
                print!(
                    "{}",
                    text.replace(&format!("cl-bench {name}"), &format!("cargo xtask {name}"))
                );
            }
        }
        Ok(())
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

/// `cl-bench <command…> <extra…>` from `root`, built first ([`release_binary`]); cargo shows its progress while it
/// builds.
fn cl_bench(root: &Path, command: &[&str], extra: &[String]) -> Result<()> {
    run_binary(root, "cl-bench", command, extra, None)
}

/// The environment variable that tells `cl-bench` the command that ran it, so that the hints it prints
/// (`continue with: cargo xtask reproduce --resume`) name a command that works.
pub const INVOKED_AS: &str = "CL_BENCH_INVOKED_AS";

/// `cargo xtask <command> <extra…>` as `cl-bench <command> <extra…>`, with [`INVOKED_AS`] set to `cargo xtask <command>`.
fn cl_bench_as(root: &Path, command: &str, extra: &[String]) -> Result<()> {
    let invoked = format!("cargo xtask {command}");
    run_binary(
        root,
        "cl-bench",
        &[command],
        extra,
        Some((INVOKED_AS, &invoked)),
    )
}

/// The feature of this crate that turns on, in the crates the libraries build, the features that the workspace's
/// dev-dependencies turn on (xtask/Cargo.toml).
pub const TEST_FEATURES: &str = "xtask/test-features";

/// The arguments of the build of [`release_binary`]: the release profile, and the features resolved over the whole
/// workspace with [`TEST_FEATURES`], as `cargo test --workspace --release` resolves them, so that its build serves
/// here as it is and every binary shares one build of the libraries.
pub fn release_build_args(bin: &str) -> Vec<&str> {
    vec![
        "build",
        "--release",
        "--workspace",
        "--bin",
        bin,
        "--features",
        TEST_FEATURES,
        "--message-format=json-render-diagnostics",
    ]
}

/// Builds the workspace's binary `bin` in the release profile ([`release_build_args`]) and returns its path.
///
/// `cargo run -p <bin>` would resolve the features of that package alone, without the dev-dependencies: a build
/// of the libraries of its own, made again after every `cargo test --workspace --release`.
///
/// # Errors
///
/// When the build fails, or cargo names no executable for `bin`.
pub fn release_binary(root: &Path, bin: &str) -> Result<PathBuf> {
    let args = release_build_args(bin);
    let messages = cargo_output(root, &args)?;
    executable(&messages, bin)
        .with_context(|| format!("`cargo {}` named no executable `{bin}`", args.join(" ")))
}

/// The path of the executable of the binary target `bin` among cargo's JSON messages `messages` (one per line).
pub fn executable(messages: &str, bin: &str) -> Option<PathBuf> {
    messages
        .lines()
        .filter(|line| line.contains(r#""reason":"compiler-artifact""#))
        .filter_map(|line| json_string_after(line, r#""executable":"#))
        .map(PathBuf::from)
        .find(|path| path.file_stem().is_some_and(|stem| stem == bin))
}

/// The JSON string that follows `key` in `line`, unescaped; `None` if `key` is absent or not followed by a string.
fn json_string_after(line: &str, key: &str) -> Option<String> {
    let rest = line[line.find(key)? + key.len()..].strip_prefix('"')?;
    let mut out = String::new();
    let mut chars = rest.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return Some(out),
            '\\' => match chars.next()? {
                'n' => out.push('\n'),
                't' => out.push('\t'),
                'r' => out.push('\r'),
                'b' => out.push('\u{8}'),
                'f' => out.push('\u{c}'),
                'u' => {
                    let hex: String = chars.by_ref().take(4).collect();
                    out.push(char::from_u32(u32::from_str_radix(&hex, 16).ok()?)?);
                }
                other => out.push(other),
            },
            c => out.push(c),
        }
    }
    None
}

/// Runs the workspace's binary `bin` with `fixed` then `extra` as its arguments, from `root`, after building it
/// ([`release_binary`]), with `env` set if given.
fn run_binary(
    root: &Path,
    bin: &str,
    fixed: &[&str],
    extra: &[String],
    env: Option<(&str, &str)>,
) -> Result<()> {
    let path = release_binary(root, bin)?;
    let mut command = std::process::Command::new(&path);
    command.current_dir(root).args(fixed).args(extra);
    if let Some((key, value)) = env {
        command.env(key, value);
    }
    let status = command
        .status()
        .with_context(|| format!("could not start {}", path.display()))?;
    if !status.success() {
        bail!("`{bin} {}` failed ({status})", fixed.join(" "));
    }
    Ok(())
}

/// The standard output of the workspace's binary `bin` run with `args` from `root`, after building it.
fn binary_output(root: &Path, bin: &str, args: &[&str]) -> Result<String> {
    let path = release_binary(root, bin)?;
    let out = std::process::Command::new(&path)
        .current_dir(root)
        .args(args)
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("could not start {}", path.display()))?;
    if !out.status.success() {
        bail!("`{bin} {}` failed ({})", args.join(" "), out.status);
    }
    String::from_utf8(out.stdout).with_context(|| format!("the output of `{bin}` is not UTF-8"))
}

/// The standard output of `cargo <args…>` run from `root` (its standard error shown as it comes).
fn cargo_output(root: &Path, args: &[&str]) -> Result<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let out = std::process::Command::new(&cargo)
        .current_dir(root)
        .args(args)
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("could not start `{cargo}`"))?;
    if !out.status.success() {
        bail!("`cargo {}` failed ({})", args.join(" "), out.status);
    }
    String::from_utf8(out.stdout).context("cargo's output is not UTF-8")
}

fn cargo(root: &Path, fixed: &[&str], extra: &[String], env: Option<(&str, &str)>) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let mut command = std::process::Command::new(&cargo);
    command.current_dir(root).args(fixed).args(extra);
    if let Some((key, value)) = env {
        command.env(key, value);
    }
    let status = command
        .status()
        .with_context(|| format!("could not start `{cargo}`"))?;
    if !status.success() {
        bail!("`cargo {}` failed ({status})", fixed.join(" "));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(args: &[&str]) -> Vec<String> {
        args.iter().map(|a| (*a).to_owned()).collect()
    }

    #[test]
    fn a_quick_reproduction_gets_its_own_default_directory() {
        assert_eq!(
            quick_out(&strings(&["--quick"])),
            strings(&["--quick", "--out", QUICK_OUT])
        );
        assert_eq!(
            quick_out(&strings(&["--quick", "--out", "x"])),
            strings(&["--quick", "--out", "x"])
        );
        assert_eq!(
            quick_out(&strings(&["--out=y", "--quick"])),
            strings(&["--out=y", "--quick"])
        );
        assert_eq!(
            quick_out(&strings(&["--runs", "2"])),
            strings(&["--runs", "2"])
        );
    }

    #[test]
    fn help_is_asked_before_any_double_dash() {
        assert!(wants_help(&strings(&["--help"])));
        assert!(wants_help(&strings(&["--quick", "-h"])));
        assert!(!wants_help(&strings(&["--", "--help"])));
        assert!(!wants_help(&strings(&["--quick"])));
    }

    #[test]
    fn the_executable_is_found_among_cargo_messages() {
        let messages = concat!(
            r#"{"reason":"compiler-artifact","target":{"name":"cl_core"},"executable":null}"#,
            "\n",
            r#"{"reason":"compiler-artifact","target":{"name":"cl-suite"},"executable":"/t/release/cl-suite"}"#,
            "\n",
            r#"{"reason":"compiler-artifact","target":{"name":"cl-bench"},"executable":"/a \"b\"\\c/release/cl-bench"}"#,
            "\n",
            r#"{"reason":"build-finished","success":true}"#,
        );
        assert_eq!(
            executable(messages, "cl-bench"),
            Some(PathBuf::from(r#"/a "b"\c/release/cl-bench"#))
        );
        assert_eq!(
            executable(messages, "cl-suite"),
            Some(PathBuf::from("/t/release/cl-suite"))
        );
        assert_eq!(executable(messages, "xtask"), None);
        assert_eq!(
            json_string_after(r#"{"k":"\u00e9\n"}"#, r#""k":"#),
            Some("é\n".to_owned())
        );
        assert_eq!(json_string_after(r#"{"k":"open"#, r#""k":"#), None);
    }

    #[test]
    fn every_command_has_its_own_usage() {
        for (command, name, _) in Command::ALL {
            assert_eq!(command.describe().0, name);
        }
        assert!(package::USAGE.starts_with("usage: cargo xtask package"));
    }
}
