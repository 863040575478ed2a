//! The check that one build serves the tests and the commands: `cargo xtask reproduce`, `compare`, `bench`, `pareto`
//! and `suite` build their binary with the features `cargo test --workspace --release` resolves, so that they
//! compile nothing after the README's test command (`docs/performance.md`, "Build and test time").

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use anyhow::Result;

use crate::tidy::Violation;

/// The features of one `cargo tree --workspace` of `root` (with `-e edges`, and `--features features` if given):
/// for each package (name, version, source), the feature sets it is built with (one for the target, one for the
/// host where they differ).
fn resolved_features(
    root: &Path,
    edges: &str,
    features: Option<&str>,
) -> Result<BTreeMap<String, BTreeSet<String>>> {
    let mut args = vec!["tree", "--workspace", "--edges", edges, "--prefix", "none"];
    args.extend(["--format", "{p}|{f}"]);
    if let Some(f) = features {
        args.extend(["--features", f]);
    }
    let text = crate::cargo_output(root, &args)?;
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in text.lines() {
        let line = line.trim_end().trim_end_matches(" (*)");
        if let Some((package, features)) = line.rsplit_once('|') {
            out.entry(package.to_owned())
                .or_default()
                .insert(features.to_owned());
        }
    }
    Ok(out)
}

/// The crates that `cargo test --workspace` builds with other features than the release build of `cargo xtask`
/// ([`crate::release_build_args`], with [`crate::TEST_FEATURES`]) does: each one means that build cannot reuse the
/// tests' build, nor anything above that crate.
///
/// # Errors
///
/// When `cargo tree` fails.
pub fn feature_drift(root: &Path) -> Result<Vec<Violation>> {
    let tests = resolved_features(root, "normal,build,dev", None)?;
    let build = resolved_features(root, "normal,build", Some(crate::TEST_FEATURES))?;
    let mut v = Vec::new();
    for (package, features) in &build {
        if package.starts_with("xtask ") {
            continue;
        }
        match tests.get(package) {
            Some(t) if t == features => {}
            t => v.push(Violation {
                manifest: "xtask/Cargo.toml".to_owned(),
                message: format!(
                    "`cargo test --workspace` builds {package} with the features {t:?}, the release build of \
                     `cargo xtask` with {features:?}: its `test-features` must turn on the same"
                ),
            }),
        }
    }
    Ok(v)
}
