//! The `diffeolab` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use diffeolab::experiment::check::{self, Experiment, Single};
use diffeolab::experiment::outdir::{Kind, OutDir, OutFile};
use diffeolab::experiment::output::{self, Timings, WorldView};
use diffeolab::experiment::pipeline::{self, Outcome};
use diffeolab::experiment::{sweep, sweep_output};
use diffeolab::logfile::{Header, LogReader, LogWriter};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output directory [default: results/<experiment name>/predict/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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
        /// Override a key, as TOML: `KEY=VALUE` with a dotted key into the
        /// experiment (`learner.search_radius_cells=[5,5]`) or, with the
        /// prefix `scenario.`, into its scenario file; repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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

fn bar(total: u64, quiet: bool, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb.set_style(
        ProgressStyle::with_template("{prefix:>20} [{bar:40}] {pos}/{len} frames ({eta})")
            .expect("template")
            .progress_chars("=> "),
    );
    pb.set_prefix(what.to_string());
    pb
}

fn load(path: &Path, seed: Option<u64>, set: &[String]) -> Result<Experiment> {
    load_with(path, seed, None, set)
}

fn load_with(
    path: &Path,
    seed: Option<u64>,
    log: Option<&Path>,
    set: &[String],
) -> Result<Experiment> {
    let loaded = check::load_experiment_set(path, log, set)?;
    let mut e = diffeolab::experiment::real::measure(loaded)?;
    if let Some(s) = seed {
        e.set_seed(s);
    }
    Ok(e)
}

fn single(e: Experiment, path: &Path) -> Result<Single> {
    match e {
        Experiment::Single(s) => Ok(*s),
        Experiment::Combined { .. } => bail!(
            "{}: a combined experiment (with `runs`) cannot be used here; give one of its parts",
            path.display()
        ),
    }
}

fn dispatch(cli: Cli) -> Result<bool> {
    match cli.command {
        Command::Predict {
            experiment,
            commands,
            frame,
            seed,
            set,
            out,
            quiet,
        } => {
            let exp = single(load(&experiment, seed, &set)?, &experiment)?;
            let mut seq = Vec::new();
            for tok in commands.split_whitespace() {
                let vals: Vec<f64> = tok
                    .split(',')
                    .map(|v| v.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite()))
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--commands: \"{tok}\" is not a command \"a,b\" of two numbers; write commands as \"a,b a,b ...\", e.g. \"0,1 -1,0\""
                        )
                    })?;
                let j = exp
                    .alphabet
                    .iter()
                    .position(|u| u[0] == vals[0] && u[1] == vals[1])
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--commands: \"{tok}\" is not in the command alphabet {:?}",
                            exp.alphabet
                        )
                    })?;
                seq.push(j);
            }
            if seq.is_empty() {
                bail!("--commands: give at least one command, e.g. --commands \"0,1 0,1\"");
            }
            if seq.len() > diffeolab::predict::MAX_PREDICT_STEPS {
                bail!(
                    "--commands: {} commands; at most {} (the cost grows with the square of the length)",
                    seq.len(),
                    diffeolab::predict::MAX_PREDICT_STEPS
                );
            }
            let Some(pcfg) = exp.prediction.clone() else {
                bail!(
                    "{}: prediction is disabled ([prediction] enabled = false); predict needs held-out data",
                    experiment.display()
                );
            };
            if frame >= pcfg.holdout_frames {
                bail!(
                    "--frame {frame}: the experiment has {} held-out frames",
                    pcfg.holdout_frames
                );
            }
            let dir =
                out.unwrap_or_else(|| PathBuf::from("results").join(&exp.name).join("predict"));
            let outdir = OutDir::prepare(&dir, Kind::Predict)?;
            let pb = bar(pipeline::total_frames(&exp), quiet, "learning");
            let o = pipeline::run(&exp, |k| pb.set_position(k))?;
            pb.finish_and_clear();
            let start = pipeline::simulated_frames(&exp)?
                .nth((exp.frames + frame) as usize)
                .expect("frame checked against the held-out length");
            let mut y0 = Vec::new();
            o.encoding.encode(&start.readings, &mut y0);
            let maps: Vec<&diffeolab::diffeo::Diffeo> = seq.iter().map(|&j| &o.maps[j]).collect();
            let steps = if o.flows.is_empty() {
                diffeolab::predict::predict(&y0, &maps)
            } else {
                let flows: Vec<&diffeolab::flow::Flow> = seq.iter().map(|&j| &o.flows[j]).collect();
                diffeolab::predict::predict_with_flows(&y0, &maps, &flows)
            };
            let tmp = outdir.path().to_path_buf();
            let label = |u: &[f64; 2]| format!("({}, {})", u[0], u[1]);
            let json = serde_json::json!({
                "experiment": exp.name,
                "seed": exp.seed,
                "start_frame": exp.frames + frame,
                "commands": seq.iter().map(|&j| exp.alphabet[j]).collect::<Vec<_>>(),
                "known_per_step": pcfg.known_per_step,
                "subcell": pcfg.subcell,
                "steps": steps.iter().enumerate().map(|(h, (_, g))| serde_json::json!({
                    "step": h + 1,
                    "command": exp.alphabet[seq[h]],
                    "certain_fraction": g.iter().filter(|&&x| x <= (h + 1) as f32 * pcfg.known_per_step).count() as f64 / g.len() as f64,
                    "mean_gamma": g.iter().map(|&x| x.min(1e6) as f64).sum::<f64>() / g.len() as f64,
                })).collect::<Vec<_>>(),
                "start": y0,
                "predicted": steps.iter().map(|(y, _)| y).collect::<Vec<_>>(),
                "gamma": steps.iter().map(|(_, g)| g).collect::<Vec<_>>(),
            });
            let jp = tmp.join("prediction.json");
            std::fs::write(&jp, serde_json::to_string(&json)? + "\n")
                .with_context(|| jp.display().to_string())?;
            let row = diffeolab::plot::PredictionRow {
                label: seq
                    .iter()
                    .map(|&j| label(&exp.alphabet[j]))
                    .collect::<Vec<_>>()
                    .join(" "),
                start: y0.clone(),
                steps: shown_steps(steps.len())
                    .into_iter()
                    .map(|h| (h, steps[h - 1].0.clone(), steps[h - 1].1.clone()))
                    .collect(),
            };
            diffeolab::plot::prediction_grid(
                &tmp.join("prediction.png"),
                &format!("{}: prediction from held-out frame {frame}", exp.name),
                std::slice::from_ref(&row),
                exp.encoding.domain(),
                pcfg.known_per_step,
            )?;
            outdir.commit()?;
            eprintln!("prediction of {} steps in {}", seq.len(), dir.display());
            Ok(true)
        }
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
            let mut pool = rayon::ThreadPoolBuilder::new();
            if let Some(t) = threads {
                if t == 0 {
                    bail!("--threads 0: give at least 1 thread");
                }
                pool = pool.num_threads(t);
            }
            let pool = pool.build()?;
            let r = pool.install(|| diffeolab::bench::learn(&setup))?;
            println!("{r}");
            Ok(r.check_ok)
        }
        Command::Sweep {
            sweep,
            out,
            seed,
            set,
            quiet,
            check,
        } => {
            let sw = sweep::load_sweep_set(&sweep, seed, &set)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&sw.name));
            let outdir = OutDir::prepare(&dir, Kind::Sweep)?;
            let pb = bar(sweep::total_frames(&sw), quiet, &sw.name);
            let t = Instant::now();
            let o = sweep::run(&sw, &|k| pb.inc(k))?;
            pb.finish_and_clear();
            sweep_output::write(outdir.path(), &sw, &o)?;
            outdir.commit()?;
            let ok = sweep_output::all_nuisances_preserved(&o);
            for r in &o.variants {
                eprintln!(
                    "  {:<24} {:<12} preserved: {}",
                    r.variant.name,
                    r.variant.kind.name(),
                    r.preserved
                );
            }
            eprintln!(
                "{}: {} ({} variants, {:.1} s); results in {}",
                sw.name,
                if ok {
                    "every nuisance preserves the structure"
                } else {
                    "some nuisance does NOT preserve the structure"
                },
                o.variants.len(),
                t.elapsed().as_secs_f64(),
                dir.display()
            );
            Ok(ok || !check)
        }
        Command::Run {
            experiment,
            seed,
            log,
            set,
            results: ResultArgs { out, quiet, check },
        } => {
            if sweep::is_sweep_file(&experiment) {
                bail!(
                    "{} is a sweep file (it has [[variant]]s); run it with `diffeolab sweep {}`",
                    experiment.display(),
                    experiment.display()
                );
            }
            let exp = load_with(&experiment, seed, log.as_deref(), &set)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(exp.name()));
            let outdir = OutDir::prepare(&dir, Kind::Run)?;
            let tmp = outdir.path().to_path_buf();
            let ok = match exp {
                Experiment::Single(s) => {
                    let (ok, _) = run_single(&s, &tmp, quiet)?;
                    outdir.commit()?;
                    ok
                }
                Experiment::Combined {
                    name,
                    description,
                    runs,
                } => {
                    let mut all = Vec::new();
                    let mut md = format!(
                        "# {name}\n\n{description}\n\n| experiment | seed | matches expected | null | reversible pairs found |\n|---|---:|---|---|---:|\n"
                    );
                    let mut ok = true;
                    for s in &runs {
                        let sub = tmp.join(&s.name);
                        std::fs::create_dir_all(&sub).with_context(|| sub.display().to_string())?;
                        let (m, sum) = run_single(s, &sub, quiet)?;
                        ok &= m;
                        md.push_str(&format!(
                            "| [{0}]({0}/report.md) | {1} | {2} | {3} | {4} |\n",
                            s.name,
                            s.seed,
                            if m { "yes" } else { "**no**" },
                            sum["null_commands"],
                            sum["reversible_pairs"].as_array().map_or(0, |a| a.len()),
                        ));
                        all.push(sum);
                    }
                    let sum = serde_json::json!({"experiment": name, "runs": all, "matches_expected": ok});
                    let sp = tmp.join("summary.json");
                    std::fs::write(&sp, serde_json::to_string_pretty(&sum)? + "\n")
                        .with_context(|| sp.display().to_string())?;
                    output::write_text(&tmp.join("report.md"), &md)?;
                    outdir.commit()?;
                    ok
                }
            };
            eprintln!("results in {}", dir.display());
            Ok(ok || !check)
        }
        Command::Simulate {
            experiment,
            out,
            seed,
            set,
            quiet,
        } => {
            let exp = single(load(&experiment, seed, &set)?, &experiment)?;
            let path = out.unwrap_or_else(|| {
                PathBuf::from("logs").join(format!("{}-seed{}.jsonl", exp.name, exp.seed))
            });
            let outfile = OutFile::prepare(&path)?;
            let sim = pipeline::simulator(&exp)?;
            let world = sim.world().clone();
            let period = sim.frame_period();
            drop(sim);
            let header = Header {
                format: "diffeolab-log".into(),
                version: 1,
                experiment: exp.name.clone(),
                seed: exp.seed,
                robot: exp.scenario.robot.dynamics().name().into(),
                frame_period_s: period,
                alphabet: exp.alphabet.clone(),
                readings: exp.scenario.sensor.readings(),
                range: exp.scenario.sensor.range(),
                arena: world.params().arena,
                obstacles: world.obstacles().iter().map(|o| o.parts.clone()).collect(),
                holdout_from: pipeline::holdout_from(&exp),
            };
            let mut w = LogWriter::create(outfile.path(), &header)?;
            let pb = bar(pipeline::total_frames(&exp), quiet, "simulating");
            for (k, f) in pipeline::simulated_frames(&exp)?.enumerate() {
                w.write(&f)?;
                if k % 256 == 0 {
                    pb.set_position(k as u64);
                }
            }
            pb.finish_and_clear();
            let n = w.finish()?;
            eprintln!("wrote {n} frames to {}", path.display());
            Ok(true)
        }
        Command::Learn {
            experiment,
            log,
            set,
            results: ResultArgs { out, quiet, check },
        } => {
            refuse_real_log_experiment(&experiment)?;
            let reader = LogReader::open(&log)?;
            let h = reader.header().clone();
            let mut exp = single(load(&experiment, None, &set)?, &experiment)?;
            check_log_matches(&log, &h, &exp, &experiment)?;
            if h.alphabet != exp.alphabet {
                bail!(
                    "{}: the log's command alphabet {:?} differs from the experiment's {:?}",
                    log.display(),
                    h.alphabet,
                    exp.alphabet
                );
            }
            if h.readings != exp.scenario.sensor.readings() {
                bail!(
                    "{}: the log has {} readings per frame; the experiment's sensor has {}",
                    log.display(),
                    h.readings,
                    exp.scenario.sensor.readings()
                );
            }
            let period = 1.0 / exp.scenario.rate_hz;
            if (h.frame_period_s - period).abs() > 1e-9 {
                bail!(
                    "{}: the log's frame period is {} s; the experiment expects {} s",
                    log.display(),
                    h.frame_period_s,
                    period
                );
            }
            exp.seed = h.seed;
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&exp.name));
            let outdir = OutDir::prepare(&dir, Kind::Run)?;
            let tmp = outdir.path().to_path_buf();
            let pb = bar(pipeline::total_frames(&exp), quiet, "learning");
            let o = pipeline::learn(&exp, reader, h.holdout_from, |k| pb.set_position(k))?;
            pb.finish_and_clear();
            exp.frames = o.tuple_stats.frames;
            let view = WorldView {
                arena: h.arena,
                obstacles: &h.obstacles,
            };
            let ok = finish_single(
                &exp,
                &o,
                Some(&view),
                &format!("log `{}`", log.display()),
                &tmp,
            )?;
            outdir.commit()?;
            eprintln!("results in {}", dir.display());
            Ok(ok || !check)
        }
    }
}

/// The steps a prediction plot shows: all of up to 12, else 1, 2, 4, 8, …
/// and the last.
fn shown_steps(n: usize) -> Vec<usize> {
    if n <= 12 {
        return (1..=n).collect();
    }
    let mut v: Vec<usize> = std::iter::successors(Some(1usize), |h| Some(h * 2))
        .take_while(|&h| h < n)
        .collect();
    v.push(n);
    v
}

/// `learn` takes logs written by `simulate`; a real-log experiment is run
/// with `run` (checked before its log is read).
fn refuse_real_log_experiment(path: &Path) -> Result<()> {
    let text = diffeolab::bounded::read_text(path, diffeolab::bounded::MAX_CONFIG_BYTES)
        .with_context(|| path.display().to_string())?;
    if text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("log"))
    {
        bail!(
            "{}: a real-log experiment (it has a [log] section); `learn` takes logs written by `diffeolab simulate` — run it with `diffeolab run {} [--log FILE]`",
            path.display(),
            path.display()
        );
    }
    Ok(())
}

/// The log must come from this experiment: name, robot, sensor, rate,
/// alphabet and (at the log's seed) world.
fn check_log_matches(log: &Path, h: &Header, exp: &Single, experiment: &Path) -> Result<()> {
    let fail = |what: &str, in_log: String, in_exp: String| {
        anyhow::anyhow!(
            "{}: the log was simulated with {what} {in_log}, but {} has {in_exp}; learn it with the experiment that wrote it",
            log.display(),
            experiment.display()
        )
    };
    if h.experiment != exp.name {
        return Err(fail(
            "experiment",
            format!("\"{}\"", h.experiment),
            format!("\"{}\"", exp.name),
        ));
    }
    let robot = exp.scenario.robot.dynamics().name();
    if h.robot != robot {
        return Err(fail("robot", h.robot.clone(), robot.to_string()));
    }
    if h.alphabet != exp.alphabet {
        return Err(fail(
            "command alphabet",
            format!("{:?}", h.alphabet),
            format!("{:?}", exp.alphabet),
        ));
    }
    if h.readings != exp.scenario.sensor.readings() {
        return Err(fail(
            "readings per frame",
            h.readings.to_string(),
            exp.scenario.sensor.readings().to_string(),
        ));
    }
    if h.range != exp.scenario.sensor.range() {
        return Err(fail(
            "sensor range",
            format!("{:?}", h.range),
            format!("{:?}", exp.scenario.sensor.range()),
        ));
    }
    let period = 1.0 / exp.scenario.rate_hz;
    if (h.frame_period_s - period).abs() > 1e-9 {
        return Err(fail(
            "frame period",
            format!("{} s", h.frame_period_s),
            format!("{period} s"),
        ));
    }
    let mut at_seed = exp.clone();
    at_seed.seed = h.seed;
    let world = pipeline::world_of(&at_seed);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    if h.arena != world.params().arena || h.obstacles != obstacles {
        return Err(fail(
            "a world",
            format!("(seed {})", h.seed),
            "another world at that seed".into(),
        ));
    }
    Ok(())
}

fn run_single(exp: &Single, dir: &Path, quiet: bool) -> Result<(bool, serde_json::Value)> {
    let pb = bar(pipeline::total_frames(exp), quiet, &exp.name);
    if let Some(real) = &exp.real {
        let frames = diffeolab::experiment::real::frames(real)?;
        let o = pipeline::learn(exp, frames, Some(real.holdout_from), |k| pb.set_position(k))?;
        pb.finish_and_clear();
        let source = format!("real log `{}`", real.path.display());
        let ok = finish_single(exp, &o, None, &source, dir)?;
        let sum = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json"))?)?;
        return Ok((ok, sum));
    }
    let o = pipeline::run(exp, |k| pb.set_position(k))?;
    pb.finish_and_clear();
    let world = pipeline::world_of(exp);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    let view = WorldView {
        arena: world.params().arena,
        obstacles: &obstacles,
    };
    let (placed, requested) = world.placed();
    let source = if placed < requested {
        eprintln!(
            "{}: placed {placed} of {requested} obstacles (the others found no free place)",
            exp.name
        );
        format!("simulation (placed {placed} of {requested} obstacles)")
    } else {
        "simulation".to_string()
    };
    let ok = finish_single(exp, &o, Some(&view), &source, dir)?;
    let sum = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json"))?)?;
    Ok((ok, sum))
}

fn finish_single(
    exp: &Single,
    o: &Outcome,
    view: Option<&WorldView>,
    source: &str,
    dir: &Path,
) -> Result<bool> {
    let t = Instant::now();
    output::write_single(dir, exp, o, view)?;
    let timings = Timings {
        learn_s: o.learn_seconds,
        structure_s: o.structure_seconds,
        output_s: t.elapsed().as_secs_f64(),
    };
    output::write_text(
        &dir.join("report.md"),
        &output::report(exp, o, source, &timings),
    )?;
    eprintln!(
        "{}: {} (learning {:.1} s)",
        exp.name,
        if o.matches_expected {
            "structure matches the expected one"
        } else {
            "structure does NOT match the expected one"
        },
        o.learn_seconds
    );
    Ok(o.matches_expected)
}
