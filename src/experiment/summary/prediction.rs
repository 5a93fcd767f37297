//! `prediction.json` of `diffeolab predict`: [`PredictionFile`].

use super::{DomainSummary, wide};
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
    /// The frame of the true observation after this step (`null` past the
    /// end of the held-out data).
    #[serde(default)]
    pub truth_frame: Option<u64>,
    /// Whether the held-out data really held this step's commands up to
    /// here (without a contact): only then is `truth` what the sequence
    /// leads to; otherwise it is what the data did instead.
    #[serde(default)]
    pub truth_follows_sequence: bool,
    /// Mean |prediction − truth| on known cells (`null` when none is known).
    #[serde(default)]
    pub error: Option<f64>,
    /// Mean |start − truth| on the same cells ("nothing changes").
    #[serde(default)]
    pub baseline_error: Option<f64>,
}

/// The shapes of the image arrays: `start` (H, W), the others (steps, H,
/// W); flattened row-major (`y[r * W + c]`), as the domain's cells.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Shapes {
    /// Of `start`.
    pub start: Vec<usize>,
    /// Of `predicted`.
    pub predicted: Vec<usize>,
    /// Of `gamma`.
    pub gamma: Vec<usize>,
    /// Of `truth`.
    pub truth: Vec<usize>,
}

/// A range-finder's scans decoded from the population code, metres per
/// population-code row (`null`: no reading, or an uncertain prediction).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Ranges {
    /// Each row's direction on the robot, radians (mean of its beams).
    pub angles_rad: Vec<f64>,
    /// The start scan.
    pub start_m: Vec<Option<f64>>,
    /// Predicted after each step (rows whose peak cell is known only).
    pub predicted_m: Vec<Vec<Option<f64>>>,
    /// The true scan after each step.
    pub truth_m: Vec<Vec<Option<f64>>>,
}

/// `prediction.json` of `diffeolab predict`. Images are flattened
/// row-major with their [`Shapes`]; they are written as f64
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
    /// The domain of the images.
    #[serde(default)]
    pub domain: Option<DomainSummary>,
    /// The shapes of `start`, `predicted`, `gamma` and `truth`.
    #[serde(default)]
    pub shapes: Shapes,
    /// One step is one tuple interval: this many frames…
    #[serde(default)]
    pub step_frames: usize,
    /// …and this many seconds.
    #[serde(default)]
    pub step_s: f64,
    /// The true held-out observation after each step.
    #[serde(with = "wide", default)]
    pub truth: Vec<Vec<f32>>,
    /// For range-finders, the start, predicted and true scans in metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranges: Option<Ranges>,
}

impl PredictionFile {
    /// The text written to `prediction.json` (one line).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("predictions serialise") + "\n"
    }
}
