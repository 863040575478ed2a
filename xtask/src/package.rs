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
hold the licence file LICENSE. Nothing is uploaded. The dry run builds in target/publish-dry-run, emptied
first, so that each run verifies the sources as they are now.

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
    clear_unpacked_sources(&crates)?;
    // The dry run builds in a target directory of its own, emptied first: the packaged sources carry the fixed
    // modification time of a `.crate`'s entries and a registry crate's build lists no source files, so in a reused
    // directory Cargo would take an earlier run's build of an unchanged version as fresh.
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), std::path::PathBuf::from)
        .join("publish-dry-run");
    if target.exists() {
        std::fs::remove_dir_all(&target).with_context(|| {
            format!(
                "emptying the dry run's target directory {}",
                target.display()
            )
        })?;
    }
    let target = target.to_string_lossy().into_owned();
    let mut publish = vec![
        "publish",
        "--workspace",
        "--dry-run",
        "--target-dir",
        &target,
    ];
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

/// Removes Cargo's unpacked copies of the workspace's own crates taken from local registries, the dry run's
/// overlay of `target/package/tmp-registry` among them.
///
/// Cargo unpacks a local registry's `.crate` into `$CARGO_HOME/registry/src/-<hash>/<name>-<version>` once and
/// reuses that copy while it exists, so a second dry run from the same checkout would verify a crate against the
/// sources of a dependency as the first run packaged them, not as they are now (an error that names a missing
/// item, or a stale success). Those directories are caches (Cargo unpacks them again from the `.crate`); remote
/// registries' directories (named after their host) are not touched.
///
/// # Errors
/// A directory that exists and cannot be removed.
fn clear_unpacked_sources(crates: &[String]) -> Result<()> {
    let home = match std::env::var_os("CARGO_HOME") {
        Some(h) => std::path::PathBuf::from(h),
        None => match std::env::var_os("HOME") {
            Some(h) => Path::new(&h).join(".cargo"),
            None => return Ok(()),
        },
    };
    let Ok(registries) = std::fs::read_dir(home.join("registry").join("src")) else {
        return Ok(());
    };
    for registry in registries.flatten() {
        // A local registry's directory has no host name: `-<hash>`.
        if !registry.file_name().to_string_lossy().starts_with('-') {
            continue;
        }
        let Ok(unpacked) = std::fs::read_dir(registry.path()) else {
            continue;
        };
        for dir in unpacked.flatten() {
            let name = dir.file_name().to_string_lossy().into_owned();
            let ours = crates.iter().any(|c| {
                name.strip_prefix(c.as_str())
                    .and_then(|v| v.strip_prefix('-'))
                    .is_some_and(|v| v.starts_with(|ch: char| ch.is_ascii_digit()))
            });
            if ours {
                std::fs::remove_dir_all(dir.path()).with_context(|| {
                    format!(
                        "removing the stale unpacked sources {}",
                        dir.path().display()
                    )
                })?;
            }
        }
    }
    Ok(())
}
