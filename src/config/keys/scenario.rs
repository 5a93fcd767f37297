//! The keys of a scenario file: `[world]`, `[robot]`, `[sensor]`.

pub use super::Key;
use super::{Dflt, FileKind::Scenario as S, Range, closed, ints, key, open};
use crate::config::defaults as d;
use crate::config::rules::{
    MAX_ANGULAR_RAD_S, MAX_DT_S, MAX_LENGTH_M, MAX_OBSTACLES, MAX_RATE_HZ, MAX_READINGS,
    MAX_SPEED_M_S, MIN_DT_S,
};

const READINGS: i64 = MAX_READINGS as i64;

/// `world.arena`.
pub const WORLD_ARENA: Key = key(
    S,
    "world.arena",
    "[number, number]",
    Dflt::Text("[10, 8]"),
    closed(1.0, MAX_LENGTH_M, "m (each side)"),
    "Arena width and height, metres.",
);
/// `world.obstacles`.
pub const WORLD_OBSTACLES: Key = key(
    S,
    "world.obstacles",
    "integer",
    Dflt::Int(28),
    ints(0, MAX_OBSTACLES),
    "Number of obstacles; at least 90 % must be placed or the run fails.",
);
/// `world.movers`.
pub const WORLD_MOVERS: Key = key(
    S,
    "world.movers",
    "integer",
    Dflt::Int(0),
    ints(0, 200),
    "Pedestrians walking between random free-space waypoints.",
);
/// `world.mover_radius`.
pub const WORLD_MOVER_RADIUS: Key = key(
    S,
    "world.mover_radius",
    "number",
    Dflt::Real(0.2),
    open(0.0, 1.0, "m"),
    "Pedestrian radius, metres.",
);
/// `world.mover_speed`.
pub const WORLD_MOVER_SPEED: Key = key(
    S,
    "world.mover_speed",
    "number",
    Dflt::Real(0.3),
    closed(0.0, 5.0, "m/s"),
    "Pedestrian walking speed.",
);
/// `world.boxes`.
pub const WORLD_BOXES: Key = key(
    S,
    "world.boxes",
    "integer",
    Dflt::Int(0),
    ints(0, 200),
    "Pushable boxes (dynamic bodies the robot pushes).",
);
/// `world.box_side`.
pub const WORLD_BOX_SIDE: Key = key(
    S,
    "world.box_side",
    "number",
    Dflt::Real(0.4),
    open(0.0, 2.0, "m"),
    "Box side, metres.",
);
/// `world.nonconvex_fraction`.
pub const WORLD_NONCONVEX: Key = key(
    S,
    "world.nonconvex_fraction",
    "number",
    Dflt::Text("the generator's (WorldParams)"),
    closed(0.0, 1.0, ""),
    "Fraction of non-convex obstacles.",
);

/// `robot.max_linear`.
pub const ROBOT_MAX_LINEAR: Key = key(
    S,
    "robot.max_linear",
    "number",
    Dflt::Real(d::MAX_LINEAR),
    open(0.0, MAX_SPEED_M_S, "m/s"),
    "Unicycle and car-like: speed at u = 1.",
);
/// `robot.max_angular`.
pub const ROBOT_MAX_ANGULAR: Key = key(
    S,
    "robot.max_angular",
    "number",
    Dflt::Real(d::MAX_ANGULAR),
    open(0.0, MAX_ANGULAR_RAD_S, "rad/s"),
    "Unicycle: angular speed at u = 1.",
);
/// `robot.wheelbase`.
pub const ROBOT_WHEELBASE: Key = key(
    S,
    "robot.wheelbase",
    "number",
    Dflt::Real(d::WHEELBASE),
    open(0.0, MAX_LENGTH_M, "m"),
    "Car-like: wheelbase.",
);
/// `robot.max_wheel`.
pub const ROBOT_MAX_WHEEL: Key = key(
    S,
    "robot.max_wheel",
    "number",
    Dflt::Real(d::MAX_WHEEL),
    open(0.0, MAX_SPEED_M_S, "m/s"),
    "Differential drive: wheel speed at u = 1.",
);
/// `robot.axle`.
pub const ROBOT_AXLE: Key = key(
    S,
    "robot.axle",
    "number",
    Dflt::Real(d::AXLE),
    open(0.0, MAX_LENGTH_M, "m"),
    "Differential drive: axle width.",
);
/// `robot.dt`.
pub const ROBOT_DT: Key = key(
    S,
    "robot.dt",
    "number",
    Dflt::Real(d::ROBOT_DT),
    closed(MIN_DT_S, MAX_DT_S, "s"),
    "Integration time step; the sensor period must be a whole number of steps, at most 10 000.",
);

/// `sensor.rays`.
pub const SENSOR_RAYS: Key = key(
    S,
    "sensor.rays",
    "integer",
    Dflt::Text("the preset's (360: 360)"),
    ints(1, READINGS),
    "Range-finder: number of rays.",
);
/// `sensor.min_range`.
pub const SENSOR_MIN_RANGE: Key = key(
    S,
    "sensor.min_range",
    "number",
    Dflt::Text("the preset's"),
    closed(0.0, MAX_LENGTH_M, "m"),
    "Range-finder: minimum range.",
);
/// `sensor.max_range`.
pub const SENSOR_MAX_RANGE: Key = key(
    S,
    "sensor.max_range",
    "number",
    Dflt::Text("the preset's; a camera's 30"),
    open(0.0, MAX_LENGTH_M, "m"),
    "Maximum range (above min_range).",
);
/// `sensor.rate_hz`.
pub const SENSOR_RATE_HZ: Key = key(
    S,
    "sensor.rate_hz",
    "number",
    Dflt::Real(d::RATE_HZ),
    open(0.0, MAX_RATE_HZ, "Hz"),
    "Frames per second.",
);
/// `sensor.noise_proportional`.
pub const SENSOR_NOISE_PROPORTIONAL: Key = key(
    S,
    "sensor.noise_proportional",
    "number",
    Dflt::Text("the preset's"),
    closed(0.0, 1.0, ""),
    "Range-finder: noise std's part proportional to the range (σ = noise_std + this · ρ).",
);
/// `sensor.dropout`.
pub const SENSOR_DROPOUT: Key = key(
    S,
    "sensor.dropout",
    "number",
    Dflt::Text("the preset's"),
    closed(0.0, 0.9, "(a probability)"),
    "Range-finder: probability that a ray returns nothing.",
);
/// `sensor.angular_jitter_deg`.
pub const SENSOR_JITTER: Key = key(
    S,
    "sensor.angular_jitter_deg",
    "number",
    Dflt::Text("the preset's"),
    closed(0.0, 10.0, "degrees"),
    "Range-finder: std of each ray's angular jitter.",
);
/// `sensor.image`.
pub const SENSOR_IMAGE: Key = key(
    S,
    "sensor.image",
    "[integer, integer]",
    Dflt::Pair([64, 48]),
    ints(2, 1000),
    "Camera-2d: image [width, height] in pixels; width × height ≤ 100 000.",
);
/// `sensor.mount_height`.
pub const SENSOR_MOUNT_HEIGHT: Key = key(
    S,
    "sensor.mount_height",
    "number",
    Dflt::Real(0.5),
    open(0.0, 2.4, "m (below the 2.5 m walls)"),
    "Camera-2d: height of the optical centre above the floor.",
);
/// `sensor.pixels`.
pub const SENSOR_PIXELS: Key = key(
    S,
    "sensor.pixels",
    "integer",
    Dflt::Int(d::CAMERA_PIXELS),
    ints(2, READINGS),
    "Camera: photoreceptors.",
);
/// `sensor.grid`.
pub const SENSOR_GRID: Key = key(
    S,
    "sensor.grid",
    "[integer, integer]",
    Dflt::Pair(d::FIELD_GRID),
    ints(2, 10_000),
    "Field sampler: sensel grid [rows, cols]; rows × cols ≤ 100 000.",
);
/// `sensor.field_bumps`.
pub const SENSOR_FIELD_BUMPS: Key = key(
    S,
    "sensor.field_bumps",
    "integer",
    Dflt::Int(d::FIELD_BUMPS),
    ints(1, 100_000),
    "Field sampler: Gaussian bumps of the world's scalar field.",
);
/// `sensor.occlusions.range`.
pub const OCCLUSION_RANGE: Key = key(
    S,
    "sensor.occlusions.range",
    "number",
    Dflt::Required,
    open(0.0, MAX_LENGTH_M, "m"),
    "Constant reading of a blocked interval.",
);

/// The scenario file's keys.
pub const KEYS: &[Key] = &[
    WORLD_ARENA,
    WORLD_OBSTACLES,
    key(
        S,
        "world.obstacle_size",
        "[number, number]",
        Dflt::Text("the generator's (WorldParams)"),
        Range::Rule("[min, max] with 0 < min ≤ max ≤ the smaller arena side, m"),
        "Obstacle size range, metres.",
    ),
    key(
        S,
        "world.min_free_space",
        "number",
        Dflt::Text("the generator's (WorldParams)"),
        Range::Rule("[0, half the smaller arena side] m"),
        "Minimum free space between obstacles.",
    ),
    WORLD_NONCONVEX,
    WORLD_MOVERS,
    WORLD_MOVER_RADIUS,
    WORLD_MOVER_SPEED,
    WORLD_BOXES,
    WORLD_BOX_SIDE,
    key(
        S,
        "robot.kind",
        "string",
        Dflt::Required,
        Range::Choice(&["unicycle", "car-like", "differential-drive"]),
        "The robot's dynamics.",
    ),
    key(
        S,
        "robot.radius",
        "number",
        Dflt::Real(d::ROBOT_RADIUS),
        Range::Rule("positive, below a quarter of the smaller arena side less 0.1 m"),
        "Body radius, metres.",
    ),
    ROBOT_DT,
    ROBOT_MAX_LINEAR,
    ROBOT_MAX_ANGULAR,
    key(
        S,
        "robot.max_steering_deg",
        "number",
        Dflt::Real(d::MAX_STEERING_DEG),
        Range::Rule("(0, 80) degrees"),
        "Car-like: steering angle at u = 1.",
    ),
    ROBOT_WHEELBASE,
    ROBOT_MAX_WHEEL,
    ROBOT_AXLE,
    key(
        S,
        "robot.start",
        "[number, number, number]",
        Dflt::Text("a random free pose"),
        Range::Rule(
            "[x, y, heading_deg]: the disc inside the arena, |heading_deg| ≤ 360, in free space",
        ),
        "Fixed start pose.",
    ),
    key(
        S,
        "sensor.kind",
        "string",
        Dflt::Required,
        Range::Choice(&["range-finder", "camera", "camera-2d", "field-sampler"]),
        "The sensor.",
    ),
    SENSOR_IMAGE,
    SENSOR_MOUNT_HEIGHT,
    SENSOR_PIXELS,
    SENSOR_GRID,
    key(
        S,
        "sensor.spacing",
        "number",
        Dflt::Real(d::FIELD_SPACING),
        Range::Rule("positive; the grid spans at most 1000 m (≤ 1000 / (max(rows, cols) − 1))"),
        "Field sampler: distance between sensels, metres.",
    ),
    SENSOR_FIELD_BUMPS,
    key(
        S,
        "sensor.preset",
        "string",
        Dflt::Str("360"),
        Range::Choice(&[
            "360",
            "hokuyo-270",
            "cheap-360",
            "sick-lms200",
            "hokuyo-urg-04lx",
        ]),
        "Range-finder preset: defaults the other keys override.",
    ),
    key(
        S,
        "sensor.fov_deg",
        "number",
        Dflt::Text("the preset's; a camera's 70"),
        Range::Rule("(0, 360] degrees; a camera (0, 360), a camera-2d (0, 170)"),
        "Field of view.",
    ),
    SENSOR_RAYS,
    SENSOR_MIN_RANGE,
    SENSOR_MAX_RANGE,
    SENSOR_RATE_HZ,
    key(
        S,
        "sensor.noise_std",
        "number",
        Dflt::Text("the preset's; camera 0.01, field sampler 0.005"),
        Range::Rule("range-finder [0, max_range] m; camera, field sampler [0, 10]"),
        "Noise standard deviation.",
    ),
    SENSOR_NOISE_PROPORTIONAL,
    SENSOR_DROPOUT,
    key(
        S,
        "sensor.no_return",
        "string",
        Dflt::Str("max-range"),
        Range::Choice(&["max-range", "invalid"]),
        "Range-finder: what a ray without a return reads (invalid: NaN, as real logs).",
    ),
    SENSOR_JITTER,
    key(
        S,
        "sensor.mount",
        "[number, number, number]",
        Dflt::Text("[0, 0, 0]"),
        Range::Rule("finite, |x|, |y| ≤ 1000 m, |heading_deg| ≤ 360"),
        "Mounting pose [x, y, heading_deg].",
    ),
    key(
        S,
        "sensor.occlusions",
        "array of tables",
        Dflt::Text("none"),
        Range::Rule("entries { from_deg, to_deg, range }"),
        "Blocked angular intervals.",
    ),
    key(
        S,
        "sensor.occlusions.from_deg",
        "number",
        Dflt::Required,
        Range::Rule("[-180, to_deg) degrees"),
        "Start of a blocked interval (sensor frame).",
    ),
    key(
        S,
        "sensor.occlusions.to_deg",
        "number",
        Dflt::Required,
        Range::Rule("(from_deg, 180] degrees"),
        "End of a blocked interval.",
    ),
    OCCLUSION_RANGE,
];
