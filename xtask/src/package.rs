//! `cargo xtask package`: every publishable crate of the workspace packaged and checked as crates.io would check it,
//! in dependency order, and each `.crate` holding the licence file.

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::tidy;

/// The usage of `cargo xtask package`.
pub const USAGE: &str = "\
usage: cargo xtask package [--allow-dirty] [--no-verify]

Packages every publishable crate of the workspace (every member without `publish = false`, found from the
workspace, not from a list) and runs the publishing dry run on them in dependency order
(`cargo publish --workspace --dry-run`): each crate is packaged, its dependencies resolved against the crates
packaged before it, and, unless --no-verify, built from its .crate alone. Then each .crate's file list must
hold the licence file LICENSE. Nothing is uploaded.

options:
  --allow-dirty   package a work tree with uncommitted changes
  --no-verify     skip building each crate from its .crate
  -h, --help      this text
";

/// Runs the dry run from the workspace root `root` with the options `args`.
///
/// # Errors
/// An unknown option, a crate that does not package or verify, or a `.crate` without its licence file.
pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut passed: Vec<&str> = Vec::new();
    for a in args {
        match a.as_str() {
            "--allow-dirty" | "--no-verify" => passed.push(a),
            _ => bail!("unknown option `{a}` of `cargo xtask package`\n\n{USAGE}"),
        }
    }
    let crates = tidy::publishable_crates(root)?;
    if crates.is_empty() {
        bail!("no publishable crate found under crates/");
    }
    println!(
        "package: {} publishable crates: {}",
        crates.len(),
        crates.join(", ")
    );
    let mut publish = vec!["publish", "--workspace", "--dry-run"];
    publish.extend(passed.iter().copied());
    crate::cargo(root, &publish, &[], None)?;
    for name in &crates {
        let mut list = vec!["package", "--list", "--quiet", "-p", name];
        if passed.contains(&"--allow-dirty") {
            list.push("--allow-dirty");
        }
        let files = crate::cargo_output(root, &list)
            .with_context(|| format!("listing the files of {name}'s .crate"))?;
        if !files.lines().any(|f| f.trim() == "LICENSE") {
            bail!(
                "the .crate of {name} has no LICENSE: add crates/{name}/LICENSE (a link to the workspace's LICENSE)"
            );
        }
    }
    println!(
        "package: all {} crates package, pass the publishing dry run and carry LICENSE",
        crates.len()
    );
    Ok(())
}
