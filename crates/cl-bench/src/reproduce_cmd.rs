//! `cl-bench reproduce`: the whole reproduction into a locked output directory, its summary and its golden check.

use super::*;

pub(crate) fn cmd_reproduce(a: ReproduceArgs) -> Result<()> {
    let started = Instant::now();
    if a.check && a.bless {
        bail!("--check and --bless exclude each other");
    }
    let spec = reproduce_spec(&a)?;
    let pool = pool(a.threads)?;
    let (options, out_dir) = a
        .checkpoints
        .prepare(false, &a.out, &reproduce_invocation(&spec))?;
    let runs_dir = out_dir.runs().to_path_buf();
    announce_reproduce(&spec, a.quick, &runs_dir);
    let progress = Progress::new(Some(runs_dir), None);
    let rep = pool
        .install(|| reproduce_with(&spec, options, &progress))
        .with_context(|| {
            format!(
                "the finished runs are kept; continue with: {}",
                resume_command()
            )
        })?;
    let stopped: usize = rep.outcomes.iter().map(|o| o.stopped.len()).sum();
    if stopped > 0 {
        say!(
            "{stopped} run(s) stopped at --stop-after with their checkpoints saved; continue with: {}",
            resume_command()
        );
        return Ok(());
    }
    let files = write_outputs(&a.out, &rep)?;
    let r = &rep.report;
    print_reproduction(r, spec.protocol.runs);
    say!(
        "outputs in {} ({} files: report.json, REPORT.md, figures, CSV; runs/ holds each run)",
        a.out.display(),
        files.len()
    );
    let failure = golden_step(&a, &files, r)?;
    say!("took {:.1} s", started.elapsed().as_secs_f64());
    let failed: usize = r.learners.iter().map(|l| l.failed.len()).sum();
    if let Some(f) = failure {
        bail!(f);
    }
    if failed > 0 {
        bail!(
            "{failed} run(s) failed (see REPORT.md and {}/runs/*.failed.json); the other results are written; after a fix, `--resume` keeps the finished runs",
            a.out.display()
        );
    }
    Ok(())
}

/// The reproduction the command line asks for: the paper's (or the quick) protocol with the overrides, validated.
fn reproduce_spec(a: &ReproduceArgs) -> Result<ReproduceSpec> {
    let mut spec = ReproduceSpec::new(a.quick);
    let f = a.protocol;
    override_protocol(&mut spec.protocol, f.runs, f.iterations, f.seed);
    validate_protocol(&spec.protocol, f.runs, f.iterations)?;
    count_in("--seeds", a.seeds as u64, 1, MAX_MASTER_SEEDS as u64)?;
    spec.master_seeds = a.seeds;
    Ok(spec)
}

/// The record of a reproduction that `--resume` compares with the one in the output directory.
fn reproduce_invocation(spec: &ReproduceSpec) -> Invocation {
    let learners: Vec<_> = spec.learners.iter().map(|(n, l)| (n, l)).collect();
    Invocation::new(
        "reproduce",
        spec.learners.iter().map(|(n, _)| n.to_string()).collect(),
        spec.protocol.runs,
        serde_json::json!({"task": spec.task, "protocol": spec.protocol, "learners": learners, "master_seeds": spec.master_seeds}),
    )
}

/// Tells what is about to run and how to continue it if it is interrupted.
fn announce_reproduce(spec: &ReproduceSpec, quick: bool, runs_dir: &Path) {
    let p = &spec.protocol;
    eprintln!(
        "cl-bench reproduce: {} runs × {} iterations for `cl` and `cl_paper`{}, master seed {}",
        p.runs,
        p.iterations,
        if quick { " (quick protocol)" } else { "" },
        p.seed
    );
    eprintln!(
        "finished runs and checkpoints go to {}; if this is interrupted, continue with: {}",
        runs_dir.display(),
        resume_command()
    );
}

/// Prints the PID, each learner's figures on the evaluation reference and its held-out set summaries.
fn print_reproduction(r: &Report, runs: usize) {
    say!(
        "PID (Ziegler–Nichols): K_u = {:.2} V/rad, T_u = {:.4} s, MSE = {:.3e} rad²",
        r.pid.ku,
        r.pid.tu,
        r.pid.mse
    );
    for lr in &r.learners {
        say!(
            "{:<8} mean MSE {:.3e} rad² ({:.2} × PID), best {:.3e} ({:.2} ×), last 3 checkpoints {:.2} ×, {:.0} rules, {} of {} runs finished",
            lr.name,
            lr.mse_mean,
            lr.ratio_mean,
            lr.mse_best,
            lr.ratio_best,
            lr.ratio_last3,
            lr.rules_mean,
            lr.runs.len(),
            runs
        );
    }
    for lr in &r.learners {
        for set in &lr.sets {
            if let Some(sm) = &set.summary {
                say!(
                    "{:<8} {} set ({} references, {} runs): IQM {:.2} × PID [{:.2}, {:.2}], P(better than PID) {:.2} [{:.2}, {:.2}], worst {:.2} ×",
                    lr.name,
                    set.set.as_str(),
                    set.reference_seeds.len(),
                    set.rows.len(),
                    sm.iqm.point,
                    sm.iqm.interval.lower,
                    sm.iqm.interval.upper,
                    sm.probability_of_improvement.point,
                    sm.probability_of_improvement.interval.lower,
                    sm.probability_of_improvement.interval.upper,
                    sm.worst.value
                );
            }
        }
    }
}

/// `--bless` and `--check`: returns the golden mismatch, if any, so that the caller reports it after the timing line.
fn golden_step(a: &ReproduceArgs, files: &[PathBuf], r: &Report) -> Result<Option<BenchError>> {
    let mode = if a.quick { "quick" } else { "full" };
    let golden_dir = a
        .golden
        .clone()
        .unwrap_or_else(|| workspace_root().join("docs/results").join(mode));
    if a.bless {
        cl_report::bless(files, &golden_dir)?;
        say!(
            "blessed: the golden copy in {} is now this run's outputs",
            golden_dir.display()
        );
    }
    if !a.check {
        return Ok(None);
    }
    match cl_report::check(r, &golden_dir, a.quick) {
        Ok(path) => {
            say!(
                "check: report.json matches {} (timing fields aside)",
                path.display()
            );
            Ok(None)
        }
        Err(e @ BenchError::GoldenMismatch(_)) => Ok(Some(e)),
        Err(e @ BenchError::Io { .. }) => Err(anyhow::Error::new(e).context(format!(
            "no golden copy to check against; create it with `cargo xtask reproduce{} --bless`",
            if a.quick { " --quick" } else { "" }
        ))),
        Err(e) => Err(e.into()),
    }
}
