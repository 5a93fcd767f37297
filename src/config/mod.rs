//! Experiment and scenario files: TOML ([`file`]) → checked config
//! ([`checked`]), every rule with its own error ([`error`]) that names the
//! file, the key, the value and what would be valid. The rest of the
//! program only sees checked values.
//!
//! Loading never reads a robot log: a `[log]` experiment loads as a
//! [`checked::LogRun`] (the log's [`checked::RealLogSpec`] and the
//! experiment's sections); [`crate::experiment::real::measure`] reads the
//! log and finishes the check right before the run.
//!
//! Dependencies go one way: `error` and `checked` are leaves; `rules`,
//! `learner`, `scenario`, `log` and `experiment` check; `read` and
//! `overrides` turn text into tables; this module holds the entry points.

pub mod checked;
pub mod continuous;
pub mod defaults;
pub mod error;
pub(crate) mod exact;
pub mod experiment;
pub mod file;
mod held_out;
pub mod keys;
pub mod kind;
pub mod learner;
pub mod log;
pub mod overrides;
pub mod paper;
pub mod planning;
pub mod preset;
pub mod read;
pub mod rules;
pub mod scenario;
#[cfg(test)]
mod tests;

pub use checked::*;
pub use error::{ConfigError, invalid, num};
pub use experiment::check_single;
pub use file::*;
pub use learner::{learner_memory_bytes, popcode_centres};
pub use overrides::Override;
pub use rules::{
    MAX_ANGULAR_RAD_S, MAX_DT_S, MAX_DURATION_S, MAX_FRAMES, MAX_LENGTH_M, MAX_OBSTACLES,
    MAX_RATE_HZ, MAX_READINGS, MAX_SIGMA_FRACTION, MAX_SPEED_M_S, MAX_STEPS, MAX_STEPS_PER_FRAME,
    MAX_UNIT_NOISE, MIN_DT_S, MIN_PLACED_FRACTION, check_name, only_keys_of,
};

use std::path::Path;

/// Load and check a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, ConfigError> {
    scenario::load_scenario_with(path, &[])
}

/// Check a scenario given as TOML text; `origin` names it in errors.
pub fn load_scenario_str(text: &str, origin: &Path) -> Result<Scenario, ConfigError> {
    scenario::check_scenario_text(text, origin, &[])
}

/// Load and check an experiment file (and its scenario, or its parts).
/// No robot log is read: see [`crate::experiment::real::measure`].
pub fn load_experiment(path: &Path) -> Result<Loaded, ConfigError> {
    load_experiment_with(path, None)
}

/// Load and check an experiment; for a real-log experiment, `log`
/// overrides the file's `log.path`.
pub fn load_experiment_with(path: &Path, log: Option<&Path>) -> Result<Loaded, ConfigError> {
    load_experiment_set(path, log, &[])
}

/// Load and check an experiment with `--set KEY=VALUE` overrides (see
/// [`overrides`]): applied to each single experiment file, or with the
/// prefix `scenario.` to its scenario file.
pub fn load_experiment_set(
    path: &Path,
    log: Option<&Path>,
    set: &[String],
) -> Result<Loaded, ConfigError> {
    let overrides = Override::parse_all(set)?;
    let mut ctx = experiment::Ctx {
        log,
        overrides: &overrides,
        chain: Vec::new(),
    };
    experiment::load_in(path, &mut ctx)
}

/// Check an experiment given as TOML text; `origin` names it in errors
/// and its directory is where the scenario and runs are looked up.
pub fn load_experiment_str(text: &str, origin: &Path) -> Result<Loaded, ConfigError> {
    load_experiment_str_set(text, origin, &[])
}

/// [`load_experiment_str`] with `--set` overrides.
pub fn load_experiment_str_set(
    text: &str,
    origin: &Path,
    set: &[String],
) -> Result<Loaded, ConfigError> {
    let overrides = Override::parse_all(set)?;
    let mut ctx = experiment::Ctx {
        log: None,
        overrides: &overrides,
        chain: Vec::new(),
    };
    experiment::check_text(origin, text, &mut ctx)
}
