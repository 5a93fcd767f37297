//! The `diffeolab` command line.

mod commands;

use anyhow::Result;
use clap::{Parser, Subcommand};
use commands::args::{
    AnalyseArgs, BenchCommand, CurveArgs, FitArgs, LearnArgs, MergeArgs, PlanArgs, PredictArgs,
    RunArgs, ServoArgs, SimulateArgs, SweepArgs,
};

/// Learning diffeomorphism models of robotic sensorimotor cascades
/// (Censi, ICRA 2012): simulate robots, learn their DDS, find the command
/// structure.
///
/// Exit status: 0 on success, 2 on bad input (config, log, flags), 3 when
/// `--check` is given and the structure found does not match the expected
/// (for `plan`: the planning acceptance rule fails).
#[derive(Parser)]
#[command(name = "diffeolab", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate and learn an experiment; write tables, report, summary.json and plots.
    Run(RunArgs),
    /// Simulate an experiment and write its log (JSON Lines; see docs/experiments-and-outputs.md, "Simulation log format").
    Simulate(SimulateArgs),
    /// Learn from a log written by `simulate`, with the experiment's learner settings.
    Learn(LearnArgs),
    /// Add learner states (`--state` of run, learn, fit; shards of one
    /// simulation in any order) and write what `learn` would have written
    /// on all their data: state.npz, model.npz, tables, summary.json,
    /// report.
    Merge(MergeArgs),
    /// Learn an experiment (or load its model with --model), then predict
    /// ahead from one of its held-out observations under a command
    /// sequence, with uncertainty (Fig. 3).
    /// Writes prediction.json and prediction.png.
    Predict(PredictArgs),
    /// Learn an experiment (or load its model with --model), then plan and
    /// servo with the learned maps in its simulator and grade the results
    /// against the ground truth ([planning] configures it). Writes
    /// plan.json, plan.md and plots; with --check, exit 3 when the
    /// acceptance rule fails.
    Plan(PlanArgs),
    /// Drive the observation to a goal you give (--start/--goal .npy,
    /// --start-pose/--goal-pose, or --log --start-scan/--goal-scan) with a
    /// one- or two-command lookahead on the learned maps, in closed loop:
    /// the simulator for poses, the model's predictions for .npy
    /// observations, the recorded scans (and their next scans) for a log.
    /// Writes servo.json and servo.md.
    Servo(ServoArgs),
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
    Sweep(SweepArgs),
    /// Run an experiment over a grid of up to two axes (training
    /// durations, or any dotted key with `--axis KEY=V1,V2,...`) × seeds,
    /// in parallel; write per cell the fraction of seeds whose structure
    /// matches and the held-out one-step error relative to "nothing
    /// changes": curve.json, curve.csv, curve.md and curve.png (a line plot
    /// for one axis, a heat map of the match fraction for two).
    Curve(CurveArgs),
    /// Tables, structure and summary.json from a model file (model.npz)
    /// alone, without learning again.
    Analyse(AnalyseArgs),
    /// Learn from any data: frames from a NumPy .npy file, commands from a
    /// CSV file; writes model.npz, tables, summary.json and plots.
    Fit(FitArgs),
    /// Measure speed (see `bench learn --help`, `bench sim --help`).
    #[command(subcommand)]
    Bench(BenchCommand),
    /// The configuration keys: `config keys [SECTION]` lists each key's
    /// type, default, valid range and meaning.
    #[command(subcommand)]
    Config(commands::config::ConfigCommand),
}

fn main() {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(true) => {}
        Ok(false) => std::process::exit(3),
        Err(e) => {
            eprintln!("error: {}", message(&e));
            std::process::exit(2);
        }
    }
}

/// An error and its causes on one line, each cause once: a cause whose
/// text its error already shows (an error type that prints its I/O
/// error and also returns it as its source) is not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut out = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !out.contains(&c) {
            out.push_str(": ");
            out.push_str(&c);
        }
    }
    out
}

/// Run the subcommand: whether it succeeded (false: exit status 3).
fn dispatch(cli: Cli) -> Result<bool> {
    commands::check_kernel()?;
    match cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Simulate(a) => commands::simulate::simulate(
            &a.experiment,
            &a.overrides.set,
            a.out,
            a.seed,
            a.shard,
            a.quiet,
        ),
        Command::Learn(a) => commands::learn::learn(a),
        Command::Merge(a) => commands::merge::merge(a),
        Command::Predict(a) => commands::predict::predict(&a),
        Command::Plan(a) => commands::plan::plan(a),
        Command::Servo(a) => commands::servo::servo(a),
        Command::Sweep(a) => commands::sweep::sweep(a),
        Command::Curve(a) => commands::curve::curve(a),
        Command::Analyse(a) => {
            commands::analyse::analyse(&a.model, a.out, a.method.as_deref(), a.contrast)
        }
        Command::Fit(a) => commands::fit::fit(a),
        Command::Config(c) => commands::config::config(c),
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
        Command::Bench(BenchCommand::Run(a)) => commands::bench::run(a),
        Command::Bench(BenchCommand::Sim {
            rays,
            frames,
            movers,
            repeat,
            threads,
        }) => {
            let setup = diffeolab::bench_sim::SimBench {
                rays,
                frames,
                movers,
                repeat,
            };
            commands::bench::sim(&setup, threads)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::message;

    #[test]
    fn an_os_error_is_printed_once() {
        #[derive(Debug, thiserror::Error)]
        #[error("log.jsonl: {source}")]
        struct Shown {
            source: std::io::Error,
        }
        let io = std::io::Error::from_raw_os_error(2);
        let text = io.to_string();
        let e = anyhow::Error::new(Shown { source: io }).context("reading the log");
        let m = message(&e);
        assert_eq!(m.matches(&text).count(), 1, "{m}");
        assert!(m.starts_with("reading the log: log.jsonl: "), "{m}");
    }
}
