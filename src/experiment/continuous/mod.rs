//! Running a continuous-command experiment (`learner.commands =
//! "continuous"`): frames with command values → tuples `(u, y0, y1)` →
//! [`dds::continuous`] model; beside it, on the same tuples, the discrete
//! 3 × 3 sign model; then the structure of the command space and the
//! held-out one-step prediction of both (and, for a real log, of the
//! geometric reference, [`super::real::reference`]).
//!
//! A simulation's tuples hold one value for the whole interval (the
//! policy's); a real log's command is the mean of the measured velocities
//! of the tuple's pairs, so every pair with odometry is used and nothing
//! waits to settle. Learning is fixed at the configured tuple interval (no
//! adaptation). Memory: the continuous learner holds `bins × cells ×
//! window cells` sums (no inverses), the sign learner 9 × the same.

mod held_out;
pub mod output;
pub mod state;

use crate::config::{RobotKind, Single};
use crate::encoding::Encoding;
use crate::experiment::pipeline::{RunError, calibrated_encoding, learner_params};
use crate::sim::Frame;
use dds::continuous::structure::{ContinuousStructure, probe_scale, structure};
use dds::continuous::tuples::{ValueTupleStats, ValueTuples, Values};
use dds::continuous::{AxisBins, CommandSpace, ContinuousModel, ContinuousParams, ContinuousState};
pub use held_out::{HeldOut, Scored};
use std::time::Instant;

/// What a continuous run produced.
pub struct ContinuousOutcome {
    /// The continuous model.
    pub model: ContinuousModel,
    /// The discrete sign model learned from the same tuples (a 3 × 3
    /// command space of sign bins).
    pub signs: ContinuousModel,
    /// The sign deadband per axis.
    pub deadband: [f64; 2],
    /// The encoding learned with.
    pub encoding: Encoding,
    /// The training tuples.
    pub training: ValueTupleStats,
    /// Training tuples whose value fell outside the command space.
    pub outside_space: u64,
    /// The structure over the probe directions (None: fewer than two
    /// probes covered).
    pub structure: Option<ContinuousStructure>,
    /// Whether the null and reversible directions are the expected ones.
    pub matches_expected: bool,
    /// The held-out part, scored.
    pub held_out: HeldOut,
    /// Learner memory, bytes (both learners).
    pub learner_bytes: usize,
    /// Seconds learning (with producing the frames).
    pub learn_seconds: f64,
}

/// The command space of a run: uniform over the normalised limits in a
/// simulation, at the quantiles of the training pairs' values in a log.
pub fn command_space(exp: &Single) -> Result<CommandSpace, RunError> {
    let c = exp.continuous.as_ref().expect("a continuous run");
    let err = |e: dds::continuous::SpaceError| RunError::Source(format!("command space: {e}"));
    let axes = match &exp.real {
        None => c
            .bins
            .iter()
            .map(|&n| AxisBins::uniform(-1.0, 1.0, n).map_err(err))
            .collect::<Result<Vec<_>, _>>()?,
        Some(real) => {
            let train: Vec<[f64; 2]> = real
                .pair_values
                .iter()
                .take(real.holdout_from as usize)
                .flatten()
                .copied()
                .collect();
            (0..2)
                .map(|a| {
                    let v: Vec<f64> = train.iter().map(|u| u[a]).collect();
                    let q = AxisBins::quantiles(&v, c.bins[a]).ok_or_else(|| {
                        RunError::Source(format!(
                            "command axis {a}: the {} training pairs with odometry span no range of values to bin",
                            v.len()
                        ))
                    })?;
                    // the sign deadband's edges too: standing still (and
                    // turning in place) get bins of their own
                    let d = real.deadband[a];
                    q.with_edges(&[-d, d]).map_err(err)
                })
                .collect::<Result<Vec<_>, _>>()?
        }
    };
    CommandSpace::new(axes).map_err(err)
}

/// The sign deadband: a log's (from its odometry, as its discrete run),
/// a simulation's the middle third of [-1, 1].
pub fn deadband(exp: &Single) -> [f64; 2] {
    match &exp.real {
        Some(r) => r.deadband,
        None => [crate::config::continuous::SIMULATION_SIGN_DEADBAND; 2],
    }
}

/// Three sign bins per axis over `range`: below −δ, within δ, above δ (a
/// side the data never reach is left out).
pub fn sign_space(space: &CommandSpace, deadband: [f64; 2]) -> Result<CommandSpace, RunError> {
    let axes = space
        .axes()
        .iter()
        .zip(deadband)
        .map(|(a, d)| {
            let [lo, hi] = a.range();
            let mut edges = vec![lo];
            edges.extend([-d, d].into_iter().filter(|&e| e > lo && e < hi));
            edges.push(hi);
            AxisBins::new(edges)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| RunError::Source(format!("sign space: {e}")))?;
    CommandSpace::new(axes).map_err(|e| RunError::Source(format!("sign space: {e}")))
}

/// The forward speed of a command: the first axis, or for wheel speeds
/// their mean.
pub fn forward_speed(exp: &Single, u: &[f64]) -> f64 {
    match exp.scenario.robot {
        RobotKind::DifferentialDrive(_) => 0.5 * (u[0] + u[1]),
        _ => u[0],
    }
}

/// How a run's frames make tuples.
fn values(exp: &Single) -> Values {
    if exp.real.is_some() {
        Values::Mean
    } else {
        Values::Held
    }
}

/// Whether a frame arrived broken: a contact, only when the experiment
/// asks for the oracle (`learner.skip_contacts`).
fn broken(exp: &Single, f: &Frame) -> bool {
    exp.real.is_none() && exp.skip_contacts && f.contact
}

/// What training gave: the two learners' exact sums and the bookkeeping;
/// what a state file holds ([`state`]) and what states of shards add to.
pub struct ContinuousPart {
    /// The encoding learned with.
    pub encoding: Encoding,
    /// The continuous learner's state.
    pub model: ContinuousState,
    /// The sign learner's state (3 × 3 sign bins).
    pub signs: ContinuousState,
    /// The training tuples.
    pub training: ValueTupleStats,
    /// Training tuples whose value fell outside the command space.
    pub outside_space: u64,
    /// Learner memory, bytes (both learners; the largest of merged parts).
    pub learner_bytes: usize,
}

/// Learn a continuous experiment from its frames (training up to
/// `holdout_from`, then held-out).
pub fn learn<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: u64,
    progress: impl FnMut(u64),
) -> Result<ContinuousOutcome, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    learn_keeping(exp, frames, holdout_from, None, progress, |_| Ok(()))
}

/// As [`learn`], with the encoding `calibrated` when given (a shard's:
/// shard 0's calibration), and `keep` shown the trained part before it
/// is concluded (to save it as a state).
pub fn learn_keeping<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: u64,
    calibrated: Option<Encoding>,
    progress: impl FnMut(u64),
    keep: impl FnOnce(&ContinuousPart) -> Result<(), RunError>,
) -> Result<ContinuousOutcome, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let t0 = Instant::now();
    let mut frames = frames.into_iter().peekable();
    let encoding = match calibrated {
        Some(e) => e,
        None => {
            let (e, buffered) = calibrated_encoding(exp, &mut frames, Some(holdout_from))?;
            return learn_from(
                exp,
                e,
                buffered.into_iter().map(Ok).chain(frames),
                holdout_from,
                t0,
                progress,
                keep,
            );
        }
    };
    learn_from(exp, encoding, frames, holdout_from, t0, progress, keep)
}

fn learn_from<I, E>(
    exp: &Single,
    encoding: Encoding,
    mut frames: I,
    holdout_from: u64,
    t0: Instant,
    mut progress: impl FnMut(u64),
    keep: impl FnOnce(&ContinuousPart) -> Result<(), RunError>,
) -> Result<ContinuousOutcome, RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let (part, first_held_out) = train(exp, encoding, &mut frames, holdout_from, &mut progress)?;
    keep(&part)?;
    let seen = part.training.frames;
    let held = first_held_out.into_iter().map(Ok).chain(frames);
    conclude(exp, part, t0, held, |k| progress(seen + k))
}

/// Train on every frame of `frames` (a shard's: no held-out part), with
/// the encoding `calibrated` when given (shard 0's calibration).
pub fn train_part<I, E>(
    exp: &Single,
    frames: I,
    calibrated: Option<Encoding>,
    mut progress: impl FnMut(u64),
) -> Result<ContinuousPart, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let mut frames = frames.into_iter().peekable();
    let (encoding, buffered) = match calibrated {
        Some(e) => (e, Vec::new()),
        None => calibrated_encoding(exp, &mut frames, None)?,
    };
    let mut frames = buffered.into_iter().map(Ok).chain(frames);
    let (part, _) = train(exp, encoding, &mut frames, u64::MAX, &mut progress)?;
    Ok(part)
}

/// Feed the training frames (up to `holdout_from`) to both learners; the
/// first held-out frame, if any, comes back.
fn train<I, E>(
    exp: &Single,
    encoding: Encoding,
    frames: &mut I,
    holdout_from: u64,
    progress: &mut impl FnMut(u64),
) -> Result<(ContinuousPart, Option<Frame>), RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let space = command_space(exp)?;
    let signs_space = sign_space(&space, deadband(exp))?;
    let params = continuous_learner_params(exp, &encoding);
    let check = |s: CommandSpace| {
        ContinuousParams::new(params.clone(), s)
            .check(encoding.domain())
            .map_err(|e| RunError::Source(format!("continuous learner: {e}")))
    };
    let mut learner = check(space)?.learner();
    let mut signs = check(signs_space)?.learner();
    let mut tuples = ValueTuples::new(exp.interval_frames, values(exp));
    let mut outside = 0u64;
    let mut first_held_out = None;
    let mut seen = 0u64;
    for f in frames.by_ref() {
        let f = f.map_err(|e| RunError::Source(e.to_string()))?;
        if f.index >= holdout_from {
            first_held_out = Some(f);
            break;
        }
        let mut img = tuples.buffer();
        encoding.encode(&f.readings, &mut img);
        let u = f.value.map(|v| v.to_vec());
        tuples.push(img, u.as_deref(), broken(exp, &f), |u, y0, y1| {
            if learner.update(u, y0, y1).is_err() {
                outside += 1;
            } else {
                let _ = signs.update(u, y0, y1);
            }
        });
        seen += 1;
        if seen % 256 == 0 {
            progress(seen);
        }
    }
    let part = ContinuousPart {
        encoding,
        learner_bytes: learner.memory_bytes() + signs.memory_bytes(),
        model: learner.state(),
        signs: signs.state(),
        training: tuples.stats().clone(),
        outside_space: outside,
    };
    Ok((part, first_held_out))
}

/// The discrete learner's parameters of each bin: the run's, without
/// inverses, with sub-cell flows.
pub fn continuous_learner_params(exp: &Single, encoding: &Encoding) -> dds::learn::LearnerParams {
    let mut params = learner_params(exp, encoding);
    params.learn_inverses = false;
    params.flows = true;
    params
}

/// The models of a trained (or merged) part, their structure, and the
/// held-out frames `held` scored.
pub fn conclude<I, E>(
    exp: &Single,
    part: ContinuousPart,
    t0: Instant,
    held: I,
    progress: impl FnMut(u64),
) -> Result<ContinuousOutcome, RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let finish = |s: &ContinuousState, what: &str| {
        s.finish().map_err(|e| {
            RunError::Source(format!(
                "{what}: {e} ({} training tuples from {} frames; lengthen duration_s or use fewer learner.command_bins)",
                part.training.tuples, part.training.frames
            ))
        })
    };
    let model = finish(&part.model, "continuous model")?;
    let signs = finish(&part.signs, "sign model")?;
    let ContinuousPart {
        encoding,
        training,
        outside_space,
        learner_bytes,
        ..
    } = part;
    let learn_seconds = t0.elapsed().as_secs_f64();
    let st = structure(&model, &probe_scale(&model), exp.contrast);
    let matches_expected = matches(exp, st.as_ref());
    // with prediction.null_identity, a still command (inside the sign
    // deadband) is predicted as the identity once the structure finds the
    // zero direction null
    let zero_null = st.as_ref().is_some_and(|s| {
        s.null_directions()
            .iter()
            .any(|d| d.iter().all(|&x| x == 0))
    });
    let null_identity = exp.prediction.as_ref().is_some_and(|p| p.null_identity);
    let held_out = held_out::score(
        exp,
        &encoding,
        &model,
        &signs,
        zero_null && null_identity,
        held,
        progress,
    )?;
    Ok(ContinuousOutcome {
        model,
        signs,
        deadband: deadband(exp),
        encoding,
        training,
        outside_space,
        structure: st,
        matches_expected,
        held_out,
        learner_bytes,
        learn_seconds,
    })
}

/// The null and reversible directions found equal the expected ones (as
/// sets; a reversible pair in either order).
fn matches(exp: &Single, st: Option<&ContinuousStructure>) -> bool {
    let c = exp.continuous.as_ref().expect("a continuous run");
    let Some(st) = st else { return false };
    let mut null = st.null_directions();
    let mut want = c.null.clone();
    null.sort();
    want.sort();
    let norm = |p: &[Vec<i8>; 2]| {
        let mut p = p.clone();
        p.sort();
        p
    };
    let Some(want_rev) = &c.reversible else {
        return null == want;
    };
    let mut rev: Vec<_> = st.reversible_directions().iter().map(norm).collect();
    let mut want_rev: Vec<_> = want_rev.iter().map(norm).collect();
    rev.sort();
    want_rev.sort();
    null == want && rev == want_rev
}
