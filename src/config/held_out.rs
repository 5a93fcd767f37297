//! Checks of `[prediction]`: the held-out part of a run, its horizons and
//! the known-cell bound.

use super::checked::*;
use super::defaults as default;
use super::error::{ConfigError, invalid, num};
use super::file::*;
use super::keys::experiment as key;
use super::rules::*;
use std::path::Path;

/// The run's length as `[prediction]` needs it.
#[derive(Clone, Copy)]
pub(super) struct RunLength {
    pub(super) duration_s: f64,
    pub(super) frames: u64,
    pub(super) interval_s: f64,
    pub(super) simulated: bool,
}

/// `[prediction]`: held-out frames, horizons, the known-cell bound.
pub(super) fn prediction(
    p: &Path,
    f: &ExperimentFile,
    scenario: &Scenario,
    run: RunLength,
    alphabet: &[[f64; 2]],
) -> Result<Option<Prediction>, ConfigError> {
    let RunLength {
        duration_s,
        frames,
        interval_s,
        simulated,
    } = run;
    let pr = f.prediction.clone().unwrap_or_default();
    if !pr.enabled.unwrap_or(default::PREDICTION_ENABLED) {
        return Ok(None);
    }
    let holdout_s =
        key::PREDICTION_HOLDOUT_S.real(p, pr.holdout_s.unwrap_or(default::HOLDOUT_S))?;
    holdout_within_run(p, pr.holdout_s, duration_s, simulated)?;
    let mut horizons = Vec::new();
    let given = pr.horizons.clone().unwrap_or(default::HORIZONS.to_vec());
    for (k, &h) in given.iter().enumerate() {
        horizons.push(key::PREDICTION_HORIZONS.int_at(p, k, h)?);
    }
    if horizons.is_empty() || horizons.windows(2).any(|w| w[0] >= w[1]) {
        return Err(invalid(
            p,
            "prediction.horizons",
            format!("{horizons:?}"),
            "give increasing horizons ≥ 1, e.g. [1, 2, 4, 8]",
        ));
    }
    let kb = key::PREDICTION_KNOWN_PER_STEP
        .real(p, pr.known_per_step.unwrap_or(default::KNOWN_PER_STEP))?;
    let hold_s = (horizons[horizons.len() - 1] + 1) as f64 * interval_s;
    if simulated && holdout_s < hold_s * alphabet.len() as f64 {
        return Err(invalid(
            p,
            "prediction.holdout_s",
            holdout_s,
            format!(
                "too short: holding each of the {} commands for {hold_s} s (the longest horizon plus one interval) needs at least {} s",
                alphabet.len(),
                hold_s * alphabet.len() as f64
            ),
        ));
    }
    // Training and held-out frames together stay within MAX_FRAMES.
    let holdout_frames = if simulated {
        frames_of(
            p,
            "prediction.holdout_s",
            holdout_s,
            scenario.rate_hz,
            MAX_FRAMES - frames as f64,
        )?
    } else {
        0
    };
    Ok(Some(Prediction {
        holdout_frames,
        horizons,
        known_per_step: kb as f32,
        subcell: pr.subcell.unwrap_or(default::SUBCELL),
        null_identity: pr.null_identity.unwrap_or(default::NULL_IDENTITY),
    }))
}

/// A given `prediction.holdout_s` of a simulation is shorter than its
/// training run (`duration_s`).
fn holdout_within_run(
    p: &Path,
    given: Option<f64>,
    duration_s: f64,
    simulated: bool,
) -> Result<(), ConfigError> {
    let Some(h) = given else { return Ok(()) };
    if simulated && h >= duration_s {
        return Err(invalid(
            p,
            "prediction.holdout_s",
            num(h),
            format!(
                "must be shorter than the training run, duration_s = {} s (the held-out part is simulated after it)",
                num(duration_s)
            ),
        ));
    }
    Ok(())
}
