//! Learning from any data (`diffeolab fit`): frames from a NumPy `.npy`
//! file, commands from a CSV file, no simulator and no experiment file.
//!
//! Frames are (T, H, W) or (T, N) float32, float64 (read as float32) or
//! uint8, in C or Fortran order; a (T, N) array is a 1D domain of one row
//! and N cells. The CSV has one row per frame (T rows,
//! or T − 1: the last frame has no command after it), comma-separated
//! command values of any dimension, and an optional header line; row k is
//! the command applied between frames k and k + 1. The alphabet is the
//! distinct rows, sorted by value; a tuple `(y_k, u_k, y_{k+K})` is used
//! when the command is the same on rows k … k + K − 1 (K = `--interval`).

use dds::domain::Domain;
use dds::learn::LearnerParams;
use std::path::{Path, PathBuf};

/// The largest frames file read: 8 GiB of values.
pub const MAX_VALUES: u64 = 1 << 31;

/// Why fitting failed, naming the file and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// A file could not be read or is malformed.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: PathBuf,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The data do not fit together or are too few.
    #[error("{0}")]
    Data(String),
}

fn file_err(file: &Path, message: impl Into<String>) -> FitError {
    FitError::File {
        file: file.to_path_buf(),
        message: message.into(),
    }
}

/// Frames as read: the domain, the values frame after frame, and whether
/// they were 8-bit.
#[derive(Clone, Debug)]
pub struct Frames {
    /// The domain of one frame.
    pub domain: Domain,
    /// T × domain.len() values.
    pub values: Vec<f32>,
    /// Read from uint8.
    pub u8: bool,
}

impl Frames {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.values.len() / self.domain.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Frame `k`.
    pub fn frame(&self, k: usize) -> &[f32] {
        let n = self.domain.len();
        &self.values[k * n..(k + 1) * n]
    }
}

pub use dds::fit::Wrap;

/// Read frames from a `.npy` file (its header's lengths and the shape
/// checked against the file's size before the data are read; Fortran-order
/// arrays read in C order).
pub fn read_frames(path: &Path, wrap: Wrap) -> Result<Frames, FitError> {
    let f = sim::bounded::open_regular(path).map_err(|e| file_err(path, e.to_string()))?;
    let len = f
        .metadata()
        .map_err(|e| file_err(path, e.to_string()))?
        .len();
    let mut r = std::io::BufReader::new(f);
    let header = crate::npy::header(&mut r, len).map_err(|e| file_err(path, e))?;
    let shape = header.header.shape().to_vec();
    let (t, h, w) = match shape[..] {
        [t, n] => (t, 1, n),
        [t, h, w] => (t, h, w),
        _ => {
            return Err(file_err(
                path,
                format!("shape {shape:?}: frames must be (T, H, W) or (T, N)"),
            ));
        }
    };
    if t < 2 || h == 0 || w == 0 || t.saturating_mul(h).saturating_mul(w) > MAX_VALUES {
        return Err(file_err(
            path,
            format!(
                "shape {shape:?}: need T ≥ 2 frames of at least one cell, at most {MAX_VALUES} values"
            ),
        ));
    }
    let domain = dds::fit::frame_domain(h as usize, w as usize, wrap);
    let read = |e: String| file_err(path, e);
    let descr = header.header.dtype().descr();
    let (values, u8) = match descr.as_str() {
        "'<f4'" | "'>f4'" => (crate::npy::data::<f32>(header, r).map_err(read)?, false),
        "'<f8'" | "'>f8'" => {
            let v = crate::npy::data::<f64>(header, r).map_err(read)?;
            check_finite(path, domain, &v)?;
            if let Some(i) = v.iter().position(|x| x.abs() > f32::MAX as f64) {
                return Err(value_err(
                    path,
                    domain,
                    i,
                    "does not fit a float32 (|x| ≤ 3.4e38)",
                    v[i],
                ));
            }
            (v.into_iter().map(|x| x as f32).collect(), false)
        }
        "'|u1'" => (
            crate::npy::data::<u8>(header, r)
                .map_err(read)?
                .into_iter()
                .map(f32::from)
                .collect(),
            true,
        ),
        other => {
            return Err(file_err(
                path,
                format!("dtype {other}: frames must be float32, float64 or uint8"),
            ));
        }
    };
    check_finite(path, domain, &values)?;
    Ok(Frames { domain, values, u8 })
}

fn check_finite<T: Copy + Into<f64>>(path: &Path, d: Domain, v: &[T]) -> Result<(), FitError> {
    match v.iter().position(|&x| !x.into().is_finite()) {
        Some(i) => Err(value_err(path, d, i, "is not a finite value", v[i].into())),
        None => Ok(()),
    }
}

fn value_err(path: &Path, d: Domain, i: usize, what: &str, x: f64) -> FitError {
    let n = d.len();
    file_err(path, format!("frame {}, cell {}: {x} {what}", i / n, i % n))
}

/// Read commands, one row per frame, with an optional header line.
pub fn read_commands(path: &Path) -> Result<Vec<Vec<f64>>, FitError> {
    read_commands_with_header(path).map(|(rows, _)| rows)
}

/// Read commands, one row per frame, and the first line when it was read
/// as a header (not numbers). A byte-order mark at the start is dropped
/// (else it would make the first row a "header" and shift every command
/// by a frame); one elsewhere is refused, naming the line; `\n`, `\r\n`
/// and a lone `\r` end lines.
pub fn read_commands_with_header(path: &Path) -> Result<(Vec<Vec<f64>>, Option<String>), FitError> {
    let text = sim::bounded::read_text(path, 1 << 30).map_err(|e| file_err(path, e.to_string()))?;
    let mut rows = Vec::new();
    let mut header = None;
    for (k, line) in sim::bounded::text_lines(&text).enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line.contains(sim::bounded::BOM) {
            return Err(file_err(
                path,
                format!(
                    "line {}: an invisible U+FEFF character (a byte-order mark); remove it",
                    k + 1
                ),
            ));
        }
        let vals: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        match vals {
            Ok(v) if v.iter().all(|x| x.is_finite()) => rows.push((k + 1, v)),
            Ok(_) => {
                return Err(file_err(
                    path,
                    format!("line {}: values must be finite", k + 1),
                ));
            }
            Err(_) if rows.is_empty() && k == 0 => {
                header = Some(line.chars().take(60).collect());
                continue;
            }
            Err(_) => {
                return Err(file_err(
                    path,
                    format!(
                        "line {}: \"{}\" is not comma-separated numbers",
                        k + 1,
                        line.chars().take(60).collect::<String>()
                    ),
                ));
            }
        }
    }
    let Some((_, first)) = rows.first() else {
        return Err(file_err(path, "no command rows"));
    };
    let d = first.len();
    if let Some((line, v)) = rows.iter().find(|(_, v)| v.len() != d) {
        return Err(file_err(
            path,
            format!(
                "line {line}: {} values where the first row has {d}",
                v.len()
            ),
        ));
    }
    Ok((rows.into_iter().map(|(_, v)| v).collect(), header))
}

pub use dds::fit::{Fitted, alphabet};

/// Learn one map per distinct command ([`dds::fit::fit`]).
pub fn fit(
    frames: &Frames,
    commands: &[Vec<f64>],
    interval: usize,
    params: LearnerParams,
    min_tuples: u64,
    keep_state: bool,
) -> Result<Fitted, FitError> {
    let frames = dds::fit::FrameSlice {
        domain: frames.domain,
        values: &frames.values,
        u8: frames.u8,
    };
    dds::fit::fit(frames, commands, interval, params, min_tuples, keep_state)
        .map_err(|e| FitError::Data(e.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use dds::diffeo::Diffeo;
    use dds::structure::Method;

    fn write_npy_f32(path: &Path, shape: &[u64], data: &[f32]) {
        use npyz::WriterBuilder;
        let f = std::fs::File::create(path).unwrap();
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(shape)
            .writer(std::io::BufWriter::new(f))
            .begin_nd()
            .unwrap();
        w.extend(data.iter().copied()).unwrap();
        w.finish().unwrap();
    }

    /// Frames of a random-looking scene moved by known shifts per command.
    fn synthetic(
        d: Domain,
        shifts: &[(i32, i32)],
        hold: usize,
        t: usize,
    ) -> (Vec<f32>, Vec<Vec<f64>>) {
        let mut y = dds::synthetic::random_image(d, 11);
        let (mut values, mut cmds) = (Vec::new(), Vec::new());
        for k in 0..t {
            values.extend_from_slice(&y);
            let j = (k / hold) % shifts.len();
            cmds.push(vec![j as f64, -(j as f64) * 0.5]);
            let (dr, dc) = shifts[j];
            let m = Diffeo::translation(d, dr, dc);
            y = m.apply(&y);
            // fresh texture where the map has no source (none on a torus)
            if k % 7 == 0 {
                let n = dds::synthetic::random_image(d, k as u64);
                for (a, b) in y.iter_mut().zip(n) {
                    *a = 0.9 * *a + 0.1 * b;
                }
            }
        }
        (values, cmds)
    }

    #[test]
    fn known_shifts_are_recovered_and_the_identity_is_null() {
        let d = Domain::new_2d(16, true, 20, true);
        let shifts = [(0, 0), (1, 0), (0, -2), (-1, 1)];
        let (values, cmds) = synthetic(d, &shifts, 5, 400);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("frames.npy");
        write_npy_f32(&p, &[400, 16, 20], &values);
        let frames = read_frames(
            &p,
            Wrap {
                rows: true,
                cols: true,
            },
        )
        .unwrap();
        assert_eq!(frames.domain, d);
        let params = LearnerParams {
            search_radius: [3, 3],
            ..LearnerParams::default()
        };
        let fit = fit(&frames, &cmds, 1, params, 10, false).unwrap();
        assert_eq!(fit.alphabet.len(), 4);
        for (j, &(dr, dc)) in shifts.iter().enumerate() {
            let truth = Diffeo::translation(d, dr, dc);
            let right = (0..d.len())
                .filter(|&i| fit.model.maps[j].map()[i] == truth.map()[i])
                .count();
            assert!(
                right as f64 >= 0.99 * d.len() as f64,
                "command {j}: {right} of {}",
                d.len()
            );
        }
        let s = fit.model.structure(Method::Paper, 4.0).unwrap();
        assert_eq!(s.null_commands, vec![0]);
    }

    #[test]
    fn bad_files_and_mismatches_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.npy");
        write_npy_f32(&p, &[3, 2, 2, 1], &[0.0; 12]);
        let e = read_frames(
            &p,
            Wrap {
                rows: false,
                cols: false,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("(T, H, W) or (T, N)"), "{e}");
        let mut v = vec![0.0; 12];
        v[7] = f32::NAN;
        write_npy_f32(&p, &[3, 4], &v);
        let e = read_frames(
            &p,
            Wrap {
                rows: false,
                cols: false,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("frame 1, cell 3"), "{e}");
        let c = dir.path().join("c.csv");
        std::fs::write(&c, "v,w\n1,2\n1\n").unwrap();
        let e = read_commands(&c).unwrap_err().to_string();
        assert!(
            e.contains("line 3: 1 values where the first row has 2"),
            "{e}"
        );
        std::fs::write(&c, "v,w\n1,2\nx,3\n").unwrap();
        assert!(
            read_commands(&c)
                .unwrap_err()
                .to_string()
                .contains("line 3")
        );
        write_npy_f32(&p, &[3, 4], &[0.0; 12]);
        let frames = read_frames(
            &p,
            Wrap {
                rows: false,
                cols: false,
            },
        )
        .unwrap();
        let e = fit(
            &frames,
            &vec![vec![0.0]; 5],
            1,
            LearnerParams::default(),
            1,
            false,
        )
        .unwrap_err();
        assert!(e.to_string().contains("5 command rows for 3 frames"), "{e}");
    }
}
