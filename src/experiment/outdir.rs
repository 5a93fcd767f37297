//! Output directories that never lose a user's file.
//!
//! [`OutDir::prepare`] runs before any work and refuses (each with its
//! reason):
//! * the current directory or one of its ancestors, the home directory or
//!   one of its ancestors, the root;
//! * a path that is a file or a symbolic link;
//! * an existing, non-empty directory that diffeolab did not write whole:
//!   every file in it must be listed in its marker [`MARKER`] (written with
//!   each output: the command kind and the files), or — for outputs written
//!   before the marker existed — be one of the names that command kind
//!   writes, with its main file present; a directory nested inside that is
//!   an output of its own (a `predict/` inside a run) counts by its own
//!   marker;
//! * a second writer of the same path while one runs (a lock file
//!   `.NAME.lock` beside it, held with `flock`, released by the OS however
//!   the process ends).
//!
//! Results are written into `.NAME.partial-PID` beside the directory and,
//! when whole, swapped with the old output in one atomic step
//! (`renameat2(RENAME_EXCHANGE)`; two renames where the file system cannot
//! exchange); the old output is removed after. An error, or a drop before
//! [`OutDir::commit`], removes the partial directory; partial directories
//! left by killed runs are removed by the next writer of the same path.

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fs::{self, File};
use std::path::{Component, Path, PathBuf};

/// The marker file in every output directory.
pub const MARKER: &str = ".diffeolab-output.json";

/// Which command wrote an output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `run` and `learn` (tables, report, summary.json, plots).
    Run,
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
}

impl Kind {
    /// The name in the marker.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Predict => "predict",
            Kind::Sweep => "sweep",
            Kind::Analyse => "analyse",
            Kind::Fit => "fit",
            Kind::Plan => "plan",
            Kind::Curve => "curve",
        }
    }

    fn from_name(s: &str) -> Option<Kind> {
        [
            Kind::Run,
            Kind::Predict,
            Kind::Sweep,
            Kind::Analyse,
            Kind::Fit,
            Kind::Plan,
            Kind::Curve,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }

    /// The file every output of this kind has.
    fn main_file(self) -> &'static str {
        match self {
            Kind::Run => "summary.json",
            Kind::Predict => "prediction.json",
            Kind::Sweep => "sweep.json",
            Kind::Analyse | Kind::Fit => "summary.json",
            Kind::Plan => "plan.json",
            Kind::Curve => "curve.json",
        }
    }

    /// Files an output of this kind written before the marker existed may hold.
    fn legacy_names(self) -> &'static [&'static str] {
        match self {
            Kind::Run => &[
                "summary.json",
                "report.md",
                "distance.csv",
                "anti_distance.csv",
                "plots/distance.png",
                "plots/anti_distance.png",
                "plots/diffeomorphisms.png",
                "plots/uncertainty.png",
                "plots/scan_popcode.png",
                "plots/world.png",
                "plots/prediction.png",
                "plots/scan_prediction.png",
                "plots/observation.png",
            ],
            Kind::Predict => &["prediction.json", "prediction.png"],
            Kind::Sweep => &["sweep.md", "sweep.csv", "sweep.json", "sweep.png"],
            Kind::Analyse | Kind::Fit | Kind::Plan | Kind::Curve => &[],
        }
    }
}

/// Why an output path was refused or could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutError {
    /// The path is not a safe place for results.
    #[error("{flag} {path}: {why}")]
    Refused {
        /// The flag that gave it (`--out`, `--state`).
        flag: &'static str,
        /// The path as given.
        path: PathBuf,
        /// Why, and what to do instead.
        why: String,
    },
    /// The OS refused an operation.
    #[error("{path}: {cause}")]
    Io {
        /// The path operated on.
        path: PathBuf,
        /// The OS error.
        cause: std::io::Error,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> OutError + '_ {
    move |cause| OutError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

#[derive(Serialize, Deserialize)]
struct Marker {
    written_by: String,
    kind: String,
    files: Vec<String>,
}

/// Absolute, with symbolic links of the existing part resolved; the
/// missing part is taken as written (it may not contain `.` or `..`).
fn resolve(given: &Path) -> Result<PathBuf, String> {
    let cwd = std::env::current_dir().map_err(|e| format!("no current directory: {e}"))?;
    let abs = cwd.join(given);
    let mut base = abs.clone();
    let mut tail = Vec::new();
    while fs::symlink_metadata(&base).is_err() {
        match base.components().next_back() {
            Some(Component::Normal(n)) => {
                tail.push(n.to_os_string());
                base.pop();
            }
            _ => return Err("has `..` after a directory that does not exist".into()),
        }
    }
    let mut p = fs::canonicalize(&base).map_err(|e| format!("{}: {e}", base.display()))?;
    if tail.is_empty() && fs::symlink_metadata(&abs).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err("is a symbolic link; give the directory it points to".into());
    }
    p.extend(tail.iter().rev());
    Ok(p)
}

/// Refuse the root, the current and the home directory and their ancestors.
fn refuse_precious(p: &Path) -> Result<(), String> {
    if p.parent().is_none() {
        return Err("is the root directory; give a directory for the results".into());
    }
    if let Ok(cwd) = std::env::current_dir().and_then(fs::canonicalize)
        && cwd.starts_with(p)
    {
        return Err(if cwd == p {
            "is the current directory; give a new or a results directory, e.g. --out results/NAME"
                .into()
        } else {
            format!(
                "contains the current directory {}; give a new or a results directory",
                cwd.display()
            )
        });
    }
    if let Some(home) = std::env::var_os("HOME").and_then(|h| fs::canonicalize(h).ok())
        && home.starts_with(p)
    {
        return Err(format!(
            "is the home directory {} or contains it; give a directory for the results",
            home.display()
        ));
    }
    Ok(())
}

fn read_marker(dir: &Path) -> Option<Marker> {
    let text = crate::bounded::read_text(&dir.join(MARKER), 16 << 20).ok()?;
    let m: Marker = serde_json::from_str(&text).ok()?;
    (m.written_by == "diffeolab").then_some(m)
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root)
        .unwrap_or(p)
        .to_string_lossy()
        .into_owned()
}

/// Every file in `dir` that diffeolab wrote as an output of kind `kind`;
/// else the first one it did not write.
fn check_ours(dir: &Path, kind: Kind) -> Result<(), String> {
    let marker = read_marker(dir);
    if let Some(m) = &marker {
        if m.kind != kind.name() {
            return Err(format!(
                "holds the output of `diffeolab {}`, not of `diffeolab {}`; choose another --out",
                m.kind,
                kind.name()
            ));
        }
    } else if fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .next()
        .is_some()
        && !dir.join(kind.main_file()).is_file()
    {
        return Err(format!(
            "is not empty and is not an output of `diffeolab {}` (no {MARKER} or {}); choose a new or an empty directory",
            kind.name(),
            kind.main_file()
        ));
    }
    let allowed: BTreeSet<String> = match &marker {
        Some(m) => m.files.iter().cloned().collect(),
        None => kind.legacy_names().iter().map(|s| s.to_string()).collect(),
    };
    walk(dir, dir, &allowed, marker.is_none())
}

fn walk(root: &Path, dir: &Path, allowed: &BTreeSet<String>, legacy: bool) -> Result<(), String> {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let path = e.path();
        let name = rel(root, &path);
        let t = e.file_type().map_err(|e| format!("{name}: {e}"))?;
        let ok = if t.is_dir() {
            let nested = read_marker(&path).and_then(|m| Kind::from_name(&m.kind));
            let legacy_kind = [Kind::Run, Kind::Predict]
                .into_iter()
                .find(|k| legacy && path.join(k.main_file()).is_file());
            match nested.or(legacy_kind) {
                Some(k) => {
                    check_ours(&path, k).map_err(|why| format!("{name}/ {why}"))?;
                    true
                }
                None => {
                    walk(root, &path, allowed, legacy)?;
                    true
                }
            }
        } else {
            t.is_file() && (allowed.contains(&name) || name == MARKER)
        };
        if !ok {
            return Err(format!(
                "holds `{name}`, which diffeolab did not write; move it away or choose another --out (nothing was changed)"
            ));
        }
    }
    Ok(())
}

/// An exclusive lock on `path`, released (and the file removed) on drop.
struct Lock {
    path: PathBuf,
    _file: File,
}

impl Lock {
    fn take(path: &Path, target: &Path) -> Result<Lock, OutError> {
        use std::os::unix::fs::MetadataExt;
        for _ in 0..8 {
            let f = fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(path)
                .map_err(io(path))?;
            match f.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    return Err(OutError::Refused {
                        flag: "--out",
                        path: target.to_path_buf(),
                        why: format!(
                            "another diffeolab process is writing it now (lock {}); wait for it to finish or choose another --out",
                            path.display()
                        ),
                    });
                }
                Err(fs::TryLockError::Error(e)) => return Err(io(path)(e)),
            }
            // The holder before us may have removed the file after we opened it.
            let mine = f.metadata().map_err(io(path))?;
            if fs::metadata(path).is_ok_and(|m| m.ino() == mine.ino() && m.dev() == mine.dev()) {
                return Ok(Lock {
                    path: path.to_path_buf(),
                    _file: f,
                });
            }
        }
        Err(io(path)(std::io::Error::other("lock file keeps changing")))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// A checked output directory being written; see the module doc.
pub struct OutDir {
    given: PathBuf,
    dir: PathBuf,
    tmp: PathBuf,
    kind: Kind,
    done: bool,
    _lock: Lock,
}

fn refused(given: &Path, why: String) -> OutError {
    OutError::Refused {
        flag: "--out",
        path: given.to_path_buf(),
        why,
    }
}

/// The checked place of an output: absolute path, parent and name.
fn place(given: &Path) -> Result<(PathBuf, PathBuf, String), OutError> {
    let dir = resolve(given).map_err(|w| refused(given, w))?;
    refuse_precious(&dir).map_err(|w| refused(given, w))?;
    let parent = dir.parent().expect("not the root").to_path_buf();
    let name = dir
        .file_name()
        .expect("a resolved path ends in a name")
        .to_string_lossy()
        .into_owned();
    Ok((dir, parent, name))
}

/// Remove what killed writers of `name` left in `parent` (only names of ours).
fn remove_stale(parent: &Path, name: &str) {
    let prefix = format!(".{name}.partial-");
    let Ok(rd) = fs::read_dir(parent) else { return };
    for e in rd.flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            let p = e.path();
            let _ = if p.is_dir() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
        }
    }
}

impl OutDir {
    /// Check `given` for an output of `kind`, lock it and make the partial
    /// directory to write into. Call before any work.
    pub fn prepare(given: &Path, kind: Kind) -> Result<OutDir, OutError> {
        let (dir, parent, name) = place(given)?;
        if let Ok(m) = fs::symlink_metadata(&dir) {
            if !m.is_dir() {
                return Err(refused(
                    given,
                    "is a file, not a directory; give a directory for the results".into(),
                ));
            }
            check_ours(&dir, kind)
                .map_err(|w| refused(given, format!("refusing to replace it: {w}")))?;
        }
        fs::create_dir_all(&parent).map_err(io(&parent))?;
        let lock = Lock::take(&parent.join(format!(".{name}.lock")), given)?;
        remove_stale(&parent, &name);
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        fs::create_dir(&tmp).map_err(io(&tmp))?;
        Ok(OutDir {
            given: given.to_path_buf(),
            dir,
            tmp,
            kind,
            done: false,
            _lock: lock,
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The final directory, as given.
    pub fn shown(&self) -> &Path {
        &self.given
    }

    /// Write the marker and put the output in place as a whole.
    pub fn commit(mut self) -> Result<(), OutError> {
        self.write_marker()?;
        match fs::symlink_metadata(&self.dir) {
            Err(_) => fs::rename(&self.tmp, &self.dir).map_err(io(&self.dir))?,
            Ok(m) if m.is_dir() => {
                check_ours(&self.dir, self.kind).map_err(|w| {
                    refused(&self.given, format!("changed while diffeolab ran: {w}"))
                })?;
                exchange(&self.tmp, &self.dir)?;
                fs::remove_dir_all(&self.tmp).map_err(io(&self.tmp))?;
            }
            Ok(_) => {
                return Err(refused(
                    &self.given,
                    "became a file while diffeolab ran; nothing was written".into(),
                ));
            }
        }
        self.done = true;
        Ok(())
    }

    fn write_marker(&self) -> Result<(), OutError> {
        let mut files = Vec::new();
        list_files(&self.tmp, &self.tmp, &mut files).map_err(io(&self.tmp))?;
        files.sort();
        let m = Marker {
            written_by: "diffeolab".into(),
            kind: self.kind.name().into(),
            files,
        };
        let p = self.tmp.join(MARKER);
        let text = serde_json::to_string_pretty(&m).expect("plain strings") + "\n";
        fs::write(&p, text).map_err(io(&p))
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

fn list_files(root: &Path, dir: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
    for e in fs::read_dir(dir)? {
        let e = e?;
        if e.file_type()?.is_dir() {
            list_files(root, &e.path(), out)?;
        } else {
            out.push(rel(root, &e.path()));
        }
    }
    Ok(())
}

/// Swap two directories atomically; two renames where that is unsupported.
fn exchange(a: &Path, b: &Path) -> Result<(), OutError> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(()),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {
            let old = a.with_extension("old");
            fs::rename(b, &old).map_err(io(b))?;
            fs::rename(a, b).map_err(io(b))?;
            fs::rename(&old, a).map_err(io(a))
        }
        Err(e) => Err(io(b)(e.into())),
    }
}

/// A checked, locked file path for `simulate --out` (a log) or `--state`
/// (a learner state): refuses what [`OutDir::prepare`] refuses, a
/// directory, and an existing file that is not one of ours of that kind.
/// The file is written beside it and renamed.
pub struct OutFile {
    path: PathBuf,
    _lock: Lock,
}

impl OutFile {
    /// Check and lock `given`, a log file. Call before any work.
    pub fn prepare(given: &Path) -> Result<OutFile, OutError> {
        Self::prepare_as(given, is_diffeolab_log, "log")
    }

    /// Check and lock `given`, a learner state file. Call before any work.
    pub fn prepare_state(given: &Path) -> Result<OutFile, OutError> {
        Self::prepare_as(given, is_diffeolab_state, "learner state").map_err(|e| match e {
            OutError::Refused { path, why, .. } => OutError::Refused {
                flag: "--state",
                path,
                why,
            },
            e => e,
        })
    }

    fn prepare_as(given: &Path, ours: fn(&Path) -> bool, what: &str) -> Result<OutFile, OutError> {
        let (path, parent, name) = place(given)?;
        if let Ok(m) = fs::symlink_metadata(&path) {
            if !m.is_file() {
                return Err(refused(
                    given,
                    format!("exists and is not a regular file; give a {what} file name"),
                ));
            }
            if !ours(&path) {
                return Err(refused(
                    given,
                    format!(
                        "exists and is not a diffeolab {what}; refusing to overwrite it (nothing was changed)"
                    ),
                ));
            }
        }
        fs::create_dir_all(&parent).map_err(io(&parent))?;
        let lock = Lock::take(&parent.join(format!(".{name}.lock")), given)?;
        remove_stale(&parent, &name);
        Ok(OutFile { path, _lock: lock })
    }

    /// The file to write.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write the file with `write` into `.NAME.partial-PID` beside it and
    /// rename it into place once complete (removed if `write` fails).
    pub fn write_with<E: std::fmt::Display>(
        &self,
        write: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<(), OutError> {
        let name = self
            .path
            .file_name()
            .expect("a checked name")
            .to_string_lossy();
        let tmp = self
            .path
            .with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let done = write(&tmp).map_err(|e| OutError::Io {
            path: tmp.clone(),
            cause: std::io::Error::other(e.to_string()),
        });
        let done = done.and_then(|_| fs::rename(&tmp, &self.path).map_err(io(&self.path)));
        if done.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        done
    }
}

fn is_diffeolab_state(path: &Path) -> bool {
    crate::state_file::StateFile::read_meta(path).is_ok()
}

fn is_diffeolab_log(path: &Path) -> bool {
    let Ok(f) = crate::bounded::open_regular(path) else {
        return false;
    };
    let mut lines = crate::bounded::Lines::new(std::io::BufReader::new(f), 1 << 20);
    let Some(Ok(first)) = lines.next() else {
        return false;
    };
    serde_json::from_str::<serde_json::Value>(&first)
        .is_ok_and(|v| v.get("format").and_then(|f| f.as_str()) == Some("diffeolab-log"))
}
