//! A comparison keeps its runs in its directory: stopped, resumed, with results removed, it gives the same comparison
//! as an uninterrupted one; a corrupt run file is an error naming it.

use std::path::{Path, PathBuf};

use cl_compare::{
    CL, COMPARE_RUN_VERSION, CompareOutcome, CompareSpec, Saving, compare, compare_in,
    comparison_without_timing, run_paths,
};

/// A fresh, empty scratch directory, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    test_support::scratch("cl-compare-resume", name)
}

/// A small comparison: CL on the comparison's task and on its own, Q-learning at 1× and 5×, SARSA(λ) and the
/// PID corrector (its saved runs hold the PID's state), two runs each, no fixed method but the ZN PID.
fn spec() -> CompareSpec {
    let mut spec = CompareSpec::new(true);
    spec.runs = 2;
    spec.iterations = 300;
    spec.checkpoints = 3;
    let keep = [
        CL,
        "cl_sample_efficient",
        "q_1x",
        "q_5x",
        "sarsa",
        "cl_pid_corrector",
    ];
    spec.learners.retain(|m| keep.contains(&m.name.as_str()));
    assert_eq!(spec.learners.len(), keep.len());
    spec.fixed.clear();
    spec.bound = None;
    spec
}

/// The comparison's JSON without its timing fields, and the traces' evaluations, as bytes.
fn bytes(outcome: &CompareOutcome) -> (String, String) {
    let json = serde_json::to_value(&outcome.comparison).unwrap();
    let traces = serde_json::to_string(&outcome.traces).unwrap();
    (comparison_without_timing(json).to_string(), traces)
}

/// Fails showing where `a` and `b` first differ.
fn same(a: &(String, String), b: &(String, String)) {
    for (x, y) in [(&a.0, &b.0), (&a.1, &b.1)] {
        if let Some(i) = x.bytes().zip(y.bytes()).position(|(p, q)| p != q) {
            let from = i.saturating_sub(300);
            panic!(
                "differ at byte {i}:\n{}\n---\n{}",
                &x[from..(i + 100).min(x.len())],
                &y[from..(i + 100).min(y.len())]
            );
        }
        assert_eq!(x.len(), y.len());
    }
}

fn saving(dir: &Path, stop_after: Option<u64>) -> Saving {
    Saving {
        dir: dir.to_path_buf(),
        stop_after,
    }
}

fn flip_a_byte(path: &Path) {
    let mut b = std::fs::read(path).unwrap();
    let at = b.len() / 2;
    b[at] ^= 1;
    std::fs::write(path, b).unwrap();
}

#[test]
fn a_stopped_comparison_resumed_gives_the_uninterrupted_one() {
    let spec = spec();
    let whole = bytes(&compare(&spec, &[], &[]).unwrap());
    let (_dir_guard, dir) = scratch("stopped");
    // Every run stops at its first checkpoint (100 iterations, or 500 at 5×), its checkpoint saved.
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, Some(1)))).unwrap_err();
    assert!(e.to_string().contains("stopped after iteration"), "{e}");
    for m in &spec.learners {
        let (done, partial) = run_paths(&dir, &m.name, 1);
        assert!(!done.exists(), "{}", done.display());
        assert!(partial.exists(), "{}", partial.display());
    }
    // Again, to the second checkpoint, from the first.
    assert!(compare_in(&spec, &[], &[], Some(&saving(&dir, Some(150)))).is_err());
    let resumed = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap();
    same(&bytes(&resumed), &whole);
    for m in &spec.learners {
        let (done, partial) = run_paths(&dir, &m.name, 0);
        assert!(done.exists() && !partial.exists(), "{}", done.display());
    }
    // Finished runs are read back; a removed one is trained again, and the comparison is the same.
    let (removed, _) = run_paths(&dir, "q_5x", 1);
    std::fs::remove_file(&removed).unwrap();
    let again = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap();
    same(&bytes(&again), &whole);
    assert!(removed.exists());
}

#[test]
fn a_corrupt_run_file_is_an_error_naming_it() {
    let mut spec = spec();
    spec.learners.retain(|m| m.name == CL || m.name == "q_1x");
    spec.runs = 1;
    let (_dir_guard, dir) = scratch("corrupt");
    assert!(compare_in(&spec, &[], &[], Some(&saving(&dir, Some(1)))).is_err());
    let (_, partial) = run_paths(&dir, "q_1x", 0);
    flip_a_byte(&partial);
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap_err();
    let text = bench_base::error::chain(&e);
    assert!(
        text.contains(&partial.display().to_string()) && text.contains("checksum"),
        "{text}"
    );
    std::fs::remove_file(&partial).unwrap();
    compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap();
    let (done, _) = run_paths(&dir, CL, 0);
    flip_a_byte(&done);
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap_err();
    let text = bench_base::error::chain(&e);
    assert!(text.contains(&done.display().to_string()), "{text}");
    // The run file of another run is refused too, never trained over.
    let (other, _) = run_paths(&dir, "q_1x", 0);
    std::fs::copy(&other, &done).unwrap();
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap_err();
    assert!(e.to_string().contains("another learner"), "{e}");
}

/// Rewrites the sealed JSON file `path` through `edit`, sealed again.
fn reseal(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut value: serde_json::Value =
        serde_json::from_str(&bench_base::checksum::unseal(&text).unwrap()).unwrap();
    edit(&mut value);
    let json = serde_json::to_string_pretty(&value).unwrap();
    std::fs::write(path, bench_base::checksum::seal(&json)).unwrap();
}

#[test]
fn a_run_file_of_an_earlier_version_is_an_error_naming_its_version() {
    let mut spec = spec();
    spec.learners.retain(|m| m.name == "q_1x");
    spec.runs = 1;
    let (_dir_guard, dir) = scratch("version");
    compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap();
    let (done, _) = run_paths(&dir, "q_1x", 0);
    // Version 1 kept the scores beside the figure, the tuning scores as `tuning_mse`.
    reseal(&done, |v| {
        v["version"] = 1.into();
        let run = &mut v["outcome"]["finished"];
        let scores = run["scores"].take();
        let run = run.as_object_mut().unwrap();
        run.remove("scores");
        run.insert("curve".into(), scores["curve"].clone());
        run.insert("tuning_mse".into(), scores["tuning"].clone());
        run.insert("memory".into(), scores["memory"].clone());
    });
    let now = format!("reads version {COMPARE_RUN_VERSION}");
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap_err();
    let text = bench_base::error::chain(&e);
    assert!(
        text.contains(&done.display().to_string())
            && text.contains("version 1 of \"cl-bench/compare-run\"")
            && text.contains(&now),
        "{text}"
    );
    // Version 2 kept a failed run as its message.
    reseal(&done, |v| {
        v["version"] = 2.into();
        v["outcome"] = serde_json::json!({"failed": "run 0: diverged"});
    });
    let e = compare_in(&spec, &[], &[], Some(&saving(&dir, None))).unwrap_err();
    let text = bench_base::error::chain(&e);
    assert!(
        text.contains(&done.display().to_string())
            && text.contains("version 2 of \"cl-bench/compare-run\"")
            && text.contains(&now),
        "{text}"
    );
}
