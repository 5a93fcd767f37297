//! `diffeolab simulate`: write an experiment's log.

use super::{bar, load, single};
use anyhow::Result;
use diffeolab::config::Shard;
use diffeolab::experiment::outdir::OutFile;
use diffeolab::experiment::pipeline;
use diffeolab::logfile;
use diffeolab::logfile::{Header, LogWriter};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A simulation is long (its size and time are stated) from this many
/// frames or this many bytes of log.
const LONG_FRAMES: u64 = 100_000;
const LONG_BYTES: u64 = 100_000_000;
/// Seconds of simulating before the time of the whole is estimated.
const TIMING_S: f64 = 2.0;

/// The expected size of a log.
struct LogPlan {
    bytes: u64,
}

impl LogPlan {
    fn is_long(&self, frames: u64) -> bool {
        frames >= LONG_FRAMES || self.bytes >= LONG_BYTES
    }
}

/// The log of `frames` frames of about `frame_bytes` each (the first
/// frame's, plus a tenth for longer numbers) must fit the free space of
/// the file system `path` goes to (statvfs), else refused before writing.
fn log_plan(path: &Path, frames: u64, frame_bytes: u64) -> Result<LogPlan> {
    let bytes = frames
        .saturating_mul(frame_bytes)
        .saturating_add(frames.saturating_mul(frame_bytes) / 10);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(st) = rustix::fs::statvfs(dir) {
        let free = st.f_bavail.saturating_mul(st.f_frsize);
        if bytes > free {
            anyhow::bail!(
                "{}: the log of {frames} frames would take about {} ({frame_bytes} bytes a frame), but the file system of {} has {} free; shorten duration_s (or prediction.holdout_s) or write the log elsewhere with --out",
                path.display(),
                format_bytes(bytes),
                dir.display(),
                format_bytes(free)
            );
        }
    }
    Ok(LogPlan { bytes })
}

/// Bytes as "377 MB", "1.2 GB" or "10.8 TB" (decimal units).
fn format_bytes(b: u64) -> String {
    match b {
        0..1_000_000 => format!("{:.0} kB", b as f64 / 1e3),
        1_000_000..1_000_000_000 => format!("{:.0} MB", b as f64 / 1e6),
        1_000_000_000..1_000_000_000_000 => format!("{:.1} GB", b as f64 / 1e9),
        _ => format!("{:.1} TB", b as f64 / 1e12),
    }
}

/// Seconds as "40 s", "12 min" or "3.5 h".
fn format_seconds(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// Simulate the experiment file `experiment` (shard `shard` of it, when
/// given) into the log `out` [default: logs/<experiment
/// name>-seed<N>[-shard<I>of<N>].jsonl].
pub fn simulate(
    experiment: &Path,
    set: &[String],
    out: Option<PathBuf>,
    seed: Option<u64>,
    shard: Option<Shard>,
    quiet: bool,
) -> Result<bool> {
    let mut exp = single(load(experiment, seed, set)?, experiment)?;
    if let Some(s) = shard {
        exp.check_shards(s.count)
            .map_err(|m| anyhow::anyhow!("--shard {s}: {m}"))?;
        exp = exp.shard_part(s);
    }
    let path = out.unwrap_or_else(|| {
        let part = shard.map_or(String::new(), |s| format!("-shard{}of{}", s.index, s.count));
        PathBuf::from("logs").join(format!("{}-seed{}{part}.jsonl", exp.name, exp.seed))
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
        shard: shard.map(|s| [s.index, s.count]),
    };
    let total = pipeline::total_frames(&exp);
    let mut frames = pipeline::simulated_frames(&exp)?.peekable();
    let plan = match frames.peek() {
        Some(first) => log_plan(&path, total, logfile::frame_bytes(first))?,
        None => LogPlan { bytes: 0 },
    };
    if !quiet && plan.is_long(total) {
        eprintln!(
            "simulating {total} frames ({} s of data): the log {} will take about {}",
            exp.duration_s,
            path.display(),
            format_bytes(plan.bytes)
        );
    }
    let mut w = LogWriter::create(outfile.path(), &header)?;
    let pb = bar(total, quiet, "simulating");
    let t0 = Instant::now();
    let mut timed = quiet || !plan.is_long(total);
    for (k, f) in frames.enumerate() {
        w.write(&f)?;
        if k % 256 == 0 {
            pb.set_position(k as u64);
            if !timed && t0.elapsed().as_secs_f64() >= TIMING_S {
                timed = true;
                let rate = k as f64 / t0.elapsed().as_secs_f64();
                pb.suspend(|| {
                    eprintln!(
                        "simulating at {rate:.0} frames/s: about {} in all",
                        format_seconds(total as f64 / rate)
                    )
                });
            }
        }
    }
    pb.finish_and_clear();
    let n = w.finish()?;
    eprintln!("wrote {n} frames to {}", path.display());
    Ok(true)
}
