//! `summary.json`: [`Summary`] of one run, [`CombinedSummary`] of a
//! combined experiment.

use super::r6;
use super::{
    Cmd, CommandValue, DetectionSummary, StructureSummary, in_order, per_command, rounded,
};
use crate::config::{RealLog, Single};
use crate::domain::Domain;
use crate::experiment::pipeline::{Analysis, Outcome, PredictionOutcome};
use serde::{Deserialize, Serialize};

/// Tuples learned per command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandTuples {
    /// The command.
    pub command: Cmd,
    /// Tuples learned.
    pub tuples: u64,
}

/// The sensel domain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DomainSummary {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Whether rows wrap.
    pub rows_wrap: bool,
    /// Whether columns wrap.
    pub cols_wrap: bool,
}

/// One method's analysis of the learned maps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodSummary {
    /// The structure it finds.
    #[serde(flatten)]
    pub structure: StructureSummary,
    /// Whether that is the expected structure.
    pub matches_expected: bool,
    /// D(φ, Id) / normaliser per command.
    pub identity_distance: Vec<CommandValue>,
    /// D_cmd.
    pub distance: Vec<Vec<f64>>,
    /// A_cmd.
    pub anti_distance: Vec<Vec<f64>>,
}

/// The real log of a real-log experiment and how it became tuples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogSummary {
    /// The log file.
    pub path: String,
    /// Scans.
    pub scans: u64,
    /// Beams per scan.
    pub beams: usize,
    /// Duration, s.
    pub duration_s: f64,
    /// Median scan period, s.
    pub median_period_s: f64,
    /// Fraction of invalid readings.
    pub invalid_fraction: f64,
    /// The first held-out scan.
    pub holdout_from_scan: u64,
    /// Deadbands on |v| and |ω|.
    pub deadband: [f64; 2],
    /// Whether the deadbands come from the data.
    pub deadband_from_data: bool,
    /// Largest time gap inside a pair, s.
    pub max_gap_s: f64,
    /// Fewest pairs for a command to be learned.
    pub min_pairs: u64,
    /// Pairs dropped for a time gap.
    pub dropped_gap: u64,
    /// Pairs dropped for a rare command.
    pub dropped_rare_command: u64,
    /// Pairs dropped next to a command change.
    pub dropped_unsettled: u64,
    /// Pairs dropped after each command change.
    pub settle_pairs: u64,
    /// Pairs per command seen.
    pub pairs_per_command: Vec<LogPairs>,
    /// Messages used, per CARMEN message type or bag topic.
    #[serde(default)]
    pub messages_read: std::collections::BTreeMap<String, u64>,
    /// Messages skipped (not used), per CARMEN message type or bag topic.
    #[serde(default)]
    pub messages_skipped: std::collections::BTreeMap<String, u64>,
    /// A ROS 2 bag's topics used (empty for text logs).
    #[serde(default)]
    pub topics: Vec<LogTopic>,
    /// Where the pairs' commands come from (sent, or inferred from what).
    #[serde(default)]
    pub commands_from: String,
    /// Scans skipped for having no odometry around them in time or no
    /// command sent before them.
    #[serde(default)]
    pub scans_without_motion: u64,
    /// Field of view of the scans, degrees (given or detected).
    #[serde(default)]
    pub fov_deg: f64,
    /// Angles of the first and last beam as the log gives them, degrees
    /// (`null` when its lines do not carry them).
    #[serde(default)]
    pub angles_deg: Option<[f64; 2]>,
    /// Scans dropped: their time is before the previous scan's (absent
    /// when none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub scans_dropped_time_back: u64,
    /// Odometry messages dropped: their time is before the previous one's
    /// (absent when none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub odometry_dropped_time_back: u64,
    /// `log.period_s`: the scans were taken as evenly spaced at it
    /// (absent when the log's own times were used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_s: Option<f64>,
    /// `log.error_codes_below_m`: readings in (0, this) m were taken as
    /// the sensor's error codes (absent when 0, none).
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub error_codes_below_m: f64,
    /// Readings in that band, taken as no return (absent when the band is
    /// 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_codes: Option<u64>,
}

fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}

/// A ROS 2 bag's topic and what it was used for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogTopic {
    /// "scans", "odometry" or "commands".
    pub role: String,
    /// Topic name.
    pub topic: String,
    /// Message type.
    #[serde(rename = "type")]
    pub message_type: String,
    /// Messages read on it.
    pub messages: u64,
}

/// Pairs of one command in a real log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogPairs {
    /// The command.
    pub command: Cmd,
    /// Training pairs.
    pub training: u64,
    /// Held-out pairs.
    pub held_out: u64,
    /// Whether it is in the learned alphabet.
    pub learned: bool,
}

/// Held-out prediction of one command at one horizon.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionRow {
    /// The command.
    pub command: Cmd,
    /// Horizon, tuple intervals.
    pub horizon: usize,
    /// Mean error on known cells.
    pub error: f64,
    /// Mean error of "nothing changes" on the same cells.
    pub baseline_error: f64,
    /// As `error`, with the integer maps alone.
    pub error_integer_maps: f64,
    /// Fraction of cells known.
    pub certain_fraction: f64,
    /// Held-out samples.
    pub samples: u64,
}

/// The held-out prediction section of a summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionSummary {
    /// Per command and horizon.
    pub prediction: Vec<PredictionRow>,
    /// Held-out frames seen.
    pub prediction_holdout_frames: u64,
    /// The known-cell rule's Γ growth per step.
    pub prediction_known_per_step: Option<f64>,
}

/// `summary.json` of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Experiment name.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// The `--set KEY=VALUE` overrides applied to the experiment file
    /// (absent when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// Robot dynamics.
    pub robot: String,
    /// The command alphabet.
    pub commands: Vec<Cmd>,
    /// D(φ, Id) / normaliser per command (the method used).
    pub identity_distance: Vec<CommandValue>,
    /// D(φ, Id) in cells per command.
    pub identity_distance_cells: Vec<CommandValue>,
    /// D_cmd (the method used).
    pub distance: Vec<Vec<f64>>,
    /// A_cmd (the method used).
    pub anti_distance: Vec<Vec<f64>>,
    /// The expected structure.
    pub expected: StructureSummary,
    /// Whether the structure found is the expected one.
    pub matches_expected: bool,
    /// Tuples per command.
    pub tuples_per_command: Vec<CommandTuples>,
    /// Frames learned from.
    pub frames: u64,
    /// Tuples learned.
    pub tuples: u64,
    /// Tuples dropped for a command change.
    pub dropped_command_change: u64,
    /// Tuples dropped for a contact.
    pub dropped_contact: u64,
    /// Tuples dropped because a real log's pair had no command (dropped
    /// pairs; absent when zero).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropped_no_command: u64,
    /// Tuples dropped by the still gate (a blocked robot seen from the
    /// observations; absent when zero).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropped_still: u64,
    /// Frames with a contact.
    pub contact_frames: u64,
    /// Duration, s.
    pub duration_s: f64,
    /// Tuple interval, frames.
    pub tuple_interval_frames: usize,
    /// The sensel domain.
    pub domain: DomainSummary,
    /// The sensor.
    pub sensor: String,
    /// Search radius, rows and columns.
    pub search_radius_cells: [usize; 2],
    /// `f32` or `u8`.
    pub learner_images: String,
    /// Contrast of the structure rule.
    pub contrast: f64,
    /// Estimator memory, bytes.
    pub estimator_bytes: usize,
    /// The structure found (the method used).
    #[serde(flatten)]
    pub structure: StructureSummary,
    /// The real log (real-log experiments only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<LogSummary>,
    /// The method used.
    pub method: String,
    /// Γ scale τ.
    pub gamma_scale: f64,
    /// Every method on the same maps, in order.
    #[serde(with = "in_order")]
    pub methods: Vec<(String, MethodSummary)>,
    /// Held-out prediction (when enabled).
    #[serde(flatten)]
    pub prediction: Option<PredictionSummary>,
    /// Why the structure came out as it did (the method used), and what
    /// differs from the expected one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detection: Option<DetectionSummary>,
    /// Which commands commute (the learned maps; absent in summaries
    /// written before it was added).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commutation: Option<CommutationSummary>,
    /// Whether the motion fits the search window, and the tuple intervals
    /// tried (absent in summaries written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub search_window: Option<super::WindowSummary>,
    /// The paper's structure for this robot beside ours (`[paper]`; absent
    /// without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<super::PaperSummary>,
}

/// The commutation table `C(j,k) = D(φ_j then φ_k, φ_k then φ_j)`,
/// normalised like D_cmd, and the commuting pairs of moving commands
/// (`c · C(j,k) ≤ min(d_j, d_k)`, the redundancy rule's form, and below
/// the largest ratio break ≥ c of the sorted C; `dds::structure::commutation`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommutationSummary {
    /// `C(j,k)` / normaliser, alphabet order; symmetric, zero diagonal.
    pub table: Vec<Vec<f64>>,
    /// Commuting pairs.
    pub commuting_pairs: Vec<(Cmd, Cmd)>,
}

impl CommutationSummary {
    /// The commutation of run `o` of `exp`.
    pub fn new(exp: &Single, o: &Outcome) -> Self {
        let c = dds::structure::commutation(&o.maps, &o.tables, &o.structure, exp.contrast);
        let a = &exp.alphabet;
        CommutationSummary {
            table: rounded(&c.normalised),
            commuting_pairs: c
                .pairs
                .iter()
                .map(|&(j, k)| (a[j].into(), a[k].into()))
                .collect(),
        }
    }
}

impl Summary {
    /// The summary of run `o` of `exp`.
    pub fn new(exp: &Single, o: &Outcome) -> Self {
        let a = &exp.alphabet;
        Summary {
            experiment: exp.name.clone(),
            seed: exp.seed,
            overrides: exp.overrides.clone(),
            robot: exp.scenario.robot.dynamics().name().to_string(),
            commands: a.iter().map(Cmd::from).collect(),
            identity_distance: per_command(a, &o.tables.identity),
            identity_distance_cells: per_command(a, &o.tables.identity_raw),
            distance: rounded(&o.tables.distance),
            anti_distance: rounded(&o.tables.anti_distance),
            expected: StructureSummary::new(&exp.expected, a),
            matches_expected: o.matches_expected,
            tuples_per_command: CommandTuples::per_command(a, &o.counts),
            frames: o.tuple_stats.frames,
            tuples: o.tuple_stats.tuples,
            dropped_command_change: o.tuple_stats.dropped_command_change,
            dropped_contact: o.tuple_stats.dropped_contact,
            dropped_no_command: o.tuple_stats.dropped_no_command,
            dropped_still: o.tuple_stats.dropped_still,
            contact_frames: o.contacts,
            duration_s: exp.duration_s,
            tuple_interval_frames: exp.interval_frames,
            domain: DomainSummary::new(exp.encoding.domain()),
            sensor: exp.scenario.sensor.describe(),
            search_radius_cells: [exp.window.rows, exp.window.cols],
            learner_images: if exp.images_u8 { "u8" } else { "f32" }.to_string(),
            contrast: exp.contrast,
            estimator_bytes: o.estimator_bytes,
            structure: StructureSummary::new(&o.structure, a),
            log: exp.real.as_ref().map(|real| LogSummary::new(real, a)),
            method: exp.method.name().to_string(),
            gamma_scale: r6(o.tau as f64),
            methods: o
                .analyses
                .iter()
                .map(|an| (an.method.name().to_string(), MethodSummary::new(an, a)))
                .collect(),
            prediction: o
                .prediction
                .as_ref()
                .map(|p| PredictionSummary::new(p, exp, a)),
            detection: Some(crate::experiment::detection::summary(exp, o)),
            commutation: Some(CommutationSummary::new(exp, o)),
            search_window: Some(super::WindowSummary::new(exp, o)),
            paper: exp
                .paper
                .as_ref()
                .map(|p| super::PaperSummary::new(p, &o.structure, a)),
        }
    }

    /// The analysis of the method named `name` (`paper`, `weighted`, …).
    pub fn method(&self, name: &str) -> Option<&MethodSummary> {
        self.methods.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }

    /// D(φ, Id) / normaliser of command `u`.
    pub fn identity_distance_of(&self, u: [f64; 2]) -> Option<f64> {
        self.identity_distance
            .iter()
            .find(|e| e.command == u)
            .map(|e| e.value)
    }

    /// The text written to `summary.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summaries serialise") + "\n"
    }
}

/// `summary.json` of a combined experiment: every run's summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CombinedSummary {
    /// Combined experiment name.
    pub experiment: String,
    /// The runs' summaries, in order.
    pub runs: Vec<Summary>,
    /// Whether every run found its expected structure.
    pub matches_expected: bool,
}

impl CombinedSummary {
    /// The text written to `summary.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summaries serialise") + "\n"
    }
}

impl CommandTuples {
    /// The tuples `counts` of each command of alphabet `a`.
    fn per_command(a: &[[f64; 2]], counts: &[u64]) -> Vec<Self> {
        a.iter()
            .zip(counts)
            .map(|(u, &c)| CommandTuples {
                command: u.into(),
                tuples: c,
            })
            .collect()
    }
}

impl DomainSummary {
    /// The domain it describes.
    pub fn domain(&self) -> Domain {
        Domain::new_2d(self.rows, self.rows_wrap, self.cols, self.cols_wrap)
    }

    /// The summary of domain `d`.
    pub fn new(d: Domain) -> Self {
        DomainSummary {
            rows: d.rows.len,
            cols: d.cols.len,
            rows_wrap: d.rows.wraps,
            cols_wrap: d.cols.wraps,
        }
    }
}

impl MethodSummary {
    /// Analysis `an`, commands of alphabet `a`.
    fn new(an: &Analysis, a: &[[f64; 2]]) -> Self {
        MethodSummary {
            structure: StructureSummary::new(&an.structure, a),
            matches_expected: an.matches_expected,
            identity_distance: per_command(a, &an.tables.identity),
            distance: rounded(&an.tables.distance),
            anti_distance: rounded(&an.tables.anti_distance),
        }
    }
}

impl LogSummary {
    /// Real log `real`, learned alphabet `a`.
    fn new(real: &RealLog, a: &[[f64; 2]]) -> Self {
        let st = &real.stats;
        LogSummary {
            path: real.path.display().to_string(),
            scans: st.scans,
            beams: st.beams,
            duration_s: r6(st.duration_s),
            median_period_s: r6(st.median_period_s),
            invalid_fraction: r6(st.invalid_fraction),
            holdout_from_scan: real.holdout_from,
            deadband: [r6(real.deadband[0]), r6(real.deadband[1])],
            deadband_from_data: real.deadband_from_data,
            max_gap_s: r6(real.max_gap_s),
            min_pairs: st.min_pairs,
            dropped_gap: st.dropped_gap,
            dropped_rare_command: st.dropped_rare_command,
            dropped_unsettled: st.dropped_unsettled,
            settle_pairs: st.settle_pairs,
            pairs_per_command: st
                .pairs_per_command
                .iter()
                .map(|(u, tr, ho)| LogPairs {
                    command: u.into(),
                    training: *tr,
                    held_out: *ho,
                    learned: a.contains(u),
                })
                .collect(),
            messages_read: real.read.read.clone(),
            messages_skipped: real.read.skipped.clone(),
            topics: real
                .read
                .topics
                .iter()
                .map(|t| LogTopic {
                    role: t.role.to_string(),
                    topic: t.topic.clone(),
                    message_type: t.message_type.clone(),
                    messages: t.messages,
                })
                .collect(),
            commands_from: real.read.commands_from.clone(),
            scans_without_motion: real.read.scans_without_motion,
            fov_deg: r6(real.fov_deg),
            angles_deg: real
                .read
                .angles
                // to the f32 precision of a ROS scan's angles (90°, not 90.000003°)
                .map(|[a, b]| [a, b].map(|x| r6((x as f32).to_degrees() as f64))),
            scans_dropped_time_back: real.read.scans_time_back,
            odometry_dropped_time_back: real.read.odometry_time_back,
            period_s: real.read.period_s,
            error_codes_below_m: r6(real.source.error_codes_below as f64),
            error_codes: (real.source.error_codes_below > 0.0).then_some(real.read.error_codes),
        }
    }
}

impl PredictionSummary {
    /// Prediction outcome `p` of `exp`, commands of alphabet `a`.
    fn new(p: &PredictionOutcome, exp: &Single, a: &[[f64; 2]]) -> Self {
        PredictionSummary {
            prediction: p
                .stats
                .iter()
                .map(|st| PredictionRow {
                    command: a[st.command].into(),
                    horizon: st.horizon,
                    error: r6(st.error),
                    baseline_error: r6(st.baseline_error),
                    error_integer_maps: r6(st.error_integer_maps),
                    certain_fraction: r6(st.certain_fraction),
                    samples: st.samples,
                })
                .collect(),
            prediction_holdout_frames: p.frames,
            prediction_known_per_step: exp.prediction.as_ref().map(|p| p.known_per_step as f64),
        }
    }
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}
