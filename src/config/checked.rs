//! The checked configuration types: what the rest of the program sees.
//! A leaf apart from the learner's and simulator's own types.

use super::file::ExperimentFile;
use super::overrides::Override;
use crate::dynamics::{CarLike, DifferentialDrive, Dynamics, Pose, Unicycle};
use crate::encoding::Encoding;
use crate::estimator::SearchWindow;
use crate::odometry::CommandModel;
use crate::popcode::PopCode;
use crate::reallog::rosbag2::Topics;
use crate::reallog::{Format, Laser, LogSource, PoseFrom, ReadReport};
use crate::sensor::RangeFinder;
use crate::structure::{Method, Structure};
use crate::world::WorldParams;
use std::path::PathBuf;

/// The robot kinematics of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotKind {
    /// Unicycle.
    Unicycle(Unicycle),
    /// Car-like.
    CarLike(CarLike),
    /// Differential drive.
    DifferentialDrive(DifferentialDrive),
}

impl RobotKind {
    /// A boxed [`Dynamics`].
    pub fn dynamics(&self) -> Box<dyn Dynamics> {
        match self {
            RobotKind::Unicycle(r) => Box::new(r.clone()),
            RobotKind::CarLike(r) => Box::new(r.clone()),
            RobotKind::DifferentialDrive(r) => Box::new(r.clone()),
        }
    }
}

/// A checked sensor. Camera textures and the scalar field belong to the
/// world and are drawn from the experiment's seed when the sensor is built.
#[derive(Clone, Debug)]
pub enum SensorSpec {
    /// A range-finder.
    RangeFinder(RangeFinder),
    /// A camera.
    Camera {
        /// Field of view, radians.
        fov: f32,
        /// Photoreceptors.
        pixels: usize,
        /// Longest ray, metres.
        max_range: f32,
        /// Noise σ.
        noise_std: f32,
        /// Mounting pose.
        mount: [f32; 3],
    },
    /// A 2D pinhole camera.
    Camera2d(crate::sensor::Camera2dParams),
    /// A field sampler.
    FieldSampler {
        /// Grid rows.
        rows: usize,
        /// Grid columns.
        cols: usize,
        /// Sensel spacing, metres.
        spacing: f32,
        /// Noise σ.
        noise_std: f32,
        /// Bumps of the field.
        bumps: usize,
    },
}

/// A range-finder's reading model beyond Gaussian noise, in words (empty
/// for the paper's model).
fn reading_model(r: &RangeFinder) -> String {
    let mut s = String::new();
    if r.dropout > 0.0 {
        s += &format!(", {} % dropouts", 100.0 * r.dropout);
    }
    if r.no_return == crate::sensor::NoReturn::Invalid {
        s += ", no return invalid";
    }
    if r.angular_jitter_std > 0.0 {
        s += &format!(
            ", angular jitter σ = {:.2}°",
            r.angular_jitter_std.to_degrees()
        );
    }
    s
}

impl SensorSpec {
    /// Readings per frame.
    pub fn readings(&self) -> usize {
        match self {
            SensorSpec::RangeFinder(r) => r.rays,
            SensorSpec::Camera { pixels, .. } => *pixels,
            SensorSpec::Camera2d(c) => c.width * c.height,
            SensorSpec::FieldSampler { rows, cols, .. } => rows * cols,
        }
    }

    /// The range of the readings.
    pub fn range(&self) -> [f32; 2] {
        match self {
            SensorSpec::RangeFinder(r) => [r.min_range, r.max_range],
            _ => [0.0, 1.0],
        }
    }

    /// The readings' own domain (what a camera or field sampler is
    /// learned on).
    pub fn domain(&self) -> crate::domain::Domain {
        use crate::domain::Domain;
        match self {
            SensorSpec::RangeFinder(r) => Domain::new_1d(r.rays, r.is_full_circle()),
            SensorSpec::Camera { pixels, .. } => Domain::new_1d(*pixels, false),
            SensorSpec::Camera2d(c) => Domain::new_2d(c.height, false, c.width, false),
            SensorSpec::FieldSampler { rows, cols, .. } => {
                Domain::new_2d(*rows, false, *cols, false)
            }
        }
    }

    /// The range-finder, if this is one.
    pub fn range_finder(&self) -> Option<&RangeFinder> {
        match self {
            SensorSpec::RangeFinder(r) => Some(r),
            _ => None,
        }
    }

    /// Build the sensor for a world; textures and field come from `seed`.
    pub fn build(&self, world: &crate::world::World, seed: u64) -> Box<dyn crate::sensor::Sensor> {
        let appearance = |bumps| {
            std::sync::Arc::new(crate::sensor::Appearance::generate(
                world.surfaces(),
                world.params().arena,
                bumps,
                seed,
            ))
        };
        match self {
            SensorSpec::RangeFinder(r) => Box::new(r.clone()),
            SensorSpec::Camera {
                fov,
                pixels,
                max_range,
                noise_std,
                mount,
            } => Box::new(crate::sensor::Camera {
                fov: *fov,
                pixels: *pixels,
                max_range: *max_range,
                noise_std: *noise_std,
                mount: *mount,
                appearance: appearance(0),
            }),
            SensorSpec::Camera2d(c) => Box::new(crate::sensor::Camera2d::new(
                c.clone(),
                world,
                appearance(0),
                seed ^ 0x2d,
            )),
            SensorSpec::FieldSampler {
                rows,
                cols,
                spacing,
                noise_std,
                bumps,
            } => Box::new(crate::sensor::FieldSampler {
                rows: *rows,
                cols: *cols,
                spacing: *spacing,
                noise_std: *noise_std,
                appearance: appearance(*bumps),
            }),
        }
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        match self {
            SensorSpec::RangeFinder(r) => format!(
                "range-finder: {} rays over {:.0}°, range [{}, {}] m, noise σ = {} m{}, {} occlusions{}",
                r.rays,
                r.fov.to_degrees(),
                r.min_range,
                r.max_range,
                r.noise_std,
                if r.noise_proportional > 0.0 {
                    format!(" + {} · range", r.noise_proportional)
                } else {
                    String::new()
                },
                r.occlusions.len(),
                reading_model(r)
            ),
            SensorSpec::Camera {
                fov,
                pixels,
                noise_std,
                ..
            } => {
                format!(
                    "camera: {pixels} photoreceptors over {:.0}°, luminance noise σ = {noise_std}",
                    fov.to_degrees()
                )
            }
            SensorSpec::Camera2d(c) => format!(
                "2D camera: {}×{} pixels over {:.0}° at {} m height, luminance noise σ = {}",
                c.width,
                c.height,
                c.fov.to_degrees(),
                c.mount_height,
                c.noise_std
            ),
            SensorSpec::FieldSampler {
                rows,
                cols,
                spacing,
                noise_std,
                bumps,
            } => format!(
                "field sampler: {rows}×{cols} sensels {spacing} m apart, field of {bumps} bumps, noise σ = {noise_std}"
            ),
        }
    }
}

/// A checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file.
    pub path: PathBuf,
    /// World generator parameters.
    pub world: WorldParams,
    /// Kinematics.
    pub robot: RobotKind,
    /// Body radius, metres.
    pub radius: f32,
    /// Integration step, seconds.
    pub dt: f64,
    /// Fixed start pose, if any.
    pub start: Option<Pose>,
    /// The sensor.
    pub sensor: SensorSpec,
    /// Frames per second.
    pub rate_hz: f64,
    /// Integration steps per frame.
    pub steps_per_frame: usize,
}

/// A checked single experiment.
#[derive(Clone, Debug)]
pub struct Single {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The experiment file.
    pub path: PathBuf,
    /// Seed.
    pub seed: u64,
    /// Simulated seconds.
    pub duration_s: f64,
    /// Frames to simulate.
    pub frames: u64,
    /// The scenario.
    pub scenario: Scenario,
    /// Hold range in frames.
    pub hold_frames: (usize, usize),
    /// How readings become the learner's image.
    pub encoding: Encoding,
    /// Quantile population code: calibrate its centres on this many first
    /// training frames (the learner then uses the calibrated code).
    pub calibration_frames: Option<u64>,
    /// Search window.
    pub window: SearchWindow,
    /// Frames between the two observations of a tuple.
    pub interval_frames: usize,
    /// Halve the tuple interval while the motion leaves the search window
    /// (`learner.adapt_interval`).
    pub adapt_interval: bool,
    /// Drop tuples with contacts (the simulator's flag: an oracle).
    pub skip_contacts: bool,
    /// The still gate's fraction (0: off): see `dds::tuples`.
    pub still_gate: f32,
    /// Cost aggregation before the argmin.
    pub aggregation: dds::learn::Aggregation,
    /// The least-tried command next (else uniformly random).
    pub balanced_policy: bool,
    /// The learner's preference for zero displacement.
    pub still_preference: f32,
    /// Learn on 8-bit quantised images with the exact 8-bit learner.
    pub images_u8: bool,
    /// Command alphabet.
    pub alphabet: Vec<[f64; 2]>,
    /// Decision-rule contrast.
    pub contrast: f64,
    /// How the tables are computed.
    pub method: Method,
    /// Expected structure (indices into the alphabet).
    pub expected: Structure,
    /// On a real log: the commands of `[expected]` left out of the grading
    /// because the log has too few training pairs of them (`odometry.min_pairs`).
    pub expected_dropped: Vec<[f64; 2]>,
    /// What the paper found for this robot (`[paper]`), if the file says.
    pub paper: Option<super::paper::Paper>,
    /// Held-out prediction, if enabled.
    pub prediction: Option<Prediction>,
    /// The planning benchmark (`[planning]`, defaults when absent).
    pub planning: super::planning::Planning,
    /// The real log this experiment learns from, if it is not simulated.
    pub real: Option<RealLog>,
    /// The `--set KEY=VALUE` overrides it was loaded with, as given, in order.
    pub overrides: Vec<String>,
    /// The part of the simulation this run is, when split into shards.
    pub shard: Option<Shard>,
    /// Continuous commands (`learner.commands = "continuous"`), else None.
    pub continuous: Option<super::continuous::Continuous>,
}

/// Shard `index` of `count` (`0 ≤ index < count`): one part of a
/// simulation split into `count` runs of `duration_s / count` each, in the
/// same world, each with its own start pose, policy and noise streams.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct Shard {
    /// Which part, from 0.
    pub index: u64,
    /// How many parts.
    pub count: u64,
}

/// The most shards a run is split into.
pub const MAX_SHARDS: u64 = 4096;

impl std::str::FromStr for Shard {
    type Err = String;
    /// `"I/N"`, `0 ≤ I < N ≤` [`MAX_SHARDS`].
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("\"{s}\": give I/N with 0 ≤ I < N ≤ {MAX_SHARDS}, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index >= count || count > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The training frames of this shard when `total` are split: shard `I`
    /// of `N` gets frames `[⌊I·T/N⌋, ⌊(I+1)·T/N⌋)`, so the parts add up to
    /// `T`.
    pub fn frames_of(&self, total: u64) -> u64 {
        let at = |i: u64| (i as u128 * total as u128 / self.count as u128) as u64;
        at(self.index + 1) - at(self.index)
    }
}

/// Checked `[prediction]`.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// Held-out frames simulated after the training frames.
    pub holdout_frames: u64,
    /// Horizons in tuple intervals, ascending.
    pub horizons: Vec<usize>,
    /// A cell is known after h steps when Γ ≤ h × this (signal units).
    pub known_per_step: f32,
    /// Predict with sub-cell flows ([`crate::flow`]) instead of the integer
    /// maps alone.
    pub subcell: bool,
    /// Predict the commands the structure finds null as the identity
    /// ([`dds::predict::null_as_identity`]) instead of their learned maps.
    pub null_identity: bool,
}

/// A checked experiment: one run or several.
#[derive(Clone, Debug)]
pub enum Experiment {
    /// One robot.
    Single(Box<Single>),
    /// Several experiments run one after the other.
    Combined {
        /// Name.
        name: String,
        /// Description.
        description: String,
        /// The parts.
        runs: Vec<Single>,
    },
}

impl Single {
    /// This experiment's shard `shard`: its share of the training frames,
    /// no held-out part (predict with the merged model instead).
    pub fn shard_part(&self, shard: Shard) -> Single {
        let mut s = self.clone();
        s.frames = shard.frames_of(self.frames);
        s.duration_s = s.frames as f64 / self.scenario.rate_hz;
        s.prediction = None;
        s.shard = Some(shard);
        s
    }

    /// Refuse a split into `count` shards that leaves a shard without a
    /// single tuple (fewer than `interval_frames + 1` frames), before
    /// anything is simulated; the message names both sides.
    pub fn check_shards(&self, count: u64) -> Result<(), String> {
        let need = self.interval_frames as u64 + 1;
        let fewest = self.frames / count.max(1);
        if fewest >= need {
            return Ok(());
        }
        Err(format!(
            "{}: {} training frames ({} s at {} Hz) in {count} shards leave {fewest} frames in a shard; each needs at least {need} (one tuple: the tuple interval is {} frames), so give at most {} shards or lengthen duration_s",
            self.name,
            self.frames,
            self.duration_s,
            self.scenario.rate_hz,
            self.interval_frames,
            self.frames / need
        ))
    }

    /// The population code, for a range-finder experiment.
    pub fn popcode(&self) -> Option<&PopCode> {
        match &self.encoding {
            Encoding::PopCode(p) => Some(p),
            Encoding::Raw(_) => None,
        }
    }
}

impl Experiment {
    /// The experiment's name.
    pub fn name(&self) -> &str {
        match self {
            Experiment::Single(s) => &s.name,
            Experiment::Combined { name, .. } => name,
        }
    }

    /// Override the seed of every run.
    pub fn set_seed(&mut self, seed: u64) {
        match self {
            Experiment::Single(s) => s.seed = seed,
            Experiment::Combined { runs, .. } => runs.iter_mut().for_each(|r| r.seed = seed),
        }
    }
}

/// The 9 canonical commands (a, b), a, b ∈ {-1, 0, 1}, in row-major order
/// of a: (-1,-1), (-1,0), (-1,1), (0,-1), …
pub fn canonical_commands() -> Vec<[f64; 2]> {
    let mut v = Vec::new();
    for a in [-1.0, 0.0, 1.0] {
        for b in [-1.0, 0.0, 1.0] {
            v.push([a, b]);
        }
    }
    v
}

/// A checked `[log]` and `[odometry]`: what measuring the log needs. The
/// log itself is not read until [`crate::experiment::real::measure`].
#[derive(Clone, Debug)]
pub struct RealLogSpec {
    /// The experiment file (errors about its keys name it).
    pub experiment: PathBuf,
    /// The log file (`log.path` relative to the experiment, or `--log`).
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// CARMEN: the laser message that carries the scans.
    pub laser: Option<Laser>,
    /// Beams every scan must have (`None`: the first scan's count).
    pub beams: Option<usize>,
    /// Readings at or beyond this range are "no return".
    pub no_return_at: f64,
    /// The last fraction of the log (in time) held out.
    pub holdout_fraction: f64,
    /// Pairs further apart than this many median periods are dropped.
    pub max_gap_factor: f64,
    /// Commands with fewer training pairs are left out.
    pub min_pairs: u64,
    /// Pairs on each side that must share a pair's command.
    pub settle_pairs: usize,
    /// Given deadbands (`None`: from the data).
    pub deadband: Option<[f64; 2]>,
    /// How velocities are measured from the odometry.
    pub model: CommandModel,
    /// `odometry.model` as written.
    pub model_name: String,
    /// Field of view of the scans, degrees, if given (else from the log).
    pub fov_deg: Option<f64>,
    /// CARMEN: where the scans' poses come from (`None`: the default).
    pub pose_from: Option<PoseFrom>,
    /// ROS 2 bags: the topics.
    pub topics: Topics,
    /// The upper end of the population code's range, metres.
    pub max_range: f64,
    /// `learner.tuple_interval_s` if given: at most the training part of
    /// the log, checked when it is measured.
    pub tuple_interval_s: Option<f64>,
    /// `log.period_s`: the scans taken as evenly spaced at it.
    pub period_s: Option<f64>,
    /// `log.error_codes_below_m`: readings in (0, this) are error codes.
    pub error_codes_below_m: f64,
}

impl RealLogSpec {
    /// What to read from the log.
    pub fn source(&self) -> LogSource {
        LogSource {
            path: self.path.clone(),
            format: self.format,
            laser: self.laser,
            pose_from: self.pose_from,
            beams: self.beams,
            no_return_at: self.no_return_at as f32,
            topics: self.topics.clone(),
            period_s: self.period_s,
            error_codes_below: self.error_codes_below_m as f32,
        }
    }
}

/// A measured real log, ready to run.
#[derive(Clone, Debug)]
pub struct RealLog {
    /// The log file.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Readings at or beyond this are invalid.
    pub no_return_at: f32,
    /// Deadbands used.
    pub deadband: [f64; 2],
    /// Whether they came from the data.
    pub deadband_from_data: bool,
    /// Pairs further apart than this (seconds) are dropped.
    pub max_gap_s: f64,
    /// Commands with at least `min_pairs` training pairs, canonical order.
    pub alphabet: Vec<[f64; 2]>,
    /// First held-out scan.
    pub holdout_from: u64,
    /// What the first pass measured.
    pub stats: LogStats,
    /// What to read (the beams as detected by the first pass).
    pub source: LogSource,
    /// What the first pass read: messages used and skipped, topics,
    /// angles.
    pub read: ReadReport,
    /// The scans' field of view, degrees (given, or detected).
    pub fov_deg: f64,
    /// Per pair (scan k → k + 1): its command's index in `alphabet`, or
    /// `None` when the pair is dropped (gap, rare or unsettled command).
    /// One byte per scan: the only per-scan state kept between the passes.
    pub pair_commands: Vec<Option<u8>>,
    /// Per pair (k, k + 1), the measured velocity between the scans (the
    /// odometry model's two values: `(v, ω)` or wheel speeds), `None` for a
    /// gap (too far apart in time, or no odometry): the values continuous
    /// commands learn from, every pair kept, no settling.
    pub pair_values: Vec<Option<[f64; 2]>>,
    /// How the odometry became the pairs' values.
    pub model: crate::odometry::CommandModel,
}

/// What the first pass measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LogStats {
    /// Scans.
    pub scans: u64,
    /// Beams per scan.
    pub beams: usize,
    /// Seconds from the first to the last scan.
    pub duration_s: f64,
    /// Median time between scans.
    pub median_period_s: f64,
    /// Fraction of invalid readings.
    pub invalid_fraction: f64,
    /// Pairs dropped for a time gap.
    pub dropped_gap: u64,
    /// Pairs dropped because their command is too rare (not in the alphabet).
    pub dropped_rare_command: u64,
    /// Pairs dropped next to a command change (`settle_pairs`).
    pub dropped_unsettled: u64,
    /// Pairs on each side that must share a pair's command.
    pub settle_pairs: u64,
    /// Per canonical command: (command, training pairs, held-out pairs).
    pub pairs_per_command: Vec<([f64; 2], u64, u64)>,
    /// The minimum training pairs for a command to be learned.
    pub min_pairs: u64,
}

/// A `[log]` experiment as loaded: its log checked but not yet read.
#[derive(Clone, Debug)]
pub struct LogRun {
    /// The experiment file.
    pub path: PathBuf,
    /// The experiment's sections (overrides applied), checked once the
    /// log is measured.
    pub file: ExperimentFile,
    /// The log to measure.
    pub spec: RealLogSpec,
    /// The overrides of the experiment file.
    pub overrides: Vec<Override>,
}

/// One run of a loaded experiment.
#[derive(Clone, Debug)]
pub enum Run {
    /// Simulated: fully checked.
    Simulated(Box<Single>),
    /// On a real log: checked once the log is measured.
    Log(Box<LogRun>),
}

/// A loaded experiment: every file read and checked, no robot log read.
/// [`crate::experiment::real::measure`] makes it an [`Experiment`].
#[derive(Clone, Debug)]
pub struct Loaded {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Several runs (`runs = [...]`) rather than one.
    pub combined: bool,
    /// The runs, in order (one when not combined).
    pub runs: Vec<Run>,
}

impl Loaded {
    /// The experiment's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The experiment once each log run is made a [`Single`] by `measure`.
    pub fn finish<E>(
        self,
        mut measure: impl FnMut(LogRun) -> Result<Single, E>,
    ) -> Result<Experiment, E> {
        let mut runs = Vec::new();
        for r in self.runs {
            runs.push(match r {
                Run::Simulated(s) => *s,
                Run::Log(l) => measure(*l)?,
            });
        }
        Ok(if self.combined {
            Experiment::Combined {
                name: self.name,
                description: self.description,
                runs,
            }
        } else {
            Experiment::Single(Box::new(runs.pop().expect("one run")))
        })
    }

    /// The experiment, when it has no log to measure.
    pub fn ready(self) -> Option<Experiment> {
        self.finish(|_| Err(())).ok()
    }
}
