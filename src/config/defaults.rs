//! The defaults of every optional key, in one place.

/// `seed`.
pub const SEED: i64 = 1;
/// `duration_s`, seconds.
pub const DURATION_S: f64 = 1200.0;
/// `policy.min_hold_s`, seconds.
pub const MIN_HOLD_S: f64 = 2.0;
/// `policy.max_hold_s`, seconds.
pub const MAX_HOLD_S: f64 = 6.0;
/// `popcode.rows`, at most the rays.
pub const POPCODE_ROWS: i64 = 90;
/// `popcode.cells`.
pub const POPCODE_CELLS: i64 = 64;
/// `popcode.sigma_fraction`.
pub const SIGMA_FRACTION: f64 = 0.01;
/// `popcode.centres`.
pub const CENTRES: &str = "uniform";
/// `popcode.calibration_s` (and a sweep's `calibration_s`), seconds.
pub const CALIBRATION_S: f64 = 120.0;
/// `learner.tuple_interval_s` of a simulation, seconds (a real log's is
/// one scan period).
pub const TUPLE_INTERVAL_S: f64 = 1.0;
/// `learner.search_radius_cells`.
pub const SEARCH_RADIUS_CELLS: [usize; 2] = [7, 7];
/// `learner.adapt_interval`.
pub const ADAPT_INTERVAL: bool = true;
/// `learner.skip_contacts` (the simulator's contact flag: an oracle).
pub const SKIP_CONTACTS: bool = false;
/// `learner.still_gate`.
pub const STILL_GATE: f64 = 0.5;
/// `learner.aggregation`.
pub const AGGREGATION: &str = "box";
/// `learner.aggregation_radius_cells`.
pub const AGGREGATION_RADIUS_CELLS: [i64; 2] = [3, 3];
/// `policy.kind`.
pub const POLICY_KIND: &str = "balanced";
/// `learner.still_preference`.
pub const STILL_PREFERENCE: f64 = 0.0;
/// `learner.images`.
pub const IMAGES: &str = "f32";
/// `structure.contrast`.
pub const CONTRAST: f64 = 4.0;
/// `prediction.enabled`.
pub const PREDICTION_ENABLED: bool = true;
/// `prediction.holdout_s`, seconds.
pub const HOLDOUT_S: f64 = 240.0;
/// `prediction.horizons`, tuple intervals.
pub const HORIZONS: [i64; 4] = [1, 2, 4, 8];
/// `prediction.known_per_step`, signal units.
pub const KNOWN_PER_STEP: f64 = 0.05;
/// `prediction.subcell`.
pub const SUBCELL: bool = true;
/// `prediction.null_identity`.
pub const NULL_IDENTITY: bool = true;

/// `robot.radius`, metres.
pub const ROBOT_RADIUS: f64 = 0.2;
/// `robot.dt`, seconds.
pub const ROBOT_DT: f64 = 0.05;
/// `robot.max_linear` (unicycle, car-like), m/s.
pub const MAX_LINEAR: f64 = 0.3;
/// `robot.max_angular` (unicycle), rad/s.
pub const MAX_ANGULAR: f64 = 0.4;
/// `robot.max_steering_deg` (car-like), degrees.
pub const MAX_STEERING_DEG: f64 = 35.0;
/// `robot.wheelbase` (car-like), metres.
pub const WHEELBASE: f64 = 0.5;
/// `robot.max_wheel` (differential drive), m/s.
pub const MAX_WHEEL: f64 = 0.2;
/// `robot.axle` (differential drive), metres.
pub const AXLE: f64 = 0.5;
/// `sensor.rate_hz`.
pub const RATE_HZ: f64 = 10.0;
/// Camera `sensor.fov_deg`.
pub const CAMERA_FOV_DEG: f64 = 70.0;
/// Camera `sensor.pixels`.
pub const CAMERA_PIXELS: i64 = 64;
/// Camera `sensor.max_range`, metres.
pub const CAMERA_MAX_RANGE: f64 = 30.0;
/// Camera `sensor.noise_std` (luminance).
pub const CAMERA_NOISE_STD: f64 = 0.01;
/// Field sampler `sensor.grid`.
pub const FIELD_GRID: [i64; 2] = [12, 12];
/// Field sampler `sensor.spacing`, metres.
pub const FIELD_SPACING: f64 = 0.1;
/// Field sampler `sensor.noise_std`.
pub const FIELD_NOISE_STD: f64 = 0.005;
/// Field sampler `sensor.field_bumps`.
pub const FIELD_BUMPS: i64 = 40;
