//! The keys of an experiment file but `[log]` and `[odometry]` (see
//! [`super::log`]): the top level, `[policy]`, `[popcode]`, `[learner]`,
//! `[structure]`, `[expected]`, `[paper]`, `[prediction]`, `[planning]`.

use super::{Dflt, FileKind::Experiment as E, Key, Range, closed, ints, key, open};
use crate::config::continuous::{DEFAULT_BINS, MAX_BINS_PER_AXIS};
use crate::config::defaults as d;
use crate::config::rules::{MAX_DURATION_S, MAX_SIGMA_FRACTION};

/// `popcode.cells`.
pub const POPCODE_CELLS: Key = key(
    E,
    "popcode.cells",
    "integer",
    Dflt::Int(d::POPCODE_CELLS),
    ints(1, 10_000),
    "Cells per row over the range.",
);
/// `popcode.sigma_fraction`.
pub const POPCODE_SIGMA_FRACTION: Key = key(
    E,
    "popcode.sigma_fraction",
    "number",
    Dflt::Real(d::SIGMA_FRACTION),
    open(0.0, MAX_SIGMA_FRACTION, "(of the range)"),
    "Kernel σ as a fraction of the range.",
);
/// `popcode.row_deg`.
pub const POPCODE_ROW_DEG: Key = key(
    E,
    "popcode.row_deg",
    "number",
    Dflt::Text("none (popcode.rows)"),
    open(0.0, 360.0, "degrees"),
    "Angular width of a row, instead of rows (not both): the rows whose width is nearest.",
);
/// `learner.search_radius_cells`.
pub const LEARNER_SEARCH_RADIUS_CELLS: Key = key(
    E,
    "learner.search_radius_cells",
    "[integer, integer]",
    Dflt::Pair([
        d::SEARCH_RADIUS_CELLS[0] as i64,
        d::SEARCH_RADIUS_CELLS[1] as i64,
    ]),
    ints(0, 10_000),
    "Search radius in cells [rows, columns] (window side 2r + 1); must fit the domain and the memory limit.",
);
/// `learner.command_bins`.
pub const LEARNER_COMMAND_BINS: Key = key(
    E,
    "learner.command_bins",
    "[integer, integer]",
    Dflt::Pair([DEFAULT_BINS[0] as i64, DEFAULT_BINS[1] as i64]),
    ints(1, MAX_BINS_PER_AXIS as i64),
    "Continuous commands: bins per command axis (uniform in a simulation, quantiles on a real log).",
);
/// `policy.still_fraction`.
pub const POLICY_STILL_FRACTION: Key = key(
    E,
    "policy.still_fraction",
    "number",
    Dflt::Real(crate::config::continuous::DEFAULT_STILL_FRACTION),
    closed(0.0, 1.0, ""),
    "policy.kind = \"continuous\": fraction of holds that are a stop (u = 0).",
);
/// `prediction.holdout_s`.
pub const PREDICTION_HOLDOUT_S: Key = key(
    E,
    "prediction.holdout_s",
    "number",
    Dflt::Real(d::HOLDOUT_S),
    open(0.0, MAX_DURATION_S, "s"),
    "Held-out seconds simulated after the training data; shorter than duration_s when given; refused for a real log.",
);
/// `prediction.horizons`.
pub const PREDICTION_HORIZONS: Key = key(
    E,
    "prediction.horizons",
    "array of integers",
    Dflt::Text("[1, 2, 4, 8]"),
    ints(1, 1000),
    "Horizons in tuple intervals, increasing.",
);
/// `prediction.known_per_step`.
pub const PREDICTION_KNOWN_PER_STEP: Key = key(
    E,
    "prediction.known_per_step",
    "number",
    Dflt::Real(d::KNOWN_PER_STEP),
    open(0.0, 1000.0, "(signal units)"),
    "A cell is known after h steps when its predicted Γ is at most h × this.",
);
/// `planning.lengths` and `planning.servo_lengths` entries.
pub const PLANNING_LENGTHS: Key = key(
    E,
    "planning.lengths",
    "array of integers",
    Dflt::Text("[1, 2, …, 8]"),
    ints(1, 12),
    "True plan lengths L, increasing.",
);
/// `planning.servo_lengths`.
pub const PLANNING_SERVO_LENGTHS: Key = key(
    E,
    "planning.servo_lengths",
    "array of integers",
    Dflt::Text("[1, 2, 3, 4]"),
    ints(1, 12),
    "Servoing: true displacement lengths, increasing.",
);
/// `planning.cases`.
pub const PLANNING_CASES: Key = key(
    E,
    "planning.cases",
    "integer",
    Dflt::Int(20),
    ints(1, 1000),
    "Cases per plan length.",
);
/// `planning.max_depth`.
pub const PLANNING_MAX_DEPTH: Key = key(
    E,
    "planning.max_depth",
    "integer",
    Dflt::Text("the longest of planning.lengths"),
    ints(1, 16),
    "Longest plan searched.",
);
/// `planning.max_nodes`.
pub const PLANNING_MAX_NODES: Key = key(
    E,
    "planning.max_nodes",
    "integer",
    Dflt::Int(5000),
    ints(1, 10_000_000),
    "Most predicted images a search evaluates.",
);
/// `planning.max_seconds`.
pub const PLANNING_MAX_SECONDS: Key = key(
    E,
    "planning.max_seconds",
    "number",
    Dflt::Real(10.0),
    open(0.0, 3600.0, "s"),
    "Wall-clock budget of one search.",
);
/// `planning.servo_budget`.
pub const PLANNING_SERVO_BUDGET: Key = key(
    E,
    "planning.servo_budget",
    "integer",
    Dflt::Text("3 × L + 4"),
    ints(1, 1000),
    "Servoing: most steps before giving up.",
);

const DURATION_RULE: Range = Range::Rule("(0, duration_s] s; on a real log (0, 1e6] s");
const FRACTION_BELOW_1: Range = Range::Rule("[0, 1)");

/// The experiment file's keys (but `[log]` and `[odometry]`).
pub const KEYS: &[Key] = &[
    key(
        E,
        "name",
        "string",
        Dflt::Required,
        Range::Rule("a non-empty name without slashes, not starting with '.'"),
        "Name; results go to results/<name>/ by default.",
    ),
    key(
        E,
        "description",
        "string",
        Dflt::Text("none"),
        Range::Rule("any text"),
        "What the experiment is, for the report.",
    ),
    key(
        E,
        "scenario",
        "string",
        Dflt::Text("none (a [log] or runs experiment)"),
        Range::Rule("a scenario file's path, relative to this file"),
        "The simulated world, robot and sensor.",
    ),
    key(
        E,
        "runs",
        "array of strings",
        Dflt::Text("none"),
        Range::Rule(
            "single experiment files, relative to this file; no other key but name and description",
        ),
        "A combined experiment: these run one after the other.",
    ),
    key(
        E,
        "seed",
        "integer",
        Dflt::Int(d::SEED),
        Range::Rule("≥ 0"),
        "Seed of the world, the noise and the policy.",
    ),
    key(
        E,
        "duration_s",
        "number",
        Dflt::Real(d::DURATION_S),
        Range::Rule(
            "(0, 1e6] s, at least 2 and at most 1e8 frames (with the held-out part), at most 1e9 integration steps",
        ),
        "Simulated training duration.",
    ),
    key(
        E,
        "policy.min_hold_s",
        "number",
        Dflt::Real(d::MIN_HOLD_S),
        DURATION_RULE,
        "Shortest hold of a command.",
    ),
    key(
        E,
        "policy.max_hold_s",
        "number",
        Dflt::Real(d::MAX_HOLD_S),
        Range::Rule("[min_hold_s, duration_s] s"),
        "Longest hold of a command.",
    ),
    key(
        E,
        "policy.kind",
        "string",
        Dflt::Str(d::POLICY_KIND),
        Range::Choice(&["balanced", "random", "continuous"]),
        "Which command next: the one held least, uniformly, or a value over [-1, 1]² (continuous commands).",
    ),
    POLICY_STILL_FRACTION,
    key(
        E,
        "popcode.rows",
        "integer",
        Dflt::Text("90, at most the rays"),
        Range::Rule("[1, rays], dividing the rays in a simulation"),
        "Rows of the image; consecutive rays are grouped into rows.",
    ),
    POPCODE_ROW_DEG,
    POPCODE_CELLS,
    POPCODE_SIGMA_FRACTION,
    key(
        E,
        "popcode.max_range",
        "number",
        Dflt::Real(crate::config::log::bounds::DEFAULT_MAX_RANGE),
        open(0.0, crate::config::log::bounds::MAX_RANGE, "m"),
        "Real logs: the upper end of the code's range (refused for a simulation).",
    ),
    key(
        E,
        "popcode.centres",
        "string",
        Dflt::Str(d::CENTRES),
        Range::Choice(&["uniform", "quantiles"]),
        "Cells uniform in metres (the paper) or over the readings' distribution.",
    ),
    key(
        E,
        "popcode.calibration_s",
        "number",
        Dflt::Real(d::CALIBRATION_S),
        Range::Rule("(0, 1e6] s and at most 1e8 frames"),
        "Quantile centres: seconds of training data they are calibrated on.",
    ),
    key(
        E,
        "learner.tuple_interval_s",
        "number",
        Dflt::Text("1 s; a real log's one scan period"),
        Range::Rule("(0, duration_s] s, a whole number of sensor frames"),
        "Seconds between the two observations of a tuple.",
    ),
    key(
        E,
        "learner.adapt_interval",
        "boolean",
        Dflt::Bool(d::ADAPT_INTERVAL),
        Range::Rule("true or false"),
        "Halve the tuple interval while the motion leaves the search window.",
    ),
    LEARNER_SEARCH_RADIUS_CELLS,
    key(
        E,
        "learner.search_radius_fraction",
        "number",
        Dflt::Text("none (search_radius_cells)"),
        Range::Rule("(0, 1)"),
        "Search radius as a fraction of each domain side (the paper's M), instead of cells.",
    ),
    key(
        E,
        "learner.skip_contacts",
        "boolean",
        Dflt::Bool(d::SKIP_CONTACTS),
        Range::Rule("true or false; refused for a real log"),
        "Oracle: drop tuples with a contact inside (the simulator's flag).",
    ),
    key(
        E,
        "learner.still_gate",
        "number",
        Dflt::Real(d::STILL_GATE),
        FRACTION_BELOW_1,
        "Drop a tuple that moved less than this fraction of its command's median; 0 turns it off.",
    ),
    key(
        E,
        "learner.aggregation",
        "string",
        Dflt::Str(d::AGGREGATION),
        Range::Choice(&["none", "box", "gaussian"]),
        "Pool each displacement's cost over neighbouring cells before the argmin.",
    ),
    key(
        E,
        "learner.aggregation_radius_cells",
        "[integer, integer]",
        Dflt::Pair(d::AGGREGATION_RADIUS_CELLS),
        Range::Rule("each in [0, 16]"),
        "The pooling radius in cells [rows, columns].",
    ),
    key(
        E,
        "learner.still_preference",
        "number",
        Dflt::Real(d::STILL_PREFERENCE),
        FRACTION_BELOW_1,
        "A cell moves only if its best cost beats staying put by this fraction.",
    ),
    key(
        E,
        "learner.commands",
        "string or array",
        Dflt::Str("discrete"),
        Range::Rule(
            "\"discrete\", \"continuous\" or [[a, b], …]: values in [-1, 1], distinct, at least 2",
        ),
        "The command alphabet, or which kind of commands.",
    ),
    LEARNER_COMMAND_BINS,
    key(
        E,
        "learner.images",
        "string",
        Dflt::Str(d::IMAGES),
        Range::Choice(&["f32", "u8"]),
        "u8: images quantised to 8 bits, learned by the exact 8-bit learner.",
    ),
    key(
        E,
        "structure.contrast",
        "number",
        Dflt::Real(d::CONTRAST),
        Range::Rule("> 1, at most 1e6"),
        "The dimensionless contrast of the decision rule.",
    ),
    key(
        E,
        "structure.method",
        "string",
        Dflt::Str("paper"),
        Range::Choice(&[
            "paper",
            "learned-inverse",
            "weighted",
            "weighted-learned-inverse",
        ]),
        "How the tables of the decision rules are computed.",
    ),
    key(
        E,
        "expected.null_commands",
        "array of [a, b]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "Expected null commands (grading only).",
    ),
    key(
        E,
        "expected.redundant_groups",
        "array of arrays of [a, b]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "Expected redundant groups (grading only).",
    ),
    key(
        E,
        "expected.reversible_pairs",
        "array of [[a, b], [c, d]]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "Expected reversible pairs (grading only).",
    ),
    key(
        E,
        "expected.null",
        "array of [i, j]",
        Dflt::Text("none (not judged)"),
        Range::Rule("sign patterns, entries -1, 0, 1; continuous commands only"),
        "Expected null directions, e.g. [[0, 0]].",
    ),
    key(
        E,
        "expected.reversible",
        "array of [[i, j], [k, l]]",
        Dflt::Text("none (not judged)"),
        Range::Rule("pairs of sign patterns; continuous commands only"),
        "Expected reversible pairs of directions.",
    ),
    key(
        E,
        "paper.table",
        "string",
        Dflt::Required,
        Range::Choice(&crate::config::paper::TABLES),
        "The paper's table of this robot (unicycle, car-like, differential drive).",
    ),
    key(
        E,
        "paper.null_commands",
        "array of [a, b]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "The null commands the paper found.",
    ),
    key(
        E,
        "paper.redundant_groups",
        "array of arrays of [a, b]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "The redundant groups the paper found.",
    ),
    key(
        E,
        "paper.reversible_pairs",
        "array of [[a, b], [c, d]]",
        Dflt::Text("[]"),
        Range::Rule("commands of the alphabet"),
        "The reversible pairs the paper found.",
    ),
    key(
        E,
        "paper.found",
        "string",
        Dflt::Required,
        Range::Rule("non-empty, at most 2000 characters"),
        "What the paper says it found.",
    ),
    key(
        E,
        "paper.chosen",
        "string",
        Dflt::Required,
        Range::Rule("non-empty, at most 2000 characters"),
        "Which settings were chosen so that the expected structure comes out, and why.",
    ),
    key(
        E,
        "prediction.enabled",
        "boolean",
        Dflt::Bool(d::PREDICTION_ENABLED),
        Range::Rule("true or false"),
        "Evaluate prediction on held-out data.",
    ),
    PREDICTION_HOLDOUT_S,
    PREDICTION_HORIZONS,
    PREDICTION_KNOWN_PER_STEP,
    key(
        E,
        "prediction.subcell",
        "boolean",
        Dflt::Bool(d::SUBCELL),
        Range::Rule("true or false"),
        "Predict with sub-cell flows; false: the integer maps alone (the paper).",
    ),
    key(
        E,
        "prediction.null_identity",
        "boolean",
        Dflt::Bool(d::NULL_IDENTITY),
        Range::Rule("true or false"),
        "Predict the commands found null as the identity.",
    ),
    PLANNING_LENGTHS,
    PLANNING_CASES,
    key(
        E,
        "planning.planners",
        "array of strings",
        Dflt::Text("all five"),
        Range::Choice(&[
            "bfs",
            "bidirectional",
            "structure",
            "structure-bfs",
            "greedy",
        ]),
        "The planners compared.",
    ),
    PLANNING_MAX_DEPTH,
    PLANNING_MAX_NODES,
    PLANNING_MAX_SECONDS,
    PLANNING_SERVO_LENGTHS,
    PLANNING_SERVO_BUDGET,
];
