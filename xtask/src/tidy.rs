//! Repository checks: the architecture invariants of `docs/architecture.md`.
//!
//! The manifests are read as text, section by section, so this crate needs no TOML parser.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use anyhow::{Context, Result};

/// Every library crate of the workspace, under `crates/`.
pub const LIBRARY_CRATES: [&str; 29] = [
    "control-traits",
    "learning-task",
    "bench-base",
    "cl-stats",
    "cl-core",
    "plant-dcmotor",
    "ctrl-pid",
    "ctrl-rhc",
    "rl-baselines",
    "arm-task",
    "cl-results",
    "cl-experiment",
    "cl-compare",
    "cl-sweep",
    "cl-report",
    "cl-bench",
    "eval-stats",
    "task-pendulum",
    "task-swingup",
    "plant-pendulum",
    "ctrl-lqr",
    "ctrl-swingup",
    "plant-cartpole",
    "plant-twolink",
    "ctrl-computed-torque",
    "task-armload",
    "task-twolink",
    "cl-suite",
    "test-support",
];

/// The tests' support code shared by the harness crates: a `[dev-dependencies]` entry only, never published, so it
/// comes from the workspace by `path` alone (publishing drops a dev-dependency without a version).
pub const TEST_SUPPORT: &str = "test-support";

/// The crates that depend on no other project crate.
pub const LEAF_CRATES: [&str; 5] = [
    "control-traits",
    "cl-stats",
    "eval-stats",
    "rl-baselines",
    "ctrl-lqr",
];

/// The project crates each member may depend on (in any dependency section).
pub fn allowed_dependencies(krate: &str) -> &'static [&'static str] {
    match krate {
        "cl-core" => &["cl-stats"],
        "plant-dcmotor" | "ctrl-pid" | "ctrl-rhc" => &["control-traits"],
        // The task interface and the one training loop: no plant, no harness.
        "learning-task" => &["control-traits", "cl-core"],
        // What a task of one's own takes from the harness (its error, seal, atomic output, generator): no plant, no
        // controller, so a user's task depends on no task of the harness.
        "bench-base" => &["learning-task", "cl-core", "eval-stats", "rl-baselines"],
        "plant-pendulum" | "plant-cartpole" | "plant-twolink" => &["control-traits"],
        // Model-based controllers: built from their plants' models.
        "ctrl-swingup" => &[
            "control-traits",
            "ctrl-lqr",
            "plant-pendulum",
            "plant-cartpole",
        ],
        "ctrl-computed-torque" => &["control-traits", "plant-twolink"],
        "arm-task" => &[
            "bench-base",
            "cl-core",
            "control-traits",
            "learning-task",
            "plant-dcmotor",
            "ctrl-pid",
            "ctrl-rhc",
            "eval-stats",
            "rl-baselines",
        ],
        // The run record and the report's types, beneath every experiment: no run is trained here.
        "cl-results" => &["bench-base", "arm-task", "cl-core", "eval-stats"],
        // The protocol, its agents and run files, the reproduction.
        "cl-experiment" => &[
            "bench-base",
            "arm-task",
            "cl-results",
            "cl-core",
            "control-traits",
            "learning-task",
            "plant-dcmotor",
            "eval-stats",
            "rl-baselines",
            TEST_SUPPORT,
        ],
        // The comparison of methods and the sweeps: each on the experiments, neither on the other.
        "cl-compare" => &[
            "bench-base",
            "arm-task",
            "cl-results",
            "cl-experiment",
            "cl-core",
            "learning-task",
            "ctrl-pid",
            "eval-stats",
            "rl-baselines",
            TEST_SUPPORT,
        ],
        "cl-sweep" => &[
            "bench-base",
            "arm-task",
            "cl-results",
            "cl-experiment",
            "cl-core",
            "learning-task",
            "eval-stats",
            TEST_SUPPORT,
        ],
        // The figures and Markdown: the only crate with `plotters` and the font.
        "cl-report" => &[
            "bench-base",
            "arm-task",
            "cl-experiment",
            "cl-compare",
            "cl-sweep",
            "eval-stats",
        ],
        // The tests' support code: the seal of the files its edits reach.
        "test-support" => &["bench-base"],
        // A user's task on top of the harness, without the arm: the experiments' crates in its tests and example only
        // (they use a baseline learner as a user's agent).
        "task-pendulum" => &[
            "bench-base",
            "learning-task",
            "control-traits",
            "cl-core",
            "cl-experiment",
            "cl-compare",
            "cl-sweep",
            "rl-baselines",
        ],
        // The swing-up tasks of the suite: a user's task's dependencies, their plants and classical controllers.
        "task-swingup" => &[
            "bench-base",
            "learning-task",
            "control-traits",
            "cl-core",
            "cl-experiment",
            "cl-compare",
            "plant-pendulum",
            "plant-cartpole",
            "ctrl-swingup",
            "rl-baselines",
        ],
        // The variable-load arm of the suite: a user's task's dependencies, the paper's arm and its task's toolkit
        // (references, observation, PID baselines), the PID tools and the receding-horizon search.
        "task-armload" => &[
            "bench-base",
            "learning-task",
            "control-traits",
            "cl-core",
            "arm-task",
            "cl-experiment",
            "cl-compare",
            "plant-dcmotor",
            "ctrl-pid",
            "ctrl-rhc",
            "rl-baselines",
        ],
        // The two-link tracking task of the suite: a user's task's dependencies, the arm task's references and error
        // tracker, the plant, its computed torque and the PID tools.
        "task-twolink" => &[
            "bench-base",
            "learning-task",
            "control-traits",
            "cl-core",
            "arm-task",
            "cl-experiment",
            "cl-compare",
            "plant-twolink",
            "ctrl-computed-torque",
            "ctrl-pid",
            "rl-baselines",
        ],
        // The benchmark suite: its tasks, the harness that trains and reports them, the statistics across tasks,
        // the learning baselines it runs on every task and the LQR of a task's reference.
        "cl-suite" => &[
            "bench-base",
            "learning-task",
            "control-traits",
            "cl-core",
            "arm-task",
            "cl-experiment",
            "cl-compare",
            "cl-sweep",
            "cl-report",
            "eval-stats",
            "rl-baselines",
            "ctrl-lqr",
            "ctrl-pid",
            "task-swingup",
            "task-pendulum",
            "task-armload",
            "task-twolink",
        ],
        // The command: the only crate with `clap`, `indicatif` and `signal-hook`.
        "cl-bench" => &[
            "bench-base",
            "arm-task",
            "cl-experiment",
            "cl-compare",
            "cl-sweep",
            "cl-report",
            "cl-core",
        ],
        // The leaves, and xtask, which drives cargo and links no project crate.
        _ => &[],
    }
}

/// Project crates a member may use in its tests and examples only (`[dev-dependencies]`): a user's task builds on
/// `bench-base` and `learning-task`, and its tests run it through the experiments.
pub const DEV_ONLY_DEPENDENCIES: [(&str, &str); 16] = [
    ("task-pendulum", "cl-experiment"),
    ("task-pendulum", "cl-compare"),
    ("task-pendulum", "cl-sweep"),
    ("task-pendulum", "rl-baselines"),
    ("task-swingup", "cl-experiment"),
    ("task-swingup", "cl-compare"),
    ("task-swingup", "rl-baselines"),
    ("task-armload", "cl-experiment"),
    ("task-armload", "cl-compare"),
    ("task-armload", "rl-baselines"),
    ("task-twolink", "cl-experiment"),
    ("task-twolink", "cl-compare"),
    ("task-twolink", "rl-baselines"),
    ("cl-experiment", TEST_SUPPORT),
    ("cl-compare", TEST_SUPPORT),
    ("cl-sweep", TEST_SUPPORT),
];

/// External crates confined to one project crate each, so the crates below them (and the Python package, which
/// depends on `arm-task`, `cl-experiment` and `cl-compare`) never compile them: the figures' and the command line's.
pub const CONFINED_DEPENDENCIES: [(&str, &str); 4] = [
    ("plotters", "cl-report"),
    ("clap", "cl-bench"),
    ("indicatif", "cl-bench"),
    ("signal-hook", "cl-bench"),
];

/// The harness crates: their source files stay within [`MAX_FILE_LINES`] lines (the code map stays readable).
pub const HARNESS_CRATES: [&str; 14] = [
    "learning-task",
    "bench-base",
    "arm-task",
    "cl-results",
    "cl-experiment",
    "cl-compare",
    "cl-sweep",
    "cl-report",
    "cl-bench",
    "task-pendulum",
    "task-swingup",
    "task-armload",
    "task-twolink",
    "cl-suite",
];

/// The most lines a source file of a harness crate may have.
pub const MAX_FILE_LINES: usize = 600;

/// The violations of the file-length limit among `files` (each a path relative to the root and its line count).
pub fn long_files(files: &[(String, usize)]) -> Vec<Violation> {
    let mut out = Vec::new();
    for (path, lines) in files {
        if *lines > MAX_FILE_LINES {
            out.push(Violation {
                manifest: path.clone(),
                message: format!(
                    "{lines} lines, above the harness crates' limit of {MAX_FILE_LINES}: split it along its seams"
                ),
            });
        }
    }
    out
}

/// Every `.rs` file under `dir`, relative to `root`, with its line count, in path order.
fn rust_files(root: &Path, dir: &Path, out: &mut Vec<(String, usize)>) -> Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.path());
    for entry in entries {
        let path = entry.path();
        if path.is_dir() {
            rust_files(root, &path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            let relative = path.strip_prefix(root).unwrap_or(&path);
            out.push((
                relative.to_string_lossy().replace('\\', "/"),
                text.lines().count(),
            ));
        }
    }
    Ok(())
}

/// One broken invariant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// The manifest, relative to the workspace root.
    pub manifest: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.manifest, self.message)
    }
}

/// A manifest split into its `[section]`s, each a map of the keys it sets (the text after `=`).
pub fn sections(text: &str) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut out: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    let mut current = String::new();
    for raw in text.lines() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            current = line
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_owned();
            out.entry(current.clone()).or_default();
        } else if let Some((key, value)) = line.split_once('=') {
            out.entry(current.clone())
                .or_default()
                .insert(key.trim().to_owned(), value.trim().to_owned());
        }
    }
    out
}

const DEPENDENCY_SECTIONS: [&str; 3] = ["dependencies", "dev-dependencies", "build-dependencies"];

/// Checks one member's manifest text; `name` is the package name, `publishable` whether it is a library crate.
pub fn check_manifest(manifest: &str, name: &str, text: &str, publishable: bool) -> Vec<Violation> {
    let mut v = Vec::new();
    let mut fail = |message: String| {
        v.push(Violation {
            manifest: manifest.to_owned(),
            message,
        })
    };
    let sections = sections(text);
    let empty = BTreeMap::new();
    let package = sections.get("package").unwrap_or(&empty);
    if package.contains_key("version.workspace") {
        fail(
            "`version` must be the crate's own (crates are versioned separately), not inherited"
                .into(),
        );
    } else if !package.get("version").is_some_and(|v| v.starts_with('"')) {
        fail("`version` is missing".into());
    }
    if sections
        .get("lints")
        .and_then(|l| l.get("workspace"))
        .map(String::as_str)
        != Some("true")
    {
        fail("`[lints] workspace = true` is missing".into());
    }
    if publishable {
        for key in [
            "description",
            "license",
            "repository",
            "documentation",
            "readme",
            "keywords",
            "categories",
            "rust-version",
        ] {
            if !package.contains_key(key) && !package.contains_key(&format!("{key}.workspace")) {
                fail(format!(
                    "`{key}` is missing (every library crate is publishable)"
                ));
            }
        }
    }
    let allowed = allowed_dependencies(name);
    for section in DEPENDENCY_SECTIONS {
        for (key, value) in sections.get(section).unwrap_or(&empty) {
            let dep = key.trim_end_matches(".workspace");
            if let Some((_, owner)) = CONFINED_DEPENDENCIES.iter().find(|(d, _)| *d == dep)
                && *owner != name
            {
                fail(format!(
                    "depends on `{dep}` in [{section}]: only {owner} may (docs/architecture.md)"
                ));
            }
            if !LIBRARY_CRATES.contains(&dep) {
                continue;
            }
            if !allowed.contains(&dep) {
                fail(format!(
                    "depends on `{dep}` in [{section}]: {name} may depend only on {allowed:?} (docs/architecture.md)"
                ));
            } else if section != "dev-dependencies" && DEV_ONLY_DEPENDENCIES.contains(&(name, dep))
            {
                fail(format!(
                    "depends on `{dep}` in [{section}]: {name} may use it in [dev-dependencies] only (docs/architecture.md)"
                ));
            }
            let from_workspace = key.ends_with(".workspace") || value.contains("workspace = true");
            if dep == TEST_SUPPORT && !from_workspace {
                fail(format!(
                    "`{dep}` must come from the workspace (a path without a version)"
                ));
            } else if !(from_workspace || value.contains("path") && value.contains("version")) {
                fail(format!(
                    "`{dep}` must come from the workspace, or carry both `path` and `version`"
                ));
            }
        }
    }
    v
}

/// Checks every member of the workspace at `root`.
///
/// # Errors
///
/// When a manifest cannot be read.
pub fn check(root: &Path) -> Result<Vec<Violation>> {
    let mut violations = Vec::new();
    let members = LIBRARY_CRATES
        .iter()
        .map(|c| (format!("crates/{c}/Cargo.toml"), *c, true))
        .chain([("xtask/Cargo.toml".to_owned(), "xtask", false)]);
    for (manifest, name, publishable) in members {
        let text = std::fs::read_to_string(root.join(&manifest))
            .with_context(|| format!("reading {manifest}"))?;
        violations.extend(check_manifest(&manifest, name, &text, publishable));
    }
    // Project crates declared at the root must carry both path and version.
    let root_text =
        std::fs::read_to_string(root.join("Cargo.toml")).context("reading Cargo.toml")?;
    for (key, value) in sections(&root_text)
        .get("workspace.dependencies")
        .into_iter()
        .flatten()
    {
        if key == TEST_SUPPORT {
            if value.contains("version") {
                violations.push(Violation {
                    manifest: "Cargo.toml".into(),
                    message: format!(
                        "workspace dependency `{key}` is never published: a path without a version"
                    ),
                });
            }
        } else if LIBRARY_CRATES.contains(&key.as_str())
            && !(value.contains("path") && value.contains("version"))
        {
            violations.push(Violation {
                manifest: "Cargo.toml".into(),
                message: format!(
                    "workspace dependency `{key}` must carry both `path` and `version`"
                ),
            });
        }
    }
    // Every publishable crate carries the workspace's licence file, so that its .crate does.
    let licence = std::fs::read(root.join("LICENSE")).context("reading LICENSE")?;
    for name in publishable_crates(root)? {
        if std::fs::read(root.join("crates").join(&name).join("LICENSE")).ok()
            != Some(licence.clone())
        {
            violations.push(Violation {
                manifest: format!("crates/{name}/LICENSE"),
                message: "missing or not the workspace's LICENSE: every .crate carries the licence file (link it: `ln -s ../../LICENSE`)".into(),
            });
        }
    }
    // The harness crates' source files stay short.
    let mut files = Vec::new();
    for krate in HARNESS_CRATES {
        let src = root.join("crates").join(krate).join("src");
        if src.is_dir() {
            rust_files(root, &src, &mut files)?;
        }
    }
    violations.extend(long_files(&files));
    // Every crate directory must be one the checks know about.
    for entry in std::fs::read_dir(root.join("crates")).context("listing crates/")? {
        let name = entry?.file_name().to_string_lossy().into_owned();
        if !LIBRARY_CRATES.contains(&name.as_str()) {
            violations.push(Violation {
                manifest: format!("crates/{name}"),
                message: "a new crate: add it, with its allowed dependencies, to xtask/src/tidy.rs and docs/architecture.md".into(),
            });
        }
    }
    Ok(violations)
}

/// The publishable crates of the workspace: every directory of `crates/` whose manifest's `[package]` does not say
/// `publish = false`, by package name, in name order (`cargo publish --workspace` orders them by dependency).
///
/// # Errors
///
/// When `crates/` or a manifest cannot be read, or a manifest has no package name.
pub fn publishable_crates(root: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root.join("crates")).context("listing crates/")? {
        let manifest = entry?.path().join("Cargo.toml");
        if !manifest.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&manifest)
            .with_context(|| format!("reading {}", manifest.display()))?;
        let sections = sections(&text);
        let package = sections.get("package");
        if package.and_then(|p| p.get("publish")).map(String::as_str) == Some("false") {
            continue;
        }
        let name = package
            .and_then(|p| p.get("name"))
            .map(|n| n.trim_matches('"').to_owned())
            .with_context(|| format!("{} has no package name", manifest.display()))?;
        out.push(name);
    }
    out.sort();
    Ok(out)
}
