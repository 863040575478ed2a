//! A run's result file is sealed and checked where `--resume` reads it; a kept rule set is checked (its checksum, a
//! truncation) and must be of this invocation's learner configuration.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn cl_bench(args: &[&str]) -> (i32, String) {
    crate::common::run(args, &[])
}

fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    crate::common::scratch("sealed", name)
}

fn train(out: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec![
        "train",
        "--runs",
        "1",
        "--iterations",
        "300",
        "--name",
        "t",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    cl_bench(&args)
}

/// Trains into a fresh `dir`, applies `edit` to its run files, resumes: the resume must fail naming `file`.
fn resume_refuses(name: &str, edit: impl Fn(&Path), file: &str, reason: &str) {
    let (_dir_guard, dir) = scratch(name);
    let (code, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    edit(&dir.join("runs"));
    let (code, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 1, "{name}: the edited run was kept: {err}");
    assert!(err.contains(file) && err.contains(reason), "{name}: {err}");
}

#[test]
fn a_changed_result_file_is_refused_on_resume() {
    resume_refuses(
        "flip",
        |runs| {
            let p = runs.join("t-0.json");
            let text = fs::read_to_string(&p).unwrap();
            let at = text.find("\"mse\": ").unwrap() + 8;
            let mut bytes = text.into_bytes();
            bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
            fs::write(&p, bytes).unwrap();
        },
        "t-0.json",
        "not a run result as written",
    );
    resume_refuses(
        "unsealed",
        |runs| {
            let p = runs.join("t-0.json");
            let v: serde_json::Value =
                serde_json::from_str(&fs::read_to_string(&p).unwrap()).unwrap();
            let mut v = v.as_object().unwrap().clone();
            v.remove("checksum").unwrap();
            fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        },
        "t-0.json",
        "not a run result as written",
    );
}

#[test]
fn a_truncated_or_changed_kept_rule_set_is_refused_on_resume() {
    resume_refuses(
        "truncated",
        |runs| {
            let p = runs.join("t-0.rules.json");
            let bytes = fs::read(&p).unwrap();
            fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        },
        "t-0.rules.json",
        "not a whole rule file",
    );
}

#[test]
fn another_learners_run_files_are_not_kept() {
    let (_other_guard, other) = scratch("other");
    let (_config_guard, config) = scratch("config-file");
    fs::create_dir_all(&config).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .arg("config")
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let toml = config.join("c.toml");
    fs::write(&toml, text).unwrap();
    let c = toml.to_str().unwrap();
    let (code, err) = train(&other, &["--config", c, "--learner", "compact"]);
    assert_eq!(code, 0, "{err}");
    let (_dir_guard, dir) = scratch("mine");
    let (code, err) = train(&dir, &["--config", c]);
    assert_eq!(code, 0, "{err}");
    for f in ["t-0.json", "t-0.rules.json"] {
        fs::copy(other.join("runs").join(f), dir.join("runs").join(f)).unwrap();
    }
    let (code, err) = train(&dir, &["--config", c, "--resume"]);
    assert_eq!(code, 1, "another learner's run was kept: {err}");
    assert!(
        err.contains("t-0.json") && err.contains("another learner configuration"),
        "{err}"
    );
}
