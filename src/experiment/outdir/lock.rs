//! The lock `.NAME.lock` beside an output, and the record in it.
//!
//! The lock file is held with `flock` (released by the OS however the
//! process ends) and holds one line of JSON, `{"diffeolab_lock": 1, "pid":
//! P, "partial": ".NAME.partial-P"}`: the process that holds (or last held)
//! it and the partial output it writes. That record is the only proof that
//! a hidden name beside an output is diffeolab's: a lock file without it
//! is the user's and is refused, never truncated or removed; a partial is
//! removed only when the lock that names it was left by a process that is
//! no longer alive.

use super::{OutError, io};
use serde::{Deserialize, Serialize};
use std::fs::{self, File};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

/// What a diffeolab lock file holds.
#[derive(Serialize, Deserialize)]
pub(super) struct Record {
    diffeolab_lock: u32,
    pid: u32,
    partial: String,
}

fn nofollow() -> i32 {
    rustix::fs::OFlags::NOFOLLOW.bits() as i32
}

fn read_all(f: &mut File) -> std::io::Result<String> {
    let mut s = String::new();
    f.seek(std::io::SeekFrom::Start(0))?;
    Read::by_ref(f).take(4096).read_to_string(&mut s)?;
    Ok(s)
}

/// The record of the lock file at `path`, if it is diffeolab's.
pub(super) fn read_record(path: &Path) -> Option<Record> {
    let mut f = fs::OpenOptions::new()
        .read(true)
        .custom_flags(nofollow())
        .open(path)
        .ok()?;
    parse(&read_all(&mut f).ok()?)
}

fn parse(text: &str) -> Option<Record> {
    serde_json::from_str::<Record>(text.trim())
        .ok()
        .filter(|r| r.diffeolab_lock == 1)
}

impl Record {
    /// The partial output this record names, beside the lock `lock`.
    pub(super) fn partial_beside(&self, lock: &Path) -> Option<PathBuf> {
        let ok = !self.partial.is_empty()
            && !self.partial.contains('/')
            && self.partial.starts_with('.')
            && self.partial.contains(".partial-");
        ok.then(|| lock.with_file_name(&self.partial))
    }

    /// Whether the process that wrote the record is gone.
    fn dead(&self) -> bool {
        self.pid == std::process::id() || !Path::new("/proc").join(self.pid.to_string()).exists()
    }
}

/// An exclusive lock on `.NAME.lock`, with the partial output it records;
/// the lock file is removed on drop.
pub(super) struct Lock {
    path: PathBuf,
    file: File,
    /// Where this process writes its partial output (it does not exist yet).
    pub(super) partial: PathBuf,
}

/// Why a lock could not be taken.
fn busy(flag: &'static str, target: &Path, lock: &Path) -> OutError {
    OutError::Refused {
        flag,
        path: target.to_path_buf(),
        why: format!(
            "another diffeolab process is writing it now (lock {}); wait for it to finish or choose another {flag}",
            lock.display()
        ),
    }
}

fn foreign(flag: &'static str, target: &Path, lock: &Path) -> OutError {
    OutError::Refused {
        flag,
        path: target.to_path_buf(),
        why: format!(
            "{} beside it is not a diffeolab lock file (diffeolab uses that name for its lock); move it away or choose another {flag} (nothing was changed)",
            lock.display()
        ),
    }
}

/// Open the lock file, creating it with our record if it is absent; the
/// text it held before when it was there (None: we created it).
fn open(path: &Path, record: &str) -> Result<Option<(File, String)>, std::io::Error> {
    let create = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .custom_flags(nofollow())
        .open(path);
    match create {
        Ok(mut f) => {
            f.write_all(record.as_bytes())?;
            Ok(Some((f, String::new())))
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let mut f = match fs::OpenOptions::new()
                .read(true)
                .write(true)
                .custom_flags(nofollow())
                .open(path)
            {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
                Err(e) => return Err(e),
            };
            // a creator writes its record right after creating the file
            let mut text = read_all(&mut f)?;
            for _ in 0..20 {
                if !text.is_empty() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(5));
                text = read_all(&mut f)?;
            }
            Ok(Some((f, if text.is_empty() { "\0".into() } else { text })))
        }
        Err(e) => Err(e),
    }
}

impl Lock {
    /// Take the lock `path` for the output `target` (given as `flag`), clean
    /// up what a dead diffeolab writer of `target` left (its recorded
    /// partial) and choose this process's partial name `.NAME.partial-PID`.
    pub(super) fn take(path: &Path, target: &Path, flag: &'static str) -> Result<Lock, OutError> {
        let name = target_name(path);
        let partial = free_partial(path, &name)?;
        let record = serde_json::to_string(&Record {
            diffeolab_lock: 1,
            pid: std::process::id(),
            partial: partial_name(&partial),
        })
        .expect("plain fields")
            + "\n";
        for _ in 0..8 {
            let Some((mut f, before)) = open(path, &record).map_err(io(path))? else {
                continue;
            };
            let prior = if before.is_empty() {
                None
            } else {
                Some(parse(&before).ok_or_else(|| foreign(flag, target, path))?)
            };
            match f.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => return Err(busy(flag, target, path)),
                Err(fs::TryLockError::Error(e)) => return Err(io(path)(e)),
            }
            // The holder before us may have removed the file after we opened it.
            let mine = f.metadata().map_err(io(path))?;
            if !fs::symlink_metadata(path)
                .is_ok_and(|m| m.ino() == mine.ino() && m.dev() == mine.dev())
            {
                continue;
            }
            if let Some(r) = prior {
                remove_left_by(&r, path);
                f.set_len(0).map_err(io(path))?;
                f.seek(std::io::SeekFrom::Start(0)).map_err(io(path))?;
                f.write_all(record.as_bytes()).map_err(io(path))?;
            }
            return Ok(Lock {
                path: path.to_path_buf(),
                file: f,
                partial,
            });
        }
        Err(io(path)(std::io::Error::other("lock file keeps changing")))
    }
}

/// Remove the partial output recorded by a writer that died holding the lock.
fn remove_left_by(r: &Record, lock: &Path) {
    let Some(p) = r.partial_beside(lock) else {
        return;
    };
    if !r.dead() {
        return;
    }
    let _ = match fs::symlink_metadata(&p) {
        Ok(m) if m.is_dir() => fs::remove_dir_all(&p),
        Ok(m) if m.is_file() => fs::remove_file(&p),
        _ => Ok(()),
    };
}

/// NAME, from the lock's `.NAME.lock`.
fn target_name(lock: &Path) -> String {
    let n = lock.file_name().expect("a lock name").to_string_lossy();
    n[1..n.len() - ".lock".len()].to_string()
}

fn partial_name(p: &Path) -> String {
    p.file_name()
        .expect("a partial name")
        .to_string_lossy()
        .into_owned()
}

/// `.NAME.partial-PID` beside the lock, or `-PID-K` when a file of that
/// name is there already (never ours to remove).
fn free_partial(lock: &Path, name: &str) -> Result<PathBuf, OutError> {
    let pid = std::process::id();
    for k in 0..100 {
        let n = if k == 0 {
            format!(".{name}.partial-{pid}")
        } else {
            format!(".{name}.partial-{pid}-{k}")
        };
        let p = lock.with_file_name(n);
        if fs::symlink_metadata(&p).is_err() {
            return Ok(p);
        }
    }
    Err(io(lock)(std::io::Error::other(
        "100 names `.NAME.partial-PID-K` beside it are taken",
    )))
}

impl Lock {
    /// Block until the lock file at `path` (a nested writer's) is free,
    /// then hold it; None when it is gone or not diffeolab's.
    pub(super) fn wait_for(path: &Path) -> Option<File> {
        read_record(path)?;
        let f = fs::OpenOptions::new()
            .read(true)
            .custom_flags(nofollow())
            .open(path)
            .ok()?;
        if let Err(fs::TryLockError::WouldBlock) = f.try_lock() {
            eprintln!(
                "waiting for the diffeolab process holding {} to finish",
                path.display()
            );
            f.lock().ok()?;
        }
        Some(f)
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        if let Ok(mine) = self.file.metadata()
            && fs::symlink_metadata(&self.path)
                .is_ok_and(|m| m.ino() == mine.ino() && m.dev() == mine.dev())
        {
            let _ = fs::remove_file(&self.path);
        }
    }
}
