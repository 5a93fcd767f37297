//! A simulated experiment's learner state as a file, and merging states:
//! what `run`/`learn --state`, `run --shards` and `merge` share.
//!
//! A state names its experiment by the texts of the experiment and
//! scenario files (with the `--set` overrides and the seed), so `merge`
//! needs nothing but the states and checks them again like a file given on
//! the command line. States are merged in a fixed order — by shard, then
//! by seed, then by content — so the result does not depend on the order
//! they are given in or on how the work was scheduled.

pub mod check;

use super::pipeline::{self, Part};
use crate::config::{MAX_SHARDS, Shard, Single};
use crate::encoding::Encoding;
use crate::state_file::StateFile;
use crate::tuples::TupleStats;
use anyhow::{Context, Result, anyhow, bail};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A path as a state records it: absolute and canonical (symbolic links
/// and `..` resolved) when the file exists, else joined to the working
/// directory; so states named `a.toml`, `./a.toml` or `/abs/a.toml` record
/// the same path, and a merge of them does not depend on how each shard
/// was named or on the merge order.
pub fn recorded_path(p: &Path) -> String {
    std::fs::canonicalize(p)
        .or_else(|_| std::env::current_dir().map(|d| d.join(p)))
        .unwrap_or_else(|_| p.to_path_buf())
        .display()
        .to_string()
}

/// The `source` of a state: the experiment, as texts.
pub fn source_meta(exp: &Single) -> Result<Value> {
    if exp.real.is_some() {
        bail!(
            "{}: --state and shards are for simulated experiments (and `fit`); a real log is learned whole with `run`",
            exp.path.display()
        );
    }
    let read = |p: &Path| {
        sim::bounded::read_text(p, sim::bounded::MAX_CONFIG_BYTES)
            .with_context(|| format!("{}: reading it again to save it in the state", p.display()))
    };
    Ok(json!({
        "kind": "experiment",
        "experiment": exp.name,
        "experiment_file": recorded_path(&exp.path),
        "experiment_text": read(&exp.path)?,
        "scenario_file": recorded_path(&exp.scenario.path),
        "scenario_text": read(&exp.scenario.path)?,
        "overrides": exp.overrides,
        "seed": exp.seed,
        "shard": exp.shard,
    }))
}

pub fn encoding_meta(e: &Encoding) -> Value {
    match e {
        Encoding::PopCode(p) => json!({"kind": "popcode", "popcode": p}),
        Encoding::Raw(_) => json!({"kind": "raw"}),
    }
}

/// The state file of `part`, learned on experiment `exp`.
pub fn part_file(exp: &Single, part: Part) -> Result<StateFile> {
    Ok(part_file_with(source_meta(exp)?, exp, part))
}

/// The state file of `part` of experiment `exp`, with `source` saying
/// where it came from.
pub fn part_file_with(source: Value, exp: &Single, part: Part) -> StateFile {
    let s = &part.tuple_stats;
    let meta = json!({
        "source": source,
        "encoding": encoding_meta(&part.encoding),
        "tuples": {
            "frames": s.frames,
            "tuples": s.tuples,
            "dropped_command_change": s.dropped_command_change,
            "dropped_contact": s.dropped_contact,
            "dropped_no_command": s.dropped_no_command,
            "dropped_still": s.dropped_still,
            "contact_frames": part.contacts,
        },
    });
    StateFile {
        state: part.state,
        commands: exp.alphabet.iter().map(|u| u.to_vec()).collect(),
        trajectory: part.trajectory,
        sample_readings: part.sample_readings,
        meta,
    }
}

/// The part a state file holds.
pub fn part_of(f: StateFile) -> Result<Part, String> {
    let m = &f.meta;
    let count = |k: &str| {
        m["tuples"][k]
            .as_u64()
            .ok_or_else(|| format!("meta.tuples.{k}: missing or not a count"))
    };
    let encoding = encoding_of(m, f.state.domain())?;
    Ok(Part {
        tuple_stats: TupleStats {
            frames: count("frames")?,
            tuples: count("tuples")?,
            dropped_command_change: count("dropped_command_change")?,
            dropped_contact: count("dropped_contact")?,
            dropped_no_command: count("dropped_no_command")?,
            // absent from state files written before the still gate
            dropped_still: m["tuples"]["dropped_still"].as_u64().unwrap_or(0),
        },
        contacts: count("contact_frames")?,
        encoding,
        state: f.state,
        trajectory: f.trajectory,
        sample_readings: f.sample_readings,
    })
}

/// The encoding a state's `meta` names, on the state's `domain`.
pub fn encoding_of(m: &Value, domain: dds::domain::Domain) -> Result<Encoding, String> {
    let encoding = match m["encoding"]["kind"].as_str() {
        Some("raw") => Encoding::Raw(domain),
        Some("popcode") => Encoding::PopCode(
            serde_json::from_value(m["encoding"]["popcode"].clone())
                .map_err(|e| format!("meta.encoding.popcode: {e}"))?,
        ),
        _ => return Err("meta.encoding.kind: must be \"raw\" or \"popcode\"".into()),
    };
    if encoding.domain() != domain {
        return Err(format!(
            "meta.encoding: its domain {} is not the state's {}",
            encoding.domain().describe(),
            domain.describe()
        ));
    }
    Ok(encoding)
}

/// The experiment a state's `source` names (checked again from its
/// texts), at its seed, whole (not a shard).
pub fn experiment_of(source: &Value, file: &Path) -> Result<Single> {
    let text = |k: &str| {
        source[k]
            .as_str()
            .ok_or_else(|| anyhow!("{}: meta.source.{k}: missing", file.display()))
    };
    let set: Vec<String> = serde_json::from_value(source["overrides"].clone())
        .with_context(|| format!("{}: meta.source.overrides", file.display()))?;
    let mut exp = crate::config::experiment::single_from_texts(
        Path::new(text("experiment_file")?),
        text("experiment_text")?,
        Path::new(text("scenario_file")?),
        text("scenario_text")?,
        &set,
    )
    .with_context(|| format!("{}: the experiment saved in the state", file.display()))?;
    exp.seed = source["seed"]
        .as_u64()
        .ok_or_else(|| anyhow!("{}: meta.source.seed: missing", file.display()))?;
    Ok(exp)
}

/// The experiment of merged parts: the whole run, its frames those
/// learned, no held-out part.
pub fn merged_experiment(exp: &Single, part: &Part) -> Single {
    let mut e = exp.clone();
    e.shard = None;
    e.frames = part.tuple_stats.frames;
    e.prediction = None;
    // states are learned at the configured interval, never adapted
    e.adapt_interval = false;
    e
}

/// How states are ordered for merging: shard, seed, then content.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct MergeKey {
    shard: Option<Shard>,
    seed: u64,
    digest: u64,
}

impl MergeKey {
    /// The key of the state file `file` with `meta`: its content is
    /// hashed (FNV-1a) as it streams by.
    pub fn of(meta: &Value, file: &Path) -> Result<MergeKey> {
        let f = sim::bounded::open_regular(file).with_context(|| file.display().to_string())?;
        let mut r = std::io::BufReader::with_capacity(1 << 20, f);
        let mut h = crate::npz::FNV_START;
        loop {
            let buf =
                std::io::BufRead::fill_buf(&mut r).with_context(|| file.display().to_string())?;
            if buf.is_empty() {
                break;
            }
            h = crate::npz::fnv1a(h, buf);
            let n = buf.len();
            std::io::BufRead::consume(&mut r, n);
        }
        Ok(MergeKey {
            shard: serde_json::from_value(meta["source"]["shard"].clone()).unwrap_or(None),
            seed: meta["source"]["seed"].as_u64().unwrap_or(0),
            digest: h,
        })
    }
}

/// Everything that must agree between two states of one experiment, with
/// its name for errors.
fn identity(source: &Value) -> Vec<(&'static str, Value)> {
    let shards = source["shard"]["count"].clone();
    vec![
        ("experiment name", source["experiment"].clone()),
        ("experiment file text", source["experiment_text"].clone()),
        ("scenario file text", source["scenario_text"].clone()),
        ("--set overrides", source["overrides"].clone()),
        ("seed", source["seed"].clone()),
        ("shard count", shards),
    ]
}

/// Check that every state comes from one experiment (the first's), name
/// the first difference, refuse a shard given twice and say which shards
/// are missing.
pub fn check_same_source(files: &[(PathBuf, Value)]) -> Result<Vec<String>> {
    let (first, m0) = &files[0];
    let want = identity(&m0["source"]);
    let mut seen = std::collections::BTreeMap::new();
    for (f, m) in files {
        if m["source"]["kind"] != "experiment" {
            bail!(
                "{}: not the state of a simulated experiment (source kind {}); `merge` takes states of one kind",
                f.display(),
                m["source"]["kind"]
            );
        }
        for ((what, a), (_, b)) in want.iter().zip(identity(&m["source"])) {
            if *a != b {
                bail!(
                    "{} and {}: the states differ in {what} ({} vs {}); merge states of one experiment",
                    first.display(),
                    f.display(),
                    short(a),
                    short(&b)
                );
            }
        }
        let shard: Option<Shard> = serde_json::from_value(m["source"]["shard"].clone())
            .with_context(|| format!("{}: meta.source.shard", f.display()))?;
        if let Some(s) = shard
            && !(1..=MAX_SHARDS).contains(&s.count)
        {
            bail!(
                "{}: meta.source.shard.count {}: must be in [1, {MAX_SHARDS}], as `--shards` is",
                f.display(),
                s.count
            );
        }
        if let Some(s) = shard
            && s.index >= s.count
        {
            bail!(
                "{}: meta.source.shard.index {} of {}: must be in [0, {}]",
                f.display(),
                s.index,
                s.count,
                s.count - 1
            );
        }
        if let Some(s) = shard
            && let Some(other) = seen.insert(s.index, f.clone())
        {
            bail!(
                "{} and {}: both hold shard {s}; give each shard once",
                other.display(),
                f.display()
            );
        }
    }
    let mut notes = Vec::new();
    if let Some(n) = m0["source"]["shard"]["count"].as_u64()
        && (seen.len() as u64) < n
    {
        notes.push(format!(
            "merging {} of {n} shards (missing {}): the result is learned on that part of the data",
            seen.len(),
            missing_ranges(n, |i| seen.contains_key(&i))
        ));
    }
    Ok(notes)
}

/// The shards of `0..n` not `present`, as ranges ("1/3", "3–9/10"), at
/// most [`SHOWN_RANGES`] of them and how many more.
fn missing_ranges(n: u64, present: impl Fn(u64) -> bool) -> String {
    let mut ranges: Vec<(u64, u64)> = Vec::new();
    for i in (0..n).filter(|&i| !present(i)) {
        match ranges.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => ranges.push((i, i)),
        }
    }
    let mut parts: Vec<String> = ranges
        .iter()
        .take(SHOWN_RANGES)
        .map(|&(a, b)| {
            if a == b {
                format!("{a}/{n}")
            } else {
                format!("{a}–{b}/{n}")
            }
        })
        .collect();
    if ranges.len() > SHOWN_RANGES {
        parts.push(format!("and {} more ranges", ranges.len() - SHOWN_RANGES));
    }
    parts.join(", ")
}

/// How many ranges of missing shards a note lists.
const SHOWN_RANGES: usize = 8;

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

/// The states added so far, by the digest of their statistics: the same
/// data given twice (a state and its copy, whatever their names or
/// metadata) would count twice.
#[derive(Default)]
pub struct Seen(std::collections::HashMap<u64, PathBuf>);

impl Seen {
    /// Note `f` (read from `file`); an error if its statistics were seen.
    pub fn once(&mut self, f: &StateFile, file: &Path) -> Result<()> {
        let Some(digest) = f.statistics_digest() else {
            return Ok(());
        };
        if let Some(other) = self.0.insert(digest, file.to_path_buf()) {
            bail!(
                "{} and {}: the same learned statistics (identical sums and counts); merging them would count that data twice — give each state once",
                other.display(),
                file.display()
            );
        }
        Ok(())
    }
}

/// Add `next` to `acc` (the first part starts it); an incompatible part
/// is an error naming `file`.
pub fn fold(acc: &mut Option<Part>, next: Part, file: &Path) -> Result<()> {
    match acc {
        None => *acc = Some(next),
        Some(a) => {
            if encoding_meta(&a.encoding) != encoding_meta(&next.encoding) {
                bail!(
                    "{}: learned with another encoding (population code centres) than the states before it; shards of a quantile code share shard 0's calibration — learn every shard with this diffeolab",
                    file.display()
                );
            }
            a.add(&next).with_context(|| file.display().to_string())?;
        }
    }
    Ok(())
}

/// Simulate and learn every shard of `exp` in turn (in shard order, each
/// state as `merge` would read it back from its file) and
/// merge them: the part `merge` of the shards' states gives.
pub fn run_shards(exp: &Single, count: u64, mut progress: impl FnMut(u64)) -> Result<Part> {
    let mut acc = None;
    let mut done = 0;
    for index in 0..count {
        let shard = exp.shard_part(Shard { index, count });
        let calibrated = pipeline::shard_encoding(&shard)?;
        let frames = pipeline::simulated_frames(&shard)?.map(Ok::<_, std::convert::Infallible>);
        let part = pipeline::learn_part(&shard, frames, calibrated, |k| progress(done + k))?;
        done += shard.frames;
        let file = part_file(&shard, part)?;
        let back = file
            .read_back()
            .map_err(|e| anyhow!("shard {index}: {e}"))?;
        let part = part_of(back).map_err(|e| anyhow!("shard {index}: {e}"))?;
        fold(&mut acc, part, Path::new(&format!("shard {index}/{count}")))?;
    }
    Ok(acc.expect("at least one shard"))
}
