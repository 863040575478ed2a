//! The output directory of `train`, `reproduce`, `sweep`, `merge` and `compare`: claimed under an exclusive lock, cleaned of this tool's own files only.
//!
//! [`OutputDir::open`] is called once every argument is valid and before any file is written. It
//!
//! 1. refuses a directory that another command wrote (the `command` of its `runs/invocation.json`), even when forced;
//!    refuses `--resume` without `runs/invocation.json` (the kept runs could not be checked), and refuses a non-empty
//!    directory that this tool did not write (no `runs/invocation.json`) unless forced;
//! 2. takes an exclusive advisory lock on `<out>/.cl-bench.lock` (the standard library's `File::try_lock`) and writes its
//!    process id there, so a second process writing the same directory fails at once, naming the holder;
//! 3. removes stale temporaries of its own atomic writes (`.<name>.tmp-<pid>…`), which only a killed process leaves;
//! 4. without `--resume`, removes the run files of the previous invocation (the configurations and run counts its
//!    `invocation.json` lists), and nothing else; with `--force` and no such record, the run files named after the
//!    configurations of this invocation;
//! 5. records this invocation in `runs/invocation.json` or, on `--resume`, checks that it is the recorded one.
//!
//! The lock is held until the [`OutputDir`] is dropped.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use bench_base::error::BenchError;
use bench_base::{read_text, write_json};

/// The lock file, in the output directory.
pub const LOCK_FILE: &str = ".cl-bench.lock";
/// The record of the invocation that made the run files, in `<out>/runs/`.
pub const INVOCATION_FILE: &str = "invocation.json";
/// The `format` field of [`INVOCATION_FILE`].
pub const INVOCATION_FORMAT: &str = "cl-bench/invocation";
/// The suffixes of the run files of run `<name>-<k>`.
const RUN_FILE_SUFFIXES: [&str; 4] = [".json", ".rules.json", ".checkpoint.json", ".failed.json"];

/// What the run files in `<out>/runs/` are made with: written to [`INVOCATION_FILE`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Invocation {
    /// Always [`INVOCATION_FORMAT`].
    pub format: String,
    /// The command that owns the directory (`train`, `reproduce`, `sweep`, `merge`, `compare`); empty in records
    /// written before it was recorded, whose command [`Invocation::owner`] infers from `made_with`.
    #[serde(default)]
    pub command: String,
    /// The names of the learner configurations, whose runs are `<name>-<k>`.
    pub names: Vec<String>,
    /// Runs per configuration.
    pub runs: usize,
    /// The task, protocol and learners: a resumed invocation must have the same.
    pub made_with: serde_json::Value,
}

impl Invocation {
    /// The record of an invocation of `command` running `runs` runs of each of `names`, made with `made_with`.
    pub fn new(
        command: &str,
        names: Vec<String>,
        runs: usize,
        made_with: serde_json::Value,
    ) -> Self {
        Self {
            format: INVOCATION_FORMAT.into(),
            command: command.into(),
            names,
            runs,
            made_with,
        }
    }

    /// The command that wrote the directory: [`Invocation::command`], or for an older record the command whose
    /// `made_with` it has.
    pub fn owner(&self) -> &str {
        if !self.command.is_empty() {
            return &self.command;
        }
        let has = |k: &str| self.made_with.get(k).is_some();
        match () {
            _ if has("sweep") => "sweep",
            _ if has("merge") => "merge",
            _ if has("compare") => "compare",
            _ if has("config") => "train",
            _ => "reproduce",
        }
    }
}

/// How to open the output directory.
#[derive(Clone, Copy, Debug, Default)]
pub struct OpenMode {
    /// Keep the run files of the earlier, same invocation (`--resume`).
    pub resume: bool,
    /// Write into a non-empty directory this tool did not write (`--force`).
    pub force: bool,
}

/// A claimed output directory: locked, cleaned and recorded.
#[derive(Debug)]
pub struct OutputDir {
    runs: PathBuf,
    _lock: DirLock,
}

/// The exclusive lock of a directory (step 2 of the module documentation), held until it is dropped: what
/// [`OutputDir`] takes, and what a grid's shard takes on its directory (`cl_sweep::grid`).
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

impl DirLock {
    /// Creates `dir` if needed and takes its lock, writing this process's id into the lock file.
    ///
    /// # Errors
    /// [`BenchError::Output`] naming the holder's process id if another process (or another lock in this one)
    /// holds it; [`BenchError::Io`] if the directory or the lock file cannot be made.
    pub fn take(dir: &Path) -> Result<Self, BenchError> {
        fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, e))?;
        lock(dir).map(|file| Self { _file: file })
    }
}

impl OutputDir {
    /// Claims `out` for `invocation` (steps 1 to 5 of the module documentation).
    ///
    /// # Errors
    /// [`BenchError::Output`] if the directory is refused or locked by another process,
    /// [`BenchError::Io`] or [`BenchError::Format`] if a file cannot be read, written or removed.
    pub fn open(out: &Path, mode: OpenMode, invocation: &Invocation) -> Result<Self, BenchError> {
        let runs = out.join("runs");
        let record = runs.join(INVOCATION_FILE);
        if mode.resume && !record.is_file() {
            return Err(BenchError::output(
                out,
                format!(
                    "--resume needs {}, which `train`, `reproduce` and `compare` write: without it the kept runs cannot be checked; run without --resume",
                    record.display()
                ),
            ));
        }
        if record.is_file() {
            check_owner(out, &record, invocation)?;
        }
        if !mode.resume && !mode.force && !record.is_file() && has_foreign_files(out)? {
            return Err(BenchError::output(
                out,
                "the directory is not empty and was not written by cl-bench (no runs/invocation.json): choose another --out, or add --force to write into it",
            ));
        }
        fs::create_dir_all(out).map_err(|e| BenchError::io(out, e))?;
        let lock = DirLock { _file: lock(out)? };
        fs::create_dir_all(&runs).map_err(|e| BenchError::io(&runs, e))?;
        remove_stale_temporaries(out)?;
        remove_stale_temporaries(&runs)?;
        let previous = read_invocation(&record);
        if mode.resume {
            check_same(&record, previous?, invocation)?;
        } else {
            let names: Vec<_> = match previous {
                Ok(p) => {
                    let runs = p.runs;
                    p.names.into_iter().map(|n| (n, Some(runs))).collect()
                }
                Err(_) => invocation.names.iter().map(|n| (n.clone(), None)).collect(),
            };
            remove_run_files(&runs, &names)?;
            write_json(&record, invocation)?;
        }
        Ok(Self { runs, _lock: lock })
    }

    /// The directory of the run files, `<out>/runs/`.
    pub fn runs(&self) -> &Path {
        &self.runs
    }
}

/// Whether `dir` holds anything but this tool's lock file and temporaries (a missing directory holds nothing).
fn has_foreign_files(dir: &Path) -> Result<bool, BenchError> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(BenchError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| BenchError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name != LOCK_FILE && !is_temporary(&name) {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Takes the exclusive lock of `out` and writes this process's id into the lock file.
fn lock(out: &Path) -> Result<File, BenchError> {
    let path = out.join(LOCK_FILE);
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| BenchError::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let holder = match holder_pid(&mut file) {
                Some(pid) => format!("pid {pid}"),
                None => "its pid not written yet".to_owned(),
            };
            return Err(BenchError::output(
                out,
                format!(
                    "another cl-bench process ({holder}) is writing into this directory ({} is locked); wait for it to finish or choose another --out",
                    path.display()
                ),
            ));
        }
        Err(TryLockError::Error(e)) => return Err(BenchError::io(&path, e)),
    }
    let written = file
        .set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| writeln!(file, "{}", std::process::id()));
    written.map_err(|e| BenchError::io(&path, e))?;
    Ok(file)
}

/// The process id the lock's holder wrote into the lock file. The holder writes it just after taking the lock, so
/// a file still empty (or holding a partial line) is read again for up to about 0.2 s before giving up.
fn holder_pid(file: &mut File) -> Option<String> {
    for _ in 0..100 {
        let mut text = String::new();
        if file.rewind().is_ok() && file.read_to_string(&mut text).is_ok() {
            let pid = text.trim_end_matches('\n');
            if text.ends_with('\n') && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) {
                return Some(pid.to_owned());
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    None
}

/// Whether `name` is a temporary of [`bench_base::write_atomic`] or of a figure (`.<name>.tmp-<pid>[.<ext>]`).
pub fn is_temporary(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    let Some((_, tail)) = rest.rsplit_once(".tmp-") else {
        return false;
    };
    let pid = tail.split_once('.').map_or(tail, |(p, _)| p);
    !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())
}

/// Removes this tool's temporaries from `dir` (a process holding the lock writes no other).
///
/// # Errors
/// [`BenchError::Io`] if one cannot be removed.
pub fn remove_stale_temporaries(dir: &Path) -> Result<(), BenchError> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_temporary(&name) && entry.file_type().is_ok_and(|t| t.is_file()) {
            let p = entry.path();
            fs::remove_file(&p).map_err(|e| BenchError::io(&p, e))?;
        }
    }
    Ok(())
}

/// Reads a recorded invocation.
fn read_invocation(path: &Path) -> Result<Invocation, BenchError> {
    let text = read_text(path)?;
    let inv: Invocation = serde_json::from_str(&text)
        .map_err(|e| BenchError::format(path, "not an invocation record of this build", e))?;
    if inv.format != INVOCATION_FORMAT {
        return Err(BenchError::invalid(
            path,
            format!("format {:?}, expected {INVOCATION_FORMAT:?}", inv.format),
        ));
    }
    Ok(inv)
}

/// Refuses a directory that another command wrote (even with `--force`: its files are not this command's to remove).
/// An unreadable record is left to the later steps, which name it.
fn check_owner(out: &Path, record: &Path, now: &Invocation) -> Result<(), BenchError> {
    let Ok(before) = read_invocation(record) else {
        return Ok(());
    };
    let (owner, command) = (before.owner(), now.owner());
    if owner == command {
        return Ok(());
    }
    Err(BenchError::output(
        out,
        format!(
            "it holds the output of `cl-bench {owner}` ({} says so), which `cl-bench {command}` does not replace: choose another --out, or remove the directory",
            record.display()
        ),
    ))
}

/// Refuses to resume runs recorded for another invocation.
fn check_same(path: &Path, mut before: Invocation, now: &Invocation) -> Result<(), BenchError> {
    // The owner is checked first ([`check_owner`]); an older record has no command.
    before.command.clone_from(&now.command);
    if &before == now {
        return Ok(());
    }
    Err(BenchError::invalid(
        path,
        "the kept runs were made with another task, protocol or learner; run without --resume, or with another --out",
    ))
}

/// Whether `file` is a run file `<name>-<k><suffix>` of `name`, with `k < runs` when the run count is known.
fn is_run_file(file: &str, name: &str, runs: Option<usize>) -> bool {
    let Some(rest) = file.strip_prefix(name).and_then(|r| r.strip_prefix('-')) else {
        return false;
    };
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    let (k, suffix) = rest.split_at(digits);
    let in_range = k.parse::<usize>().is_ok_and(|k| runs.is_none_or(|n| k < n));
    in_range && RUN_FILE_SUFFIXES.contains(&suffix)
}

/// Removes the run files of `names` (each with its run count, if known) from `dir`.
fn remove_run_files(dir: &Path, names: &[(String, Option<usize>)]) -> Result<(), BenchError> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let ours = names.iter().any(|(n, runs)| is_run_file(&file, n, *runs));
        if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
            let p = entry.path();
            fs::remove_file(&p).map_err(|e| BenchError::io(&p, e))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// A holder that has taken the lock but not yet written its id (the window between the two) is still named:
    /// the refused process waits for the id instead of printing none.
    #[test]
    fn the_lock_holder_is_named_even_while_it_writes_its_id() {
        use std::io::Write;
        let dir_guard = tempfile::Builder::new()
            .prefix("cl-outdir-holder-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(super::LOCK_FILE);
        let mut held = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .unwrap();
        held.try_lock().unwrap();
        let writer = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(30));
            writeln!(held, "4242").unwrap();
            held
        });
        let err = super::lock(&dir).expect_err("the directory is locked");
        let _held = writer.join().unwrap();
        let text = err.to_string();
        assert!(text.contains("pid 4242"), "{text}");
    }

    use super::*;

    /// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
    fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
        let (guard, dir) = test_support::scratch("outdir", name);
        (guard, dir.join(name))
    }

    #[test]
    fn a_directory_of_another_command_is_refused_naming_it() {
        let (_dir_guard, dir) = scratch("owner");
        let train = Invocation::new(
            "train",
            vec!["t".into()],
            1,
            serde_json::json!({"config": 1}),
        );
        drop(OutputDir::open(&dir, OpenMode::default(), &train).unwrap());
        fs::write(dir.join("runs/t-0.json"), "{}").unwrap();
        for command in ["merge", "sweep", "compare", "reproduce"] {
            let other = Invocation::new(command, Vec::new(), 0, serde_json::json!({}));
            for force in [false, true] {
                let mode = OpenMode {
                    resume: false,
                    force,
                };
                let e = OutputDir::open(&dir, mode, &other).unwrap_err().to_string();
                assert!(e.contains("`cl-bench train`"), "{command}: {e}");
                assert!(
                    dir.join("runs/t-0.json").is_file(),
                    "{command} removed a run"
                );
            }
        }
        // The same command, and an older record without the command, are its owner's.
        drop(OutputDir::open(&dir, OpenMode::default(), &train).unwrap());
        let mut old = train.clone();
        old.command.clear();
        write_json(&dir.join("runs").join(INVOCATION_FILE), &old).unwrap();
        assert_eq!(
            read_invocation(&dir.join("runs").join(INVOCATION_FILE))
                .unwrap()
                .owner(),
            "train"
        );
        let merge = Invocation::new("merge", Vec::new(), 0, serde_json::json!({}));
        assert!(OutputDir::open(&dir, OpenMode::default(), &merge).is_err());
    }

    #[test]
    fn temporaries_and_run_files_are_recognised() {
        assert!(is_temporary(".report.json.tmp-123"));
        assert!(is_temporary(".figure2.tmp-77.png"));
        assert!(!is_temporary("report.json"));
        assert!(!is_temporary(".hidden"));
        assert!(!is_temporary(".x.tmp-"));
        assert!(is_run_file("cl-3.json", "cl", Some(4)));
        assert!(is_run_file("cl-3.rules.json", "cl", None));
        assert!(!is_run_file("cl-4.json", "cl", Some(4)));
        assert!(!is_run_file("cl_paper-0.json", "cl", None));
        assert!(!is_run_file("cl-0.notes.json", "cl", None));
        assert!(!is_run_file("cl-.json", "cl", None));
        assert!(!is_run_file("mine.json", "cl", None));
    }
}
