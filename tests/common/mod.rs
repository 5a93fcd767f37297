//! Helpers shared by the end-to-end tests.
#![allow(dead_code)] // each test crate uses a subset

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_diffeolab"))
}

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// Run the binary with `args`, assert success, return stderr.
pub fn ok<I, S>(args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let st = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&st.stderr).to_string();
    assert!(st.status.success(), "{err}");
    err
}

/// Read a JSON result file as its type (`Summary`, `SweepSummary`, …).
pub fn read<T: serde::de::DeserializeOwned>(p: &Path) -> T {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `summary.json` in `dir`.
pub fn summary(dir: &Path) -> diffeolab::experiment::summary::Summary {
    read(&dir.join("summary.json"))
}

/// `sweep.json` in `dir`.
pub fn sweep_summary(dir: &Path) -> diffeolab::experiment::summary::SweepSummary {
    read(&dir.join("sweep.json"))
}
