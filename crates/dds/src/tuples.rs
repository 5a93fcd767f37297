//! Training tuples `(y_k, u_k, y_{k+L})` from a stream of frames, with the
//! command held over the whole interval, fed online to the learner.
//!
//! A tuple spans `L = interval` frames. It is used only if the command is
//! the same on every frame of the interval and, when `skip_contacts` is
//! set, no contact happened inside it (a blocked robot does not move as
//! the command says). Only the last `L + 1` encoded frames are kept, so
//! memory is constant in the length of the stream.
//!
//! Every frame that starts a held interval starts a tuple: tuples overlap
//! (frames `k` and `k + 1` start two tuples sharing `L − 1` frames).
//!
//! `skip_contacts` reads the simulator's contact flag, which an agent does
//! not have: it is an oracle, for comparison. Without it, a blocked robot
//! can be seen from the observations alone ([`TupleLearner::with_still_gate`]):
//! a tuple whose observation hardly changes (mean `|y_{k+L} − y_k|` below
//! a fraction of the median of that command's tuples so far) is taken for
//! a robot that did not move as commanded and is dropped. A command that
//! does not move the robot changes the observation by noise alone on every
//! tuple, so the median is noise too and its tuples are kept.

use crate::encoding::Encoding;
use std::collections::VecDeque;

/// The command of a frame after which no valid command was held (a real
/// log's dropped pair): no tuple starts there or spans it.
pub const NO_COMMAND: usize = usize::MAX;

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
    /// Tuples dropped because no valid command was held ([`NO_COMMAND`]).
    pub dropped_no_command: u64,
    /// Tuples dropped because the observation hardly changed under a
    /// command that usually changes it (a blocked robot, seen from the
    /// observations: [`TupleLearner::with_still_gate`]).
    pub dropped_still: u64,
}

/// Tuples a command must have had before the still gate judges its next.
pub const STILL_GATE_WARMUP: usize = 20;

/// Buffers encoded frames and hands valid tuples to a sink (the learner).
pub struct TupleLearner {
    code: Encoding,
    interval: usize,
    skip_contacts: bool,
    /// (encoded image, command, contact-on-arrival)
    window: VecDeque<(Vec<f32>, usize, bool)>,
    spare: Vec<Vec<f32>>,
    stats: TupleStats,
    /// The still gate's fraction (0: off).
    still_gate: f32,
    /// Per command, the sorted still costs of its tuples so far.
    still_costs: Vec<Vec<f32>>,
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
            still_gate: 0.0,
            still_costs: Vec::new(),
        }
    }

    /// Drop a tuple whose still cost (mean `|y_{k+L} − y_k|` over cells)
    /// is below `fraction` times the median still cost of the command's
    /// tuples so far (judged once the command has had
    /// [`STILL_GATE_WARMUP`] tuples; every tuple's cost counts toward the
    /// median, dropped or not). `fraction` in `[0, 1)`; 0 turns it off.
    pub fn with_still_gate(mut self, fraction: f32) -> Self {
        self.still_gate = fraction.clamp(0.0, 0.999);
        self
    }

    /// Whether the still gate drops the tuple `(y0, y1)` of `command`
    /// (and remember its cost).
    fn still(&mut self, command: usize, y0: &[f32], y1: &[f32]) -> bool {
        if self.still_gate <= 0.0 {
            return false;
        }
        let n = y0.len().max(1) as f64;
        let c = (y0.iter().zip(y1).map(|(a, b)| (a - b).abs() as f64)).sum::<f64>() / n;
        let c = c as f32;
        if self.still_costs.len() <= command {
            self.still_costs.resize(command + 1, Vec::new());
        }
        let h = &mut self.still_costs[command];
        let drop = h.len() >= STILL_GATE_WARMUP && c < self.still_gate * h[h.len() / 2];
        let at = h.partition_point(|&x| x <= c);
        h.insert(at, c);
        drop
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
        if first_cmd == NO_COMMAND {
            self.stats.dropped_no_command += 1;
            return;
        }
        // contacts recorded on arrival at frames k+1 .. k+L
        if self.skip_contacts && self.window.iter().skip(1).any(|f| f.2) {
            self.stats.dropped_contact += 1;
            return;
        }
        let (w0, w1) = (
            std::mem::take(&mut self.window[0].0),
            std::mem::take(&mut self.window[self.interval].0),
        );
        let still = self.still(first_cmd, &w0, &w1);
        self.window[0].0 = w0;
        self.window[self.interval].0 = w1;
        if still {
            self.stats.dropped_still += 1;
            return;
        }
        let y0 = &self.window[0].0;
        let y1 = &self.window[self.interval].0;
        sink(first_cmd, y0, y1);
        self.stats.tuples += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;

    /// Frames carry their own index as their one reading, so every tuple
    /// handed to the sink names the frames it spans.
    fn run(
        interval: usize,
        skip_contacts: bool,
        commands: &[usize],
        contacts: &[bool],
    ) -> (Vec<(usize, f32, f32)>, TupleStats) {
        let mut t = TupleLearner::new(
            Encoding::Raw(Domain::new_1d(1, false)),
            interval,
            skip_contacts,
        );
        let mut out = Vec::new();
        for (f, (&u, &c)) in commands.iter().zip(contacts).enumerate() {
            t.push(&[f as f32], u, c, |j, y0, y1| out.push((j, y0[0], y1[0])));
        }
        (out, t.stats().clone())
    }

    /// A frame with no valid command never starts a tuple, with or without
    /// `skip_contacts`, and breaks the tuples that span it.
    #[test]
    fn frames_without_a_command_are_never_learned() {
        let n = NO_COMMAND;
        for skip in [false, true] {
            let (out, st) = run(1, skip, &[0, n, n, 1, 1], &[false; 5]);
            assert_eq!(out, [(0, 0.0, 1.0), (1, 3.0, 4.0)], "skip_contacts {skip}");
            assert_eq!(st.dropped_no_command, 2);
            let (out, st) = run(2, skip, &[0, 0, n, 0, 0, 0], &[false; 6]);
            assert_eq!(out, [(0, 0.0, 2.0), (0, 3.0, 5.0)]);
            assert_eq!(st.dropped_command_change + st.dropped_no_command, 2);
        }
    }

    /// `L = 2`: the tuple of frame `k` is `(u_k, y_k, y_{k+2})`, kept when
    /// the commands held after frames `k` and `k+1` equal `u_k` (the one
    /// held after `k+2` does not matter) and, with `skip_contacts`, no
    /// contact happened on arrival at `k+1` or `k+2` (a contact on arrival
    /// at `k` does not matter). Command changes are counted first.
    #[test]
    fn tuples_hold_the_command_over_the_interval_and_skip_contacts() {
        let commands = [0, 0, 0, 1, 1, 1, 1, 2, 2, 2];
        let contacts = [
            true, false, false, false, false, true, false, false, true, false,
        ];
        let (out, stats) = run(2, true, &commands, &contacts);
        // k = 0: held 0, 0; no contact at 1, 2 (the one at 0 is before)
        // k = 1: held 0, 0 (frame 3 switches to 1 after the interval)
        // k = 2: 0 → 1 changes; k = 3, 4: contact at 5; k = 5: kept;
        // k = 6: 1 → 2 changes; k = 7: contact at 8 (dropped as a contact)
        assert_eq!(out, vec![(0, 0.0, 2.0), (0, 1.0, 3.0), (1, 5.0, 7.0)]);
        assert_eq!(
            stats,
            TupleStats {
                frames: 10,
                tuples: 3,
                dropped_command_change: 2,
                dropped_contact: 3,
                dropped_no_command: 0,
                dropped_still: 0,
            }
        );
        // without skip_contacts, only command changes drop tuples
        let (out, stats) = run(2, false, &commands, &contacts);
        assert_eq!(
            out.iter().map(|t| t.1 as usize).collect::<Vec<_>>(),
            vec![0, 1, 3, 4, 5, 7]
        );
        assert_eq!(
            (
                stats.tuples,
                stats.dropped_command_change,
                stats.dropped_contact
            ),
            (6, 2, 0)
        );
    }

    /// The still gate drops a tuple whose observation hardly changes under
    /// a command whose tuples usually change it, and never the tuples of a
    /// command that always changes it by as little.
    #[test]
    fn the_still_gate_drops_tuples_that_do_not_move() {
        let mut t = TupleLearner::new(Encoding::Raw(Domain::new_1d(1, false)), 1, false)
            .with_still_gate(0.5);
        let mut out = Vec::new();
        // command 0 moves the reading by 1 a frame; command 1 by 0.01
        let mut y = 0.0f32;
        let mut feed = |t: &mut TupleLearner, u: usize, step: f32, frames: usize| {
            for _ in 0..frames {
                t.push(&[y], u, false, |j, a, b| out.push((j, a[0], b[0])));
                y += step;
            }
        };
        feed(&mut t, 0, 1.0, STILL_GATE_WARMUP + 5);
        feed(&mut t, 0, 0.0, 4); // blocked: the reading stays
        feed(&mut t, 1, 0.01, STILL_GATE_WARMUP + 10);
        let st = t.stats().clone();
        // the 4 blocked frames start 4 tuples that do not move (the last
        // ends on command 1's first frame): 4 dropped; command 1's never
        assert_eq!(st.dropped_still, 4, "{st:?}");
        assert!(out.iter().filter(|o| o.0 == 1).count() >= STILL_GATE_WARMUP + 8);
        assert!(out.iter().all(|o| o.0 == 1 || (o.2 - o.1).abs() > 0.5));
    }

    /// A change of command together with a contact counts once, as a
    /// command change; `L = 1` pairs consecutive frames; interval 0 is 1.
    #[test]
    fn drop_counters_and_short_intervals() {
        let (out, stats) = run(1, true, &[0, 1, 1, 1], &[false, true, true, false]);
        // k = 0: held 0 (after frame 0 only), contact at 1 → contact
        // k = 1: held 1, contact at 2 → contact; k = 2: kept
        assert_eq!(out, vec![(1, 2.0, 3.0)]);
        assert_eq!(
            (stats.dropped_command_change, stats.dropped_contact),
            (0, 2)
        );
        let (out, stats) = run(2, true, &[0, 1, 1], &[false, true, false]);
        assert!(out.is_empty());
        assert_eq!(
            (stats.dropped_command_change, stats.dropped_contact),
            (1, 0)
        );
        let (out, _) = run(0, true, &[3, 3, 3], &[false; 3]);
        assert_eq!(out, vec![(3, 0.0, 1.0), (3, 1.0, 2.0)]);
        // fewer than L + 1 frames: nothing yet, nothing dropped
        let (out, stats) = run(4, true, &[0, 0, 0], &[false; 3]);
        assert!(out.is_empty());
        assert_eq!(
            stats,
            TupleStats {
                frames: 3,
                ..Default::default()
            }
        );
    }
}
