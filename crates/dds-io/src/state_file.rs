//! The learner's sufficient statistics as a file (`--state FILE`, and
//! `state.npz` of `merge`), readable with plain NumPy.
//!
//! Arrays, for `n` commands on an `H × W` domain and a search window of
//! radius `(R, C)`:
//!
//! | name | shape, dtype | what |
//! |---|---|---|
//! | `sums` | (n, H, W, 2R+1, 2C+1) float32 (f32 learner) or uint64 (8-bit learner, 8-bit units) | `Σ |y_{k+1}[r, c] − y_k[r + dr, c + dc]|` over the tuples of command `j`, at `[j, r, c, dr + R, dc + C]`; 0 where the source is outside the domain |
//! | `counts` | (n,) uint64 | tuples summed per command |
//! | `inverse_sums`, `inverse_counts` | as above | the same for the reversed tuples (the inverses), when learned |
//! | `commands` | (n, d) float64 | the command values, in alphabet order |
//! | `domain_shape`, `domain_wraps` | (2,) int64, (2,) uint8 | as in `model.npz` |
//! | `trajectory` | (T, 2) float32 | the robot's positions (m), every training frame (empty when unknown) |
//! | `sample_readings` | (m,) float32 | one observation, for plots |
//! | `format_version` | (1,) int64 | [`FORMAT_VERSION`] |
//! | `meta` | (1,) unicode | JSON: `format` = "diffeolab-state", the learner's parameters, where the data came from (`source`, with the shard), the encoding, tuple bookkeeping |
//!
//! The mean cost of offset `(dr, dc)` at cell `(r, c)` is
//! `sums[j, r, c, dr+R, dc+C] / counts[j]` (divide by 255 more for the
//! 8-bit learner); φ is its argmin. States of disjoint data add up.

use crate::npz::{Array, get, need, put, put_str};
use dds::learn::{Aggregation, Images, LearnerParams, LearnerState, Statistics, Sums};
use serde_json::{Value, json};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The version written in `format_version`.
pub const FORMAT_VERSION: i64 = 1;

/// The `format` of `meta`.
pub const FORMAT: &str = "diffeolab-state";

/// A learner state as stored.
#[derive(Clone, Debug)]
pub struct StateFile {
    /// The statistics and the learner's parameters.
    pub state: LearnerState,
    /// Command values in alphabet order.
    pub commands: Vec<Vec<f64>>,
    /// Robot positions of the training frames (may be empty).
    pub trajectory: Vec<[f32; 2]>,
    /// One observation, for plots (may be empty).
    pub sample_readings: Vec<f32>,
    /// Metadata (JSON object); `learner` and `format` are written from
    /// `state`, the rest is the caller's.
    pub meta: Value,
}

/// Why a state file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum StateFileError {
    /// The OS refused.
    #[error("{file}: {cause}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// Not a state file of ours, or damaged.
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn learner_meta(p: &LearnerParams) -> Value {
    let (images, range) = match p.images {
        Images::F32 => ("f32", None),
        Images::U8 { range } => ("u8", Some(range)),
    };
    json!({
        "search_radius_cells": p.search_radius,
        "images": images,
        "u8_range": range,
        "still_preference": p.still_preference,
        "learn_inverses": p.learn_inverses,
        "flows": p.flows,
        "batch": p.batch,
        "aggregation": p.aggregation.name(),
        "aggregation_radius_cells": match p.aggregation {
            Aggregation::None => [0, 0],
            Aggregation::Box { radius } | Aggregation::Gaussian { radius } => radius,
        },
    })
}

fn learner_from_meta(v: &Value) -> Result<LearnerParams, String> {
    let bad = |key: &str| format!("meta.learner.{key}: missing or of the wrong type");
    let radius: [usize; 2] = serde_json::from_value(v["search_radius_cells"].clone())
        .map_err(|_| bad("search_radius_cells"))?;
    let images = match v["images"].as_str() {
        Some("f32") => Images::F32,
        Some("u8") => Images::U8 {
            range: serde_json::from_value(v["u8_range"].clone()).map_err(|_| bad("u8_range"))?,
        },
        _ => return Err(bad("images (\"f32\" or \"u8\")")),
    };
    let flag = |key: &str| v[key].as_bool().ok_or_else(|| bad(key));
    Ok(LearnerParams {
        search_radius: radius,
        batch: v["batch"].as_u64().ok_or_else(|| bad("batch"))? as usize,
        still_preference: v["still_preference"]
            .as_f64()
            .ok_or_else(|| bad("still_preference"))? as f32,
        images,
        learn_inverses: flag("learn_inverses")?,
        flows: flag("flows")?,
        aggregation: aggregation_from_meta(v)?,
    })
}

/// The aggregation of a state's learner (none in files written before it
/// existed).
fn aggregation_from_meta(v: &Value) -> Result<Aggregation, String> {
    let bad = |key: &str| format!("meta.learner.{key}: missing or of the wrong type");
    let radius = || -> Result<[usize; 2], String> {
        serde_json::from_value(v["aggregation_radius_cells"].clone())
            .map_err(|_| bad("aggregation_radius_cells"))
    };
    match v["aggregation"].as_str() {
        None | Some("none") => Ok(Aggregation::None),
        Some("box") => Ok(Aggregation::Box { radius: radius()? }),
        Some("gaussian") => Ok(Aggregation::Gaussian { radius: radius()? }),
        Some(_) => Err(bad("aggregation (\"none\", \"box\" or \"gaussian\")")),
    }
}

fn sums_shape(s: &LearnerState) -> [u64; 5] {
    let d = s.domain();
    let r = s.params().search_radius;
    [
        s.n_commands() as u64,
        d.rows.len as u64,
        d.cols.len as u64,
        2 * r[0] as u64 + 1,
        2 * r[1] as u64 + 1,
    ]
}

fn put_statistics<W: Write + Seek>(
    zip: &mut zip::ZipWriter<W>,
    prefix: &str,
    shape: &[u64; 5],
    s: &Statistics,
) -> std::io::Result<()> {
    let name = format!("{prefix}sums");
    match &s.sums {
        Sums::F32(v) => put(zip, &name, shape, v.iter().copied())?,
        Sums::U8(v) => put(zip, &name, shape, v.iter().copied())?,
    }
    put(
        zip,
        &format!("{prefix}counts"),
        &[shape[0]],
        s.counts.iter().copied(),
    )
}

impl StateFile {
    /// Write to `path` (replacing it).
    pub fn write(&self, path: &Path) -> Result<(), StateFileError> {
        self.write_with(path, &[])
    }

    /// Write to `path` (replacing it) with `extra` arrays after the
    /// state's own (a continuous learner's command sums and its sign
    /// model's statistics); their names must not be the state's own.
    /// [`StateFile::read`] ignores them; read them with [`crate::npz::get`].
    pub fn write_with(&self, path: &Path, extra: &[Array]) -> Result<(), StateFileError> {
        let io = |cause| StateFileError::Io {
            file: path.to_path_buf(),
            cause,
        };
        let f = std::fs::File::create(path).map_err(io)?;
        let mut w = std::io::BufWriter::new(f);
        self.write_to(&mut w, extra).map_err(io)?;
        w.flush().map_err(io)
    }

    /// The bytes of the file.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.to_bytes_with(&[])
    }

    /// The bytes of the file with `extra` arrays ([`StateFile::write_with`]).
    pub fn to_bytes_with(&self, extra: &[Array]) -> Vec<u8> {
        let mut c = std::io::Cursor::new(Vec::new());
        self.write_to(&mut c, extra).expect("writing to memory");
        c.into_inner()
    }

    fn write_to<W: Write + Seek>(&self, w: &mut W, extra: &[Array]) -> std::io::Result<()> {
        let mut zip = zip::ZipWriter::new(crate::npz::Abandon::new(w));
        let s = &self.state;
        let shape = sums_shape(s);
        put_statistics(&mut zip, "", &shape, s.forward())?;
        if let Some(inv) = s.inverse() {
            put_statistics(&mut zip, "inverse_", &shape, inv)?;
        }
        let dims = self.commands.first().map_or(0, |c| c.len()) as u64;
        let values = self.commands.iter().flatten().copied();
        put(
            &mut zip,
            "commands",
            &[self.commands.len() as u64, dims],
            values,
        )?;
        let d = s.domain();
        let dshape = [d.rows.len as i64, d.cols.len as i64];
        put(&mut zip, "domain_shape", &[2], dshape)?;
        let wraps = [d.rows.wraps as u8, d.cols.wraps as u8];
        put(&mut zip, "domain_wraps", &[2], wraps)?;
        let t = self.trajectory.iter().flatten().copied();
        put(
            &mut zip,
            "trajectory",
            &[self.trajectory.len() as u64, 2],
            t,
        )?;
        let m = self.sample_readings.len() as u64;
        put(
            &mut zip,
            "sample_readings",
            &[m],
            self.sample_readings.iter().copied(),
        )?;
        put(&mut zip, "format_version", &[1], [FORMAT_VERSION])?;
        for a in extra {
            crate::npz::put_array(&mut zip, a)?;
        }
        let mut meta = self.meta.clone();
        meta["format"] = json!(FORMAT);
        meta["learner"] = learner_meta(s.params());
        put_str(&mut zip, "meta", &meta.to_string())?;
        zip.finish().map_err(std::io::Error::other)?;
        Ok(())
    }

    /// What writing this state and reading it back gives (the metadata
    /// and the learner's parameters through their JSON text; the arrays
    /// are stored exactly), without the copies of writing it: how a state
    /// kept in memory is made to merge exactly like one read from a file.
    pub fn read_back(self) -> Result<StateFile, String> {
        let mut meta = self.meta;
        meta["format"] = json!(FORMAT);
        meta["learner"] = learner_meta(self.state.params());
        let meta: Value = serde_json::from_str(&meta.to_string()).map_err(|e| e.to_string())?;
        let params = learner_from_meta(&meta["learner"])?;
        let (d, n) = (self.state.domain(), self.state.n_commands());
        let (forward, inverse) = self.state.into_statistics();
        let state = LearnerState::new(params, d, n, forward, inverse).map_err(|e| e.to_string())?;
        Ok(StateFile {
            state,
            meta,
            ..self
        })
    }

    /// A digest (FNV-1a) of the learned statistics, sums and counts: a
    /// state and its copy have the same one whatever their metadata say;
    /// `None` when no tuple was counted (such a state adds nothing).
    pub fn statistics_digest(&self) -> Option<u64> {
        let stats = std::iter::once(self.state.forward()).chain(self.state.inverse());
        let mut h = crate::npz::FNV_START;
        let mut any = false;
        for st in stats {
            any |= st.counts.iter().any(|&c| c > 0);
            for c in &st.counts {
                h = crate::npz::fnv1a(h, &c.to_le_bytes());
            }
            match &st.sums {
                Sums::F32(v) => v
                    .iter()
                    .for_each(|x| h = crate::npz::fnv1a(h, &x.to_le_bytes())),
                Sums::U8(v) => v
                    .iter()
                    .for_each(|x| h = crate::npz::fnv1a(h, &x.to_le_bytes())),
            }
        }
        any.then_some(h)
    }

    /// Read and check a state file written by [`StateFile::write`].
    pub fn read(path: &Path) -> Result<StateFile, StateFileError> {
        let invalid = |message: String| StateFileError::Invalid {
            file: path.to_path_buf(),
            message,
        };
        let mut zip = crate::npz::open(path).map_err(invalid)?;
        read_from(&mut zip).map_err(invalid)
    }

    /// Read a state from the bytes of a file.
    pub fn from_bytes(bytes: &[u8]) -> Result<StateFile, String> {
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
            .map_err(|e| format!("not an .npz (zip) archive: {e}"))?;
        read_from(&mut zip)
    }

    /// Only the `meta` of a state file (cheap: the sums are not read).
    pub fn read_meta(path: &Path) -> Result<Value, StateFileError> {
        let invalid = |message: String| StateFileError::Invalid {
            file: path.to_path_buf(),
            message,
        };
        let mut zip = crate::npz::open(path).map_err(invalid)?;
        read_meta(&mut zip).map_err(invalid)
    }
}

fn read_meta<R: Read + Seek>(zip: &mut zip::ZipArchive<R>) -> Result<Value, String> {
    let (_, meta) = get::<String, R>(zip, "meta")?.ok_or("no array `meta`: not a state file")?;
    let meta: Value = serde_json::from_str(meta.first().map_or("", |s| s.as_str()))
        .map_err(|e| format!("array `meta`: not JSON: {e}"))?;
    if meta["format"] != FORMAT {
        return Err(format!(
            "meta.format is {}, not \"{FORMAT}\": not a learner state (a model.npz is read by `analyse` or `predict --model`)",
            meta["format"]
        ));
    }
    let v: Vec<i64> = need(zip, "format_version", &[1])?;
    if v[0] != FORMAT_VERSION {
        return Err(format!(
            "format_version {}: this diffeolab reads version {FORMAT_VERSION}",
            v[0]
        ));
    }
    Ok(meta)
}

fn read_statistics<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    prefix: &str,
    shape: &[u64; 5],
    u8: bool,
) -> Result<Option<Statistics>, String> {
    let name = format!("{prefix}sums");
    let sums = if u8 {
        get::<u64, R>(zip, &name)?.map(|(s, v)| (s, Sums::U8(v)))
    } else {
        get::<f32, R>(zip, &name)?.map(|(s, v)| (s, Sums::F32(v)))
    };
    let Some((s, sums)) = sums else {
        return Ok(None);
    };
    if s != shape {
        return Err(format!(
            "array `{name}` has shape {s:?}, expected {shape:?}"
        ));
    }
    let counts = need(zip, &format!("{prefix}counts"), &[shape[0]])?;
    Ok(Some(Statistics { sums, counts }))
}

fn read_from<R: Read + Seek>(zip: &mut zip::ZipArchive<R>) -> Result<StateFile, String> {
    let meta = read_meta(zip)?;
    let params = learner_from_meta(&meta["learner"])?;
    let domain = crate::npz::read_domain(zip)?;
    let (s, values) = get::<f64, R>(zip, "commands")?.ok_or("no array `commands`")?;
    if s.len() != 2 || s[0] == 0 || s[1] == 0 {
        return Err(format!(
            "array `commands` has shape {s:?}, expected (n, d) with n, d ≥ 1"
        ));
    }
    let n = s[0] as usize;
    let commands = values.chunks(s[1] as usize).map(|c| c.to_vec()).collect();
    let r = params.search_radius;
    let shape = [
        n as u64,
        domain.rows.len as u64,
        domain.cols.len as u64,
        2 * r[0] as u64 + 1,
        2 * r[1] as u64 + 1,
    ];
    let u8 = matches!(params.images, Images::U8 { .. });
    let forward = read_statistics(zip, "", &shape, u8)?.ok_or("no array `sums`")?;
    let inverse = read_statistics(zip, "inverse_", &shape, u8)?;
    let state =
        LearnerState::new(params, domain, n, forward, inverse).map_err(|e| e.to_string())?;
    let (ts, t) = get::<f32, R>(zip, "trajectory")?.unwrap_or((vec![0, 2], vec![]));
    if ts.len() != 2 || ts[1] != 2 {
        return Err(format!(
            "array `trajectory` has shape {ts:?}, expected (T, 2)"
        ));
    }
    let (_, sample_readings) = get::<f32, R>(zip, "sample_readings")?.unwrap_or_default();
    let f = StateFile {
        state,
        commands,
        trajectory: t.chunks(2).map(|p| [p[0], p[1]]).collect(),
        sample_readings,
        meta,
    };
    check(&f)?;
    Ok(f)
}

/// The fields of a state read against each other (the learner checked
/// its sums' shapes and values): finite, distinct commands, and no sums
/// where nothing was counted.
fn check(f: &StateFile) -> Result<(), String> {
    for (j, u) in f.commands.iter().enumerate() {
        if let Some(x) = u.iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "array `commands`: command {j} {u:?} has the value {x}; commands are finite numbers"
            ));
        }
        if let Some(k) = f.commands[..j].iter().position(|v| v == u) {
            return Err(format!(
                "array `commands`: commands {k} and {j} are both {u:?}; a state has one row per distinct command"
            ));
        }
    }
    let stats = [
        ("", Some(f.state.forward())),
        ("inverse_", f.state.inverse()),
    ];
    for (prefix, st) in stats {
        let Some(st) = st else { continue };
        let n = st.counts.len().max(1);
        for (j, _) in st.counts.iter().enumerate().filter(|(_, c)| **c == 0) {
            let zero = match &st.sums {
                Sums::F32(v) => v[j * v.len() / n..(j + 1) * v.len() / n]
                    .iter()
                    .all(|&x| x == 0.0),
                Sums::U8(v) => v[j * v.len() / n..(j + 1) * v.len() / n]
                    .iter()
                    .all(|&x| x == 0),
            };
            if !zero {
                return Err(format!(
                    "array `{prefix}counts`: command {j} {:?} has 0 tuples but non-zero `{prefix}sums`",
                    f.commands[j]
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use dds::diffeo::Diffeo;
    use dds::domain::Domain;
    use dds::synthetic::pairs;

    fn sample(images: Images) -> StateFile {
        let d = Domain::new_2d(5, false, 9, true);
        let p = LearnerParams {
            search_radius: [1, 2],
            images,
            ..LearnerParams::default()
        };
        let mut l = p.check(d, 2).unwrap().learner();
        for (j, t) in [Diffeo::translation(d, 0, 1), Diffeo::identity(d)]
            .iter()
            .enumerate()
        {
            for (y0, y1) in pairs(t, 5, j as u64) {
                l.update(j, &y0, &y1);
            }
        }
        StateFile {
            state: l.state(),
            commands: vec![vec![1.0, 0.0], vec![0.0, 0.0]],
            trajectory: vec![[0.5, 1.5], [0.75, 1.25]],
            sample_readings: vec![1.0, 2.0, 3.0],
            meta: json!({"source": {"kind": "test"}}),
        }
    }

    #[test]
    fn a_state_reads_back_as_written_with_reproducible_bytes() {
        for images in [Images::F32, Images::U8 { range: [0.0, 1.0] }] {
            let s = sample(images);
            let bytes = s.to_bytes();
            assert_eq!(bytes, sample(images).to_bytes());
            let back = StateFile::from_bytes(&bytes).unwrap();
            assert_eq!(back.state, s.state);
            assert_eq!(back.commands, s.commands);
            assert_eq!(back.trajectory, s.trajectory);
            assert_eq!(back.sample_readings, s.sample_readings);
            assert_eq!(back.meta["source"]["kind"], "test");
            assert_eq!(back.to_bytes(), bytes);
            let kept = sample(images).read_back().unwrap();
            assert_eq!(kept.state, back.state);
            assert_eq!(kept.meta, back.meta);
            assert_eq!(kept.to_bytes(), bytes);
        }
    }

    fn zip_with(
        arrays: impl FnOnce(&mut zip::ZipWriter<&mut std::io::Cursor<Vec<u8>>>),
    ) -> Vec<u8> {
        let mut c = std::io::Cursor::new(Vec::new());
        let mut z = zip::ZipWriter::new(&mut c);
        arrays(&mut z);
        z.finish().unwrap();
        c.into_inner()
    }

    #[test]
    fn damaged_or_foreign_files_are_refused_with_the_reason() {
        let bytes = sample(Images::F32).to_bytes();
        let cut = StateFile::from_bytes(&bytes[..bytes.len() / 2]).unwrap_err();
        assert!(cut.contains("zip"), "{cut}");
        assert!(StateFile::from_bytes(b"not a zip").is_err());
        // one flipped bit inside the sums: the zip CRC-32 names it damaged
        let mut flipped = bytes.clone();
        let at = flipped.len() / 3;
        flipped[at] ^= 1;
        let e = StateFile::from_bytes(&flipped).unwrap_err();
        assert!(e.contains("damaged") || e.contains("zip"), "{e}");
        let model = zip_with(|z| {
            put_str(z, "meta", r#"{"format": "diffeolab-model"}"#).unwrap();
        });
        let e = StateFile::from_bytes(&model).unwrap_err();
        assert!(e.contains("not a learner state"), "{e}");
        // a NaN sum, a count array of the wrong length: named
        let mut s = sample(Images::F32);
        let back = |s: &StateFile| StateFile::from_bytes(&s.to_bytes());
        let fwd = s.state.forward().clone();
        let mut bad = fwd.clone();
        if let Sums::F32(v) = &mut bad.sums {
            v[3] = f32::NAN;
        }
        let rebuilt = |f: Statistics| {
            LearnerState::new(
                s.state.params().clone(),
                s.state.domain(),
                2,
                f,
                s.state.inverse().cloned(),
            )
        };
        assert!(rebuilt(bad).is_err());
        s.commands.pop();
        let e = back(&s).unwrap_err();
        assert!(e.contains("counts") || e.contains("shape"), "{e}");
    }
}
