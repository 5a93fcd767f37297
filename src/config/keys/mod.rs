//! The table of every configuration key: name, type, default, valid range
//! and one line of meaning. It is the one source of the ranges: the checks
//! of the numeric keys with a fixed range call [`Key::real`] and
//! [`Key::int`] on the key's entry, so the error message and
//! `diffeolab config keys` print the same range. A range that depends on
//! other keys (at most `duration_s`, below the arena side, …) is a
//! [`Range::Rule`]: its text is what the check's error says, and the check
//! stays beside the keys it compares.
//!
//! The tables are per file kind: [`scenario`] (`scenarios/*.toml`),
//! [`experiment`] and [`log`] (`experiments/*.toml`), [`sweep`]
//! (`experiments/invariance-*.toml`). A test walks the TOML structs of
//! [`super::file`] and checks that every key they accept is in a table and
//! every table key is accepted.

pub mod experiment;
pub mod log;
mod render;
pub mod scenario;
pub mod sweep;
#[cfg(test)]
mod tests;

pub use render::{Format, render};

use super::error::ConfigError;
use super::rules;
use std::path::Path;

/// Which file a key is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A scenario file (`scenarios/*.toml`; `--set scenario.KEY=…`).
    Scenario,
    /// An experiment file (`experiments/*.toml`).
    Experiment,
    /// A sweep file (`experiments/invariance-*.toml`).
    Sweep,
}

impl FileKind {
    /// How the file is named in the listing.
    pub fn describe(self) -> &'static str {
        match self {
            FileKind::Scenario => "scenario file (scenarios/*.toml; --set scenario.KEY=VALUE)",
            FileKind::Experiment => "experiment file (experiments/*.toml; --set KEY=VALUE)",
            FileKind::Sweep => "sweep file (experiments/invariance-*.toml)",
        }
    }
}

/// A key's default.
#[derive(Clone, Copy, Debug)]
pub enum Dflt {
    /// A number.
    Real(f64),
    /// An integer.
    Int(i64),
    /// A pair of integers.
    Pair([i64; 2]),
    /// A boolean.
    Bool(bool),
    /// A string value (printed quoted).
    Str(&'static str),
    /// A default that is a rule (printed as is).
    Text(&'static str),
    /// The key must be given.
    Required,
}

/// A key's valid values.
#[derive(Clone, Copy, Debug)]
pub enum Range {
    /// A finite number in `[lo, hi]`, or `(lo, hi]` when `open_lo`;
    /// `unit` is printed after the interval.
    Real {
        /// Lower end.
        lo: f64,
        /// Upper end (included).
        hi: f64,
        /// The lower end is excluded.
        open_lo: bool,
        /// Unit (may be empty).
        unit: &'static str,
    },
    /// An integer in `[lo, hi]`.
    Int {
        /// Lower end.
        lo: i64,
        /// Upper end.
        hi: i64,
    },
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// A range that depends on other keys, or a structure: the text says it.
    Rule(&'static str),
}

/// One key.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The file it is written in.
    pub file: FileKind,
    /// Dotted name as written in its file (`sensor.rays`, `duration_s`,
    /// `variant.domain.beam_warp`).
    pub name: &'static str,
    /// Its TOML type.
    pub ty: &'static str,
    /// Its default.
    pub default: Dflt,
    /// Its valid values.
    pub range: Range,
    /// One line of meaning.
    pub meaning: &'static str,
}

impl Key {
    /// The section: the part of the name before the last dot (`""` for a
    /// top-level key).
    pub fn section(&self) -> &'static str {
        self.name.rsplit_once('.').map_or("", |(s, _)| s)
    }

    /// `v` within the key's numeric range, the error naming it `key` (the
    /// key with an index, e.g. `sensor.occlusions[2].range`).
    pub fn real_as(&self, file: &Path, key: &str, v: f64) -> Result<f64, ConfigError> {
        match self.range {
            Range::Real {
                lo,
                hi,
                open_lo,
                unit,
            } => rules::within(file, key, v, lo, hi, open_lo, unit),
            _ => unreachable!("{} has no numeric range", self.name),
        }
    }

    /// `v` within the key's numeric range, else the error naming the file,
    /// the key, the value and the range.
    pub fn real(&self, file: &Path, v: f64) -> Result<f64, ConfigError> {
        self.real_as(file, self.name, v)
    }

    /// `v`, element `i` of the key's array, within its numeric range.
    pub fn real_at(&self, file: &Path, i: usize, v: f64) -> Result<f64, ConfigError> {
        self.real_as(file, &format!("{}[{i}]", self.name), v)
    }

    fn int_named(&self, file: &Path, key: &str, v: i64) -> Result<usize, ConfigError> {
        match self.range {
            Range::Int { lo, hi } => rules::count(file, key, v, lo, hi),
            _ => unreachable!("{} has no integer range", self.name),
        }
    }

    /// `v` within the key's integer range.
    pub fn int(&self, file: &Path, v: i64) -> Result<usize, ConfigError> {
        self.int_named(file, self.name, v)
    }

    /// `v`, element `i` of the key's array, within its integer range.
    pub fn int_at(&self, file: &Path, i: usize, v: i64) -> Result<usize, ConfigError> {
        self.int_named(file, &format!("{}[{i}]", self.name), v)
    }
}

/// A key of `file`.
pub(crate) const fn key(
    file: FileKind,
    name: &'static str,
    ty: &'static str,
    default: Dflt,
    range: Range,
    meaning: &'static str,
) -> Key {
    Key {
        file,
        name,
        ty,
        default,
        range,
        meaning,
    }
}

/// A number range `[lo, hi]`.
pub(crate) const fn closed(lo: f64, hi: f64, unit: &'static str) -> Range {
    Range::Real {
        lo,
        hi,
        open_lo: false,
        unit,
    }
}

/// A number range `(lo, hi]`.
pub(crate) const fn open(lo: f64, hi: f64, unit: &'static str) -> Range {
    Range::Real {
        lo,
        hi,
        open_lo: true,
        unit,
    }
}

/// An integer range.
pub(crate) const fn ints(lo: i64, hi: i64) -> Range {
    Range::Int { lo, hi }
}

/// Every key, scenario file first, in the tables' order.
pub fn all() -> impl Iterator<Item = &'static Key> {
    scenario::KEYS
        .iter()
        .chain(experiment::KEYS)
        .chain(log::KEYS)
        .chain(sweep::KEYS)
}

/// The sections a listing can be asked for, in order: `experiment` (the
/// experiment file's top-level keys), `sweep` (the sweep file's), then
/// every named section.
pub fn sections() -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for k in all() {
        let s = section_name(k);
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The name a key's section is asked for by.
pub fn section_name(k: &Key) -> String {
    match (k.section(), k.file) {
        ("", FileKind::Sweep) => "sweep".into(),
        ("", _) => "experiment".into(),
        (s, _) => s.into(),
    }
}

/// The keys of `section` (all when `None`), or an error listing the
/// sections.
pub fn select(section: Option<&str>) -> Result<Vec<&'static Key>, String> {
    let Some(s) = section else {
        return Ok(all().collect());
    };
    let keys: Vec<&Key> = all()
        .filter(|k| {
            let name = section_name(k);
            name == s || name.starts_with(&format!("{s}."))
        })
        .collect();
    if keys.is_empty() {
        return Err(format!(
            "unknown section \"{s}\"; valid sections are {}",
            sections().join(", ")
        ));
    }
    Ok(keys)
}
