//! A sweep of the CL learner and the user's tabular Q agent on the pendulum through the harness's public grid: two
//! shards run separately, one of their cells stopped and resumed, merged in either order into the unsharded report.

use std::path::{Path, PathBuf};

use cl_compare::{checkpoints, cl_agent};
use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use cl_sweep::grid::{Grid, Shard, agent};
use task_pendulum::{Balance, Pendulum};

use super::TableQ;

/// The grid of CL and Q under `seeds`, each cell trained for 40 000 iterations, scored at 4 checkpoints.
fn grid(task: &Balance, seeds: Vec<u64>) -> Grid<'_, Balance> {
    let agents = vec![
        agent("cl", |t: &Balance, s| {
            cl_agent(t, &LearnerConfig::recommended(), s)
        }),
        agent("q", |_: &Balance, s| {
            Ok(Values(TableQ::new(s.learner_seed)))
        }),
    ];
    Grid::new(task, agents, seeds, checkpoints(40_000, 4)).unwrap()
}

/// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
fn dir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("task-pendulum-grid-{name}-"))
        .tempdir()
        .unwrap();
    let d = guard.path().join(name);
    (guard, d)
}

/// The number of checkpoints a running cell's file holds.
fn partial_curve(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let value: serde_json::Value =
        serde_json::from_str(&bench_base::checksum::unseal(&text).unwrap()).unwrap();
    value["curve"].as_array().unwrap().len()
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap()
}

#[test]
fn a_two_shard_sweep_of_any_agents_resumes_and_merges_to_the_unsharded_report() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let grid = grid(&task, vec![11, 12, 13]);
    let cells = grid.cells();
    assert_eq!(cells.len(), 6);
    let ((_g0, all), (_g1, d0), (_g2, d1)) = (dir("all"), dir("0"), dir("1"));
    let whole = grid.run_shard(Shard::ALL, &all).unwrap();
    assert_eq!(whole.len(), 6);
    // Shard 1 of 2 runs cells 1, 3, 5; its cell 1 stops after two checkpoints, then after a
    // third, then the shard finishes it.
    let stopped = &cells[1];
    assert_eq!(grid.run_cell(1, &d1, Some(2)).unwrap(), None);
    assert!(stopped.partial_path(&d1).exists() && !stopped.path(&d1).exists());
    // Run again for one checkpoint, it continues from the second: its running file then holds three.
    assert_eq!(grid.run_cell(1, &d1, Some(1)).unwrap(), None);
    assert_eq!(partial_curve(&stopped.partial_path(&d1)), 3);
    let one = grid.run_shard(Shard::new(1, 2).unwrap(), &d1).unwrap();
    let zero = grid.run_shard(Shard::new(0, 2).unwrap(), &d0).unwrap();
    assert_eq!((zero.len(), one.len()), (3, 3));
    assert!(!stopped.partial_path(&d1).exists());
    assert_eq!(
        bytes(&stopped.path(&d1)),
        bytes(&stopped.path(&all)),
        "the resumed cell is the uninterrupted one"
    );
    let json = |dirs: &[PathBuf]| serde_json::to_string(&grid.merge(dirs).unwrap()).unwrap();
    let merged = json(&[d0.clone(), d1.clone()]);
    assert_eq!(
        merged,
        json(&[d1.clone(), d0.clone()]),
        "the order of the shards does not matter"
    );
    assert_eq!(
        merged,
        json(std::slice::from_ref(&all)),
        "the shards merge to the unsharded run"
    );
    // Overlapping directories with equal copies merge too.
    assert_eq!(merged, json(&[all.clone(), d0.clone(), d1.clone()]));

    let report = grid.merge(&[d0.clone(), d1.clone()]).unwrap();
    assert_eq!(report.agents.len(), 2);
    for a in &report.agents {
        assert_eq!(a.final_scores.len(), 3);
        let (m, iqm) = (a.mean_ratio, a.iqm_ratio);
        assert!(
            m.point > 0.0 && m.point.is_finite() && iqm.point > 0.0,
            "{}: {m:?} {iqm:?}",
            a.name
        );
        assert!(m.interval.lower <= m.point && m.point <= m.interval.upper);
    }
    refusals(&grid, &task, &all, &d0, &d1);
}

/// The merge refuses a missing cell, two copies of a cell that differ and cells of another grid, naming the files.
fn refusals(grid: &Grid<'_, Balance>, task: &Balance, all: &Path, d0: &Path, d1: &Path) {
    let err = |dirs: &[&Path]| {
        let dirs: Vec<PathBuf> = dirs.iter().map(|d| d.to_path_buf()).collect();
        grid.merge(&dirs).err().unwrap().to_string()
    };
    let missing = err(&[d0]);
    assert!(
        missing.contains("cl-seed12.cell.json") && missing.contains("missing"),
        "{missing}"
    );
    // A copy of a cell, sealed again after one score was changed.
    let (_bad_guard, bad) = dir("bad");
    let cell = &grid.cells()[3];
    std::fs::create_dir_all(bad.join("cells")).unwrap();
    let text = std::fs::read_to_string(cell.path(d1)).unwrap();
    let mut value: serde_json::Value =
        serde_json::from_str(&bench_base::checksum::unseal(&text).unwrap()).unwrap();
    let s = &mut value["scores"]["curve"][0][0];
    *s = serde_json::json!(s.as_f64().unwrap() * 2.0);
    let edited = bench_base::checksum::seal(&serde_json::to_string_pretty(&value).unwrap());
    std::fs::write(cell.path(&bad), edited).unwrap();
    let differ = err(&[all, &bad]);
    assert!(
        differ.contains("different copy")
            && differ.contains(&cell.path(all).display().to_string())
            && differ.contains(&cell.path(&bad).display().to_string()),
        "{differ}"
    );
    // An edit without the seal is refused as corrupt.
    std::fs::write(cell.path(&bad), text.replacen("0.", "1.", 1)).unwrap();
    assert!(err(&[all, &bad]).contains("sealed"));
    let other = self::grid(task, vec![11, 12]);
    let foreign = other.merge(&[d0.to_path_buf()]).err().unwrap().to_string();
    assert!(
        foreign.contains("another grid") && foreign.contains("cl-seed11.cell.json"),
        "{foreign}"
    );
}

#[test]
fn a_grid_refuses_repeated_agents_and_seeds_and_checkpoints_out_of_order() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let q = |name: &str| {
        agent(name, |_: &Balance, s| {
            Ok(Values(TableQ::new(s.learner_seed)))
        })
    };
    let err = |agents, seeds, at| {
        Grid::new(&task, agents, seeds, at)
            .err()
            .unwrap()
            .to_string()
    };
    assert!(err(vec![q("q"), q("q")], vec![1], vec![10]).contains("`agents`"));
    assert!(err(vec![q("a/b")], vec![1], vec![10]).contains("`agents`"));
    assert!(err(vec![q("q")], vec![], vec![10]).contains("`seeds`"));
    assert!(err(vec![q("q")], vec![1, 1], vec![10]).contains("`seeds`"));
    assert!(err(vec![q("q")], vec![1], vec![20, 10]).contains("`at`"));
    let grid = Grid::new(&task, vec![q("q")], vec![1], vec![10]).unwrap();
    assert!(
        grid.run_cell(1, &dir("none").1, None)
            .err()
            .unwrap()
            .to_string()
            .contains("`cell`")
    );
}

#[test]
fn a_shard_directory_is_locked_while_it_runs() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let grid = grid(&task, vec![11]);
    let (_d_guard, d) = dir("locked");
    // Another writer holds the directory: the shard and a single cell are refused at once, naming it.
    let held = cl_experiment::outdir::DirLock::take(&d).unwrap();
    for e in [
        grid.run_shard(Shard::ALL, &d).err().unwrap(),
        grid.run_cell(0, &d, Some(1)).err().unwrap(),
    ] {
        let text = e.to_string();
        assert!(
            text.contains("another cl-bench process")
                && text.contains(&std::process::id().to_string()),
            "{text}"
        );
    }
    assert!(!d.join("cells").exists(), "nothing was written");
    drop(held);
    // A temporary a killed writer left is removed; the shard then runs.
    std::fs::create_dir_all(d.join("cells")).unwrap();
    let stale = d.join("cells").join(".cl-seed11.cell.json.tmp-99999");
    std::fs::write(&stale, "half").unwrap();
    assert_eq!(grid.run_shard(Shard::ALL, &d).unwrap().len(), 2);
    assert!(!stale.exists());
}
