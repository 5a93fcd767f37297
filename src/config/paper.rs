//! `[paper]`: what Censi (ICRA 2012) Section V found for the robot an
//! experiment models, so that every run can set its result beside the
//! paper's ("Against the paper" in the report, `paper` in `summary.json`).
//!
//! The table is the paper's own finding, which need not be the experiment's
//! `[expected]` structure: the paper found 2 of the differential drive's 4
//! reversible pairs (Table IV), where the experiment expects all 4.
//! `chosen` says plainly which of the experiment's settings were chosen so
//! that its expected structure comes out (a contrast, a method, a
//! duration), so that a reader knows what was tuned.

use super::error::{ConfigError, invalid};
use super::file::ExpectedSection;
use crate::structure::Structure;
use serde::Deserialize;
use std::path::Path;

/// The paper's tables of Section V.
pub const TABLES: [&str; 3] = ["II", "III", "IV"];

/// The longest `found` or `chosen` text, characters.
pub const MAX_TEXT: usize = 2000;

/// `[paper]` as written.
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct PaperSection {
    /// The paper's table of this robot: "II" (unicycle), "III" (car-like)
    /// or "IV" (differential drive, the Landroid).
    pub table: Option<String>,
    /// The null commands the paper found.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub null_commands: Vec<[f64; 2]>,
    /// The redundant groups the paper found.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub redundant_groups: Vec<Vec<[f64; 2]>>,
    /// The reversible pairs the paper found.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub reversible_pairs: Vec<[[f64; 2]; 2]>,
    /// What the paper says it found, in a sentence or two (with its data).
    pub found: Option<String>,
    /// Which settings of this experiment were chosen so that its expected
    /// structure comes out, and why.
    pub chosen: Option<String>,
}

/// `[paper]`, checked: the structure as indices into the alphabet.
#[derive(Clone, Debug, PartialEq)]
pub struct Paper {
    /// "II", "III" or "IV".
    pub table: String,
    /// The structure the paper found.
    pub structure: Structure,
    /// What the paper says it found.
    pub found: String,
    /// The settings chosen so that the expected structure comes out.
    pub chosen: String,
}

fn text(p: &Path, key: &str, v: &Option<String>) -> Result<String, ConfigError> {
    let t = v.as_deref().map(str::trim).unwrap_or_default();
    if t.is_empty() || t.chars().count() > MAX_TEXT {
        return Err(invalid(
            p,
            key,
            format!("{:?}", v.as_deref().unwrap_or("")),
            format!("give one to {MAX_TEXT} characters"),
        ));
    }
    Ok(t.to_string())
}

/// `[paper]` of `p` checked against the command alphabet (`None` when the
/// file has none).
pub fn paper(
    p: &Path,
    section: Option<&PaperSection>,
    alphabet: &[[f64; 2]],
) -> Result<Option<Paper>, ConfigError> {
    let Some(s) = section else { return Ok(None) };
    let table = s.table.clone().unwrap_or_default();
    if !TABLES.contains(&table.as_str()) {
        return Err(invalid(
            p,
            "paper.table",
            format!("{table:?}"),
            "\"II\" (unicycle), \"III\" (car-like) or \"IV\" (differential drive)",
        ));
    }
    let e = ExpectedSection {
        null_commands: s.null_commands.clone(),
        redundant_groups: s.redundant_groups.clone(),
        reversible_pairs: s.reversible_pairs.clone(),
        null: None,
        reversible: None,
    };
    Ok(Some(Paper {
        table,
        structure: super::experiment::structure_of(p, "paper", &e, alphabet)?,
        found: text(p, "paper.found", &s.found)?,
        chosen: text(p, "paper.chosen", &s.chosen)?,
    }))
}
