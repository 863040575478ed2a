//! The hint printed when runs stop before their end names the command that continues them: `cl-bench …` when run
//! directly, the launcher's command (`cargo xtask reproduce …`) when a launcher says how it ran `cl-bench`.

use std::process::Command;

/// `cl-bench reproduce --quick` with one short run stopped early, into `dir`; its standard output.
fn stopped_reproduction(dir: &std::path::Path, invoked_as: Option<&str>) -> String {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cl-bench"));
    command.args([
        "reproduce",
        "--quick",
        "--runs",
        "1",
        "--iterations",
        "300",
        "--stop-after",
        "100",
        "--out",
        dir.to_str().unwrap(),
    ]);
    command.env_remove("CL_BENCH_INVOKED_AS");
    if let Some(launcher) = invoked_as {
        command.env("CL_BENCH_INVOKED_AS", launcher);
    }
    let out = command.output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "{stdout}{stderr}");
    stdout + &stderr
}

#[test]
fn the_resume_hint_names_the_command_that_ran() {
    let base_guard = tempfile::Builder::new()
        .prefix("cl-bench-resume-hint-")
        .tempdir()
        .unwrap();
    let base = base_guard.path().join("scratch");
    let direct = base.join("direct");
    let text = stopped_reproduction(&direct, None);
    let hint = format!(
        "continue with: cl-bench reproduce --quick --runs 1 --iterations 300 --out {} --resume",
        direct.display()
    );
    assert!(text.contains(&hint), "{text}");
    // The hinted command finishes the runs.
    let args: Vec<&str> = hint.split_whitespace().skip(3).collect();
    let out = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .args(&args)
        .output()
        .unwrap();
    assert!(
        out.status.success() && direct.join("report.json").is_file(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let launched = base.join("launched");
    let text = stopped_reproduction(&launched, Some("cargo xtask reproduce"));
    let hint = format!(
        "continue with: cargo xtask reproduce --quick --runs 1 --iterations 300 --out {} --resume",
        launched.display()
    );
    assert!(text.contains(&hint), "{text}");
    assert!(!text.contains("continue with: cl-bench"), "{text}");
}
