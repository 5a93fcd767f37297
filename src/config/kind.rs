//! Which kind of config file a TOML file is (experiment, sweep or
//! scenario), told from its top-level keys, so that a command given the
//! wrong kind says so and names the command that takes it, instead of the
//! first key its own format does not know.

use std::path::{Path, PathBuf};

/// A config file's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// An experiment file (`scenario`, `[log]` or `runs`), for `run`,
    /// `simulate`, `learn`, `predict`, `plan`, `curve`.
    Experiment,
    /// A sweep file (`experiment` and `[[variant]]`s), for `sweep`.
    Sweep,
    /// A scenario file (`[world]`, `[robot]`, `[sensor]`), named by an
    /// experiment file.
    Scenario,
    /// None of these (or not readable TOML: the command's own reader says
    /// what is wrong).
    Unknown,
}

/// A file of the wrong kind for a command.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", file.display())]
pub struct WrongKind {
    /// The file.
    pub file: PathBuf,
    /// What it is and what to do with it.
    pub message: String,
}

/// The kind of the TOML file at `path`, from its top-level keys.
pub fn file_kind(path: &Path) -> FileKind {
    crate::bounded::read_text(path, crate::bounded::MAX_CONFIG_BYTES)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .map_or(FileKind::Unknown, |t| kind_of(&t))
}

fn kind_of(t: &toml::Table) -> FileKind {
    let has = |k: &str| t.contains_key(k);
    if has("variant") || (has("experiment") && !has("scenario") && !has("log") && !has("runs")) {
        FileKind::Sweep
    } else if has("scenario") || has("log") || has("runs") || has("duration_s") {
        FileKind::Experiment
    } else if !has("name") && (has("world") || has("robot") || has("sensor")) {
        FileKind::Scenario
    } else {
        FileKind::Unknown
    }
}

/// `path` is not a sweep or scenario file (the command takes an
/// experiment).
pub fn expect_experiment(path: &Path) -> Result<(), WrongKind> {
    let p = path.display();
    let message = match file_kind(path) {
        FileKind::Sweep => {
            format!("is a sweep file (it has [[variant]]s); run it with `diffeolab sweep {p}`")
        }
        FileKind::Scenario => format!(
            "is a scenario file ([world], [robot], [sensor]); give an experiment file, which names its scenario (`scenario = \"{}\"`)",
            path.file_name()
                .map_or(p.to_string(), |n| n.to_string_lossy().into_owned())
        ),
        FileKind::Experiment | FileKind::Unknown => return Ok(()),
    };
    Err(WrongKind {
        file: path.to_path_buf(),
        message,
    })
}

/// `path` is not an experiment or scenario file (`sweep` takes a sweep).
pub fn expect_sweep(path: &Path) -> Result<(), WrongKind> {
    let p = path.display();
    let wanted = "`sweep` takes a sweep file (`experiment = \"BASE.toml\"` and [[variant]]s, as experiments/invariance-unicycle.toml)";
    let message = match file_kind(path) {
        FileKind::Experiment => {
            format!("is an experiment file; {wanted}; run it with `diffeolab run {p}`")
        }
        FileKind::Scenario => format!(
            "is a scenario file ([world], [robot], [sensor]); {wanted}, whose base experiment names the scenario"
        ),
        FileKind::Sweep | FileKind::Unknown => return Ok(()),
    };
    Err(WrongKind {
        file: path.to_path_buf(),
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(text: &str) -> FileKind {
        kind_of(&text.parse().unwrap())
    }

    #[test]
    fn kinds_are_told_from_top_level_keys() {
        let exp = "name = \"x\"\nscenario = \"s.toml\"\nduration_s = 60.0\n";
        assert_eq!(kind(exp), FileKind::Experiment);
        assert_eq!(
            kind("name = \"x\"\nruns = [\"a.toml\"]\n"),
            FileKind::Experiment
        );
        assert_eq!(
            kind("name = \"x\"\nexperiment = \"a.toml\"\n[[variant]]\nname = \"v\"\n"),
            FileKind::Sweep
        );
        assert_eq!(
            kind("name = \"x\"\nexperiment = \"a.toml\"\n"),
            FileKind::Sweep
        );
        assert_eq!(
            kind("[world]\nobstacles = 3\n[robot]\nkind = \"unicycle\"\n"),
            FileKind::Scenario
        );
        assert_eq!(kind("name = \"x\"\n"), FileKind::Unknown);
    }
}
