//! Which cells of a grid one process runs: [`Shard`], from `--shard I/N` or a Slurm job array's variables.

use bench_base::error::BenchError;

/// Which cells one process runs: those with `index % count == index_of_shard`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Parses `I/N` (0 ≤ I < N).
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `--shard`.
    pub fn parse(text: &str) -> Result<Self, BenchError> {
        let bad = || {
            BenchError::config(
                "--shard",
                text,
                "I/N with 0 <= I < N, N >= 1 (I is 0-based)",
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        Self::new(index, count).ok_or_else(bad)
    }

    /// Shard `index` of `count`, if `index < count`.
    pub fn new(index: usize, count: usize) -> Option<Self> {
        (index < count).then_some(Self { index, count })
    }

    /// The shard of a Slurm job array: `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`
    /// (`None` unless both the id and the count are set).
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the variable that is not a number or out of range.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, BenchError> {
        let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let number = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| BenchError::config(name, v, "a non-negative integer"))
        };
        let id = number("SLURM_ARRAY_TASK_ID", &id)?;
        let count = number("SLURM_ARRAY_TASK_COUNT", &count)?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        let index = id.checked_sub(min).filter(|&i| i < count).ok_or_else(|| {
            BenchError::config(
                "SLURM_ARRAY_TASK_ID",
                id,
                format!("in SLURM_ARRAY_TASK_MIN ({min}) .. + SLURM_ARRAY_TASK_COUNT ({count})"),
            )
        })?;
        Ok(Self::new(index, count))
    }

    /// Whether this shard runs cell `index`.
    pub fn runs(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}
