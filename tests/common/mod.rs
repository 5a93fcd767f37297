//! Helpers shared by the end-to-end tests.
#![allow(dead_code)] // each test crate uses a subset

pub mod bag;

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

/// Whether python3 with NumPy is here. CI must have it (`.ci/run` installs
/// it): there a missing NumPy is a failure, elsewhere the test is skipped.
pub fn have_numpy(what: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var("CI").is_err(),
            "CI must provide python3 with numpy (see .ci/run)"
        );
        eprintln!("numpy not installed: {what} not exercised");
    }
    ok
}

/// The sorted names of the entries of `dir`.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
