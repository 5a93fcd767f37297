//! Running a checked experiment: frames (from the simulator or a log) →
//! population code → tuples → DDS learner → tables → structure.

pub use super::parts::{Part, conclude_part, learn_part, shard_encoding};
use super::stages::{self, Stage};
use crate::config::{Prediction, Single};
use crate::diffeo::Diffeo;
use crate::encoding::Encoding;
use crate::flow::Flow;
use crate::policy::{Balanced, ContinuousHold, Cycle, Policy, RandomHold};
use crate::predict::{Evaluator, PredictionStat};
use crate::sim::{Frame, SimError, SimSetup, Simulator, derive_seed, purpose};
use crate::structure::{self, Method, Structure, Tables};
use crate::tuples::{TupleLearner, TupleStats};
use crate::world::World;
use dds::learn::{Images, LearnError, Learner, LearnerParams, Model};
use std::time::Instant;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation could not start.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A frame source failed (for example a corrupt log).
    #[error("{0}")]
    Source(String),
    /// A command never got a training tuple.
    #[error(
        "command {command} got no training tuples ({frames} frames seen); lengthen duration_s or shorten learner.tuple_interval_s"
    )]
    NoTuples {
        /// The command, as values.
        command: String,
        /// Frames seen.
        frames: u64,
    },
}

/// The tables and structure of one [`Method`].
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The method.
    pub method: Method,
    /// Its tables.
    pub tables: Tables,
    /// The structure detected from them.
    pub structure: Structure,
    /// Whether it equals the expected structure.
    pub matches_expected: bool,
}

/// Held-out prediction results.
pub struct PredictionOutcome {
    /// Held-out frames seen.
    pub frames: u64,
    /// Per command and horizon.
    pub stats: Vec<PredictionStat>,
    /// The evaluator (powers of the maps, one example per command).
    pub evaluator: Evaluator,
}

/// What a run produced.
pub struct Outcome {
    /// Held-out prediction, when the experiment asks for it and the data
    /// has a held-out part.
    pub prediction: Option<PredictionOutcome>,
    /// The encoding learned with (a quantile population code calibrated).
    pub encoding: Encoding,
    /// Learned maps, one per command.
    pub maps: Vec<Diffeo>,
    /// Inverses learned from the reversed tuples, one per command.
    pub inverses: Vec<Diffeo>,
    /// The argmin margin of every cell of each map (larger = more certain).
    pub certainty: Vec<Vec<f32>>,
    /// The same for the inverses.
    pub inverse_certainty: Vec<Vec<f32>>,
    /// Sub-cell flows refining the maps (empty unless prediction uses them).
    pub flows: Vec<Flow>,
    /// The scale of Γ (mean one-step change of the signal).
    pub tau: f32,
    /// Every method's tables and structure (the chosen one is also below).
    pub analyses: Vec<Analysis>,
    /// Tuples per command.
    pub counts: Vec<u64>,
    /// D_cmd, A_cmd, identity distances of the experiment's method.
    pub tables: Tables,
    /// Structure detected with the experiment's method.
    pub structure: Structure,
    /// Whether it equals the expected structure.
    pub matches_expected: bool,
    /// Tuple bookkeeping.
    pub tuple_stats: TupleStats,
    /// Frames with a contact.
    pub contacts: u64,
    /// Robot positions, every frame.
    pub trajectory: Vec<[f32; 2]>,
    /// A sample observation (the readings of the middle frame).
    pub sample_readings: Vec<f32>,
    /// Estimator memory, bytes.
    pub estimator_bytes: usize,
    /// Seconds spent producing frames and learning (interleaved).
    pub learn_seconds: f64,
    /// Seconds spent on tables and structure.
    pub structure_seconds: f64,
    /// Per command, the share of its map's certainty on the search
    /// window's edge ([`dds::learn::scale`]).
    pub window_edge: Vec<f64>,
    /// The tuple intervals learned at, in frames, in order (the last is
    /// this outcome's; more than one when the interval was adapted).
    pub interval_tries: Vec<usize>,
}

impl Outcome {
    /// The population code learned with, if any.
    pub fn popcode(&self) -> Option<&crate::popcode::PopCode> {
        match &self.encoding {
            Encoding::PopCode(p) => Some(p),
            Encoding::Raw(_) => None,
        }
    }
}

/// The world of an experiment (same seed, same world).
pub fn world_of(exp: &Single) -> World {
    World::generate(&exp.scenario.world, derive_seed(exp.seed, purpose::WORLD))
}

/// The seed of the start, policy and noise streams: the experiment's, or
/// for a shard one derived from (seed, shard index). The world and its
/// appearance always come from the experiment's seed.
pub fn simulation_seed(exp: &Single) -> u64 {
    match exp.shard {
        Some(s) => derive_seed(derive_seed(exp.seed, purpose::SHARD), s.index),
        None => exp.seed,
    }
}

/// The exploration policy of an experiment's training frames.
pub fn exploration(exp: &Single) -> Policy {
    let (min_frames, max_frames) = exp.hold_frames;
    if let Some(c) = exp.continuous.as_ref().filter(|c| c.policy) {
        return Policy::Continuous(ContinuousHold {
            min_frames,
            max_frames,
            still: c.still_fraction,
        });
    }
    if exp.balanced_policy {
        Policy::Balanced(Balanced::new(exp.alphabet.len(), min_frames, max_frames))
    } else {
        Policy::RandomHold(RandomHold {
            n_commands: exp.alphabet.len(),
            min_frames,
            max_frames,
        })
    }
}

/// A simulator for an experiment.
pub fn simulator(exp: &Single) -> Result<Simulator, SimError> {
    let sc = &exp.scenario;
    let world = world_of(exp);
    let scenario_error = |key: &str, value: String, message: String| SimError::Scenario {
        file: sc.path.clone(),
        key: key.to_string(),
        value,
        message,
    };
    if !world.placed_enough() {
        let (placed, asked) = world.placed();
        return Err(scenario_error(
            "world.obstacles",
            asked.to_string(),
            format!(
                "placed {placed} of {asked} obstacles (seed {}), fewer than the {} needed ({} %); ask for fewer or smaller obstacles (world.obstacles, world.obstacle_size), less world.min_free_space or a larger world.arena",
                exp.seed,
                World::min_placed(asked),
                crate::world::MIN_PLACED_FRACTION * 100.0
            ),
        ));
    }
    let sensor = sc
        .sensor
        .build(&world, derive_seed(exp.seed, purpose::APPEARANCE));
    let sim = Simulator::new(SimSetup {
        world,
        dynamics: sc.robot.dynamics(),
        radius: sc.radius,
        alphabet: exp.alphabet.clone(),
        sensor,
        policy: exploration(exp),
        dt: sc.dt,
        steps_per_frame: sc.steps_per_frame,
        seed: simulation_seed(exp),
        start: sc.start,
    });
    sim.map_err(|e| match e {
        SimError::StartBlocked { x, y, .. } => {
            let h = sc.start.map_or(0.0, |p| p.theta.to_degrees());
            scenario_error("robot.start", format!("[{x}, {y}, {h}]"), e.to_string())
        }
        SimError::NoFreeStart(_) => {
            scenario_error("robot.radius", sc.radius.to_string(), e.to_string())
        }
        e => e,
    })
}

/// The learner's parameters of an experiment: maps and inverses, sub-cell
/// flows when prediction uses them, 8-bit images over the code's range.
pub(crate) fn learner_params(exp: &Single, encoding: &Encoding) -> LearnerParams {
    let images = if exp.images_u8 {
        let range = match encoding {
            Encoding::PopCode(_) => [0.0, 1.0],
            Encoding::Raw(_) => exp.scenario.sensor.range(),
        };
        Images::U8 { range }
    } else {
        Images::F32
    };
    LearnerParams {
        search_radius: [exp.window.rows, exp.window.cols],
        still_preference: exp.still_preference,
        images,
        learn_inverses: true,
        flows: exp.prediction.as_ref().is_some_and(|p| p.subcell),
        aggregation: exp.aggregation,
        ..LearnerParams::default()
    }
}

/// What the training frames left besides the learner's statistics.
pub(crate) struct Training {
    pub(crate) tuples: TupleLearner,
    pub(crate) trajectory: Vec<[f32; 2]>,
    pub(crate) sample: Vec<f32>,
    pub(crate) contacts: u64,
    pub(crate) frames_seen: u64,
    pub(crate) first_held_out: Option<Frame>,
}

fn source_error(e: impl std::fmt::Display) -> RunError {
    RunError::Source(e.to_string())
}

/// The experiment's encoding; a quantile population code is calibrated on
/// the first training frames, which are returned to be learned from like
/// the others.
pub(crate) fn calibrated_encoding<I, E>(
    exp: &Single,
    frames: &mut std::iter::Peekable<I>,
    holdout_from: Option<u64>,
) -> Result<(Encoding, Vec<Frame>), RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let (Encoding::PopCode(pc), Some(n)) = (&exp.encoding, exp.calibration_frames) else {
        return Ok((exp.encoding.clone(), Vec::new()));
    };
    let mut buffered = Vec::new();
    while (buffered.len() as u64) < n {
        let training = |f: &Result<Frame, E>| {
            f.as_ref()
                .map_or(true, |f| holdout_from.is_none_or(|h| f.index < h))
        };
        match frames.next_if(training) {
            Some(f) => buffered.push(f.map_err(source_error)?),
            None => break,
        }
    }
    let samples = buffered.iter().flat_map(|f| f.readings.iter().copied());
    let code = pc.calibrated(samples).ok_or_else(|| {
        RunError::Source(format!(
            "the first {} frames have fewer than two valid readings to calibrate the population code's quantile centres on",
            buffered.len()
        ))
    })?;
    Ok((Encoding::PopCode(code), buffered))
}

/// Feed the training frames (up to `holdout_from`) to the learner.
pub(crate) fn train<I, E>(
    exp: &Single,
    encoding: &Encoding,
    frames: &mut I,
    holdout_from: Option<u64>,
    learner: &mut dyn Learner,
    progress: &mut impl FnMut(u64),
) -> Result<Training, RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let mut t = Training {
        tuples: TupleLearner::new(encoding.clone(), exp.interval_frames, exp.skip_contacts)
            .with_still_gate(exp.still_gate),
        trajectory: Vec::new(),
        sample: Vec::new(),
        contacts: 0,
        frames_seen: 0,
        first_held_out: None,
    };
    let mid = exp.frames / 2;
    for f in frames.by_ref() {
        let f = f.map_err(source_error)?;
        if holdout_from.is_some_and(|h| f.index >= h) {
            t.first_held_out = Some(f);
            break;
        }
        t.frames_seen += 1;
        let encoding = stages::enter(Stage::Encoding);
        t.tuples
            .push(&f.readings, f.command, f.contact, |u, y0, y1| {
                stages::time(Stage::Learning, || learner.update(u, y0, y1))
            });
        drop(encoding);
        t.trajectory.push([f.pose.x as f32, f.pose.y as f32]);
        t.contacts += f.contact as u64;
        if t.frames_seen == mid || t.sample.is_empty() {
            t.sample = f.readings.clone();
        }
        if t.frames_seen % 256 == 0 {
            progress(t.frames_seen);
        }
    }
    progress(t.tuples.stats().frames);
    Ok(t)
}

/// Tables and structure by every method.
fn analyse(exp: &Single, model: &Model) -> Vec<Analysis> {
    Method::ALL
        .iter()
        .map(|&method| {
            let tables = model.tables(method).expect("inverses are learned");
            let structure = structure::detect(&tables, exp.contrast);
            Analysis {
                method,
                matches_expected: structure == exp.expected,
                tables,
                structure,
            }
        })
        .collect()
}

/// The maps prediction uses: with `prediction.null_identity`, the commands
/// found null (`nulls`) are predicted as the identity, with their Γ
/// ([`dds::predict::null_as_identity`]); otherwise the learned maps.
pub fn prediction_maps(exp: &Single, maps: &[Diffeo], nulls: &[usize]) -> Vec<Diffeo> {
    match &exp.prediction {
        Some(p) if p.null_identity => dds::predict::null_as_identity(maps, nulls),
        _ => maps.to_vec(),
    }
}

/// Sub-cell flows refining the maps, for prediction. A null command's map
/// is the identity up to noise: refining it would only blur, so it keeps
/// its integer map (the identity with `prediction.null_identity`).
fn prediction_flows(refined: Option<Vec<Flow>>, maps: &[Diffeo], nulls: &[usize]) -> Vec<Flow> {
    let Some(refined) = refined else {
        return Vec::new();
    };
    refined
        .into_iter()
        .enumerate()
        .map(|(j, f)| {
            if nulls.contains(&j) {
                Flow::from_diffeo(&maps[j])
            } else {
                f
            }
        })
        .collect()
}

/// Held-out prediction: the frames after the training part, never learned.
#[allow(clippy::too_many_arguments)]
fn predict_held_out<I, E>(
    p: &Prediction,
    exp: &Single,
    code: &Encoding,
    maps: &[Diffeo],
    flows: &[Flow],
    first: Frame,
    rest: I,
    mut progress: impl FnMut(u64),
) -> Result<PredictionOutcome, RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let mut ev = Evaluator::new(maps, &p.horizons, exp.interval_frames, p.known_per_step);
    if !flows.is_empty() {
        ev = ev.with_flows(flows);
    }
    let push = |f: Frame, ev: &mut Evaluator| {
        let mut img = Vec::new();
        code.encode(&f.readings, &mut img);
        ev.push(img, f.readings, f.command, f.contact);
    };
    push(first, &mut ev);
    let mut held = 1u64;
    for f in rest {
        push(f.map_err(source_error)?, &mut ev);
        held += 1;
        if held % 256 == 0 {
            progress(held);
        }
    }
    Ok(PredictionOutcome {
        frames: held,
        stats: ev.results(),
        evaluator: ev,
    })
}

/// The encoding (calibrated on the first training frames unless
/// `calibrated` gives it) and a learner for it; the frames used to
/// calibrate are put back in front of the stream.
#[allow(clippy::type_complexity)]
pub(crate) fn start<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: Option<u64>,
    calibrated: Option<Encoding>,
) -> Result<
    (
        Encoding,
        impl Iterator<Item = Result<Frame, E>>,
        Box<dyn Learner>,
    ),
    RunError,
>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let mut frames = frames.into_iter().peekable();
    let (encoding, buffered) = match calibrated {
        Some(e) => (e, Vec::new()),
        None => calibrated_encoding(exp, &mut frames, holdout_from)?,
    };
    let frames = buffered.into_iter().map(Ok).chain(frames);
    let learner = learner_params(exp, &encoding)
        .check(encoding.domain(), exp.alphabet.len())
        .map_err(|e| RunError::Source(format!("learner: {e}")))?
        .learner();
    Ok((encoding, frames, learner))
}

/// The model of a trained learner, or the error naming the command that
/// got no tuples.
pub(crate) fn finish(
    exp: &Single,
    learner: Box<dyn Learner>,
    frames: u64,
) -> Result<Model, RunError> {
    stages::time(Stage::Finishing, || learner.finish()).map_err(
        |LearnError::NoTuples { command }| RunError::NoTuples {
            command: format!("{:#}", crate::command::Command(exp.alphabet[command])),
            frames,
        },
    )
}

/// Learn from a stream of frames. `progress` is called with the number of
/// frames consumed so far.
pub fn learn<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: Option<u64>,
    progress: impl FnMut(u64),
) -> Result<Outcome, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    learn_keeping(exp, frames, holdout_from, None, false, progress)?.outcome
}

/// What [`learn_keeping`] learned: the outcome, or why there is none (a
/// command without tuples), and the part when asked for — kept either way,
/// since a shard that lacks a command is still worth merging.
pub struct Kept {
    /// The outcome.
    pub outcome: Result<Outcome, RunError>,
    /// The part learned.
    pub part: Option<Part>,
}

/// As [`learn`], with the encoding `calibrated` when given (a shard's: see
/// [`shard_encoding`]); with `keep`, also the [`Part`] learned (to save or
/// merge).
pub fn learn_keeping<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: Option<u64>,
    calibrated: Option<Encoding>,
    keep: bool,
    mut progress: impl FnMut(u64),
) -> Result<Kept, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let t0 = Instant::now();
    let (encoding, mut frames, mut learner) = start(exp, frames, holdout_from, calibrated)?;
    let t = train(
        exp,
        &encoding,
        &mut frames,
        holdout_from,
        &mut *learner,
        &mut progress,
    )?;
    let part = keep.then(|| Part {
        state: learner.state(),
        encoding: encoding.clone(),
        tuple_stats: t.tuples.stats().clone(),
        contacts: t.contacts,
        trajectory: t.trajectory.clone(),
        sample_readings: t.sample.clone(),
    });
    let model = match finish(exp, learner, t.tuples.stats().frames) {
        Ok(m) => m,
        Err(e) => {
            return Ok(Kept {
                outcome: Err(e),
                part,
            });
        }
    };
    let learn_seconds = t0.elapsed().as_secs_f64();
    let code = t.tuples.code().clone();
    let frames_seen = t.frames_seen;
    let extras = Extras {
        encoding,
        tuple_stats: t.tuples.stats().clone(),
        contacts: t.contacts,
        trajectory: t.trajectory,
        sample_readings: t.sample,
        learn_seconds,
    };
    let outcome = conclude(exp, model, extras, |maps, flows| {
        match (&exp.prediction, t.first_held_out) {
            (Some(p), Some(first)) => {
                predict_held_out(p, exp, &code, maps, flows, first, frames, |held| {
                    progress(frames_seen + held)
                })
                .map(Some)
            }
            _ => Ok(None),
        }
    });
    Ok(Kept { outcome, part })
}

/// What the training left besides the model.
pub(crate) struct Extras {
    pub(crate) encoding: Encoding,
    pub(crate) tuple_stats: TupleStats,
    pub(crate) contacts: u64,
    pub(crate) trajectory: Vec<[f32; 2]>,
    pub(crate) sample_readings: Vec<f32>,
    pub(crate) learn_seconds: f64,
}

/// Tables, structure, (with `predict`) held-out prediction, and the
/// outcome of a learned model.
pub(crate) fn conclude(
    exp: &Single,
    model: Model,
    x: Extras,
    predict: impl FnOnce(&[Diffeo], &[Flow]) -> Result<Option<PredictionOutcome>, RunError>,
) -> Result<Outcome, RunError> {
    let t1 = Instant::now();
    let analyses = stages::time(Stage::Structure, || analyse(exp, &model));
    let structure_seconds = t1.elapsed().as_secs_f64();
    let chosen = analyses
        .iter()
        .find(|a| a.method == exp.method)
        .expect("every method analysed")
        .clone();
    let tau = model.tau();
    let radius = [exp.window.rows, exp.window.cols];
    let window_edge = stages::time(Stage::Adaptation, || {
        dds::learn::scale::edge_fractions(&model.maps, &model.certainty, radius)
    });
    let maps = model.maps;
    let nulls = &chosen.structure.null_commands;
    let predicting = prediction_maps(exp, &maps, nulls);
    let flows = prediction_flows(model.flows, &predicting, nulls);
    let prediction = stages::time(Stage::Prediction, || predict(&predicting, &flows))?;
    Ok(Outcome {
        matches_expected: chosen.matches_expected,
        structure: chosen.structure,
        tables: chosen.tables,
        analyses,
        prediction,
        counts: model.counts,
        encoding: x.encoding,
        maps,
        inverses: model.inverses.expect("inverses are learned"),
        certainty: model.certainty,
        inverse_certainty: model.inverse_certainty.expect("inverses are learned"),
        flows,
        tau,
        tuple_stats: x.tuple_stats,
        contacts: x.contacts,
        trajectory: x.trajectory,
        sample_readings: x.sample_readings,
        estimator_bytes: model.learner_bytes,
        learn_seconds: x.learn_seconds,
        structure_seconds,
        window_edge,
        interval_tries: vec![exp.interval_frames],
    })
}

/// The first held-out frame of an experiment's simulation, if it has one.
pub fn holdout_from(exp: &Single) -> Option<u64> {
    exp.prediction.as_ref().map(|_| exp.frames)
}

/// Frames a simulation of the experiment produces: the training frames,
/// then (with prediction) the held-out frames, in which every command is
/// held in turn for the longest horizon plus one interval.
pub fn total_frames(exp: &Single) -> u64 {
    exp.frames + exp.prediction.as_ref().map_or(0, |p| p.holdout_frames)
}

/// The simulation of an experiment as a stream of frames (training, then
/// held-out).
pub fn simulated_frames(exp: &Single) -> Result<impl Iterator<Item = Frame>, SimError> {
    let mut sim = simulator(exp)?;
    let train = exp.frames;
    let cycle = exp.prediction.as_ref().map(|p| Cycle {
        n_commands: exp.alphabet.len(),
        frames: (p.horizons[p.horizons.len() - 1] + 1) * exp.interval_frames,
        queue: vec![],
    });
    Ok((0..total_frames(exp)).map(move |k| {
        // a continuous policy goes on drawing values in the held-out part
        if k == train
            && !exp.continuous.as_ref().is_some_and(|c| c.policy)
            && let Some(c) = &cycle
        {
            sim.set_policy(Policy::Cycle(c.clone()));
        }
        stages::time(Stage::Simulation, || sim.next_frame())
    }))
}

/// Simulate and learn at once.
pub fn run(exp: &Single, progress: impl FnMut(u64)) -> Result<Outcome, RunError> {
    let frames = simulated_frames(exp)?.map(Ok::<Frame, std::convert::Infallible>);
    learn(exp, frames, holdout_from(exp), progress)
}

#[cfg(test)]
#[path = "pipeline_tests.rs"]
mod tests;
