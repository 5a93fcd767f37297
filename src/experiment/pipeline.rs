//! Running a checked experiment: frames (from the simulator or a log) →
//! population code → tuples → DDS learner → tables → structure.

use crate::config::Single;
use crate::diffeo::Diffeo;
use crate::encoding::Encoding;
use crate::estimator::DdsEstimator;
use crate::estimator_u8::{self, DdsEstimatorU8};
use crate::flow::Flow;
use crate::policy::{Cycle, Policy, RandomHold};
use crate::predict::{Evaluator, PredictionStat};
use crate::sim::{Frame, SimError, SimSetup, Simulator, derive_seed, purpose};
use crate::structure::{self, Method, Structure, Tables};
use crate::tuples::{TupleLearner, TupleStats};
use crate::world::World;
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
        policy: Policy::RandomHold(RandomHold {
            n_commands: exp.alphabet.len(),
            min_frames: exp.hold_frames.0,
            max_frames: exp.hold_frames.1,
        }),
        dt: sc.dt,
        steps_per_frame: sc.steps_per_frame,
        seed: exp.seed,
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

/// The f32 learner, or the exact 8-bit one with the range it quantises.
#[derive(Clone)]
enum Learner {
    F32(DdsEstimator),
    U8(DdsEstimatorU8, [f32; 2], (Vec<u8>, Vec<u8>)),
}

impl Learner {
    fn update(&mut self, u: usize, y0: &[f32], y1: &[f32]) {
        match self {
            Learner::F32(e) => e.update(u, y0, y1),
            Learner::U8(e, [lo, hi], (q0, q1)) => {
                q0.clear();
                q0.extend(y0.iter().map(|&v| estimator_u8::quantise(v, *lo, *hi)));
                q1.clear();
                q1.extend(y1.iter().map(|&v| estimator_u8::quantise(v, *lo, *hi)));
                e.update(u, q0, q1);
            }
        }
    }
    fn estimate_with_margin(&mut self, j: usize) -> Option<(Diffeo, Vec<f32>)> {
        match self {
            Learner::F32(e) => e.estimate_with_margin(j),
            Learner::U8(e, ..) => e.estimate_with_margin(j),
        }
    }
    fn flow(&mut self, j: usize, map: &Diffeo) -> Option<crate::flow::Flow> {
        match self {
            Learner::F32(e) => e.flow(j, map),
            Learner::U8(e, ..) => e.flow(j, map),
        }
    }
    fn still_cost(&mut self, j: usize) -> Option<f64> {
        match self {
            Learner::F32(e) => e.still_cost(j),
            Learner::U8(e, ..) => e.still_cost(j),
        }
    }
    fn counts(&self) -> Vec<u64> {
        match self {
            Learner::F32(e) => e.counts(),
            Learner::U8(e, ..) => e.counts(),
        }
    }
    fn memory_bytes(&self) -> usize {
        match self {
            Learner::F32(e) => e.memory_bytes(),
            Learner::U8(e, ..) => e.memory_bytes(),
        }
    }
}

/// Learn from a stream of frames. `progress` is called with the number of
/// frames consumed so far.
pub fn learn<I, E>(
    exp: &Single,
    frames: I,
    holdout_from: Option<u64>,
    mut progress: impl FnMut(u64),
) -> Result<Outcome, RunError>
where
    I: IntoIterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let t0 = Instant::now();
    let mut frames = frames.into_iter().peekable();
    // A quantile population code is calibrated on the first training
    // frames, which are then learned from like the others.
    let mut buffered = Vec::new();
    let encoding = match (&exp.encoding, exp.calibration_frames) {
        (Encoding::PopCode(pc), Some(n)) => {
            while (buffered.len() as u64) < n {
                match frames.next_if(|f| {
                    f.as_ref()
                        .map_or(true, |f| holdout_from.is_none_or(|h| f.index < h))
                }) {
                    Some(f) => buffered.push(f.map_err(|e| RunError::Source(e.to_string()))?),
                    None => break,
                }
            }
            let samples = buffered
                .iter()
                .flat_map(|f: &Frame| f.readings.iter().copied());
            Encoding::PopCode(pc.calibrated(samples).ok_or_else(|| {
                RunError::Source(format!(
                    "the first {} frames have fewer than two valid readings to calibrate the population code's quantile centres on",
                    buffered.len()
                ))
            })?)
        }
        (e, _) => e.clone(),
    };
    let frames = buffered.into_iter().map(Ok).chain(frames);
    let domain = encoding.domain();
    let mut est = if exp.images_u8 {
        let range = match &encoding {
            Encoding::PopCode(_) => [0.0, 1.0],
            Encoding::Raw(_) => exp.scenario.sensor.range(),
        };
        Learner::U8(
            DdsEstimatorU8::new(domain, exp.window, exp.alphabet.len())
                .expect("window checked against the domain at load time")
                .with_still_preference(exp.still_preference),
            range,
            (Vec::new(), Vec::new()),
        )
    } else {
        Learner::F32(
            DdsEstimator::new(domain, exp.window, exp.alphabet.len())
                .expect("window checked against the domain at load time")
                .with_still_preference(exp.still_preference),
        )
    };
    // The same learner on the reversed tuples estimates the inverses.
    let mut inv_est = est.clone();
    let mut tuples = TupleLearner::new(encoding.clone(), exp.interval_frames, exp.skip_contacts);
    let mut trajectory = Vec::new();
    let mut sample = Vec::new();
    let mut contacts = 0;
    let mid = exp.frames / 2;
    let code = tuples.code().clone();
    let mut frames = frames.into_iter();
    let mut first_held_out = None;
    let mut k = 0u64;
    while let Some(f) = frames.next() {
        let f = f.map_err(|e| RunError::Source(e.to_string()))?;
        if holdout_from.is_some_and(|h| f.index >= h) {
            first_held_out = Some(f);
            break;
        }
        k += 1;
        tuples.push(&f.readings, f.command, f.contact, |u, y0, y1| {
            est.update(u, y0, y1);
            inv_est.update(u, y1, y0);
        });
        trajectory.push([f.pose.x as f32, f.pose.y as f32]);
        contacts += f.contact as u64;
        if k == mid || sample.is_empty() {
            sample = f.readings.clone();
        }
        if k % 256 == 0 {
            progress(k);
        }
    }
    progress(tuples.stats().frames);
    let counts = est.counts();
    let mut maps = Vec::new();
    let mut inverses = Vec::new();
    let mut margins = Vec::new();
    let mut inv_margins = Vec::new();
    let mut still = 0.0;
    for j in 0..exp.alphabet.len() {
        match (est.estimate_with_margin(j), inv_est.estimate_with_margin(j)) {
            (Some((m, mm)), Some((inv, im))) => {
                maps.push(m);
                inverses.push(inv);
                margins.push(mm);
                inv_margins.push(im);
                still += est.still_cost(j).unwrap_or(0.0);
            }
            _ => {
                return Err(RunError::NoTuples {
                    command: format!("[{}, {}]", exp.alphabet[j][0], exp.alphabet[j][1]),
                    frames: tuples.stats().frames,
                });
            }
        }
    }
    // The scale of Γ: the mean one-step change of the signal ("nothing
    // changes" predicts with this error).
    let tau = (still / exp.alphabet.len() as f64).max(1e-12) as f32;
    let learn_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let analyses: Vec<Analysis> = Method::ALL
        .iter()
        .map(|&method| {
            let learned = matches!(
                method,
                Method::LearnedInverse | Method::WeightedLearnedInverse
            );
            let weighted = matches!(method, Method::Weighted | Method::WeightedLearnedInverse);
            let weights = structure::Weights {
                maps: &margins,
                inverses: learned.then_some(inv_margins.as_slice()),
            };
            let tables = structure::tables_with(
                &maps,
                learned.then_some(inverses.as_slice()),
                weighted.then_some(weights),
            );
            let structure = structure::detect(&tables, exp.contrast);
            Analysis {
                method,
                matches_expected: structure == exp.expected,
                tables,
                structure,
            }
        })
        .collect();
    let structure_seconds = t1.elapsed().as_secs_f64();
    // Held-out prediction: the frames after `holdout_from`, never learned.
    let chosen = analyses
        .iter()
        .find(|a| a.method == exp.method)
        .expect("every method analysed")
        .clone();
    // Sub-cell flows refining the maps, for prediction. A null command's
    // map is the identity up to noise: refining it would only blur, so it
    // keeps its integer map.
    let flows: Vec<Flow> = match &exp.prediction {
        Some(p) if p.subcell => (0..maps.len())
            .map(|j| {
                if chosen.structure.null_commands.contains(&j) {
                    Flow::from_diffeo(&maps[j])
                } else {
                    est.flow(j, &maps[j]).expect("every command has tuples")
                }
            })
            .collect(),
        _ => Vec::new(),
    };
    let prediction = match (&exp.prediction, first_held_out) {
        (Some(p), Some(first)) => {
            let mut ev = Evaluator::new(&maps, &p.horizons, exp.interval_frames, p.known_per_step);
            if !flows.is_empty() {
                ev = ev.with_flows(&flows);
            }
            let mut held = 0u64;
            let push = |f: Frame, ev: &mut Evaluator| {
                let mut img = Vec::new();
                code.encode(&f.readings, &mut img);
                ev.push(img, f.readings, f.command, f.contact);
            };
            push(first, &mut ev);
            held += 1;
            for f in frames {
                let f = f.map_err(|e| RunError::Source(e.to_string()))?;
                push(f, &mut ev);
                held += 1;
                if held % 256 == 0 {
                    progress(k + held);
                }
            }
            Some(PredictionOutcome {
                frames: held,
                stats: ev.results(),
                evaluator: ev,
            })
        }
        _ => None,
    };
    Ok(Outcome {
        matches_expected: chosen.matches_expected,
        structure: chosen.structure,
        tables: chosen.tables,
        analyses,
        prediction,
        counts,
        encoding,
        maps,
        inverses,
        flows,
        tau,
        tuple_stats: tuples.stats().clone(),
        contacts,
        trajectory,
        sample_readings: sample,
        estimator_bytes: est.memory_bytes() + inv_est.memory_bytes(),
        learn_seconds,
        structure_seconds,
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
        if k == train
            && let Some(c) = &cycle
        {
            sim.set_policy(Policy::Cycle(c.clone()));
        }
        sim.next_frame()
    }))
}

/// Simulate and learn at once.
pub fn run(exp: &Single, progress: impl FnMut(u64)) -> Result<Outcome, RunError> {
    let frames = simulated_frames(exp)?.map(Ok::<Frame, std::convert::Infallible>);
    learn(exp, frames, holdout_from(exp), progress)
}
