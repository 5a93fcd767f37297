//! Learning in parts: what one part of the data leaves (a [`Part`]: the
//! learner's statistics and the frames' bookkeeping), adding parts, and
//! the outcome of merged parts — what shards, `--state` and `merge` build
//! on. The whole-run pipeline is [`super::pipeline`].

use super::pipeline::{
    Extras, Outcome, RunError, calibrated_encoding, conclude, finish, simulated_frames, start,
    train,
};
use crate::config::Single;
use crate::encoding::Encoding;
use crate::sim::Frame;
use crate::tuples::TupleStats;
use dds::learn::LearnerState;
use std::time::Instant;

/// What learning on one part of the data leaves, to be merged with the
/// other parts: the learner's statistics and the bookkeeping of the frames.
#[derive(Clone, Debug)]
pub struct Part {
    /// The learner's sufficient statistics.
    pub state: LearnerState,
    /// The encoding learned with.
    pub encoding: Encoding,
    /// Tuple bookkeeping.
    pub tuple_stats: TupleStats,
    /// Frames with a contact.
    pub contacts: u64,
    /// Robot positions, every frame.
    pub trajectory: Vec<[f32; 2]>,
    /// A sample observation (the readings of the middle frame).
    pub sample_readings: Vec<f32>,
}

impl Part {
    /// Add `other` (learned after this part, on other data): statistics
    /// and counts add, trajectories follow each other, the sample stays.
    pub fn add(&mut self, other: &Part) -> Result<(), dds::learn::StateError> {
        self.state.add(&other.state)?;
        let (a, b) = (&mut self.tuple_stats, &other.tuple_stats);
        a.frames += b.frames;
        a.tuples += b.tuples;
        a.dropped_command_change += b.dropped_command_change;
        a.dropped_contact += b.dropped_contact;
        a.dropped_no_command += b.dropped_no_command;
        a.dropped_still += b.dropped_still;
        self.contacts += other.contacts;
        self.trajectory.extend_from_slice(&other.trajectory);
        Ok(())
    }
}

/// Train on every frame of `frames` (no held-out part) into a [`Part`];
/// `calibrated` is the encoding to use instead of calibrating one (the
/// same for every shard of a simulation).
pub fn learn_part<I, E>(
    exp: &Single,
    frames: I,
    calibrated: Option<Encoding>,
    mut progress: impl FnMut(u64),
) -> Result<Part, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let (encoding, mut frames, mut learner) = start(exp, frames, None, calibrated)?;
    let t = train(
        exp,
        &encoding,
        &mut frames,
        None,
        &mut *learner,
        &mut progress,
    )?;
    Ok(Part {
        state: learner.state(),
        encoding,
        tuple_stats: t.tuples.stats().clone(),
        contacts: t.contacts,
        trajectory: t.trajectory,
        sample_readings: t.sample,
    })
}

/// The outcome of merged parts: the model of their summed statistics, its
/// tables and structure (no held-out prediction: predict with the model).
pub fn conclude_part(exp: &Single, part: &Part) -> Result<Outcome, RunError> {
    let t0 = Instant::now();
    let model = finish(exp, part.state.learner(), part.tuple_stats.frames)?;
    let extras = Extras {
        encoding: part.encoding.clone(),
        tuple_stats: part.tuple_stats.clone(),
        contacts: part.contacts,
        trajectory: part.trajectory.clone(),
        sample_readings: part.sample_readings.clone(),
        learn_seconds: t0.elapsed().as_secs_f64(),
    };
    conclude(exp, model, extras, |_, _| Ok(None))
}

/// The encoding every shard of `exp` learns with: a quantile population
/// code calibrated on the first frames of shard 0 (so all shards share
/// one code, and merging them is meaningful), or the experiment's fixed
/// encoding (`None`: nothing to calibrate).
pub fn shard_encoding(exp: &Single) -> Result<Option<Encoding>, RunError> {
    let (Some(shard), Some(_)) = (exp.shard, exp.calibration_frames) else {
        return Ok(None);
    };
    let first = exp.shard_part(crate::config::Shard {
        index: 0,
        count: shard.count,
    });
    let frames = simulated_frames(&first)?.map(Ok::<Frame, std::convert::Infallible>);
    let mut frames = frames.peekable();
    let (encoding, _) = calibrated_encoding(&first, &mut frames, None)?;
    Ok(Some(encoding))
}
