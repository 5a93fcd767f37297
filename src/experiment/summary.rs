//! The machine-readable results as types: `summary.json` ([`Summary`], or
//! [`CombinedSummary`] for a combined experiment), `prediction.json`
//! ([`PredictionFile`]) and `sweep.json` ([`SweepSummary`]). Each
//! serialises (serde_json, fields in declaration order) to exactly the
//! file it names and reads back from it, so tools and tests use fields, not
//! strings.
//!
//! In `summary.json` and `sweep.json` a command is written [`Cmd`]-style,
//! integer values as integers (`[0, -1]`, `[0.5, 1]`); `prediction.json`
//! writes [`Command`]s as they are (`[0.0, -1.0]`). Table values are
//! rounded to 6 decimals. A non-finite number is written as `null` (as
//! serde_json does).

use super::check::Single;
use super::output::r6;
use super::pipeline::Outcome;
use super::sweep::{Sweep, SweepOutcome};
use crate::command::Command;
use crate::structure::Structure;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A command in `summary.json` and `sweep.json`: its two values, an
/// integer value (below 10^15) written as an integer.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Cmd(pub Command);

impl Cmd {
    /// Its values.
    pub fn values(self) -> [f64; 2] {
        self.0.values()
    }
}

impl From<[f64; 2]> for Cmd {
    fn from(u: [f64; 2]) -> Self {
        Cmd(Command(u))
    }
}

impl From<&[f64; 2]> for Cmd {
    fn from(u: &[f64; 2]) -> Self {
        Cmd(Command(*u))
    }
}

impl PartialEq<[f64; 2]> for Cmd {
    fn eq(&self, u: &[f64; 2]) -> bool {
        self.values() == *u
    }
}

impl std::fmt::Display for Cmd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl Serialize for Cmd {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(2)?;
        for v in self.values() {
            if v.fract() == 0.0 && v.abs() < 1e15 {
                t.serialize_element(&(v as i64))?;
            } else {
                t.serialize_element(&v)?;
            }
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Cmd {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        <[f64; 2]>::deserialize(d).map(Cmd::from)
    }
}

fn cmds(a: &[[f64; 2]], js: impl IntoIterator<Item = usize>) -> Vec<Cmd> {
    js.into_iter().map(|j| Cmd::from(a[j])).collect()
}

fn rounded(m: &[Vec<f64>]) -> Vec<Vec<f64>> {
    m.iter()
        .map(|r| r.iter().map(|&x| r6(x)).collect())
        .collect()
}

fn per_command(a: &[[f64; 2]], values: &[f64]) -> Vec<CommandValue> {
    a.iter()
        .zip(values)
        .map(|(u, &d)| CommandValue {
            command: u.into(),
            value: r6(d),
        })
        .collect()
}

/// A command structure, commands by value.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StructureSummary {
    /// Null commands.
    pub null_commands: Vec<Cmd>,
    /// Redundant groups.
    pub redundant_groups: Vec<Vec<Cmd>>,
    /// Reversible pairs.
    pub reversible_pairs: Vec<(Cmd, Cmd)>,
}

impl StructureSummary {
    /// `s` with the commands of alphabet `a`.
    pub fn new(s: &Structure, a: &[[f64; 2]]) -> Self {
        StructureSummary {
            null_commands: cmds(a, s.null_commands.iter().copied()),
            redundant_groups: s
                .redundant_groups
                .iter()
                .map(|g| cmds(a, g.iter().copied()))
                .collect(),
            reversible_pairs: s
                .reversible_pairs
                .iter()
                .map(|&(j, k)| (a[j].into(), a[k].into()))
                .collect(),
        }
    }
}

/// A value per command (`{"command": [a, b], "value": x}`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandValue {
    /// The command.
    pub command: Cmd,
    /// Its value.
    pub value: f64,
}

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
}

impl Summary {
    /// The summary of run `o` of `exp`.
    pub fn new(exp: &Single, o: &Outcome) -> Self {
        let a = &exp.alphabet;
        let d = exp.encoding.domain();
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
            tuples_per_command: a
                .iter()
                .zip(&o.counts)
                .map(|(u, &c)| CommandTuples {
                    command: u.into(),
                    tuples: c,
                })
                .collect(),
            frames: o.tuple_stats.frames,
            tuples: o.tuple_stats.tuples,
            dropped_command_change: o.tuple_stats.dropped_command_change,
            dropped_contact: o.tuple_stats.dropped_contact,
            contact_frames: o.contacts,
            duration_s: exp.duration_s,
            tuple_interval_frames: exp.interval_frames,
            domain: DomainSummary {
                rows: d.rows.len,
                cols: d.cols.len,
                rows_wrap: d.rows.wraps,
                cols_wrap: d.cols.wraps,
            },
            sensor: exp.scenario.sensor.describe(),
            search_radius_cells: [exp.window.rows, exp.window.cols],
            learner_images: if exp.images_u8 { "u8" } else { "f32" }.to_string(),
            contrast: exp.contrast,
            estimator_bytes: o.estimator_bytes,
            structure: StructureSummary::new(&o.structure, a),
            log: exp.real.as_ref().map(|real| {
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
                }
            }),
            method: exp.method.name().to_string(),
            gamma_scale: r6(o.tau as f64),
            methods: o
                .analyses
                .iter()
                .map(|an| {
                    let m = MethodSummary {
                        structure: StructureSummary::new(&an.structure, a),
                        matches_expected: an.matches_expected,
                        identity_distance: per_command(a, &an.tables.identity),
                        distance: rounded(&an.tables.distance),
                        anti_distance: rounded(&an.tables.anti_distance),
                    };
                    (an.method.name().to_string(), m)
                })
                .collect(),
            prediction: o.prediction.as_ref().map(|p| PredictionSummary {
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
            }),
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

/// A base command and what it became in a sweep variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandPair {
    /// In the base run.
    pub base: Cmd,
    /// In the variant.
    pub variant: Cmd,
}

/// The base run of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepBase {
    /// Its alphabet.
    pub commands: Vec<Cmd>,
    /// The structure found.
    pub structure: StructureSummary,
    /// The expected structure.
    pub expected: StructureSummary,
    /// Whether they are equal.
    pub matches_expected: bool,
}

/// One variant of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantSummary {
    /// Variant name.
    pub name: String,
    /// `commands`, `observations`, `domain` or `control`.
    pub kind: String,
    /// The nuisance, in words.
    pub nuisance: String,
    /// Whether the structure is preserved.
    pub preserved: bool,
    /// The structure found (variant commands).
    pub structure: StructureSummary,
    /// The expected structure, mapped through the nuisance.
    pub expected: StructureSummary,
    /// Whether it found exactly what the base run found.
    pub same_as_base: bool,
    /// Spearman ρ of D_cmd with the base run's.
    pub rank_correlation_distance: Option<f64>,
    /// Spearman ρ of A_cmd with the base run's.
    pub rank_correlation_anti_distance: Option<f64>,
    /// Base commands and the variant's.
    pub commands: Vec<CommandPair>,
    /// Tuples learned.
    pub tuples: u64,
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub sweep: String,
    /// Its description.
    pub description: String,
    /// The base experiment.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// The method of the tables.
    pub method: String,
    /// Training frames.
    pub frames: u64,
    /// The base run.
    pub base: SweepBase,
    /// Whether every nuisance (controls aside) preserved the structure.
    pub all_nuisances_preserved: bool,
    /// The variants.
    pub variants: Vec<VariantSummary>,
}

impl SweepSummary {
    /// The summary of sweep `s`'s outcome `o`.
    pub fn new(s: &Sweep, o: &SweepOutcome) -> Self {
        let b = &s.base;
        SweepSummary {
            sweep: s.name.clone(),
            description: s.description.clone(),
            experiment: b.name.clone(),
            seed: b.seed,
            method: b.method.name().to_string(),
            frames: b.frames,
            base: SweepBase {
                commands: b.alphabet.iter().map(Cmd::from).collect(),
                structure: StructureSummary::new(&o.base.structure, &b.alphabet),
                expected: StructureSummary::new(&b.expected, &b.alphabet),
                matches_expected: o.base.matches_expected,
            },
            all_nuisances_preserved: super::sweep_output::all_nuisances_preserved(o),
            variants: o
                .variants
                .iter()
                .map(|r| {
                    let a = &r.exp.alphabet;
                    VariantSummary {
                        name: r.variant.name.clone(),
                        kind: r.variant.kind.name().to_string(),
                        nuisance: r.variant.description.clone(),
                        preserved: r.preserved,
                        structure: StructureSummary::new(&r.outcome.structure, a),
                        expected: StructureSummary::new(&r.exp.expected, a),
                        same_as_base: r.same_as_base,
                        rank_correlation_distance: r.rank_distance.map(r6),
                        rank_correlation_anti_distance: r.rank_anti_distance.map(r6),
                        commands: b
                            .alphabet
                            .iter()
                            .enumerate()
                            .map(|(j, u)| CommandPair {
                                base: u.into(),
                                variant: a[r.relabel.index[j]].into(),
                            })
                            .collect(),
                        tuples: r.outcome.tuple_stats.tuples,
                    }
                })
                .collect(),
        }
    }

    /// The variant named `name`.
    pub fn variant(&self, name: &str) -> Option<&VariantSummary> {
        self.variants.iter().find(|v| v.name == name)
    }

    /// The text written to `sweep.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summaries serialise") + "\n"
    }
}

/// `(name, value)` pairs as a JSON object, keeping their order.
mod in_order {
    use serde::de::{MapAccess, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::marker::PhantomData;

    pub fn serialize<T: Serialize, S: Serializer>(
        v: &[(String, T)],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_map(v.iter().map(|(k, x)| (k, x)))
    }

    pub fn deserialize<'de, T: Deserialize<'de>, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(String, T)>, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Vec<(String, T)>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(e) = m.next_entry()? {
                    out.push(e);
                }
                Ok(out)
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

/// f32 values written as f64 (as `serde_json::json!` writes them: the
/// f64 of the f32, e.g. `0.05000000074505806`); `null` (a non-finite
/// value) read back as +∞.
mod wide {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Values that widen to f64 for writing.
    pub trait Wide: Sized {
        /// As written.
        type Out: Serialize + for<'de> Deserialize<'de>;
        /// Widen.
        fn widen(&self) -> Self::Out;
        /// Back.
        fn narrow(o: Self::Out) -> Self;
    }

    impl Wide for f32 {
        type Out = Option<f64>;
        fn widen(&self) -> Option<f64> {
            Some(*self as f64)
        }
        fn narrow(o: Option<f64>) -> f32 {
            o.map_or(f32::INFINITY, |v| v as f32)
        }
    }

    impl<T: Wide> Wide for Vec<T> {
        type Out = Vec<T::Out>;
        fn widen(&self) -> Self::Out {
            self.iter().map(Wide::widen).collect()
        }
        fn narrow(o: Self::Out) -> Self {
            o.into_iter().map(T::narrow).collect()
        }
    }

    pub fn serialize<T: Wide, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
        v.widen().serialize(s)
    }

    pub fn deserialize<'de, T: Wide, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
        T::Out::deserialize(d).map(T::narrow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_are_written_with_integer_values_as_integers() {
        let j = |u: [f64; 2]| serde_json::to_string(&Cmd::from(u)).unwrap();
        assert_eq!(j([0.0, -1.0]), "[0,-1]");
        assert_eq!(j([0.5, -0.0]), "[0.5,0]");
        assert_eq!(j([2.25, f64::NAN]), "[2.25,null]");
        let back: Cmd = serde_json::from_str("[0,-1.5]").unwrap();
        assert_eq!(back, [0.0, -1.5]);
        assert_eq!(back.to_string(), "(0, -1.5)");
    }

    #[test]
    fn method_tables_keep_their_order_and_images_widen() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct M {
            #[serde(with = "in_order")]
            m: Vec<(String, u8)>,
            #[serde(with = "wide")]
            g: Vec<f32>,
        }
        let m = M {
            m: vec![("b".into(), 1), ("a".into(), 2)],
            g: vec![0.05, f32::INFINITY],
        };
        let text = serde_json::to_string(&m).unwrap();
        assert_eq!(
            text,
            r#"{"m":{"b":1,"a":2},"g":[0.05000000074505806,null]}"#
        );
        assert_eq!(serde_json::from_str::<M>(&text).unwrap(), m);
    }
}
