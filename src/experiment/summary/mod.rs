//! The machine-readable results as types: `summary.json` ([`Summary`], or
//! [`CombinedSummary`] for a combined experiment), `prediction.json`
//! ([`PredictionFile`]) and `sweep.json` ([`SweepSummary`]). Each
//! serialises (serde_json, fields in declaration order) to exactly the
//! file it names and reads back from it, so tools and tests use fields, not
//! strings.
//!
//! In `summary.json` and `sweep.json` a command is written [`Cmd`]-style,
//! integer values as integers (`[0, -1]`, `[0.5, 1]`); `prediction.json`
//! writes [`Command`]s as they are (`[0.0, -1.0]`). Table values are
//! rounded to 6 decimals. A non-finite number is written as `null` (as
//! serde_json does).

mod detection;
mod in_order;
mod paper;
mod prediction;
mod run;
mod sweep;
mod wide;
mod window;

pub use detection::{
    DetectionSummary, IdentityDistance, Mismatch, NullBreak, RedundancyEntry, ReverserEntry,
    ReverserValue,
};
pub use paper::PaperSummary;
pub use prediction::{PredictionFile, PredictionStep, Ranges, Shapes};
pub use run::{
    CombinedSummary, CommandTuples, CommutationSummary, DomainSummary, LogPairs, LogSummary,
    LogTopic, MethodSummary, PredictionRow, PredictionSummary, Summary,
};
pub use sweep::{CommandPair, SweepBase, SweepSummary, VariantSummary};
pub use window::WindowSummary;

use crate::command::Command;
use crate::structure::Structure;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A command in `summary.json` and `sweep.json`: its two values, an
/// integer value (below 10^15) written as an integer.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Cmd(pub Command);

impl Cmd {
    /// Its values.
    pub fn values(self) -> [f64; 2] {
        self.0.values()
    }
}

impl From<[f64; 2]> for Cmd {
    fn from(u: [f64; 2]) -> Self {
        Cmd(Command(u))
    }
}

impl From<&[f64; 2]> for Cmd {
    fn from(u: &[f64; 2]) -> Self {
        Cmd(Command(*u))
    }
}

impl PartialEq<[f64; 2]> for Cmd {
    fn eq(&self, u: &[f64; 2]) -> bool {
        self.values() == *u
    }
}

impl std::fmt::Display for Cmd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl Serialize for Cmd {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(2)?;
        for v in self.values() {
            if v.fract() == 0.0 && v.abs() < 1e15 {
                t.serialize_element(&(v as i64))?;
            } else {
                t.serialize_element(&v)?;
            }
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Cmd {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        <[f64; 2]>::deserialize(d).map(Cmd::from)
    }
}

fn cmds(a: &[[f64; 2]], js: impl IntoIterator<Item = usize>) -> Vec<Cmd> {
    js.into_iter().map(|j| Cmd::from(a[j])).collect()
}

fn rounded(m: &[Vec<f64>]) -> Vec<Vec<f64>> {
    m.iter()
        .map(|r| r.iter().map(|&x| r6(x)).collect())
        .collect()
}

fn per_command(a: &[[f64; 2]], values: &[f64]) -> Vec<CommandValue> {
    a.iter()
        .zip(values)
        .map(|(u, &d)| CommandValue {
            command: u.into(),
            value: r6(d),
        })
        .collect()
}

/// A command structure, commands by value.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StructureSummary {
    /// Null commands.
    pub null_commands: Vec<Cmd>,
    /// Redundant groups.
    pub redundant_groups: Vec<Vec<Cmd>>,
    /// Reversible pairs.
    pub reversible_pairs: Vec<(Cmd, Cmd)>,
}

impl StructureSummary {
    /// `s` with the commands of alphabet `a`.
    pub fn new(s: &Structure, a: &[[f64; 2]]) -> Self {
        StructureSummary {
            null_commands: cmds(a, s.null_commands.iter().copied()),
            redundant_groups: s
                .redundant_groups
                .iter()
                .map(|g| cmds(a, g.iter().copied()))
                .collect(),
            reversible_pairs: s
                .reversible_pairs
                .iter()
                .map(|&(j, k)| (a[j].into(), a[k].into()))
                .collect(),
        }
    }
}

/// A value per command (`{"command": [a, b], "value": x}`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandValue {
    /// The command.
    pub command: Cmd,
    /// Its value.
    pub value: f64,
}

#[cfg(test)]
mod tests;

/// Round for reports: 6 significant decimals keep files readable and stable.
pub fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}
