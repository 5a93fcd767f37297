//! The key tables against the TOML structs: every key a struct accepts is
//! in a table and every table key is accepted. The structs' own field
//! lists come from serde: a key no struct knows makes `deny_unknown_fields`
//! name every field the struct expects.

use super::{FileKind, Key, Range, all};
use crate::config::file::{ExperimentFile, ScenarioFile, SweepFile};
use std::collections::BTreeSet;

/// The fields serde lists for the table at `path` ("" the top level) of
/// the file kind, found by putting an unknown key there.
fn fields(file: FileKind, path: &str) -> BTreeSet<String> {
    let mut doc = String::new();
    if path.is_empty() {
        doc.push_str("0unknown = 1\n");
    } else {
        // Open each table on the way; an array of tables with [[...]].
        let parts: Vec<&str> = path.split('.').collect();
        for i in 0..parts.len() {
            let p = parts[..=i].join(".");
            let array = matches!(p.as_str(), "sensor.occlusions" | "variant");
            if array {
                doc.push_str(&format!("[[{p}]]\n"));
            } else {
                doc.push_str(&format!("[{p}]\n"));
            }
        }
        doc.push_str("0unknown = 1\n");
    }
    let err = match file {
        FileKind::Scenario => toml::from_str::<ScenarioFile>(&doc).err(),
        FileKind::Experiment => toml::from_str::<ExperimentFile>(&doc).err(),
        FileKind::Sweep => toml::from_str::<SweepFile>(&doc).err(),
    }
    .unwrap_or_else(|| panic!("{doc}: an unknown key was accepted"))
    .to_string();
    let listed = err
        .split_once("expected")
        .unwrap_or_else(|| panic!("{doc}: no field list in {err}"))
        .1;
    let out: BTreeSet<String> = listed
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    assert!(!out.is_empty(), "{doc}: no fields in {err}");
    out
}

/// What the tables say the table at `path` holds: its keys' last parts
/// and the names of the tables inside it.
fn tabled(file: FileKind, path: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for k in all().filter(|k| k.file == file) {
        let s = k.section();
        if s == path {
            out.insert(k.name.rsplit('.').next().unwrap_or(k.name).to_string());
        } else if path.is_empty() {
            out.insert(s.split('.').next().unwrap_or(s).to_string());
        } else if let Some(rest) = s.strip_prefix(&format!("{path}.")) {
            out.insert(rest.split('.').next().unwrap_or(rest).to_string());
        }
    }
    out
}

/// Every table of each file kind, by the tables' names.
fn paths(file: FileKind) -> BTreeSet<String> {
    let mut out = BTreeSet::from([String::new()]);
    for k in all().filter(|k| k.file == file) {
        let mut s = k.section();
        while !s.is_empty() {
            out.insert(s.to_string());
            s = s.rsplit_once('.').map_or("", |(a, _)| a);
        }
    }
    out
}

#[test]
fn every_key_the_files_accept_is_in_the_tables_and_back() {
    for file in [FileKind::Scenario, FileKind::Experiment, FileKind::Sweep] {
        let ps = paths(file);
        assert!(ps.len() > 2, "{file:?}: {ps:?}");
        for p in &ps {
            assert_eq!(
                tabled(file, p),
                fields(file, p),
                "{file:?} [{p}]: the key table (left) and the TOML struct (right) differ"
            );
        }
    }
}

#[test]
fn every_table_the_files_have_is_walked() {
    // The experiment's sections, the scenario's and the sweep's nested
    // tables: a section the tables forgot entirely would not be walked.
    let top = |f| fields(f, "");
    for f in [FileKind::Scenario, FileKind::Experiment, FileKind::Sweep] {
        let ps = paths(f);
        for name in top(f) {
            let nested = matches!(
                (f, name.as_str()),
                (FileKind::Scenario, _)
                    | (
                        FileKind::Experiment,
                        "policy" | "popcode" | "learner" | "structure"
                    )
                    | (
                        FileKind::Experiment,
                        "expected" | "paper" | "prediction" | "planning"
                    )
                    | (FileKind::Experiment, "log" | "odometry")
                    | (FileKind::Sweep, "variant")
            );
            assert_eq!(ps.contains(&name), nested, "{f:?}: {name}");
        }
    }
}

#[test]
fn names_are_unique_and_ranges_are_sound() {
    let mut seen = BTreeSet::new();
    for k in all() {
        assert!(seen.insert((k.file as u8, k.name)), "{} twice", k.name);
        assert!(!k.meaning.is_empty() && !k.ty.is_empty(), "{}", k.name);
        match k.range {
            Range::Real { lo, hi, .. } => assert!(lo < hi, "{}", k.name),
            Range::Int { lo, hi } => assert!(lo <= hi, "{}", k.name),
            Range::Choice(c) => assert!(!c.is_empty(), "{}", k.name),
            Range::Rule(r) => assert!(!r.is_empty(), "{}", k.name),
        }
    }
}

#[test]
fn a_checked_key_reports_the_tables_range() {
    let key: &Key = &super::scenario::SENSOR_RAYS;
    let e = key
        .int(std::path::Path::new("s.toml"), 0)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "s.toml: sensor.rays = 0: must be an integer in [1, 100000]"
    );
    let shown = super::render(&[key], super::Format::Text);
    assert!(shown.contains("valid: integer in [1, 100000]"), "{shown}");
}
