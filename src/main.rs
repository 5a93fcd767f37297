//! The `diffeolab` command line.

mod commands;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Learning diffeomorphism models of robotic sensorimotor cascades
/// (Censi, ICRA 2012): simulate robots, learn their DDS, find the command
/// structure.
///
/// Exit status: 0 on success, 2 on bad input (config, log, flags), 3 when
/// `--check` is given and the structure found does not match the expected.
#[derive(Parser)]
#[command(name = "diffeolab", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate and learn an experiment; write tables, report, summary.json and plots.
    Run {
        /// Experiment file (experiments/*.toml).
        experiment: PathBuf,
        /// Override the experiment's seed (world, noise and policy).
        #[arg(long, allow_hyphen_values = true)]
        seed: Option<u64>,
        /// For an experiment on a real robot log: the log file, instead of
        /// the experiment's `log.path`.
        #[arg(long)]
        log: Option<PathBuf>,
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        results: ResultArgs,
    },
    /// Simulate an experiment and write its log (JSON Lines; see the logfile docs).
    Simulate {
        /// Experiment file (a single robot).
        experiment: PathBuf,
        /// Log file to write [default: logs/<experiment name>-seed<N>.jsonl].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the experiment's seed.
        #[arg(long, allow_hyphen_values = true)]
        seed: Option<u64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Learn from a log written by `simulate`, with the experiment's learner settings.
    Learn {
        /// Experiment file (learner, population code and expected structure).
        experiment: PathBuf,
        /// The log to learn from.
        #[arg(long)]
        log: PathBuf,
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        results: ResultArgs,
    },
    /// Learn an experiment, then predict ahead from one of its held-out
    /// observations under a command sequence, with uncertainty (Fig. 3).
    /// Writes prediction.json and prediction.png.
    Predict {
        /// Experiment file (a single robot).
        experiment: PathBuf,
        /// The command sequence, first command first: "a,b a,b ...", each
        /// command as values from the alphabet, e.g. "0,1 0,1 1,0" or
        /// "-1,0 1,0"; at most 200 commands (one tuple interval each).
        #[arg(long, allow_hyphen_values = true)]
        commands: String,
        /// Which held-out frame to start from (0 = the first).
        #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
        frame: u64,
        /// Override the experiment's seed.
        #[arg(long, allow_hyphen_values = true)]
        seed: Option<u64>,
        /// Output directory [default: results/<experiment name>/predict/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Rerun an experiment under reparametrisations of its commands,
    /// observations and sensel domain, and under negative controls (paper
    /// Section VI); write sweep.md, sweep.csv, sweep.json and sweep.png.
    ///
    /// A sweep file (experiments/invariance-*.toml) names a base experiment
    /// and lists [[variant]]s, each with one nuisance:
    /// `commands = { permute = "random" | per_axis = [..] | linear = [[..],[..]] }`,
    /// `observations = { map = "log" | "sqrt" | "square" | "nearness" | "affine" | "fold" | "sine", .. }`,
    /// `domain = { beam_warp = w | permute = "random" }`.
    /// A variant is preserved when the structure it finds equals the base's
    /// expected structure mapped through the nuisance.
    Sweep {
        /// Sweep file.
        sweep: PathBuf,
        /// Output directory [default: results/<sweep name>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the seed (of the base run and of the random nuisances).
        #[arg(long, allow_hyphen_values = true)]
        seed: Option<u64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Exit with status 3 unless every nuisance (controls aside) preserves the structure.
        #[arg(long)]
        check: bool,
    },
    /// Measure speed (see `bench learn --help`).
    #[command(subcommand)]
    Bench(BenchCommand),
}

/// Benchmarks.
#[derive(Subcommand)]
enum BenchCommand {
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
        /// Frames to feed per repetition.
        #[arg(long, default_value_t = 200)]
        frames: usize,
        /// Repetitions; frames_per_s is the best, frames_per_s_median the median.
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
}

/// Where results go and how the run reports.
#[derive(clap::Args)]
struct ResultArgs {
    /// Output directory [default: results/<experiment name>/].
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Exit with status 3 if the structure found does not match the expected one.
    #[arg(long)]
    check: bool,
}

fn main() {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(true) => {}
        Ok(false) => std::process::exit(3),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(2);
        }
    }
}

/// Run the subcommand: whether it succeeded (false: exit status 3).
fn dispatch(cli: Cli) -> Result<bool> {
    commands::check_kernel()?;
    match cli.command {
        Command::Run {
            experiment,
            seed,
            log,
            set,
            results: ResultArgs { out, quiet, check },
        } => commands::run::run(&experiment, &set, seed, log.as_deref(), out, quiet, check),
        Command::Simulate {
            experiment,
            out,
            seed,
            quiet,
            set,
        } => commands::simulate::simulate(&experiment, &set, out, seed, quiet),
        Command::Learn {
            experiment,
            log,
            set,
            results: ResultArgs { out, quiet, check },
        } => commands::learn::learn(&experiment, &set, &log, out, quiet, check),
        Command::Predict {
            experiment,
            commands,
            frame,
            seed,
            out,
            quiet,
            set,
        } => commands::predict::predict(&experiment, &set, &commands, frame, seed, out, quiet),
        Command::Sweep {
            sweep,
            out,
            seed,
            quiet,
            set,
            check,
        } => commands::sweep::sweep(&sweep, &set, out, seed, quiet, check),
        Command::Bench(BenchCommand::Learn {
            height,
            width,
            window,
            frames,
            repeat,
            threads,
            u8,
        }) => {
            let setup = diffeolab::bench::LearnBench {
                height,
                width,
                window,
                frames,
                repeat,
                u8,
            };
            commands::bench::learn(&setup, threads)
        }
    }
}
