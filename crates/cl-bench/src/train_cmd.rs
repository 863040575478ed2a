//! `cl-bench train`, `eval`, `tune-pid` and `bench`: the configured protocol, a saved rule set's evaluation, the PID's tuning and the performance table.

use super::*;

pub(crate) fn cmd_train(a: TrainArgs) -> Result<()> {
    let started = Instant::now();
    let mut cfg = load_config(a.config.as_deref())?;
    if let Some(p) = a.learner {
        apply_preset(&mut cfg, p, a.config.is_some());
    }
    let f = a.protocol;
    override_protocol(&mut cfg.protocol, f.runs, f.iterations, f.seed);
    cfg.validate()
        .map_err(|e| flag_context(e, f.runs, f.iterations))
        .with_context(|| config_source(a.config.as_deref()))?;
    check_name(&a.name)?;
    let task = Task::new(cfg.task.clone())?;
    let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
    let pid_eval = pid_baseline::evaluate(&task, pid.gains)?;
    let invocation = Invocation::new(
        "train",
        vec![a.name.clone()],
        cfg.protocol.runs,
        serde_json::json!({"config": cfg, "name": a.name}),
    );
    let (options, out_dir) = a.checkpoints.prepare(true, &a.out, &invocation)?;
    let runs_dir = out_dir.runs().to_path_buf();
    eprintln!(
        "finished runs and checkpoints go to {}; if this is interrupted, continue with: {}",
        runs_dir.display(),
        resume_command()
    );
    let mut progress = Progress::new(Some(runs_dir), None);
    progress.set_pid_mse(pid_eval.mse);
    let outcome = run_protocol(
        &task,
        &a.name,
        &cfg.learner,
        &cfg.protocol,
        options,
        &progress,
    );
    if !outcome.stopped.is_empty() {
        say!(
            "{} run(s) stopped at --stop-after with their checkpoints saved; continue with: {}",
            outcome.stopped.len(),
            resume_command()
        );
        return Ok(());
    }
    let report = LearnerReport::summarize(
        &a.name,
        cfg.learner.clone(),
        outcome.runs.iter().map(|r| r.summary.clone()).collect(),
        outcome.failed.clone(),
        pid_eval.mse,
        cfg.protocol.acceptable_factor,
    );
    let out = serde_json::json!({
        "format": "cl-bench/train",
        "version": 1,
        "config": cfg,
        "situations_total": task.situations_total(),
        "pid": pid.report(&pid_eval),
        "result": report,
        "wall_seconds": started.elapsed().as_secs_f64(),
    });
    write_json(&a.out.join("train.json"), &out)?;
    say!("PID MSE {:.3e} rad²", pid_eval.mse);
    print_train(&a, &report, outcome.runs.is_empty(), started)
}

/// The summary of a finished `train`: the learner's figures, or why no run finished.
fn print_train(
    a: &TrainArgs,
    report: &LearnerReport,
    none_finished: bool,
    started: Instant,
) -> Result<()> {
    if none_finished {
        bail!(
            "no run finished: all {} run(s) failed (see {}/runs/*.failed.json); train.json lists them",
            report.failed.len(),
            a.out.display()
        );
    }
    say!(
        "{}: mean MSE {:.3e} rad² ({:.2} × PID), best {:.3e} ({:.2} ×), {:.0} rules",
        a.name,
        report.mse_mean,
        report.ratio_mean,
        report.mse_best,
        report.ratio_best,
        report.rules_mean
    );
    say!("outputs in {} (train.json, runs/)", a.out.display());
    say!("took {:.1} s", started.elapsed().as_secs_f64());
    if !report.failed.is_empty() {
        bail!("{} run(s) failed", report.failed.len());
    }
    Ok(())
}

pub(crate) fn cmd_eval(a: EvalArgs) -> Result<()> {
    let cfg = load_config(a.config.as_deref())?;
    let task = Task::new(cfg.task)?;
    let text = read_text(&a.rules)?;
    let learner = Learner::from_json(&text)
        .map_err(|e| BenchError::format(&a.rules, "not a rule file of this build", e))?;
    if learner.problem() != task.problem() {
        bail!(
            "{}: the rule set was learned on another problem (detectors or actions differ from the configuration's)",
            a.rules.display()
        );
    }
    let ev = evaluate_learner(&task, &learner)?;
    let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
    let pid_eval = pid_baseline::evaluate(&task, pid.gains)?;
    say!(
        "MSE {:.3e} rad² on the evaluation reference ({:.2} × the PID's {:.3e}), max |e| {:.3} rad, {} rules",
        ev.mse,
        ev.mse / pid_eval.mse,
        pid_eval.mse,
        ev.max_abs_error,
        learner.rules_total()
    );
    if let Some(p) = a.trace {
        write_json(&p, &ev)?;
        say!("trace in {}", p.display());
    }
    Ok(())
}

pub(crate) fn cmd_tune_pid(a: ConfigArg) -> Result<()> {
    let cfg = load_config(a.config.as_deref())?;
    let task = Task::new(cfg.task)?;
    let t = PidTuningConfig::default();
    let b = pid_baseline::tune(&task, &t)?;
    let ev = pid_baseline::evaluate(&task, b.gains)?;
    let u = &b.ultimate;
    say!(
        "ultimate-gain experiment: P loop at {} s, ±{} V, set-point {} rad from rest at {} rad",
        task.config().control_period,
        task.config().voltage_limit,
        t.setpoint,
        t.start_angle
    );
    say!("K_u = {:.3} ± {:.3} V/rad", u.ku, u.ku_uncertainty);
    say!(
        "T_u = {:.4} ± {:.4} s ({} half-cycles, {} experiments)",
        u.tu,
        u.tu_uncertainty,
        u.half_cycles,
        u.experiments
    );
    say!(
        "Ziegler–Nichols classic PID: K_p = {:.3} V/rad, T_i = {:.4} s, T_d = {:.4} s",
        b.gains.kp,
        b.gains.ti,
        b.gains.td
    );
    say!(
        "MSE on the evaluation reference: {:.4e} rad² (max |e| {:.3} rad)",
        ev.mse,
        ev.max_abs_error
    );
    Ok(())
}

pub(crate) fn cmd_bench(a: BenchArgs) -> Result<()> {
    let config = if a.quick {
        PerfConfig::quick()
    } else {
        PerfConfig::full()
    };
    let started = Instant::now();
    let table = measure(&config)?;
    say!("{table}");
    say!(
        "took {:.1} s; figures and method: docs/performance.md",
        started.elapsed().as_secs_f64()
    );
    if !table.all_pass() {
        say!("some targets are not met on this machine (rows marked **no**)");
    }
    Ok(())
}
