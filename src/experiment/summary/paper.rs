//! `paper` in `summary.json`: the structure the paper found for this robot
//! (`[paper]`, Censi 2012 Tables II-IV) beside ours, what differs, and the
//! settings chosen so that the expected structure comes out. The report's
//! "Against the paper" section is written from this same value.

use super::StructureSummary;
use crate::command::Command;
use crate::config::paper::Paper;
use crate::structure::Structure;
use serde::{Deserialize, Serialize};

/// Our structure against the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperSummary {
    /// The paper's table: "II", "III" or "IV".
    pub table: String,
    /// The structure the paper found.
    pub structure: StructureSummary,
    /// What the paper says it found.
    pub found: String,
    /// The settings of this experiment chosen so that its expected
    /// structure comes out.
    pub chosen_settings: String,
    /// Whether this run found the paper's structure.
    pub matches_ours: bool,
    /// Every difference between this run's structure and the paper's, one
    /// sentence each (empty when they agree).
    pub differences: Vec<String>,
}

impl PaperSummary {
    /// The paper's `p` beside `ours` (alphabet `a`).
    pub fn new(p: &Paper, ours: &Structure, a: &[[f64; 2]]) -> Self {
        let differences = differences(ours, &p.structure, a);
        PaperSummary {
            table: p.table.clone(),
            structure: StructureSummary::new(&p.structure, a),
            found: p.found.clone(),
            chosen_settings: p.chosen.clone(),
            matches_ours: differences.is_empty(),
            differences,
        }
    }
}

fn name(a: &[[f64; 2]], j: usize) -> String {
    Command(a[j]).to_string()
}

fn group(a: &[[f64; 2]], g: &[usize]) -> String {
    let v: Vec<String> = g.iter().map(|&j| name(a, j)).collect();
    format!("{{{}}}", v.join(", "))
}

/// One sentence per item found by one side only ("here" = this run).
pub fn differences(ours: &Structure, paper: &Structure, a: &[[f64; 2]]) -> Vec<String> {
    let side = |here: bool| {
        if here {
            "found here, not by the paper"
        } else {
            "found by the paper, not here"
        }
    };
    let mut out = Vec::new();
    for (here, from, other) in [(true, ours, paper), (false, paper, ours)] {
        for &j in &from.null_commands {
            if !other.null_commands.contains(&j) {
                out.push(format!("null {}: {}", name(a, j), side(here)));
            }
        }
        for g in &from.redundant_groups {
            if !other.redundant_groups.contains(g) {
                out.push(format!("redundant group {}: {}", group(a, g), side(here)));
            }
        }
        for &(j, k) in &from.reversible_pairs {
            if !other.reversible_pairs.contains(&(j, k)) {
                out.push(format!(
                    "reversible pair ⟨{}, {}⟩: {}",
                    name(a, j),
                    name(a, k),
                    side(here)
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_each_side() {
        let a = [[0.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
        let ours = Structure {
            null_commands: vec![0],
            redundant_groups: vec![],
            reversible_pairs: vec![(1, 2), (3, 4)],
        };
        let paper = Structure {
            null_commands: vec![0],
            redundant_groups: vec![],
            reversible_pairs: vec![(1, 2)],
        };
        let d = differences(&ours, &paper, &a);
        assert_eq!(
            d,
            ["reversible pair ⟨(0, 1), (0, -1)⟩: found here, not by the paper"]
        );
        assert!(differences(&paper, &paper, &a).is_empty());
        let d = differences(&paper, &ours, &a);
        assert_eq!(
            d,
            ["reversible pair ⟨(0, 1), (0, -1)⟩: found by the paper, not here"]
        );
    }
}
