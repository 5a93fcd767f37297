//! `diffeolab simulate`: write an experiment's log.

use super::{bar, load, single};
use anyhow::Result;
use diffeolab::experiment::outdir::OutFile;
use diffeolab::experiment::pipeline;
use diffeolab::logfile::{Header, LogWriter};
use std::path::{Path, PathBuf};

/// Simulate the experiment file `experiment` into the log `out` [default:
/// logs/<experiment name>-seed<N>.jsonl].
pub fn simulate(
    experiment: &Path,
    set: &[String],
    out: Option<PathBuf>,
    seed: Option<u64>,
    quiet: bool,
) -> Result<bool> {
    let exp = single(load(experiment, seed, set)?, experiment)?;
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
