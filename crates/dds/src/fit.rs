//! Learning from any recorded data: frames on a domain and one command row
//! per frame (of any dimension), no simulator. What `diffeolab fit` and the
//! Python package's `fit` both run, so that the two learn the same model.
//!
//! Row k of the commands is the command applied between frames k and
//! k + 1 (T rows, or T − 1: the last frame has no command after it). The
//! alphabet is the distinct rows, sorted by value; a tuple
//! `(y_k, u_k, y_{k+K})` is used when the command is the same on rows
//! k … k + K − 1 (K = `interval`).

use crate::domain::Domain;
use crate::encoding::Encoding;
use crate::learn::{Images, LearnerParams, LearnerState, Model};
use crate::tuples::{TupleLearner, TupleStats};

/// Which axes wrap (`--wrap rows|cols|both|none`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wrap {
    /// Rows wrap.
    pub rows: bool,
    /// Columns wrap.
    pub cols: bool,
}

impl std::str::FromStr for Wrap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (rows, cols) = match s {
            "rows" => (true, false),
            "cols" => (false, true),
            "both" => (true, true),
            "none" => (false, false),
            _ => return Err(format!("\"{s}\": must be rows, cols, both or none")),
        };
        Ok(Wrap { rows, cols })
    }
}

/// The domain of frames of `h` rows and `w` columns (`h` = 1 for a 1D
/// frame of `w` cells, whose rows never wrap).
pub fn frame_domain(h: usize, w: usize, wrap: Wrap) -> Domain {
    Domain::new_2d(h, wrap.rows && h > 1, w, wrap.cols)
}

/// The search radius used when none is given: 7 cells on each axis longer
/// than one cell, at most what the axis holds ((len − 1) / 2).
pub fn default_radius(d: Domain) -> [usize; 2] {
    [
        if d.rows.len > 1 {
            7.min((d.rows.len - 1) / 2)
        } else {
            0
        },
        7.min((d.cols.len.max(1) - 1) / 2),
    ]
}

/// The sorted distinct commands and each row's index into them.
pub fn alphabet(commands: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut a: Vec<Vec<f64>> = commands.to_vec();
    a.sort_by(|x, y| x.partial_cmp(y).expect("finite values"));
    a.dedup();
    let index = commands
        .iter()
        .map(|c| {
            a.binary_search_by(|x| x.partial_cmp(c).expect("finite"))
                .expect("in the alphabet")
        })
        .collect();
    (a, index)
}

/// What fitting learned.
#[derive(Debug)]
pub struct Fitted {
    /// The distinct commands, sorted.
    pub alphabet: Vec<Vec<f64>>,
    /// The model.
    pub model: Model,
    /// Tuple counts and drops.
    pub stats: TupleStats,
    /// The learner's statistics, when asked for.
    pub state: Option<LearnerState>,
}

/// Frames as the learner takes them: `values` holds T frames of
/// `domain.len()` values each, one after the other; `u8` says they were
/// 8-bit readings (0 … 255), learned by the exact 8-bit learner.
#[derive(Clone, Copy, Debug)]
pub struct FrameSlice<'a> {
    /// The domain of one frame.
    pub domain: Domain,
    /// T × domain.len() values.
    pub values: &'a [f32],
    /// Read from uint8.
    pub u8: bool,
}

/// Why the data cannot be fitted (the message names the flag and what
/// would be valid, as the CLI prints it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FitDataError(pub String);

/// Learn one map per distinct command (commands finite, all rows of one
/// dimension).
pub fn fit(
    frames: FrameSlice<'_>,
    commands: &[Vec<f64>],
    interval: usize,
    mut params: LearnerParams,
    min_tuples: u64,
    keep_state: bool,
) -> Result<Fitted, FitDataError> {
    let n = frames.domain.len();
    let t = frames.values.len() / n.max(1);
    if commands.len() != t && commands.len() + 1 != t {
        return Err(FitDataError(format!(
            "{} command rows for {t} frames: give one row per frame (or one fewer)",
            commands.len()
        )));
    }
    if interval == 0 || interval >= t {
        return Err(FitDataError(format!(
            "--interval {interval}: must be in [1, {}] (frames − 1)",
            t.saturating_sub(1)
        )));
    }
    let (alphabet, index) = alphabet(commands);
    if frames.u8 && params.images == Images::F32 {
        params.images = Images::U8 {
            range: [0.0, 255.0],
        };
    }
    let mut learner = params
        .check(frames.domain, alphabet.len())
        .map_err(|e| FitDataError(format!("learner: {e}")))?
        .learner();
    let mut tuples = TupleLearner::new(Encoding::Raw(frames.domain), interval, false);
    for (k, y) in frames.values.chunks_exact(n).enumerate() {
        // the last frame has no command after it: never the start of a tuple
        let u = index.get(k).copied().unwrap_or(usize::MAX);
        tuples.push(y, u, false, |j, y0, y1| learner.update(j, y0, y1));
    }
    let counts = learner.counts();
    let few: Vec<String> = counts
        .iter()
        .enumerate()
        .filter(|&(_, &c)| c < min_tuples)
        .map(|(j, c)| format!("{:?}: {c}", alphabet[j]))
        .collect();
    if !few.is_empty() {
        return Err(FitDataError(format!(
            "too few tuples (at least {min_tuples} per command) for {}; record longer holds of each command or shorten --interval",
            few.join(", ")
        )));
    }
    let state = keep_state.then(|| learner.state());
    let model = learner.finish().map_err(|e| FitDataError(e.to_string()))?;
    Ok(Fitted {
        alphabet,
        model,
        stats: tuples.stats().clone(),
        state,
    })
}
