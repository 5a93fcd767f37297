//! `sweep.json`: [`SweepSummary`].

use super::r6;
use super::{Cmd, StructureSummary};
use crate::experiment::sweep::{Sweep, SweepOutcome, VariantResult};
use serde::{Deserialize, Serialize};

/// A base command and what it became in a sweep variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandPair {
    /// In the base run.
    pub base: Cmd,
    /// In the variant.
    pub variant: Cmd,
}

/// The base run of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepBase {
    /// Its alphabet.
    pub commands: Vec<Cmd>,
    /// The structure found.
    pub structure: StructureSummary,
    /// The expected structure.
    pub expected: StructureSummary,
    /// Whether they are equal.
    pub matches_expected: bool,
}

/// One variant of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantSummary {
    /// Variant name.
    pub name: String,
    /// `commands`, `observations`, `domain` or `control`.
    pub kind: String,
    /// The nuisance, in words.
    pub nuisance: String,
    /// Whether the structure is preserved.
    pub preserved: bool,
    /// The structure found (variant commands).
    pub structure: StructureSummary,
    /// The expected structure, mapped through the nuisance.
    pub expected: StructureSummary,
    /// Whether it found exactly what the base run found.
    pub same_as_base: bool,
    /// What `preserved` compares with: `"expected"` (the expected structure
    /// mapped through the nuisance) or `"base"` (the base run's structure,
    /// when the base run does not find its expected one).
    #[serde(default = "expected_reference")]
    pub judged_against: String,
    /// Spearman ρ of D_cmd with the base run's.
    pub rank_correlation_distance: Option<f64>,
    /// Spearman ρ of A_cmd with the base run's.
    pub rank_correlation_anti_distance: Option<f64>,
    /// Base commands and the variant's.
    pub commands: Vec<CommandPair>,
    /// Tuples learned.
    pub tuples: u64,
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub sweep: String,
    /// Its description.
    pub description: String,
    /// The base experiment.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// The method of the tables.
    pub method: String,
    /// Training frames.
    pub frames: u64,
    /// The base run.
    pub base: SweepBase,
    /// Whether every nuisance (controls aside) preserved the structure.
    pub all_nuisances_preserved: bool,
    /// The variants.
    pub variants: Vec<VariantSummary>,
}

impl SweepSummary {
    /// The summary of sweep `s`'s outcome `o`.
    pub fn new(s: &Sweep, o: &SweepOutcome) -> Self {
        let b = &s.base;
        SweepSummary {
            sweep: s.name.clone(),
            description: s.description.clone(),
            experiment: b.name.clone(),
            seed: b.seed,
            method: b.method.name().to_string(),
            frames: b.frames,
            base: SweepBase {
                commands: b.alphabet.iter().map(Cmd::from).collect(),
                structure: StructureSummary::new(&o.base.structure, &b.alphabet),
                expected: StructureSummary::new(&b.expected, &b.alphabet),
                matches_expected: o.base.matches_expected,
            },
            all_nuisances_preserved: o.all_nuisances_preserved(),
            variants: o
                .variants
                .iter()
                .map(|r| VariantSummary::new(r, &b.alphabet))
                .collect(),
        }
    }

    /// The variant named `name`.
    pub fn variant(&self, name: &str) -> Option<&VariantSummary> {
        self.variants.iter().find(|v| v.name == name)
    }

    /// The text written to `sweep.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summaries serialise") + "\n"
    }
}

impl VariantSummary {
    /// Variant result `r`, base alphabet `base`.
    fn new(r: &VariantResult, base: &[[f64; 2]]) -> Self {
        let a = &r.exp.alphabet;
        VariantSummary {
            name: r.variant.name.clone(),
            kind: r.variant.kind.name().to_string(),
            nuisance: r.variant.description.clone(),
            preserved: r.preserved,
            structure: StructureSummary::new(&r.outcome.structure, a),
            expected: StructureSummary::new(&r.exp.expected, a),
            same_as_base: r.same_as_base,
            judged_against: if r.judged_against_base {
                "base"
            } else {
                "expected"
            }
            .to_string(),
            rank_correlation_distance: r.rank_distance.map(r6),
            rank_correlation_anti_distance: r.rank_anti_distance.map(r6),
            commands: base
                .iter()
                .enumerate()
                .map(|(j, u)| CommandPair {
                    base: u.into(),
                    variant: a[r.relabel.index[j]].into(),
                })
                .collect(),
            tuples: r.outcome.tuples,
        }
    }
}

fn expected_reference() -> String {
    "expected".to_string()
}
