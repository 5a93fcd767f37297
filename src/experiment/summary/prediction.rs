//! `prediction.json` of `diffeolab predict`: [`PredictionFile`].

use super::wide;
use crate::command::Command;
use serde::{Deserialize, Serialize};

/// One step of a `predict` sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionStep {
    /// Steps so far (1 = after the first command).
    pub step: usize,
    /// The command of this step.
    pub command: Command,
    /// Fraction of cells known after this step.
    pub certain_fraction: f64,
    /// Mean Γ (each capped at 10^6).
    pub mean_gamma: f64,
}

/// `prediction.json` of `diffeolab predict`. Images are written as f64
/// (of their f32 values); a non-finite value as `null`, read back as +∞.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionFile {
    /// Experiment name.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// The frame predicted from (training frames + `--frame`).
    pub start_frame: u64,
    /// The command sequence.
    pub commands: Vec<Command>,
    /// The known-cell rule's Γ growth per step.
    #[serde(with = "wide")]
    pub known_per_step: f32,
    /// Whether values come through sub-cell flows.
    pub subcell: bool,
    /// Per step.
    pub steps: Vec<PredictionStep>,
    /// The start image.
    #[serde(with = "wide")]
    pub start: Vec<f32>,
    /// The predicted image after each step.
    #[serde(with = "wide")]
    pub predicted: Vec<Vec<f32>>,
    /// Its Γ after each step.
    #[serde(with = "wide")]
    pub gamma: Vec<Vec<f32>>,
}

impl PredictionFile {
    /// The text written to `prediction.json` (one line).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("predictions serialise") + "\n"
    }
}
