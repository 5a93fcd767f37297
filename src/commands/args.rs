//! The command line's flags, one struct per subcommand.

use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Flags of `run`.
#[derive(Args)]
pub struct RunArgs {
    /// Experiment file (experiments/*.toml).
    pub experiment: PathBuf,
    /// Override the experiment's seed (world, noise and policy).
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// For an experiment on a real robot log: the log file, instead of
    /// the experiment's `log.path`.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Also write the learner's sufficient statistics to this file (a
    /// NumPy .npz; merge states with `diffeolab merge`). Learns at the
    /// configured `learner.tuple_interval_s` (no adaptation), so the state
    /// merges with others.
    #[arg(long)]
    pub state: Option<PathBuf>,
    /// Simulate the experiment as N shards (each `duration_s / N`, its own
    /// start, policy and noise streams), learn each and merge them: the
    /// same result, byte for byte, as `simulate --shard I/N` + `learn
    /// --state` per shard and `merge`. No held-out prediction (predict
    /// with the merged model: `predict --model`); no adaptation of the
    /// tuple interval (`learner.adapt_interval` applies to whole runs).
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(1..=diffeolab::config::MAX_SHARDS))]
    pub shards: Option<u64>,
    #[command(flatten)]
    pub overrides: Overrides,
    #[command(flatten)]
    pub results: ResultArgs,
}

/// Flags of `simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// Experiment file (a single robot).
    pub experiment: PathBuf,
    /// Log file to write [default: logs/<experiment name>-seed<N>.jsonl].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the experiment's seed.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Simulate only shard I of N (0 ≤ I < N): `duration_s / N` of data in
    /// the same world, with the shard's own start, policy and noise
    /// streams derived from (seed, I); no held-out part. Learn it with
    /// `learn --state` and merge the states with `merge`.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    pub shard: Option<diffeolab::config::Shard>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub overrides: Overrides,
}

/// Flags of `learn`.
#[derive(Args)]
pub struct LearnArgs {
    /// Experiment file (learner, population code and expected structure).
    pub experiment: PathBuf,
    /// The log to learn from.
    #[arg(long)]
    pub log: PathBuf,
    /// Also write the learner's sufficient statistics to this file (merge
    /// states with `diffeolab merge`).
    #[arg(long)]
    pub state: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: Overrides,
    #[command(flatten)]
    pub results: ResultArgs,
}

/// Flags of `predict`.
#[derive(Args)]
pub struct PredictArgs {
    /// Experiment file (a single robot).
    pub experiment: PathBuf,
    /// Predict with this model (model.npz of a run of the same
    /// experiment) instead of learning again.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The command sequence, first command first: "a,b a,b ...", each
    /// command as values from the alphabet, e.g. "0,1 0,1 1,0" or
    /// "-1,0 1,0"; at most 200 commands (one tuple interval each).
    #[arg(long, allow_hyphen_values = true)]
    pub commands: String,
    /// Which held-out frame to start from (0 = the first).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub frame: u64,
    /// A real-log experiment's log, instead of the one its file names.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Override the experiment's seed.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Output directory [default: results/<experiment name>/predict/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub overrides: Overrides,
}

/// Flags of `sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Sweep file (not with --merge).
    #[arg(required_unless_present = "merge")]
    pub sweep: Option<PathBuf>,
    /// Output directory [default: results/<sweep name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the seed (of the base run and of the random nuisances).
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Run the base and only every N-th variant, from the I-th (0 ≤ I < N),
    /// into `--out` (sweep-shard.json); merge the shards with `--merge`.
    #[arg(
        long,
        value_name = "I/N",
        conflicts_with = "merge",
        allow_hyphen_values = true
    )]
    pub shard: Option<diffeolab::config::Shard>,
    /// Merge the output directories of `sweep FILE --shard I/N` (every
    /// shard once, any order) into `--out`: the same sweep.json, sweep.csv,
    /// sweep.md and sweep.png as one `sweep FILE`.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["sweep", "seed", "set"])]
    pub merge: Vec<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Exit with status 3 unless every nuisance (controls aside) preserves the structure.
    #[arg(long)]
    pub check: bool,
}

/// Benchmarks.
#[derive(Subcommand)]
pub enum BenchCommand {
    /// Learner throughput on synthetic frames with a known shift (checked).
    /// Prints one line with frames_per_s=, pairs_per_s=, memory_bytes=.
    Learn {
        /// Domain rows.
        #[arg(long, default_value_t = 100)]
        height: usize,
        /// Domain columns.
        #[arg(long, default_value_t = 100)]
        width: usize,
        /// Search window side in cells (odd: 2r + 1).
        #[arg(long, default_value_t = 15)]
        window: usize,
        /// Frames to feed per repetition, at most 1 000 000 (and frames ×
        /// height × width × window² at most 1e12). The learner must fit the
        /// memory limit (DIFFEOLAB_MEMORY_LIMIT or 3/4 of RAM, `ulimit -v`,
        /// the cgroup's memory.max).
        #[arg(long, default_value_t = 200)]
        frames: usize,
        /// Repetitions, at most 100; frames_per_s is the best,
        /// frames_per_s_median the median.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// 8-bit images through the exact 8-bit learner (vpsadbw) instead
        /// of f32 images.
        #[arg(long)]
        u8: bool,
    },
    /// An experiment end to end (as `run`, into a scratch directory unless
    /// --out is given): prints, per run, the wall time of each stage with
    /// its share, and the end-to-end time against the time the learner's
    /// kernels alone would take for its tuples at their peak.
    Run(RunArgs),
    /// Simulator throughput on the default cluttered lab with a 360°
    /// range-finder: scans alone, whole frames in the static world and with
    /// moving pedestrians, and 64 × 48 camera-2d images. Prints one line
    /// with static_scans_per_s=, sim_frames_per_s=,
    /// sim_movers_frames_per_s=, camera_2d_frames_per_s= and their ratios
    /// to static_scans_per_s.
    Sim {
        /// Rays of the range-finder, at most 100 000.
        #[arg(long, default_value_t = 360)]
        rays: usize,
        /// Scans (and frames, over all simulators) per repetition, at most
        /// 1 000 000 (and rays × frames at most 1e9).
        #[arg(long, default_value_t = 4000)]
        frames: usize,
        /// Pedestrians in the moving world, at most 200.
        #[arg(long, default_value_t = 10)]
        movers: usize,
        /// Repetitions, at most 100; the best is reported.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
    },
}

/// Where results go and how the run reports.
#[derive(Args)]
pub struct ResultArgs {
    /// Output directory [default: results/<experiment name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with status 3 if the structure found does not match the expected one.
    #[arg(long)]
    pub check: bool,
}

/// Flags of `analyse`.
#[derive(Args)]
pub struct AnalyseArgs {
    /// A model file written by `run`, `learn` or `fit` (model.npz).
    pub model: PathBuf,
    /// Output directory [default: `analyse/` beside the model].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Table method: paper, learned-inverse, weighted or
    /// weighted-learned-inverse [default: the model's].
    #[arg(long)]
    pub method: Option<String>,
    /// Contrast c of the structure rule, > 1 [default: the model's, else 4].
    #[arg(long, allow_hyphen_values = true)]
    pub contrast: Option<f64>,
}

/// Flags of `fit`.
#[derive(Args)]
pub struct FitArgs {
    /// Frames: a NumPy .npy file, (T, H, W) or (T, N), float32, float64 or uint8.
    #[arg(long)]
    pub frames: PathBuf,
    /// Commands: CSV, one row per frame (T or T − 1 rows), comma-separated
    /// values of any dimension, optional header line; row k is the command
    /// applied between frames k and k + 1.
    #[arg(long)]
    pub commands: PathBuf,
    /// Frames per tuple: (y_k, u_k, y_{k+K}) with the command held on rows k … k+K−1.
    #[arg(long, default_value_t = 1)]
    pub interval: usize,
    /// Search window radius R,C in cells [default: 7 on each axis longer than one cell].
    #[arg(long)]
    pub search_radius: Option<String>,
    /// Which axes wrap around: rows, cols, both or none.
    #[arg(long, default_value = "none")]
    pub wrap: diffeolab::experiment::fit::Wrap,
    /// Fewest tuples a command needs.
    #[arg(long, default_value_t = 10)]
    pub min_tuples: u64,
    /// Table method of the structure.
    #[arg(long, default_value = "paper")]
    pub method: String,
    /// Contrast c of the structure rule, > 1.
    #[arg(long, default_value_t = 4.0, allow_hyphen_values = true)]
    pub contrast: f64,
    /// Output directory [default: results/fit/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the learner's sufficient statistics to this file (merge
    /// states of other data with `diffeolab merge`).
    #[arg(long)]
    pub state: Option<PathBuf>,
}

/// Flags of `merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// State files written by `run`, `learn` or `fit --state` (all of one
    /// experiment, or all of `fit` with the same settings), in any order.
    #[arg(required = true)]
    pub states: Vec<PathBuf>,
    /// Output directory: state.npz, model.npz, tables, summary.json, report.
    #[arg(long)]
    pub out: PathBuf,
    /// No progress messages.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with status 3 if the structure found does not match the expected one.
    #[arg(long)]
    pub check: bool,
}

/// `--set KEY=VALUE`, on every command that loads an experiment.
#[derive(Args)]
pub struct Overrides {
    /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
    /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
    /// prefix `scenario.`, into its scenario file; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Flags of `plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Experiment file (a single simulated robot; `[planning]` configures
    /// the benchmark).
    pub experiment: PathBuf,
    /// Plan with this model (model.npz of a run of the same experiment)
    /// instead of learning again.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output directory [default: results/<experiment name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the experiment's seed (the world, the learning data and
    /// the cases all follow it).
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with status 3 when the acceptance rule fails (see plan.md).
    #[arg(long)]
    pub check: bool,
    #[command(flatten)]
    pub goal: GoalArgs,
    #[command(flatten)]
    pub overrides: Overrides,
}

/// Flags of `servo`.
#[derive(Args)]
pub struct ServoArgs {
    /// Experiment file (a single robot: simulated, or a real log).
    pub experiment: PathBuf,
    /// Servo with this model (model.npz of a run of the same experiment)
    /// instead of learning again.
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub ends: GoalInputs,
    /// Most steps (commands) before giving up [default: the experiment's
    /// planning.servo_budget, else 16].
    #[arg(long, value_name = "N")]
    pub budget: Option<usize>,
    /// Lookahead: 1 or 2 commands predicted before choosing the first.
    #[arg(long, default_value_t = 2, value_name = "K")]
    pub lookahead: usize,
    /// Output directory [default: results/<experiment name>-servo/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the experiment's seed (the world and the learning data).
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub overrides: Overrides,
}

/// The start and goal of `plan` to a goal the user gives (instead of the
/// benchmark), with the planner and the length limit.
#[derive(Args, Clone, Default)]
pub struct GoalArgs {
    #[command(flatten)]
    pub ends: GoalInputs,
    /// Planner of the plan to a goal: bfs, bidirectional, structure,
    /// greedy or structure-bfs.
    #[arg(long, default_value = "structure", value_name = "P")]
    pub planner: String,
    /// Longest plan to a goal, in commands (1 to 8).
    #[arg(long, default_value_t = 4, value_name = "L")]
    pub max_length: usize,
}

/// A start and a goal the user gives (`plan`, `servo`): two observations,
/// two poses in the experiment's world, or two scans of a real log.
#[derive(Args, Clone, Default)]
pub struct GoalInputs {
    /// Start observation: a .npy of the model's domain shape (rows, cols),
    /// float32 or float64 (uint8 for 8-bit models); with --goal.
    #[arg(long, value_name = "FILE.npy", requires = "goal")]
    pub start: Option<PathBuf>,
    /// Goal observation (as --start).
    #[arg(long, value_name = "FILE.npy", requires = "start")]
    pub goal: Option<PathBuf>,
    /// Start pose `x,y,θ` (m, m, rad) in the simulated world, observed
    /// there; with --goal-pose.
    #[arg(long, value_name = "X,Y,THETA", requires = "goal_pose", allow_hyphen_values = true,
          conflicts_with_all = ["start", "goal"])]
    pub start_pose: Option<String>,
    /// Goal pose (as --start-pose).
    #[arg(
        long,
        value_name = "X,Y,THETA",
        requires = "start_pose",
        allow_hyphen_values = true
    )]
    pub goal_pose: Option<String>,
    /// A real-log experiment's log, instead of the one its file names: the
    /// scans of --start-scan/--goal-scan, or (alone) the log of the
    /// real-log benchmark.
    #[arg(long, value_name = "LOG")]
    pub log: Option<PathBuf>,
    /// Start at this scan of the log (0 = its first scan), encoded with
    /// the model's population code; with --goal-scan.
    #[arg(long, value_name = "I", requires = "goal_scan",
          conflicts_with_all = ["start", "goal", "start_pose", "goal_pose"])]
    pub start_scan: Option<u64>,
    /// Goal scan of the log (as --start-scan).
    #[arg(long, value_name = "J", requires = "start_scan")]
    pub goal_scan: Option<u64>,
}

impl GoalInputs {
    /// Whether a start and a goal were given (plan to them, not the
    /// benchmark).
    pub fn given(&self) -> bool {
        self.start.is_some() || self.start_pose.is_some() || self.start_scan.is_some()
    }
}

/// Flags of `curve`.
#[derive(Args)]
pub struct CurveArgs {
    /// Experiment file (a single robot).
    pub experiment: PathBuf,
    /// Training durations, seconds: shorthand for `--axis duration_s=V1,V2,...`.
    #[arg(long, value_name = "S1,S2,...")]
    pub durations: Option<String>,
    /// An axis: a dotted key (as for `--set`) and its values,
    /// `KEY=V1,V2,...` (commas inside brackets belong to a value:
    /// `learner.search_radius_cells=[5,5],[7,7]`). At most two axes in
    /// all, `--durations` counted; the first is the outer one.
    #[arg(long = "axis", value_name = "KEY=V1,V2,...")]
    pub axes: Vec<String>,
    /// Seeds of every cell: `1-10`, `3`, `1,4,7` or `1-3,11-20`.
    #[arg(long, default_value = "1-5")]
    pub seeds: String,
    /// Output directory [default: results/curve-<experiment name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub overrides: Overrides,
}
