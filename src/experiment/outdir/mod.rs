//! Output directories that never lose a user's file.
//!
//! [`OutDir::prepare`] runs before any work and refuses (each with its
//! reason):
//! * the current directory or one of its ancestors, the home directory or
//!   one of its ancestors, the root;
//! * a path that is a file or a symbolic link (dangling or not), or whose
//!   name is too long for the hidden names beside it;
//! * a path that is, contains or lies inside an input of the command
//!   ([`OutDir::prepare_apart`]);
//! * an existing, non-empty directory without the marker [`MARKER`]
//!   (written with each output: the command kind and the files): it is not
//!   diffeolab's;
//! * an output written by another command kind (a `run` never replaces
//!   what `merge` wrote);
//! * an output holding a file its marker does not list;
//! * a second writer of the same path while one runs (the lock
//!   `.NAME.lock` beside it, see [`lock`]), or a `.NAME.lock` that is not
//!   diffeolab's.
//!
//! A directory nested inside an output with a marker of its own (a
//! `predict/` or `analyse/` inside a run) is another output: the new output
//! carries it over, never removes it; at commit, under the lock, the old
//! output is checked again, writers of nested outputs still running are
//! waited for, and nested outputs that appeared meanwhile are carried too.
//!
//! Results are written into `.NAME.partial-PID` beside the directory and,
//! when whole, swapped with the old output in one atomic step
//! (`renameat2(RENAME_EXCHANGE)`; two renames where the file system cannot
//! exchange); the old output is removed after. When it cannot be removed
//! (an immutable file) the new output stands, and a warning names where
//! the old copy was left. An error, or a drop before [`OutDir::commit`],
//! removes the partial directory; a partial left by a killed writer is
//! removed by the next writer of the same path (the lock's record proves
//! whose it is). Nothing else beside the output is touched.

mod check;
mod lock;

pub use check::{Kind, MARKER};
use check::{Marker, check_ours, rel};
use lock::Lock;
use std::fs::{self, File};
use std::path::{Component, Path, PathBuf};

/// The longest output name: the hidden `.NAME.partial-PID-K` beside it must
/// fit the 255 bytes of a file name.
const MAX_NAME: usize = 255 - ".partial-4294967295-99".len() - 1;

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
    if fs::metadata(&base).is_err()
        && let Ok(to) = fs::read_link(&base)
    {
        return Err(format!(
            "{} is a dangling symbolic link (to {}, which does not exist); give a directory that exists or a new path",
            base.display(),
            to.display()
        ));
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

/// Refuse an output `out` (resolved) that is, contains or lies inside one
/// of `others` (flag and path: the command's inputs, or its other output).
fn refuse_overlap(out: &Path, others: &[(&str, &Path)]) -> Result<(), String> {
    for (flag, given) in others {
        let Ok(other) = fs::canonicalize(given).or_else(|_| resolve(given)) else {
            continue;
        };
        let how = if other == out {
            "is"
        } else if out.starts_with(&other) {
            "lies inside"
        } else if other.starts_with(out) {
            "contains"
        } else {
            continue;
        };
        return Err(format!(
            "{how} {flag} {}; an output and what the command reads or writes besides it must be apart: choose another path (nothing was changed)",
            given.display()
        ));
    }
    Ok(())
}

/// A checked output directory being written; see the module doc.
pub struct OutDir {
    given: PathBuf,
    dir: PathBuf,
    tmp: PathBuf,
    kind: Kind,
    /// Whether `dir` held anything when prepared.
    existed: bool,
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
fn place(given: &Path, others: &[(&str, &Path)]) -> Result<(PathBuf, PathBuf, String), OutError> {
    let dir = resolve(given).map_err(|w| refused(given, w))?;
    refuse_precious(&dir).map_err(|w| refused(given, w))?;
    refuse_overlap(&dir, others).map_err(|w| refused(given, w))?;
    let parent = dir.parent().expect("not the root").to_path_buf();
    let name = dir
        .file_name()
        .expect("a resolved path ends in a name")
        .to_string_lossy()
        .into_owned();
    if name.len() > MAX_NAME {
        return Err(refused(
            given,
            format!(
                "its name is {} bytes long; at most {MAX_NAME} (diffeolab writes the hidden `.NAME.lock` and `.NAME.partial-PID` beside it, and a file name has at most 255 bytes)",
                name.len()
            ),
        ));
    }
    Ok((dir, parent, name))
}

impl OutDir {
    /// Check `given` for an output of `kind`, lock it and make the partial
    /// directory to write into. Call before any work.
    pub fn prepare(given: &Path, kind: Kind) -> Result<OutDir, OutError> {
        Self::prepare_apart(given, kind, &[])
    }

    /// The output directory of a command with `inputs` and, when asked,
    /// its `--state` file: the state is refused when it overlaps an input
    /// or the directory, the directory when it overlaps an input.
    pub fn prepare_with_state(
        given: &Path,
        kind: Kind,
        state: Option<&Path>,
        inputs: &[(&str, &Path)],
    ) -> Result<(OutDir, Option<OutFile>), OutError> {
        let others = [inputs, &[("--out", given)]].concat();
        let state = state
            .map(|s| OutFile::prepare_state_apart(s, &others))
            .transpose()?;
        Ok((Self::prepare_apart(given, kind, inputs)?, state))
    }

    /// As [`OutDir::prepare`], refusing an output that is, contains or lies
    /// inside one of `inputs` (each with the flag that gave it).
    pub fn prepare_apart(
        given: &Path,
        kind: Kind,
        inputs: &[(&str, &Path)],
    ) -> Result<OutDir, OutError> {
        let (dir, parent, name) = place(given, inputs)?;
        let mut existed = false;
        if let Ok(m) = fs::symlink_metadata(&dir) {
            if !m.is_dir() {
                return Err(refused(
                    given,
                    "is a file, not a directory; give a directory for the results".into(),
                ));
            }
            check_ours(&dir, kind, false)
                .map_err(|w| refused(given, format!("refusing to replace it: {w}")))?;
            existed = fs::read_dir(&dir).map_err(io(&dir))?.next().is_some();
        }
        fs::create_dir_all(&parent).map_err(io(&parent))?;
        let lock = Lock::take(&parent.join(format!(".{name}.lock")), given, "--out")?;
        let tmp = lock.partial.clone();
        fs::create_dir(&tmp).map_err(io(&tmp))?;
        Ok(OutDir {
            given: given.to_path_buf(),
            dir,
            tmp,
            kind,
            existed,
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

    /// Write the marker and put the output in place as a whole, with the
    /// nested outputs of the old one carried over.
    pub fn commit(mut self) -> Result<(), OutError> {
        self.write_marker()?;
        match fs::symlink_metadata(&self.dir) {
            Err(_) => fs::rename(&self.tmp, &self.dir).map_err(io(&self.dir))?,
            Ok(m) if m.is_dir() => {
                // the nested writers' locks are held until the swap
                let (nested, _held) = self.settle_old()?;
                self.carry(&nested)?;
                exchange(&self.tmp, &self.dir)?;
                self.done = true;
                if let Err(e) = fs::remove_dir_all(&self.tmp) {
                    eprintln!(
                        "warning: {} is in place, but its old copy could not be removed ({e}); it is left in {}: remove it yourself",
                        self.given.display(),
                        self.tmp.display()
                    );
                }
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

    /// Check the old output again, waiting for the writers of outputs
    /// nested in it; its nested outputs, and the nested writers' locks.
    fn settle_old(&self) -> Result<(Vec<String>, Vec<(PathBuf, File)>), OutError> {
        let mut held: Vec<(PathBuf, File)> = Vec::new();
        loop {
            let found = check_ours(&self.dir, self.kind, !self.existed)
                .map_err(|w| refused(&self.given, format!("changed while diffeolab ran: {w}")))?;
            let new: Vec<PathBuf> = found
                .locks
                .into_iter()
                .filter(|l| !held.iter().any(|(h, _)| h == l))
                .collect();
            if new.is_empty() {
                return Ok((found.nested, held));
            }
            for l in new {
                if let Some(f) = Lock::wait_for(&l) {
                    held.push((l, f));
                }
            }
        }
    }

    /// Move the nested outputs of the old output into the new one.
    fn carry(&self, nested: &[String]) -> Result<(), OutError> {
        let mut moved: Vec<&String> = Vec::new();
        let back = |moved: &[&String]| {
            for n in moved {
                let _ = fs::rename(self.tmp.join(n), self.dir.join(n));
            }
        };
        for n in nested {
            let to = self.tmp.join(n);
            if fs::symlink_metadata(&to).is_ok() {
                back(&moved);
                return Err(refused(
                    &self.given,
                    format!(
                        "holds `{n}/`, an output of its own, and this command writes `{n}` too; move it away or choose another --out (nothing was changed)"
                    ),
                ));
            }
            let made = to
                .parent()
                .map_or(Ok(()), fs::create_dir_all)
                .and_then(|()| fs::rename(self.dir.join(n), &to));
            if let Err(e) = made {
                back(&moved);
                return Err(io(&self.dir.join(n))(e));
            }
            moved.push(n);
        }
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
            let mut old = a.as_os_str().to_owned();
            old.push(".old");
            let old = PathBuf::from(old);
            if fs::symlink_metadata(&old).is_ok() {
                return Err(io(&old)(std::io::Error::other(
                    "is in the way of swapping the output into place; move it away",
                )));
            }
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
    lock: Lock,
}

impl OutFile {
    /// Check and lock `given`, a log file. Call before any work.
    pub fn prepare(given: &Path) -> Result<OutFile, OutError> {
        Self::prepare_as(given, is_diffeolab_log, "log", "--out", &[])
    }

    /// Check and lock `given`, a learner state file. Call before any work.
    pub fn prepare_state(given: &Path) -> Result<OutFile, OutError> {
        Self::prepare_state_apart(given, &[])
    }

    /// As [`OutFile::prepare_state`], refusing a state that is, contains or
    /// lies inside one of `others` (the `--out` directory, the inputs).
    pub fn prepare_state_apart(
        given: &Path,
        others: &[(&str, &Path)],
    ) -> Result<OutFile, OutError> {
        Self::prepare_as(
            given,
            is_diffeolab_state,
            "learner state",
            "--state",
            others,
        )
        .map_err(|e| match e {
            OutError::Refused { path, why, .. } => OutError::Refused {
                flag: "--state",
                path,
                why,
            },
            e => e,
        })
    }

    fn prepare_as(
        given: &Path,
        ours: fn(&Path) -> bool,
        what: &str,
        flag: &'static str,
        others: &[(&str, &Path)],
    ) -> Result<OutFile, OutError> {
        let (path, parent, name) = place(given, others)?;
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
        let lock = Lock::take(&parent.join(format!(".{name}.lock")), given, flag)?;
        Ok(OutFile { path, lock })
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
        let tmp = &self.lock.partial;
        let done = write(tmp).map_err(|e| OutError::Io {
            path: self.path.clone(),
            cause: std::io::Error::other(e.to_string()),
        });
        let done = done.and_then(|_| fs::rename(tmp, &self.path).map_err(io(&self.path)));
        if done.is_err() {
            let _ = fs::remove_file(tmp);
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

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
