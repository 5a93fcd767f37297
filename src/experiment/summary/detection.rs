//! `detection` in `summary.json`: why the structure came out as it did
//! ([`dds::structure::explain`], commands by value), and, when it differs
//! from the expected one, what was missed and by how much.

use super::{Cmd, r6};
use crate::structure::{Detection, Reverser};
use serde::{Deserialize, Serialize};

/// One command's distance from the identity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentityDistance {
    /// The command.
    pub command: Cmd,
    /// D(φ, Id), cells.
    pub cells: f64,
    /// D(φ, Id) / normaliser (the normaliser of D_cmd).
    pub normalised: f64,
    /// D(φ, Id) where φ is known (certainty-weighted), cells: the value
    /// the null rule sorts and breaks.
    #[serde(default)]
    pub known_cells: f64,
}

/// The largest ratio break in the lower half of the sorted identity
/// distances: the commands below it are null when `ratio ≥ contrast`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NullBreak {
    /// How many commands lie below the break.
    pub index: usize,
    /// d_(index+1) / d_(index) (`null` when infinite: a zero below).
    pub ratio: Option<f64>,
    /// The contrast c.
    pub contrast: f64,
    /// Whether `ratio ≥ contrast`.
    pub accepted: bool,
}

/// A candidate reverser: a command, or `null` for "doing nothing".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReverserValue {
    /// The command, `null` for doing nothing (the identity).
    pub command: Option<Cmd>,
    /// Its anti-distance, in A_cmd units.
    pub a: f64,
}

/// The best and runner-up reverser of a moving command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReverserEntry {
    /// The command.
    pub command: Cmd,
    /// Its best reverser.
    pub best: ReverserValue,
    /// The best one not redundant with `best`.
    pub runner_up: Option<ReverserValue>,
    /// `runner_up.a − best.a`, A_cmd units.
    pub margin: f64,
}

/// A moving command's nearest other moving command (the redundancy test).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RedundancyEntry {
    /// The command.
    pub command: Cmd,
    /// Its nearest other moving command.
    pub nearest: Cmd,
    /// D_cmd between them.
    pub distance: f64,
    /// min(D(φ, Id)) / c of the two, D_cmd units: redundant at or below.
    pub threshold: f64,
    /// Whether they are redundant.
    pub redundant: bool,
}

/// A difference between the structure found and the expected one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mismatch {
    /// `"null"`, `"redundant"` or `"reversible"`: the criterion that
    /// decided.
    pub criterion: String,
    /// What was missed (or found in excess) and by how much.
    pub message: String,
    /// What might help, where a cause is known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
}

/// `detection`: the comparisons of the decision rule with their numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectionSummary {
    /// The contrast c.
    pub contrast: f64,
    /// Every command by increasing distance from the identity.
    pub identity_sorted: Vec<IdentityDistance>,
    /// The break chosen among them.
    pub null_break: Option<NullBreak>,
    /// Per moving command, its best and runner-up reverser.
    pub reversers: Vec<ReverserEntry>,
    /// Per moving command, its nearest redundancy candidate.
    pub redundancy: Vec<RedundancyEntry>,
    /// Differences from the expected structure (empty when it matches).
    pub mismatches: Vec<Mismatch>,
}

impl DetectionSummary {
    /// Explanation `d` with the commands of alphabet `a`, and the
    /// `mismatches` found against the expected structure.
    pub fn new(d: &Detection, a: &[[f64; 2]], mismatches: Vec<Mismatch>) -> Self {
        let rev = |r: &Reverser| ReverserValue {
            command: r.command.map(|j| a[j].into()),
            a: r6(r.a),
        };
        DetectionSummary {
            contrast: d.contrast,
            identity_sorted: d
                .identity_sorted
                .iter()
                .map(|e| IdentityDistance {
                    command: a[e.command].into(),
                    cells: r6(e.cells),
                    normalised: r6(e.normalised),
                    known_cells: r6(e.known_cells),
                })
                .collect(),
            null_break: d.null_break.as_ref().map(|b| NullBreak {
                index: b.index,
                ratio: b.ratio.is_finite().then(|| r6(b.ratio)),
                contrast: b.contrast,
                accepted: b.accepted,
            }),
            reversers: d
                .reversers
                .iter()
                .map(|r| ReverserEntry {
                    command: a[r.command].into(),
                    best: rev(&r.best),
                    runner_up: r.runner_up.as_ref().map(rev),
                    margin: r6(r.margin),
                })
                .collect(),
            redundancy: d
                .redundancy
                .iter()
                .map(|r| RedundancyEntry {
                    command: a[r.command].into(),
                    nearest: a[r.nearest].into(),
                    distance: r6(r.distance),
                    threshold: r6(r.threshold),
                    redundant: r.redundant,
                })
                .collect(),
            mismatches,
        }
    }
}
