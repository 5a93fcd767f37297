//! A continuous run's learner state as a state file (`run --state`,
//! `learn --state`, `run --shards`, `merge`): the state-file machinery of
//! [`crate::state_file`] with the continuous learner's statistics as the
//! state (one command per bin; `commands` holds the bin centres) and, as
//! extra arrays beside it:
//!
//! | name | shape, dtype | what |
//! |---|---|---|
//! | `command_sums` | (bins, d) int64 | the commands of each bin summed in fixed point (2⁻²⁰) |
//! | `edges_<a>` | (n_a + 1,) float64 | the bin edges of command axis `a` |
//! | `sign_sums`, `sign_counts` | as `sums`, `counts`, one row per sign bin | the 3 × 3 sign model's statistics |
//! | `sign_command_sums`, `sign_edges_<a>` | as above | its command sums and edges |
//!
//! `meta.commands_kind` is `"continuous"`; `meta.continuous` holds the
//! tuple bookkeeping. Every sum adds exactly (the 8-bit learner's and the
//! command sums are integers; the f32 sums are added in `merge`'s fixed
//! order), so states of shards merge to the same bytes whatever the split
//! is given in.

use super::{ContinuousPart, command_space, continuous_learner_params, deadband, sign_space};
use crate::config::Single;
use crate::experiment::shards::{self, encoding_meta};
use crate::npz::{Array, Values};
use crate::state_file::StateFile;
use anyhow::{Result, anyhow, bail};
use dds::continuous::tuples::ValueTupleStats;
use dds::continuous::{CommandSpace, ContinuousParams, ContinuousState};
use dds::learn::{LearnerState, Statistics, Sums};
use serde_json::{Value, json};
use std::path::Path;

/// `meta.commands_kind` of a continuous state.
pub const KIND: &str = "continuous";

/// Whether a state's `meta` is a continuous learner's.
pub fn is_continuous(meta: &Value) -> bool {
    meta["commands_kind"] == KIND
}

/// The state file of `part` (learned on `exp`) and its extra arrays.
pub fn part_file(exp: &Single, part: &ContinuousPart) -> Result<(StateFile, Vec<Array>)> {
    Ok(part_file_with(shards::source_meta(exp)?, part))
}

/// As [`part_file`], with `source` saying where it came from.
pub fn part_file_with(source: Value, part: &ContinuousPart) -> (StateFile, Vec<Array>) {
    let t = &part.training;
    let space = part.model.checked().space();
    let meta = json!({
        "source": source,
        "commands_kind": KIND,
        "encoding": encoding_meta(&part.encoding),
        "tuples": {"tuples": t.tuples},
        "continuous": {
            "training": {
                "frames": t.frames,
                "tuples": t.tuples,
                "dropped_command_change": t.dropped_command_change,
                "dropped_no_command": t.dropped_no_command,
                "dropped_broken": t.dropped_broken,
            },
            "outside_space": part.outside_space,
            "edges": space.axes().iter().map(|a| a.edges().to_vec()).collect::<Vec<_>>(),
            "learner_bytes": part.learner_bytes,
        },
    });
    let file = StateFile {
        state: part.model.inner().clone(),
        commands: centres(space),
        trajectory: Vec::new(),
        sample_readings: Vec::new(),
        meta,
    };
    let mut extra = vec![sums_array("command_sums", &part.model)];
    extra.extend(edges_arrays("edges_", space));
    let signs = part.signs.inner().forward();
    let shape = sign_shape(&part.signs);
    extra.push(Array::new(
        "sign_sums",
        &shape,
        match &signs.sums {
            Sums::F32(v) => Values::F32(v.clone()),
            Sums::U8(v) => Values::U64(v.clone()),
        },
    ));
    extra.push(Array::new(
        "sign_counts",
        &shape[..1],
        Values::U64(signs.counts.clone()),
    ));
    extra.push(sums_array("sign_command_sums", &part.signs));
    extra.extend(edges_arrays("sign_edges_", part.signs.checked().space()));
    (file, extra)
}

fn sign_shape(s: &ContinuousState) -> Vec<u64> {
    let d = s.inner().domain();
    let r = s.inner().params().search_radius;
    vec![
        s.inner().n_commands() as u64,
        d.rows.len as u64,
        d.cols.len as u64,
        2 * r[0] as u64 + 1,
        2 * r[1] as u64 + 1,
    ]
}

fn sums_array(name: &str, s: &ContinuousState) -> Array {
    let d = s.checked().space().dim() as u64;
    let n = s.checked().space().len() as u64;
    Array::new(name, &[n, d], Values::I64(s.command_sums().to_vec()))
}

fn edges_arrays(prefix: &str, space: &CommandSpace) -> Vec<Array> {
    space
        .axes()
        .iter()
        .enumerate()
        .map(|(a, ax)| {
            let e = ax.edges();
            Array::new(
                format!("{prefix}{a}"),
                &[e.len() as u64],
                Values::F64(e.to_vec()),
            )
        })
        .collect()
}

/// The centre of every bin (row-major, the last axis fastest): distinct,
/// finite values for the state's `commands`.
fn centres(space: &CommandSpace) -> Vec<Vec<f64>> {
    let axes = space.axes();
    (0..space.len())
        .map(|b| {
            let mut rest = b;
            let mut u = vec![0.0; axes.len()];
            for (a, ax) in axes.iter().enumerate().rev() {
                let k = rest % ax.len();
                rest /= ax.len();
                u[a] = 0.5 * (ax.edges()[k] + ax.edges()[k + 1]);
            }
            u
        })
        .collect()
}

/// The extra arrays of a continuous state file at `path`.
pub fn read_extra(path: &Path) -> Result<Vec<Array>, String> {
    let mut zip = crate::npz::open(path)?;
    let mut names: Vec<String> = [
        "command_sums",
        "sign_sums",
        "sign_counts",
        "sign_command_sums",
    ]
    .map(String::from)
    .to_vec();
    // edges of every command axis (up to the space's limit of axes)
    for prefix in ["edges_", "sign_edges_"] {
        names.extend(
            (0..=dds::continuous::space::MAX_BINS.ilog2() as usize + 1)
                .map(|a| format!("{prefix}{a}")),
        );
    }
    let mut out = Vec::new();
    for name in names {
        let values = if name == "sign_sums" {
            match crate::npz::get::<f32, _>(&mut zip, &name) {
                Ok(Some((s, v))) => Some((s, Values::F32(v))),
                _ => crate::npz::get::<u64, _>(&mut zip, &name)?.map(|(s, v)| (s, Values::U64(v))),
            }
        } else if name.contains("edges_") {
            crate::npz::get::<f64, _>(&mut zip, &name)?.map(|(s, v)| (s, Values::F64(v)))
        } else if name == "sign_counts" {
            crate::npz::get::<u64, _>(&mut zip, &name)?.map(|(s, v)| (s, Values::U64(v)))
        } else {
            crate::npz::get::<i64, _>(&mut zip, &name)?.map(|(s, v)| (s, Values::I64(v)))
        };
        if let Some((shape, values)) = values {
            out.push(Array::new(name, &shape, values));
        }
    }
    Ok(out)
}

fn take(extra: &[Array], name: &str) -> Result<(Vec<u64>, Values), String> {
    extra
        .iter()
        .find(|a| a.name == name)
        .map(|a| (a.shape.clone(), a.values.clone()))
        .ok_or_else(|| format!("no array `{name}`: not a continuous learner's state"))
}

/// Refuse edges `found` (array `prefix<a>`) that are not the command
/// space `want` of the experiment saved in the state.
fn same_edges(
    extra: &[Array],
    prefix: &str,
    want: &CommandSpace,
    exp: &Single,
) -> Result<(), String> {
    for (a, ax) in want.axes().iter().enumerate() {
        let name = format!("{prefix}{a}");
        let (_, v) = take(extra, &name)?;
        let Values::F64(found) = v else {
            return Err(format!("array `{name}`: not float64"));
        };
        if found != ax.edges() {
            let bins = exp.continuous.as_ref().map(|c| c.bins.clone());
            return Err(format!(
                "array `{name}` (command axis {a}'s bin edges) is {found:?}; the experiment saved in the state has {:?} (learner.command_bins = {bins:?})",
                ax.edges()
            ));
        }
    }
    if extra
        .iter()
        .any(|x| x.name == format!("{prefix}{}", want.dim()))
    {
        return Err(format!(
            "array `{prefix}{}`: more command axes than the experiment's {}",
            want.dim(),
            want.dim()
        ));
    }
    Ok(())
}

fn command_sums(extra: &[Array], name: &str, space: &CommandSpace) -> Result<Vec<i64>, String> {
    let (shape, v) = take(extra, name)?;
    let want = [space.len() as u64, space.dim() as u64];
    match v {
        Values::I64(v) if shape == want => Ok(v),
        _ => Err(format!(
            "array `{name}`: shape {shape:?}, expected {want:?} int64 (bins × command axes)"
        )),
    }
}

/// The part a continuous state file holds (`extra`: its extra arrays),
/// checked against the experiment `exp` saved in it: the command space's
/// edges, the learner's parameters and the sums' shapes.
pub fn part_of(exp: &Single, f: StateFile, extra: &[Array]) -> Result<ContinuousPart, String> {
    let m = &f.meta;
    if !is_continuous(m) {
        return Err("meta.commands_kind: not \"continuous\": a discrete learner's state".into());
    }
    let encoding = shards::encoding_of(m, f.state.domain())?;
    let space = command_space(exp).map_err(|e| e.to_string())?;
    let signs_space = sign_space(&space, deadband(exp)).map_err(|e| e.to_string())?;
    same_edges(extra, "edges_", &space, exp)?;
    same_edges(extra, "sign_edges_", &signs_space, exp)?;
    let want = continuous_learner_params(exp, &encoding);
    if *f.state.params() != want {
        return Err(format!(
            "meta.learner is {:?}; the experiment saved in the state learns with {want:?}",
            f.state.params()
        ));
    }
    if f.commands != centres(&space) {
        return Err("array `commands`: not the centres of the command space's bins".into());
    }
    let sums = command_sums(extra, "command_sums", &space)?;
    let sign_sums = command_sums(extra, "sign_command_sums", &signs_space)?;
    let (shape, v) = take(extra, "sign_sums")?;
    let (_, counts) = take(extra, "sign_counts")?;
    let Values::U64(counts) = counts else {
        return Err("array `sign_counts`: not uint64".into());
    };
    let sums_of = match v {
        Values::F32(v) => Sums::F32(v),
        Values::U64(v) => Sums::U8(v),
        _ => return Err("array `sign_sums`: not float32 or uint64".into()),
    };
    let d = f.state.domain();
    let r = want.search_radius;
    let expect = [
        signs_space.len() as u64,
        d.rows.len as u64,
        d.cols.len as u64,
        2 * r[0] as u64 + 1,
        2 * r[1] as u64 + 1,
    ];
    if shape != expect || counts.len() != signs_space.len() {
        return Err(format!(
            "array `sign_sums` has shape {shape:?} ({} counts), expected {expect:?}",
            counts.len()
        ));
    }
    let sign_state = LearnerState::new(
        want.clone(),
        d,
        signs_space.len(),
        Statistics {
            sums: sums_of,
            counts,
        },
        None,
    )
    .map_err(|e| format!("the sign model's statistics: {e}"))?;
    let c = &m["continuous"];
    let count = |k: &str| {
        c["training"][k]
            .as_u64()
            .ok_or_else(|| format!("meta.continuous.training.{k}: missing or not a count"))
    };
    let training = ValueTupleStats {
        frames: count("frames")?,
        tuples: count("tuples")?,
        dropped_command_change: count("dropped_command_change")?,
        dropped_no_command: count("dropped_no_command")?,
        dropped_broken: count("dropped_broken")?,
    };
    let counted: u64 = f.state.forward().counts.iter().sum();
    let outside_space = c["outside_space"]
        .as_u64()
        .ok_or("meta.continuous.outside_space: missing or not a count")?;
    if counted + outside_space != training.tuples {
        return Err(format!(
            "meta.continuous.training.tuples is {}, but array `counts` adds up to {counted} tuples (and {outside_space} outside the space)",
            training.tuples
        ));
    }
    let learner_bytes = c["learner_bytes"]
        .as_u64()
        .ok_or("meta.continuous.learner_bytes: missing or not a count")?
        as usize;
    let err = |e: dds::continuous::ContinuousError| e.to_string();
    let model = ContinuousState::new(&ContinuousParams::new(want.clone(), space), f.state, sums)
        .map_err(err)?;
    let signs = ContinuousState::new(
        &ContinuousParams::new(want, signs_space),
        sign_state,
        sign_sums,
    )
    .map_err(err)?;
    Ok(ContinuousPart {
        encoding,
        model,
        signs,
        training,
        outside_space,
        learner_bytes,
    })
}

/// What writing `part` (of `exp`) and reading it back gives: how a part
/// kept in memory (`run --shards`) is made to merge exactly like one read
/// from its file.
pub fn read_back(exp: &Single, part: &ContinuousPart) -> Result<ContinuousPart> {
    let (file, extra) = part_file(exp, part)?;
    let back = file.read_back().map_err(|e| anyhow!(e))?;
    part_of(exp, back, &extra).map_err(|e| anyhow!(e))
}

/// Add `next` to `acc` (the first part starts it); an incompatible part
/// is an error naming `file`.
pub fn fold(acc: &mut Option<ContinuousPart>, next: ContinuousPart, file: &Path) -> Result<()> {
    let Some(a) = acc else {
        *acc = Some(next);
        return Ok(());
    };
    if encoding_meta(&a.encoding) != encoding_meta(&next.encoding) {
        bail!(
            "{}: learned with another encoding (population code centres) than the states before it; shards of a quantile code share shard 0's calibration",
            file.display()
        );
    }
    let named = |e: dds::continuous::ContinuousError| anyhow!("{}: {e}", file.display());
    a.model.add(&next.model).map_err(named)?;
    a.signs.add(&next.signs).map_err(named)?;
    let (t, n) = (&mut a.training, &next.training);
    t.frames += n.frames;
    t.tuples += n.tuples;
    t.dropped_command_change += n.dropped_command_change;
    t.dropped_no_command += n.dropped_no_command;
    t.dropped_broken += n.dropped_broken;
    a.outside_space += next.outside_space;
    a.learner_bytes = a.learner_bytes.max(next.learner_bytes);
    Ok(())
}

/// Refuse to merge a continuous state with a discrete one: the first
/// state of the other kind is named.
pub fn same_kind(files: &[(std::path::PathBuf, Value)]) -> Result<()> {
    let (first, m0) = &files[0];
    let kind = |m: &Value| {
        if is_continuous(m) {
            "a continuous learner's (learner.commands = \"continuous\")"
        } else {
            "a discrete learner's"
        }
    };
    if let Some((f, m)) = files
        .iter()
        .find(|(_, m)| is_continuous(m) != is_continuous(m0))
    {
        bail!(
            "{} and {}: {} holds {} state, {} {} state; merge states of one kind",
            first.display(),
            f.display(),
            first.display(),
            kind(m0),
            f.display(),
            kind(m)
        );
    }
    let edges = |m: &Value| m["continuous"]["edges"].clone();
    if let Some((f, m)) = files.iter().find(|(_, m)| edges(m) != edges(m0)) {
        let bins = |m: &Value| -> Vec<usize> {
            m["continuous"]["edges"].as_array().map_or(vec![], |a| {
                a.iter()
                    .map(|e| e.as_array().map_or(0, |e| e.len().saturating_sub(1)))
                    .collect()
            })
        };
        bail!(
            "{} and {}: the states have different command spaces (learner.command_bins {:?} vs {:?}; bin edges {} vs {}); merge states learned with one command space",
            first.display(),
            f.display(),
            bins(m0),
            bins(m),
            edges(m0),
            edges(m)
        );
    }
    Ok(())
}

/// Read the continuous state file `p` and check it against `exp`.
pub fn read(exp: &Single, p: &Path) -> Result<ContinuousPart> {
    let f = StateFile::read(p)?;
    let extra = read_extra(p).map_err(|e| anyhow!("{}: {e}", p.display()))?;
    part_of(exp, f, &extra).map_err(|e| anyhow!("{}: {e}", p.display()))
}

/// The experiment of merged parts: the whole run, its frames those
/// learned, no held-out part (as [`shards::merged_experiment`]).
pub fn merged_experiment(exp: &Single, part: &ContinuousPart) -> Single {
    let mut e = exp.clone();
    e.shard = None;
    e.frames = part.training.frames;
    e.prediction = None;
    e.adapt_interval = false;
    e
}

/// Check and add the continuous states `files` (in merge order): the
/// experiment saved in them and their sum; `quiet` says nothing per file.
pub fn merge_files(
    files: &[(std::path::PathBuf, Value)],
    quiet: bool,
) -> Result<(Single, ContinuousPart)> {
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
        seen.once(&f, p)?;
        let extra = read_extra(p).map_err(|e| anyhow!("{}: {e}", p.display()))?;
        let part = part_of(&exp, f, &extra).map_err(|e| anyhow!("{}: {e}", p.display()))?;
        fold(&mut acc, part, p)?;
    }
    Ok((exp, acc.expect("at least one state")))
}
