//! Experiment and scenario files: TOML → unchecked config (this file) →
//! checked config ([`super::checked`]). Every section's `Default` is the
//! section left out; the values of left-out keys are in [`super::defaults`].
//! Unknown keys are rejected. A config file must be a regular UTF-8 file of at most 1 MiB
//! ([`crate::bounded::MAX_CONFIG_BYTES`]). Every number is checked finite
//! and within the range documented on its key; a value outside it is an
//! error naming the file, the key, the value and the valid range.

use serde::Deserialize;

/// A scenario file (`scenarios/*.toml`): world, robot, sensor.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// The world generator.
    pub world: WorldSection,
    /// The robot.
    pub robot: RobotSection,
    /// The sensor.
    pub sensor: SensorSection,
}

/// `[world]`
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// Arena width and height, metres. Each in [1, 1000].
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub arena: Option<[f64; 2]>,
    /// Number of obstacles, in [0, 1000]. A world must place at least 90 %
    /// of them (rounded up; [`crate::world::MIN_PLACED_FRACTION`]) or the
    /// run fails with "placed N of M".
    pub obstacles: Option<i64>,
    /// Obstacle size range, metres: `[min, max]` with
    /// 0 < min ≤ max ≤ the smaller arena side.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub obstacle_size: Option<[f64; 2]>,
    /// Minimum free space between obstacles, metres, in [0, half the
    /// smaller arena side].
    pub min_free_space: Option<f64>,
    /// Fraction of non-convex obstacles, in [0, 1].
    pub nonconvex_fraction: Option<f64>,
    /// Pedestrians (discs walking between random free-space waypoints;
    /// the sensors see them), in [0, 200]; default 0 (a static world).
    /// Those that find no free room are left out.
    pub movers: Option<i64>,
    /// Pedestrian radius, metres, in (0, 1]; default 0.2.
    pub mover_radius: Option<f64>,
    /// Pedestrian walking speed, m/s, in [0, 5]; default 0.3.
    pub mover_speed: Option<f64>,
    /// Pushable boxes (dynamic bodies the robot pushes), in [0, 200];
    /// default 0.
    pub boxes: Option<i64>,
    /// Box side, metres, in (0, 2]; default 0.4.
    pub box_side: Option<f64>,
}

/// `[robot]`
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// "unicycle", "car-like" or "differential-drive".
    pub kind: String,
    /// Body radius, metres: positive and below a quarter of the smaller
    /// arena side less 0.1 m (so the robot fits, with room to start).
    pub radius: Option<f64>,
    /// Integration time step, seconds, in [1e-4, 1]; the sensor period
    /// must be a whole number of steps, at most 10 000 of them.
    pub dt: Option<f64>,
    /// Unicycle and car-like: speed at u = 1, m/s, in (0, 100].
    pub max_linear: Option<f64>,
    /// Unicycle: angular speed at u = 1, rad/s, in (0, 100].
    pub max_angular: Option<f64>,
    /// Car-like: steering angle at u = 1, degrees, in (0, 80).
    pub max_steering_deg: Option<f64>,
    /// Car-like: wheelbase, metres, in (0, 1000].
    pub wheelbase: Option<f64>,
    /// Differential drive: wheel speed at u = 1, m/s, in (0, 100].
    pub max_wheel: Option<f64>,
    /// Differential drive: axle width, metres, in (0, 1000].
    pub axle: Option<f64>,
    /// Fixed start pose `[x, y, heading_deg]`; random free pose if absent.
    /// Finite; the robot's disc must lie inside the arena
    /// (x in [radius, width − radius], y likewise), |heading_deg| ≤ 360,
    /// and the pose must be in free space in the generated world (checked
    /// when the run starts).
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub start: Option<[f64; 3]>,
}

/// `[sensor]`
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// "range-finder", "camera", "camera-2d" or "field-sampler".
    pub kind: String,
    /// Camera-2d: image `[width, height]`, pixels, each in [2, 1000],
    /// width × height ≤ 100 000; default [64, 48].
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub image: Option<[i64; 2]>,
    /// Camera-2d: height of the optical centre above the floor, metres, in
    /// (0, 2.4] (below the 2.5 m walls); default 0.5.
    pub mount_height: Option<f64>,
    /// Camera: photoreceptors, in [2, 100 000].
    pub pixels: Option<i64>,
    /// Field sampler: sensel grid `[rows, cols]`, each in [2, 10 000],
    /// rows × cols ≤ 100 000.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub grid: Option<[i64; 2]>,
    /// Field sampler: distance between sensels, metres: positive, and the
    /// grid spans at most 1000 m (spacing ≤ 1000 / (max(rows, cols) − 1)).
    pub spacing: Option<f64>,
    /// Field sampler: Gaussian bumps of the world's scalar field, in
    /// [1, 100 000].
    pub field_bumps: Option<i64>,
    /// A range-finder preset, defaults that the other keys override: "360"
    /// (the paper's), "hokuyo-270" (the paper's Hokuyo-like, with its
    /// antenna), or a real sensor after its datasheet (figures cited in
    /// `sim::sensor::RangeFinder`): "cheap-360" (an RPLIDAR A1-class 360°
    /// lidar: 0.15–12 m, 1 % noise, 3 % dropouts), "sick-lms200" (180°,
    /// 8.191 m, 1 cm), "hokuyo-urg-04lx" (240°, 0.06–5.6 m, 1 cm + 1 %).
    pub preset: Option<String>,
    /// Field of view, degrees, in (0, 360] (a camera: (0, 360)).
    pub fov_deg: Option<f64>,
    /// Number of rays, in [1, 100 000].
    pub rays: Option<i64>,
    /// Minimum range, metres, in [0, 1000].
    pub min_range: Option<f64>,
    /// Maximum range, metres, in (min_range, 1000].
    pub max_range: Option<f64>,
    /// Frames per second, in (0, 1000].
    pub rate_hz: Option<f64>,
    /// Noise standard deviation: a range-finder's in metres, in
    /// [0, max_range]; a camera's (luminance) or field sampler's in [0, 10].
    pub noise_std: Option<f64>,
    /// Range-finder: the noise std's part proportional to the range,
    /// σ = noise_std + noise_proportional · ρ; in [0, 1].
    pub noise_proportional: Option<f64>,
    /// Range-finder: probability that a ray returns nothing, in [0, 0.9].
    pub dropout: Option<f64>,
    /// Range-finder: what a ray without a return reads: "max-range" (the
    /// paper's model, the default of "360" and "hokuyo-270") or "invalid"
    /// (NaN, as real logs mark it; then a return closer than min_range is
    /// invalid too, and the population code gives it no activation).
    pub no_return: Option<String>,
    /// Range-finder: std of each ray's angular jitter, degrees, in [0, 10].
    pub angular_jitter_deg: Option<f64>,
    /// Mounting pose `[x, y, heading_deg]`: finite, |x|, |y| ≤ 1000 m,
    /// |heading_deg| ≤ 360.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub mount: Option<[f64; 3]>,
    /// Blocked angular intervals.
    pub occlusions: Option<Vec<OcclusionEntry>>,
}

/// One entry of `sensor.occlusions`.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct OcclusionEntry {
    /// Start, degrees (sensor frame), in [-180, to_deg).
    pub from_deg: f64,
    /// End, degrees, in (from_deg, 180].
    pub to_deg: f64,
    /// Constant reading, metres, in (0, 1000].
    pub range: f64,
}

/// An experiment file (`experiments/*.toml`).
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name; results go to `results/<name>/` by default.
    pub name: String,
    /// What the experiment is, for the report.
    pub description: Option<String>,
    /// Path of the scenario file, relative to this file.
    pub scenario: Option<String>,
    /// Several experiment files to run one after the other (a combined
    /// experiment); excludes every other key but `name` and `description`.
    /// Each is a single experiment; a file that includes itself, directly
    /// or through another, is an error naming the chain.
    pub runs: Option<Vec<String>>,
    /// Seed of the world, the noise and the policy (≥ 0).
    pub seed: Option<i64>,
    /// Simulated duration, seconds, in (0, 1e6]. At `sensor.rate_hz` it
    /// gives at least 2 and, with the held-out part, at most 1e8 frames;
    /// the frames times the integration steps per frame are at most 1e9.
    pub duration_s: Option<f64>,
    /// Exploration policy.
    pub policy: Option<PolicySection>,
    /// Population code.
    pub popcode: Option<PopCodeSection>,
    /// Learner.
    pub learner: Option<LearnerSection>,
    /// Structure detection.
    pub structure: Option<StructureSection>,
    /// Expected structure, for grading only.
    pub expected: Option<ExpectedSection>,
    /// What the paper (Censi 2012, Tables II-IV) found for this robot, and
    /// the settings chosen so that the expected structure comes out.
    pub paper: Option<super::paper::PaperSection>,
    /// Held-out prediction.
    pub prediction: Option<PredictionSection>,
    /// The planning and servoing benchmark (`diffeolab plan`).
    pub planning: Option<super::planning::PlanningSection>,
    /// A real robot log to learn from, instead of a scenario.
    pub log: Option<LogSection>,
    /// How the log's odometry becomes commands.
    pub odometry: Option<OdometrySection>,
}

/// `[log]`: a real robot log.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct LogSection {
    /// "carmen", "breezyslam" or "rosbag2" (a rosbag2 directory with
    /// MCAP or SQLite3 storage, a bare `.mcap` or a `.db3` file).
    pub format: String,
    /// Path, relative to the experiment file (overridable with `--log`).
    pub path: String,
    /// Field of view of the scans, degrees: the angle from the first beam
    /// to the last. Needed when the log does not carry it (FLASER,
    /// RLASER, BreezySLAM); else taken from the log, and a given value
    /// must agree with it (within 0.01°).
    pub fov_deg: Option<f64>,
    /// Beams per scan (default: detected, the first scan's count); every
    /// scan must have them, and a given value must agree with the log.
    pub beams: Option<i64>,
    /// Readings at or beyond this range (metres) are "no return".
    pub no_return_at: Option<f64>,
    /// The last fraction of the log (in time) is held out for testing.
    pub holdout_fraction: Option<f64>,
    /// A pair of scans further apart than this many median periods is dropped.
    pub max_gap_factor: Option<f64>,
    /// CARMEN only: the laser message that carries the scans, "FLASER",
    /// "RLASER", "ROBOTLASER1" or "RAWLASER1" (default: the one of FLASER
    /// and ROBOTLASER1 the log has).
    pub laser: Option<String>,
    /// CARMEN only: where the scans' poses come from, "laser" (the laser
    /// line's robot pose) or "ODOM" (ODOM lines, interpolated at the
    /// scan's time). Default: "laser" when the laser line has a pose
    /// (all but RAWLASER1), else "ODOM".
    pub pose_from: Option<String>,
    /// ROS 2 bags only: the `sensor_msgs/msg/LaserScan` topic (default
    /// "/scan").
    pub scan_topic: Option<String>,
    /// ROS 2 bags only: the `nav_msgs/msg/Odometry` topic (default
    /// "/odom", used when the bag has it).
    pub odom_topic: Option<String>,
    /// ROS 2 bags only: the `geometry_msgs/msg/Twist` (or TwistStamped)
    /// command topic (default "/cmd_vel", used when the bag has it; ""
    /// ignores the commands).
    pub cmd_topic: Option<String>,
    /// ROS 2 bags only: what the odometry gives, "pose" (default: a
    /// pair's command is inferred from the motion between its poses) or
    /// "twist" (the odometry's twist at the pair's first scan).
    pub odom_motion: Option<String>,
    /// CARMEN and BreezySLAM only: seconds between scans, for a log with
    /// no usable time (all time stamps equal, or time running backwards):
    /// the scans are taken as evenly spaced at it, in the log's order.
    pub period_s: Option<f64>,
    /// Readings in (0, this) metres are the sensor's error codes, not
    /// ranges, and count as no return (default 0.02 for BreezySLAM logs,
    /// whose Hokuyo URG-04LX reports errors as values under 20 mm; else 0,
    /// none).
    pub error_codes_below_m: Option<f64>,
}

/// `[odometry]`
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct OdometrySection {
    /// "unicycle" (v, ω from poses) or "differential-drive" (wheel ticks).
    pub model: String,
    /// Deadbands of the two components; default: from the data.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub deadband: Option<[f64; 2]>,
    /// Differential drive: ticks per wheel turn.
    pub ticks_per_turn: Option<f64>,
    /// Differential drive: wheel radius, metres.
    pub wheel_radius: Option<f64>,
    /// Differential drive: "wheels" (default; commands are the signs of
    /// the left and right wheel speeds) or "twist" (the signs of v and ω,
    /// needs `axle`).
    pub commands: Option<String>,
    /// Differential drive with `commands = "twist"`: axle width, metres.
    pub axle: Option<f64>,
    /// Commands with fewer training pairs are left out of the alphabet.
    pub min_pairs: Option<i64>,
    /// Use a pair only when the `settle_pairs` pairs before and after it
    /// have the same command (drops the transitions, where odometry and
    /// laser timing disagree); default 1, 0 keeps every pair.
    pub settle_pairs: Option<i64>,
}

/// `[prediction]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct PredictionSection {
    /// Evaluate prediction on held-out data (default true).
    pub enabled: Option<bool>,
    /// Held-out seconds simulated after the training data, in (0, 1e6],
    /// long enough to hold every command for the longest horizon plus one
    /// interval; training and held-out frames together are at most 1e8.
    /// Given, shorter than `duration_s`; refused for a real log (its
    /// held-out part is `log.holdout_fraction`).
    pub holdout_s: Option<f64>,
    /// Horizons, in tuple intervals: increasing, each in [1, 1000].
    pub horizons: Option<Vec<i64>>,
    /// A cell is known after h steps when its predicted Γ is at most
    /// h × this (signal units), in (0, 1000].
    pub known_per_step: Option<f64>,
    /// Predict with sub-cell flows (default true); false: the integer maps
    /// alone, as the paper.
    pub subcell: Option<bool>,
    /// Predict the commands the structure finds null as the identity
    /// (default true; their Γ, and so the known cells, are their learned
    /// maps'); false: with their learned maps, as the paper.
    pub null_identity: Option<bool>,
}

/// `[policy]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct PolicySection {
    /// Shortest hold, seconds, in (0, duration_s] (default 2).
    pub min_hold_s: Option<f64>,
    /// Longest hold, seconds, in [min_hold_s, duration_s] (default 6).
    pub max_hold_s: Option<f64>,
    /// Which command next: "random" (uniformly), "balanced" (the one
    /// held least so far) or "continuous" (a value drawn uniformly over the
    /// robot's limits [-1, 1]², with `learner.commands = "continuous"`)
    /// (default "balanced").
    pub kind: Option<String>,
    /// `kind = "continuous"`: the fraction of holds that are a stop
    /// (u = 0, as real robots stop), in [0, 1] (default 0.1).
    pub still_fraction: Option<f64>,
}

/// `[popcode]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct PopCodeSection {
    /// Rows of the image; consecutive rays are grouped into rows. In
    /// [1, rays], dividing the number of rays.
    pub rows: Option<i64>,
    /// The angular width of a row, degrees, in (0, 360], instead of `rows`
    /// (not both): the rows are the divisor of the rays (in a simulation;
    /// any count for a real log) whose width is nearest. A rotation then
    /// moves the image by the same rows whatever the sensor's field of
    /// view and ray count.
    pub row_deg: Option<f64>,
    /// Cells per row over the range, in [1, 10 000].
    pub cells: Option<i64>,
    /// Kernel σ as a fraction of the range, in (0, 10].
    pub sigma_fraction: Option<f64>,
    /// Real logs: the upper end of the code's range, metres (refused for a
    /// simulation, whose code spans its sensor's range).
    pub max_range: Option<f64>,
    /// "uniform" (the paper: cells uniform in metres) or "quantiles"
    /// (cells uniform over the readings' distribution, calibrated on data).
    pub centres: Option<String>,
    /// Quantile centres: seconds of training data they are calibrated on,
    /// in (0, 1e6] and at most 1e8 frames.
    pub calibration_s: Option<f64>,
}

/// `[learner]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct LearnerSection {
    /// Seconds between the two observations of a tuple: a whole number of
    /// sensor frames; given, at most duration_s (default 1; a real log's
    /// default is one scan period).
    pub tuple_interval_s: Option<f64>,
    /// Adapt the tuple interval to the motion (default true): when the
    /// motion of some command leaves the search window (most of its map's
    /// certainty on the window's edge, see `dds::learn::scale`), halve the
    /// interval (whole frames, at least one) and learn again;
    /// `tuple_interval_s` is then the longest interval tried. `false`
    /// learns at `tuple_interval_s` only and reports the commands whose
    /// motion leaves the window (as does every `run --shards` or `--state`,
    /// whose states must merge with states learned at `tuple_interval_s`).
    pub adapt_interval: Option<bool>,
    /// Search radius in cells `[rows, columns]` (window side 2r+1), each in
    /// [0, 10 000] and fitting the domain. The learner and its inverse
    /// (domain × window × commands) and the frames kept must fit in
    /// memory: at most `DIFFEOLAB_MEMORY_LIMIT` (bytes, or with a K/M/G/T
    /// suffix; else 3/4 of RAM), what `ulimit -v` leaves and 3/4 of the
    /// cgroup's `memory.max` ([`crate::memory`]), checked before anything
    /// is allocated.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub search_radius_cells: Option<[i64; 2]>,
    /// Search radius as a fraction of each domain side (the paper's M), in
    /// (0, 1); the same memory bound applies.
    pub search_radius_fraction: Option<f64>,
    /// Oracle, for comparison: drop tuples with a contact inside, as the
    /// simulator's contact flag says (information the learner does not
    /// have otherwise; default false). Without it blocked motion is
    /// handled from the observations (`still_gate`). Refused for a real
    /// log, which records no contacts.
    pub skip_contacts: Option<bool>,
    /// Drop a tuple whose mean |y_{k+L} − y_k| is below this fraction of
    /// the median of its command's tuples so far (a robot that did not
    /// move as commanded, seen from the observations), in [0, 1); 0 turns
    /// it off (default 0.5).
    pub still_gate: Option<f64>,
    /// Pool each candidate displacement's cost over neighbouring cells
    /// before the argmin: "none" (the paper's argmin), "box" or
    /// "gaussian" (σ = radius / 2) (default "box").
    pub aggregation: Option<String>,
    /// The pooling radius in cells `[rows, columns]`, each in [0, 16]
    /// (default [3, 3]).
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub aggregation_radius_cells: Option<[i64; 2]>,
    /// A cell moves only if its best cost beats staying put by this
    /// fraction (0, the default, is the paper's plain argmin), in [0, 1).
    pub still_preference: Option<f64>,
    /// Command alphabet: list of `[a, b]`; default: the 9 canonical
    /// commands. Values in [-1, 1], distinct, at least 2. Or
    /// `"discrete"` (that default alphabet, one map per command) or
    /// `"continuous"`: a model whose map depends on the command value
    /// (`dds::continuous`), learned from the values held (a simulation's
    /// policy, a real log's measured velocities).
    #[serde(default, deserialize_with = "commands_key")]
    pub commands: Option<CommandsKey>,
    /// Continuous commands: bins per command axis `[n0, n1]`, each in
    /// [1, 64] (default [5, 5]); uniform over [-1, 1] in a simulation, at
    /// the quantiles of the training pairs' velocities for a real log.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub command_bins: Option<[i64; 2]>,
    /// "f32" (default) or "u8": images quantised to 8 bits and learned by
    /// the exact 8-bit learner (faster; see `estimator_u8`).
    pub images: Option<String>,
}

/// `learner.commands`: an alphabet, or which kind of commands.
#[derive(Debug, Clone, PartialEq)]
pub enum CommandsKey {
    /// `"discrete"`: the default alphabet, one map per command.
    Discrete,
    /// `"continuous"`: a map for every command value.
    Continuous,
    /// An alphabet of `[a, b]` values.
    Alphabet(Vec<[f64; 2]>),
}

fn commands_key<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<CommandsKey>, D::Error> {
    use serde::de::Error;
    let v = toml::Value::deserialize(d)?;
    match v.as_str() {
        Some("discrete") => Ok(Some(CommandsKey::Discrete)),
        Some("continuous") => Ok(Some(CommandsKey::Continuous)),
        Some(other) => Err(D::Error::custom(format!(
            "\"{other}\": must be \"discrete\", \"continuous\" or a list of [a, b] commands"
        ))),
        None => {
            <Vec<[f64; 2]> as super::exact::Shaped>::check(&v).map_err(D::Error::custom)?;
            Vec::<[f64; 2]>::deserialize(v)
                .map(|c| Some(CommandsKey::Alphabet(c)))
                .map_err(D::Error::custom)
        }
    }
}

/// `[structure]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct StructureSection {
    /// The dimensionless contrast of the decision rule (> 1, at most 1e6).
    pub contrast: Option<f64>,
    /// "paper", "learned-inverse", "weighted" or "weighted-learned-inverse".
    pub method: Option<String>,
}

/// `[expected]`
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct ExpectedSection {
    /// Null commands.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub null_commands: Vec<[f64; 2]>,
    /// Redundant groups.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub redundant_groups: Vec<Vec<[f64; 2]>>,
    /// Reversible pairs.
    #[serde(default, deserialize_with = "super::exact::req")]
    pub reversible_pairs: Vec<[[f64; 2]; 2]>,
    /// Continuous commands: the null directions, as sign patterns of the
    /// command axes (entries -1, 0, 1), e.g. `[[0, 0]]`.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub null: Option<Vec<[i64; 2]>>,
    /// Continuous commands: the reversible pairs of directions, e.g.
    /// `[[[1, 0], [-1, 0]]]`.
    #[serde(default, deserialize_with = "super::exact::opt")]
    pub reversible: Option<Vec<[[i64; 2]; 2]>>,
}

/// A sweep file (`experiments/invariance-*.toml`): a base experiment rerun
/// under reparametrisations of its commands, observations and domain.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name (the default output directory is `results/<name>/`).
    pub name: String,
    /// One line for reports.
    pub description: Option<String>,
    /// The base experiment file, relative to this file.
    pub experiment: String,
    /// Seed of the base run and of the random nuisances (default: the
    /// base experiment's seed).
    pub seed: Option<i64>,
    /// Override the base's `popcode.centres`: "uniform" or "quantiles".
    pub popcode_centres: Option<String>,
    /// With quantile centres: seconds of data they are calibrated on
    /// (default 120).
    pub calibration_s: Option<f64>,
    /// The variants, `[[variant]]`.
    #[serde(default)]
    pub variant: Vec<VariantSection>,
}

/// `[[variant]]`: a name and exactly one nuisance.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct VariantSection {
    /// Name, unique in the sweep.
    pub name: String,
    /// A map of the command values.
    pub commands: Option<CommandsSection>,
    /// A map of the observation values.
    pub observations: Option<ObservationsSection>,
    /// A map of the sensel domain.
    pub domain: Option<DomainSection>,
}

/// `commands = { ... }`: exactly one of the keys.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct CommandsSection {
    /// `"random"`: a random permutation of the labels.
    pub permute: Option<String>,
    /// One axis map per axis: "identity", "exp", "quadratic", "cube".
    pub per_axis: Option<Vec<String>>,
    /// A 2×2 matrix `M`, `u' = M u` (commands are 2-D: any other size
    /// is refused).
    pub linear: Option<Vec<Vec<f64>>>,
}

/// `observations = { map = ..., ... }`.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct ObservationsSection {
    /// "log", "sqrt", "square", "nearness", "affine", "fold", "sine".
    pub map: String,
    /// affine: scale.
    pub scale: Option<f64>,
    /// affine: offset.
    pub offset: Option<f64>,
    /// fold: the fold point.
    pub at: Option<f64>,
    /// sine: the period.
    pub period: Option<f64>,
}

/// `domain = { ... }`: exactly one of the keys.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// Beam-direction warp amplitude, in (-1, 1).
    pub beam_warp: Option<f64>,
    /// `"random"`: a random permutation of the sensels.
    pub permute: Option<String>,
}
