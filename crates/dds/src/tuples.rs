//! Training tuples `(y_k, u_k, y_{k+L})` from a stream of frames, with the
//! command held over the whole interval, fed online to the learner.
//!
//! A tuple spans `L = interval` frames. It is used only if the command is
//! the same on every frame of the interval and, when `skip_contacts` is
//! set, no contact happened inside it (a blocked robot does not move as
//! the command says). Only the last `L + 1` encoded frames are kept, so
//! memory is constant in the length of the stream.

use crate::encoding::Encoding;
use std::collections::VecDeque;

/// Counts of what happened to the frames of a stream.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TupleStats {
    /// Frames seen.
    pub frames: u64,
    /// Tuples fed to the learner.
    pub tuples: u64,
    /// Tuples dropped because the command changed inside the interval.
    pub dropped_command_change: u64,
    /// Tuples dropped because of a contact inside the interval.
    pub dropped_contact: u64,
}

/// Buffers encoded frames and hands valid tuples to a sink (the learner).
pub struct TupleLearner {
    code: Encoding,
    interval: usize,
    skip_contacts: bool,
    /// (encoded image, command, contact-on-arrival)
    window: VecDeque<(Vec<f32>, usize, bool)>,
    spare: Vec<Vec<f32>>,
    stats: TupleStats,
}

impl TupleLearner {
    /// A tuple builder with interval `interval ≥ 1` frames.
    pub fn new(code: Encoding, interval: usize, skip_contacts: bool) -> Self {
        TupleLearner {
            code,
            interval: interval.max(1),
            skip_contacts,
            window: VecDeque::new(),
            spare: Vec::new(),
            stats: TupleStats::default(),
        }
    }

    /// The observation encoding in use.
    pub fn code(&self) -> &Encoding {
        &self.code
    }

    /// What happened so far.
    pub fn stats(&self) -> &TupleStats {
        &self.stats
    }

    /// Push the next frame: its readings, the command held after it, and
    /// whether a contact happened on the way to it. A valid tuple is handed
    /// to `sink(command, y_k, y_{k+L})` (encoded images).
    pub fn push(
        &mut self,
        readings: &[f32],
        command: usize,
        contact: bool,
        mut sink: impl FnMut(usize, &[f32], &[f32]),
    ) {
        let mut img = self.spare.pop().unwrap_or_default();
        self.code.encode(readings, &mut img);
        self.stats.frames += 1;
        if self.window.len() == self.interval + 1
            && let Some((old, _, _)) = self.window.pop_front()
        {
            self.spare.push(old);
        }
        self.window.push_back((img, command, contact));
        if self.window.len() < self.interval + 1 {
            return;
        }
        let first_cmd = self.window[0].1;
        // commands held on frames k .. k+L-1 must all equal u_k
        let same = self
            .window
            .iter()
            .take(self.interval)
            .all(|f| f.1 == first_cmd);
        if !same {
            self.stats.dropped_command_change += 1;
            return;
        }
        // contacts recorded on arrival at frames k+1 .. k+L
        if self.skip_contacts && self.window.iter().skip(1).any(|f| f.2) {
            self.stats.dropped_contact += 1;
            return;
        }
        let y0 = &self.window[0].0;
        let y1 = &self.window[self.interval].0;
        sink(first_cmd, y0, y1);
        self.stats.tuples += 1;
    }
}
