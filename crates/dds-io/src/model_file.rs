//! The learned model as a file: `model.npz`, readable with plain NumPy
//! (`np.load(path)`, no pickles).
//!
//! Arrays, for `n` commands on an `H × W` domain (a 1D domain has `H = 1`,
//! one row, `W` cells):
//!
//! | name | shape, dtype | what |
//! |---|---|---|
//! | `commands` | (n, d) float64 | the command values, in alphabet order |
//! | `phi` | (n, H, W, 2) int32 | source cell (row, column) of the pull-back map: `y_{k+1}[i] ≈ y_k[phi[j, i]]` |
//! | `gamma` | (n, H, W) float32 | Γ, larger = less certain |
//! | `certainty` | (n, H, W) float32 | the argmin margin (second-best minus best mean cost) |
//! | `phi_inverse`, `gamma_inverse`, `certainty_inverse` | as above | the inverses learned from the reversed tuples, when learned |
//! | `flow` | (n, H, W, 2) float32 | the sub-cell pull-back displacement (rows, columns): the source of cell `i` is at `i + flow[j, i]`, when computed |
//! | `counts` | (n,) uint64 | tuples learned from, per command |
//! | `domain_shape` | (2,) int64 | `[H, W]` |
//! | `domain_wraps` | (2,) uint8 | whether rows, columns wrap (1) or are bounded (0) |
//! | `format_version` | (1,) int64 | [`FORMAT_VERSION`] |
//! | `row_angle_rad` | (H,) float64 | range-finder population codes: each row's mean beam direction in the sensor frame, radians, counter-clockwise from straight ahead (±π behind, positive left), when the sensor is known |
//! | `col_range_m` | (W,) float64 | range-finder population codes: the range at each column's centre, metres (through the quantile knots of a calibrated code) |
//! | `pixel_direction_rad` | (H, W, 2) float64 | cameras: each pixel's (azimuth, elevation) in the sensor frame, radians (azimuth positive left, elevation positive up; a 1D camera has H = 1 and elevation 0) |
//! | `meta` | (1,) unicode | JSON: experiment, seed, encoding, learner parameters, Γ scale, the layout above |
//!
//! The geometry arrays are written by `run` and `learn` (which know the
//! sensor) and absent from `fit`'s models and from files written before
//! them; readers take them when present ([`ModelFile::geometry`]).
//!
//! The archive is stored uncompressed with fixed timestamps, so the same
//! model gives the same bytes.

use crate::npz::{Array, Values, get, need, put_array};
use dds::diffeo::Diffeo;
use dds::domain::Domain;
use dds::flow::Flow;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// How to read the arrays, stored in `meta.layout`.
pub const LAYOUT: &str = "phi[j, r, c] = (row, column) of the source cell: y_{k+1}[r, c] ≈ y_k[phi[j, r, c]]; a 1D domain (a (T, N) input of `fit`) has H = 1; flow[j, r, c] = sub-cell pull-back displacement (rows, columns); Γ larger = less certain";

/// The version written in `format_version`.
pub const FORMAT_VERSION: i64 = 1;

/// A model as stored: everything `model.npz` holds.
#[derive(Clone, Debug)]
pub struct ModelFile {
    /// Command values in alphabet order (each of the same dimension).
    pub commands: Vec<Vec<f64>>,
    /// The maps with Γ.
    pub maps: Vec<Diffeo>,
    /// Their argmin margins.
    pub certainty: Vec<Vec<f32>>,
    /// The learned inverses and their margins, when learned.
    pub inverses: Option<(Vec<Diffeo>, Vec<Vec<f32>>)>,
    /// Sub-cell flows, when computed.
    pub flows: Option<Vec<Flow>>,
    /// Tuples per command.
    pub counts: Vec<u64>,
    /// Free-form metadata (JSON object).
    pub meta: serde_json::Value,
    /// The encoding's axes, when known ([`ROW_ANGLE`], [`COL_RANGE`],
    /// [`PIXEL_DIRECTION`]; float64): absent from older files and from
    /// `fit`'s, which has no sensor.
    pub geometry: Vec<Array>,
}

/// Why a model file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The OS refused.
    #[error("{file}: {cause}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// Not a model file of ours, or damaged.
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn shape_of(d: Domain, n: usize) -> [u64; 3] {
    [n as u64, d.rows.len as u64, d.cols.len as u64]
}

fn map_arrays(suffix: &str, maps: &[Diffeo], certainty: &[Vec<f32>]) -> [Array; 3] {
    let d = maps[0].domain();
    let [n, h, w] = shape_of(d, maps.len());
    let cols = d.cols.len as u32;
    let phi = maps
        .iter()
        .flat_map(|m| {
            m.map()
                .iter()
                .flat_map(move |&s| [(s / cols) as i32, (s % cols) as i32])
        })
        .collect();
    let gamma = maps
        .iter()
        .flat_map(|m| m.gamma().iter().copied())
        .collect();
    let c = certainty.iter().flat_map(|c| c.iter().copied()).collect();
    [
        Array::new(format!("phi{suffix}"), &[n, h, w, 2], Values::I32(phi)),
        Array::new(format!("gamma{suffix}"), &[n, h, w], Values::F32(gamma)),
        Array::new(format!("certainty{suffix}"), &[n, h, w], Values::F32(c)),
    ]
}

/// The geometry arrays a reader knows, with their shapes on an `H × W`
/// domain: the encoding's axes (see the module doc).
pub fn geometry_shape(name: &str, d: Domain) -> Option<Vec<u64>> {
    let (h, w) = (d.rows.len as u64, d.cols.len as u64);
    match name {
        ROW_ANGLE => Some(vec![h]),
        COL_RANGE => Some(vec![w]),
        PIXEL_DIRECTION => Some(vec![h, w, 2]),
        _ => None,
    }
}

/// `row_angle_rad`: (H,) float64, the mean direction of each row's readings
/// in the sensor frame (radians, counter-clockwise from straight ahead:
/// ±π is behind, positive is to the left) of a range-finder's population code.
pub const ROW_ANGLE: &str = "row_angle_rad";
/// `col_range_m`: (W,) float64, the range (metres) at each column's centre
/// of a range-finder's population code.
pub const COL_RANGE: &str = "col_range_m";
/// `pixel_direction_rad`: (H, W, 2) float64, each camera pixel's
/// direction in the sensor frame: (azimuth, counter-clockwise from the
/// optical axis: positive to the left; elevation, positive up), radians.
pub const PIXEL_DIRECTION: &str = "pixel_direction_rad";

impl ModelFile {
    /// The domain of the maps.
    pub fn domain(&self) -> Domain {
        self.maps[0].domain()
    }

    /// The learner's model of this file (the Γ scale `tau` from `meta`,
    /// 1 when absent): what tables, structure and prediction take.
    pub fn model(&self) -> dds::learn::Model {
        let tau = self.meta.get("tau").and_then(|t| t.as_f64()).unwrap_or(1.0);
        let (inverses, inverse_certainty) = match &self.inverses {
            Some((i, c)) => (Some(i.clone()), Some(c.clone())),
            None => (None, None),
        };
        dds::learn::Model {
            domain: self.domain(),
            maps: self.maps.clone(),
            certainty: self.certainty.clone(),
            inverses,
            inverse_certainty,
            flows: self.flows.clone(),
            still_cost: vec![tau; self.maps.len()],
            counts: self.counts.clone(),
            learner_bytes: 0,
        }
    }

    /// Write to `path` (replacing it).
    pub fn write(&self, path: &Path) -> Result<(), ModelFileError> {
        let io = |cause| ModelFileError::Io {
            file: path.to_path_buf(),
            cause,
        };
        let f = std::fs::File::create(path).map_err(io)?;
        let mut zip = zip::ZipWriter::new(crate::npz::Abandon::new(std::io::BufWriter::new(f)));
        self.write_to(&mut zip).map_err(io)?;
        let mut inner = zip
            .finish()
            .map_err(|e| io(std::io::Error::other(e)))?
            .into_inner();
        inner.flush().map_err(io)
    }

    fn write_to<W: Write + Seek>(&self, zip: &mut zip::ZipWriter<W>) -> std::io::Result<()> {
        for a in self.arrays() {
            put_array(zip, &a)?;
        }
        Ok(())
    }

    /// Every array of the file, in the order written: what `write` stores.
    /// A new array is one more entry here (and its reading in `read`).
    pub fn arrays(&self) -> Vec<Array> {
        let d = self.domain();
        let n = self.maps.len() as u64;
        let dims = self.commands.first().map_or(0, |c| c.len()) as u64;
        let commands = self.commands.iter().flatten().copied().collect();
        let mut out = vec![Array::new("commands", &[n, dims], Values::F64(commands))];
        out.extend(map_arrays("", &self.maps, &self.certainty));
        if let Some((inv, c)) = &self.inverses {
            out.extend(map_arrays("_inverse", inv, c));
        }
        if let Some(flows) = &self.flows {
            let [n, h, w] = shape_of(d, flows.len());
            let disp = flows
                .iter()
                .flat_map(|f| f.displacements().iter().flatten().copied())
                .collect();
            out.push(Array::new("flow", &[n, h, w, 2], Values::F32(disp)));
        }
        out.push(Array::new("counts", &[n], Values::U64(self.counts.clone())));
        let shape = vec![d.rows.len as i64, d.cols.len as i64];
        out.push(Array::new("domain_shape", &[2], Values::I64(shape)));
        let wraps = vec![d.rows.wraps as u8, d.cols.wraps as u8];
        out.push(Array::new("domain_wraps", &[2], Values::U8(wraps)));
        let version = vec![FORMAT_VERSION];
        out.push(Array::new("format_version", &[1], Values::I64(version)));
        out.extend(self.geometry.iter().cloned());
        let meta = serde_json::to_string(&self.meta).expect("JSON values serialise");
        out.push(Array::new("meta", &[1], Values::Str(meta)));
        out
    }

    /// Read and check a model file written by [`ModelFile::write`].
    pub fn read(path: &Path) -> Result<ModelFile, ModelFileError> {
        let invalid = |message: String| ModelFileError::Invalid {
            file: path.to_path_buf(),
            message,
        };
        let mut zip = crate::npz::open(path).map_err(invalid)?;
        read_from(&mut zip).map_err(invalid)
    }
}

fn read_maps<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    suffix: &str,
    d: Domain,
    n: usize,
) -> Result<Option<(Vec<Diffeo>, Vec<Vec<f32>>)>, String> {
    let [n64, h, w] = shape_of(d, n);
    let name = format!("phi{suffix}");
    let Some((s, phi)) = get::<i32, R>(zip, &name)? else {
        return Ok(None);
    };
    if s != [n64, h, w, 2] {
        return Err(format!(
            "array `{name}` has shape {s:?}, expected {:?}",
            [n64, h, w, 2]
        ));
    }
    let gamma: Vec<f32> = need(zip, &format!("gamma{suffix}"), &[n64, h, w])?;
    let cert: Vec<f32> = need(zip, &format!("certainty{suffix}"), &[n64, h, w])?;
    let cells = d.len();
    let mut maps = Vec::with_capacity(n);
    for j in 0..n {
        let mut map = Vec::with_capacity(cells);
        for i in 0..cells {
            let (r, c) = (phi[2 * (j * cells + i)], phi[2 * (j * cells + i) + 1]);
            if !(0..h as i32).contains(&r) || !(0..w as i32).contains(&c) {
                return Err(format!(
                    "array `{name}`: command {j}, cell {i}: source ({r}, {c}) is outside the {h}×{w} domain"
                ));
            }
            map.push(d.cell(r as usize, c as usize) as u32);
        }
        let g = gamma[j * cells..(j + 1) * cells].to_vec();
        if let Some(x) = g.iter().find(|x| x.is_nan() || **x < 0.0) {
            return Err(format!(
                "array `gamma{suffix}`: command {j}: Γ = {x}, must be ≥ 0"
            ));
        }
        maps.push(Diffeo::from_parts(d, map, g));
    }
    let cert = cert.chunks(cells).map(|c| c.to_vec()).collect();
    Ok(Some((maps, cert)))
}

fn read_domain<R: Read + Seek>(zip: &mut zip::ZipArchive<R>) -> Result<Domain, String> {
    let v: Vec<i64> = need(zip, "format_version", &[1])?;
    if v[0] != FORMAT_VERSION {
        return Err(format!(
            "format_version {}: this diffeolab reads version {FORMAT_VERSION}",
            v[0]
        ));
    }
    crate::npz::read_domain(zip)
}

fn read_from<R: Read + Seek>(zip: &mut zip::ZipArchive<R>) -> Result<ModelFile, String> {
    let d = read_domain(zip)?;
    let (s, cmds) = get::<f64, R>(zip, "commands")?.ok_or("no array `commands`")?;
    if s.len() != 2 || s[0] == 0 || s[1] == 0 {
        return Err(format!(
            "array `commands` has shape {s:?}, expected (n, d) with n, d ≥ 1"
        ));
    }
    let n = s[0] as usize;
    let commands: Vec<Vec<f64>> = cmds.chunks(s[1] as usize).map(|c| c.to_vec()).collect();
    let (maps, certainty) = read_maps(zip, "", d, n)?.ok_or("no array `phi`")?;
    let inverses = read_maps(zip, "_inverse", d, n)?;
    let [n64, h, w] = shape_of(d, n);
    let flows = match get::<f32, R>(zip, "flow")? {
        None => None,
        Some((s, v)) if s == [n64, h, w, 2] => Some(
            v.chunks(2 * d.len())
                .map(|f| Flow::new(d, f.chunks(2).map(|p| [p[0], p[1]]).collect()))
                .collect(),
        ),
        Some((s, _)) => {
            return Err(format!(
                "array `flow` has shape {s:?}, expected {:?}",
                [n64, h, w, 2]
            ));
        }
    };
    let counts: Vec<u64> = need(zip, "counts", &[n64])?;
    let geometry = read_geometry(zip, d)?;
    let (_, meta) = get::<String, R>(zip, "meta")?.ok_or("no array `meta`")?;
    let meta = serde_json::from_str(meta.first().map_or("", |s| s.as_str()))
        .map_err(|e| format!("array `meta`: not JSON: {e}"))?;
    let m = ModelFile {
        commands,
        maps,
        certainty,
        inverses,
        flows,
        counts,
        meta,
        geometry,
    };
    check(&m)?;
    Ok(m)
}

/// The geometry arrays present, each of its shape with finite values.
fn read_geometry<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    d: Domain,
) -> Result<Vec<Array>, String> {
    let mut out = Vec::new();
    for name in [ROW_ANGLE, COL_RANGE, PIXEL_DIRECTION] {
        let Some((s, v)) = get::<f64, R>(zip, name)? else {
            continue;
        };
        let want = geometry_shape(name, d).expect("a known name");
        if s != want {
            return Err(format!("array `{name}` has shape {s:?}, expected {want:?}"));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "array `{name}`: element {i} is {}, not finite",
                v[i]
            ));
        }
        out.push(Array::new(name, &s, Values::F64(v)));
    }
    Ok(out)
}

/// Every field of a model read against what a learner writes: finite,
/// distinct commands; at least one tuple per command; finite margins ≥ 0;
/// finite flows within the domain; `meta` an object.
fn check(m: &ModelFile) -> Result<(), String> {
    for (j, u) in m.commands.iter().enumerate() {
        if let Some(x) = u.iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "array `commands`: command {j} {u:?} has the value {x}; commands are finite numbers"
            ));
        }
        if let Some(k) = m.commands[..j].iter().position(|v| v == u) {
            return Err(format!(
                "array `commands`: commands {k} and {j} are both {u:?}; a model has one map per distinct command"
            ));
        }
    }
    if let Some(j) = m.counts.iter().position(|&c| c == 0) {
        return Err(format!(
            "array `counts`: command {j} {:?} has 0 tuples; a model learns each command from at least one",
            m.commands[j]
        ));
    }
    let inverse = m.inverses.as_ref().map(|(_, c)| ("certainty_inverse", c));
    for (name, margins) in std::iter::once(("certainty", &m.certainty)).chain(inverse) {
        for (j, c) in margins.iter().enumerate() {
            if let Some(i) = c.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(format!(
                    "array `{name}`: command {j}, cell {i}: {} is not a margin (finite, ≥ 0)",
                    c[i]
                ));
            }
        }
    }
    let d = m.domain();
    let reach = d.rows.len.max(d.cols.len) as f32;
    for (j, f) in m.flows.iter().flatten().enumerate() {
        let bad = |p: &[f32; 2]| p.iter().any(|x| !(x.is_finite() && x.abs() <= reach));
        if let Some(i) = f.displacements().iter().position(bad) {
            return Err(format!(
                "array `flow`: command {j}, cell {i}: displacement {:?} is not finite within the {}×{} domain",
                f.displacements()[i],
                d.rows.len,
                d.cols.len
            ));
        }
    }
    if !m.meta.is_object() {
        return Err(format!("array `meta`: {} is not a JSON object", m.meta));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(d: Domain) -> ModelFile {
        let maps = vec![Diffeo::translation(d, 1, -2), Diffeo::identity(d)];
        let cert = vec![vec![0.5; d.len()], vec![0.25; d.len()]];
        let inv = vec![Diffeo::translation(d, -1, 2), Diffeo::identity(d)];
        ModelFile {
            commands: vec![vec![1.0, -1.0], vec![0.0, 0.0]],
            flows: Some(maps.iter().map(Flow::from_diffeo).collect()),
            maps,
            certainty: cert.clone(),
            inverses: Some((inv, cert)),
            counts: vec![7, 9],
            meta: serde_json::json!({"experiment": "t", "seed": 3}),
            geometry: vec![
                Array::new(
                    ROW_ANGLE,
                    &[d.rows.len as u64],
                    Values::F64(vec![0.5; d.rows.len]),
                ),
                Array::new(
                    COL_RANGE,
                    &[d.cols.len as u64],
                    Values::F64(vec![2.0; d.cols.len]),
                ),
            ],
        }
    }

    #[test]
    fn a_model_reads_back_as_written_and_the_bytes_are_reproducible() {
        let dir = tempfile::tempdir().unwrap();
        for d in [Domain::new_2d(5, true, 7, false), Domain::new_1d(9, true)] {
            let m = sample(d);
            let (a, b) = (dir.path().join("a.npz"), dir.path().join("b.npz"));
            m.write(&a).unwrap();
            m.write(&b).unwrap();
            assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
            let r = ModelFile::read(&a).unwrap();
            assert_eq!(r.domain(), d);
            assert_eq!(r.commands, m.commands);
            for j in 0..2 {
                assert_eq!(r.maps[j].map(), m.maps[j].map());
                assert_eq!(r.maps[j].gamma(), m.maps[j].gamma());
                assert_eq!(
                    r.inverses.as_ref().unwrap().0[j].map(),
                    m.inverses.as_ref().unwrap().0[j].map()
                );
                assert_eq!(
                    r.flows.as_ref().unwrap()[j].displacements(),
                    m.flows.as_ref().unwrap()[j].displacements()
                );
            }
            assert_eq!(r.certainty, m.certainty);
            assert_eq!(r.counts, m.counts);
            assert_eq!(r.meta, m.meta);
            assert_eq!(r.geometry, m.geometry);
        }
    }

    #[test]
    fn geometry_is_optional_and_checked_against_the_domain() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.npz");
        let d = Domain::new_2d(5, true, 7, false);
        let mut m = sample(d);
        m.geometry.clear();
        m.write(&p).unwrap();
        assert!(ModelFile::read(&p).unwrap().geometry.is_empty());
        m.geometry = vec![Array::new(COL_RANGE, &[5], Values::F64(vec![1.0; 5]))];
        m.write(&p).unwrap();
        let e = ModelFile::read(&p).unwrap_err().to_string();
        assert!(
            e.contains("array `col_range_m` has shape [5], expected [7]"),
            "{e}"
        );
        m.geometry = vec![Array::new(
            PIXEL_DIRECTION,
            &[5, 7, 2],
            Values::F64(vec![f64::NAN; 70]),
        )];
        m.write(&p).unwrap();
        let e = ModelFile::read(&p).unwrap_err().to_string();
        assert!(e.contains("`pixel_direction_rad`: element 0 is NaN"), "{e}");
    }

    #[test]
    fn damaged_or_foreign_files_are_refused_with_the_reason() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.npz");
        std::fs::write(&p, b"not a zip").unwrap();
        let e = ModelFile::read(&p).unwrap_err().to_string();
        assert!(e.contains("not an .npz"), "{e}");
        sample(Domain::new_1d(6, false)).write(&p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        assert!(ModelFile::read(&p).is_err());
        assert!(ModelFile::read(Path::new("/dev/zero")).is_err());
    }
}
