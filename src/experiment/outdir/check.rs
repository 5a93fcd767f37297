//! What an existing output directory holds, and whether this command may
//! replace it: the marker [`MARKER`] names the command kind that wrote it
//! and every file it wrote; a directory nested inside with a marker of its
//! own (a `predict/` inside a run) is another output, carried over into the
//! new one, never removed. Anything else is the user's.

use super::lock;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The marker file in every output directory.
pub const MARKER: &str = ".diffeolab-output.json";

/// Which command wrote an output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `run` and `learn` (tables, report, summary.json, plots).
    Run,
    /// `merge` (a run's files and the merged state.npz, or a fit's).
    Merge,
    /// `predict`.
    Predict,
    /// `sweep`.
    Sweep,
    /// `analyse`.
    Analyse,
    /// `fit`.
    Fit,
    /// `plan`.
    Plan,
    /// `curve`.
    Curve,
    /// `servo`.
    Servo,
}

impl Kind {
    /// The name in the marker.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Merge => "merge",
            Kind::Predict => "predict",
            Kind::Sweep => "sweep",
            Kind::Analyse => "analyse",
            Kind::Fit => "fit",
            Kind::Plan => "plan",
            Kind::Curve => "curve",
            Kind::Servo => "servo",
        }
    }
}

#[derive(Serialize, Deserialize)]
pub(super) struct Marker {
    pub(super) written_by: String,
    pub(super) kind: String,
    pub(super) files: Vec<String>,
}

fn read_marker(dir: &Path) -> Option<Marker> {
    let text = crate::bounded::read_text(&dir.join(MARKER), 16 << 20).ok()?;
    let m: Marker = serde_json::from_str(&text).ok()?;
    (m.written_by == "diffeolab").then_some(m)
}

pub(super) fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root)
        .unwrap_or(p)
        .to_string_lossy()
        .into_owned()
}

/// What an existing output holds besides its own files.
#[derive(Default)]
pub(super) struct Found {
    /// Nested outputs (relative paths), to carry over.
    pub(super) nested: Vec<String>,
    /// Lock files of nested writers (absolute paths).
    pub(super) locks: Vec<PathBuf>,
}

/// Whether `dir` may be replaced by an output of `kind`: the nested outputs
/// and lock files it holds besides the files its marker lists; else why not.
/// `unmarked`: a directory without a marker is accepted when it holds
/// nothing but nested outputs (it appeared while this command ran).
pub(super) fn check_ours(dir: &Path, kind: Kind, unmarked: bool) -> Result<Found, String> {
    let allowed: BTreeSet<String> = match read_marker(dir) {
        Some(m) if m.kind != kind.name() => {
            return Err(format!(
                "was written by `diffeolab {}`, not by `diffeolab {}` (an output is replaced only by the command that wrote it); choose another --out",
                m.kind,
                kind.name()
            ));
        }
        Some(m) => m.files.into_iter().collect(),
        None if unmarked => BTreeSet::new(),
        None => {
            return match first_file(dir, dir).map_err(|e| e.to_string())? {
                None => Ok(Found::default()),
                Some(f) => Err(format!(
                    "holds `{f}` and no {MARKER}: it is not an output of diffeolab; move its files away or choose a new or an empty directory (nothing was changed)"
                )),
            };
        }
    };
    let mut found = Found::default();
    walk(dir, dir, &allowed, &mut found)?;
    Ok(found)
}

/// The first entry (a file, or an empty directory) under `dir`, sorted.
fn first_file(root: &Path, dir: &Path) -> std::io::Result<Option<String>> {
    let mut entries: Vec<_> = fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    let Some(e) = entries.into_iter().next() else {
        return Ok(None);
    };
    let p = e.path();
    if e.file_type()?.is_dir()
        && let Some(f) = first_file(root, &p)?
    {
        return Ok(Some(f));
    }
    Ok(Some(rel(root, &p)))
}

/// Partial outputs recorded by the diffeolab lock files among `entries`.
fn recorded_partials(entries: &[fs::DirEntry]) -> BTreeSet<PathBuf> {
    entries
        .iter()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".lock"))
        .filter_map(|e| lock::read_record(&e.path())?.partial_beside(&e.path()))
        .collect()
}

fn walk(
    root: &Path,
    dir: &Path,
    allowed: &BTreeSet<String>,
    found: &mut Found,
) -> Result<(), String> {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    entries.sort_by_key(|e| e.file_name());
    let partials = recorded_partials(&entries);
    for e in entries {
        let path = e.path();
        let name = rel(root, &path);
        let t = e.file_type().map_err(|e| format!("{name}: {e}"))?;
        let ok = if partials.contains(&path) {
            true // a nested writer's, with its lock
        } else if t.is_dir() {
            if read_marker(&path).is_some() {
                found.nested.push(name.clone());
            } else {
                walk(root, &path, allowed, found)?;
            }
            true
        } else if t.is_file() && (allowed.contains(&name) || name == MARKER) {
            true
        } else if t.is_file() && lock::read_record(&path).is_some() {
            found.locks.push(path.clone());
            true
        } else {
            false
        };
        if !ok {
            return Err(format!(
                "holds `{name}`, which diffeolab did not write; move it away or choose another --out (nothing was changed)"
            ));
        }
    }
    Ok(())
}
