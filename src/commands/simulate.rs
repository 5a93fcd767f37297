//! `diffeolab simulate`: write an experiment's log.

use super::{bar, load, single};
use anyhow::Result;
use diffeolab::config::Shard;
use diffeolab::experiment::outdir::OutFile;
use diffeolab::experiment::pipeline;
use diffeolab::logfile::{Header, LogWriter};
use std::path::{Path, PathBuf};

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
