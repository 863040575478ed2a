//! The performance table of `cl-bench bench` (`perf::measure`), printed in Markdown.
//!
//! `cargo bench -p cl-bench --bench perf_table` runs `PerfConfig::full` (about a minute);
//! with `CL_PERF=quick` in the environment it runs `PerfConfig::quick` (a few seconds).
//! Run without `--bench` (as `cargo test --benches` does) it runs `PerfConfig::smoke`, which only checks that every
//! measurement works.

#[allow(dead_code)]
#[path = "../src/perf.rs"]
mod perf;
#[allow(dead_code)]
#[path = "../src/perf_table.rs"]
mod perf_table;

use perf::{PerfConfig, measure};

fn main() -> Result<(), bench_base::error::BenchError> {
    let benching = std::env::args().any(|a| a == "--bench");
    let config = match (benching, std::env::var("CL_PERF").as_deref()) {
        (false, _) => PerfConfig::smoke(),
        (true, Ok("quick")) => PerfConfig::quick(),
        (true, _) => PerfConfig::full(),
    };
    let table = measure(&config)?;
    println!("{table}");
    Ok(())
}
