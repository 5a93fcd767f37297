//! `diffeolab merge STATE… --out DIR`: add learner states and write what
//! `learn` would have written on all their data.

use super::args::MergeArgs;
use super::{finish_single, fit};
use anyhow::{Result, anyhow, bail};
use diffeolab::experiment::continuous::{self, output as cout, state as cstate};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::WorldView;
use diffeolab::experiment::pipeline;
use diffeolab::experiment::shards::{self, MergeKey};
use diffeolab::experiment::stages;
use diffeolab::state_file::StateFile;
use serde_json::Value;
use std::path::PathBuf;

/// `diffeolab merge`.
pub fn merge(a: MergeArgs) -> Result<bool> {
    let inputs: Vec<(&str, &std::path::Path)> = a
        .states
        .iter()
        .map(|p| ("the state", p.as_path()))
        .collect();
    let outdir = OutDir::prepare_apart(&a.out, Kind::Merge, &inputs)?;
    let mut files = Vec::new();
    for p in &a.states {
        let meta = StateFile::read_meta(p)?;
        files.push((MergeKey::of(&meta, p)?, p.clone(), meta));
    }
    files.sort_by(|x, y| x.0.cmp(&y.0));
    let files: Vec<(PathBuf, Value)> = files.into_iter().map(|(_, p, m)| (p, m)).collect();
    let ok = match files[0].1["source"]["kind"].as_str() {
        Some("experiment") => {
            cstate::same_kind(&files)?;
            if cstate::is_continuous(&files[0].1) {
                merge_continuous(&files, outdir.path(), a.quiet)?
            } else {
                merge_experiment(&files, outdir.path(), a.quiet)?
            }
        }
        Some("fit") => fit::merge_fits(&files, outdir.path())?,
        k => bail!(
            "{}: meta.source.kind {k:?}: not a state `merge` knows (experiment or fit)",
            files[0].0.display()
        ),
    };
    outdir.commit()?;
    eprintln!("merged {} states into {}", files.len(), a.out.display());
    Ok(ok || !a.check)
}

/// States of one simulated experiment, in their merge order.
fn merge_experiment(
    files: &[(PathBuf, Value)],
    dir: &std::path::Path,
    quiet: bool,
) -> Result<bool> {
    let start = stages::snapshot();
    for note in shards::check_same_source(files)? {
        eprintln!("note: {note}");
    }
    let (first, meta) = &files[0];
    let exp = shards::experiment_of(&meta["source"], first)?;
    let mut acc = None;
    let mut seen = shards::Seen::default();
    for (p, _) in files {
        if !quiet {
            eprintln!("adding {}", p.display());
        }
        let f = StateFile::read(p)?;
        let named = |e: String| anyhow!("{}: {e}", p.display());
        shards::check::against(&exp, &f).map_err(named)?;
        seen.once(&f, p)?;
        let part = shards::part_of(f).map_err(named)?;
        shards::fold(&mut acc, part, p)?;
    }
    let part = acc.expect("at least one state");
    let merged = shards::merged_experiment(&exp, &part);
    let o = pipeline::conclude_part(&merged, &part)?;
    let mut source = meta["source"].clone();
    source["shard"] = Value::Null;
    shards::part_file_with(source, &merged, part).write(&dir.join("state.npz"))?;
    let world = pipeline::world_of(&merged);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    let view = WorldView {
        arena: world.params().arena,
        obstacles: &obstacles,
    };
    let source = format!("{} learner states, merged", files.len());
    Ok(finish_single(&merged, &o, Some(&view), &source, dir, &start)?.matches_expected)
}

/// States of one continuous experiment, in their merge order: state.npz
/// and the outputs of a continuous run on all their data.
fn merge_continuous(
    files: &[(PathBuf, Value)],
    dir: &std::path::Path,
    quiet: bool,
) -> Result<bool> {
    let start = stages::snapshot();
    let t0 = std::time::Instant::now();
    let (exp, part) = cstate::merge_files(files, quiet)?;
    let merged = cstate::merged_experiment(&exp, &part);
    let mut source = files[0].1["source"].clone();
    source["shard"] = Value::Null;
    let (file, extra) = cstate::part_file_with(source, &part);
    file.write_with(&dir.join("state.npz"), &extra)?;
    let none = std::iter::empty::<Result<_, std::convert::Infallible>>();
    let o = continuous::conclude(&merged, part, t0, none, |_| {})?;
    let source = format!("{} learner states, merged", files.len());
    cout::write_all(&merged, &o, &source, dir, &start)?;
    Ok(o.matches_expected)
}
