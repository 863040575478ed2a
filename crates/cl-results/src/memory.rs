//! What an agent or a method keeps to act, in the run record of every run ([`crate::report::RunScores`]) and in the
//! comparison's table: its unit, its count and the bytes they take.

use serde::{Deserialize, Serialize};

/// What a method keeps to act: its unit and count, and the bytes they take.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// What is counted.
    pub kind: MemoryKind,
    /// How many (the mean over runs for a learner whose size varies), rounded.
    pub count: u64,
    /// Bytes (the mean over runs), rounded.
    pub bytes: u64,
}

/// The unit of a method's memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MemoryKind {
    /// CL's rules.
    Rules,
    /// The cells of a complete table.
    Cells,
    /// The weights of a function approximator.
    Weights,
    /// A controller's gains or parameters.
    Parameters,
    /// Nothing learned: the controller simulates the exact model of the plant.
    Model,
}

impl MemoryKind {
    /// The plural noun of the unit, for tables.
    pub fn noun(self) -> &'static str {
        match self {
            Self::Rules => "rules",
            Self::Cells => "cells",
            Self::Weights => "weights",
            Self::Parameters => "parameters",
            Self::Model => "(the exact model)",
        }
    }
}
