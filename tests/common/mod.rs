//! Helpers shared by the end-to-end tests.
#![allow(dead_code)] // each test crate uses a subset

pub mod bag;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The binary, started in a scratch directory (one per test process): a
/// command a test runs without `--out` writes its default output there,
/// never into the checkout. Tests that need another directory set
/// `current_dir` themselves.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_diffeolab"));
    c.current_dir(scratch());
    c
}

/// The scratch directory of [`bin`], removed with the temporary files of
/// the system (kept for the life of the test process).
pub fn scratch() -> &'static Path {
    static D: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    D.get_or_init(|| tempfile::tempdir().expect("a scratch directory"))
        .path()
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

/// The rule for tests that need something outside the repository (the
/// real logs of `../shared/data`, python3 with NumPy): with `CI` set (as
/// `.ci/run` does) a missing prerequisite fails the test; elsewhere the
/// test says on stderr what it did not exercise and passes.
pub fn missing(what: &str, why: &str) {
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must provide {why}: {what} would not be exercised (see .ci/run and docs/development.md, Tests)"
    );
    eprintln!("{why} missing: {what} not exercised");
}

/// Whether python3 with NumPy is here (see [`missing`] for the rule).
pub fn have_numpy(what: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        missing(what, "python3 with numpy");
    }
    ok
}

/// A file (or bag directory) of the shared real-log data:
/// `$DIFFEOLAB_DATA/name`, else `../shared/data/name` beside the checkout
/// (see [`missing`] for the rule when it is absent).
pub fn data(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("DIFFEOLAB_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let p = dir.join(name);
    if p.exists() {
        Some(p)
    } else {
        missing(&format!("the tests on {name}"), &p.display().to_string());
        None
    }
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

/// A result file's bytes as two runs must agree on them: all of them, but
/// for `summary.json` without its `"timings"` line (wall times, the one
/// part that is not reproducible).
pub fn result_bytes(p: &Path) -> Vec<u8> {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    if p.file_name().is_some_and(|n| n == "summary.json") {
        let text = String::from_utf8(bytes).expect("summary.json is UTF-8");
        return diffeolab::experiment::stages::without_timings(&text).into_bytes();
    }
    bytes
}

/// Where proptest keeps the failures it finds: `NAME.proptest-regressions`
/// beside the test file, replayed first on later runs. With `CI` set the
/// file is only read: a CI run never writes into the checkout.
pub fn proptest_persistence() -> Option<Box<dyn proptest::test_runner::FailurePersistence>> {
    let file =
        proptest::test_runner::FileFailurePersistence::SourceParallel("proptest-regressions");
    if std::env::var_os("CI").is_some() {
        Some(Box::new(ReadOnly(file)))
    } else {
        Some(Box::new(file))
    }
}

/// A failure persistence that replays the saved failures and saves none.
#[derive(Debug, Clone, PartialEq)]
struct ReadOnly(proptest::test_runner::FileFailurePersistence);

impl proptest::test_runner::FailurePersistence for ReadOnly {
    fn load_persisted_failures2(
        &self,
        source_file: Option<&'static str>,
    ) -> Vec<proptest::test_runner::PersistedSeed> {
        self.0.load_persisted_failures2(source_file)
    }

    fn save_persisted_failure2(
        &mut self,
        _: Option<&'static str>,
        seed: proptest::test_runner::PersistedSeed,
        value: &dyn std::fmt::Debug,
    ) {
        eprintln!("CI: not saving the failing case (seed {seed}): {value:?}");
    }

    fn box_clone(&self) -> Box<dyn proptest::test_runner::FailurePersistence> {
        Box::new(self.clone())
    }

    fn eq(&self, other: &dyn proptest::test_runner::FailurePersistence) -> bool {
        other.as_any().downcast_ref::<Self>() == Some(self)
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
