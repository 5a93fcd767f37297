//! Tuples `(u, y0, y1)` from a stream of frames that carry command values.
//!
//! Frame `k` carries its image `y_k`, the command value held from it to the
//! next frame (`None`: no valid command, e.g. a gap in a log) and whether
//! something broke on the way to it (a contact, a dropped pair). With an
//! interval of `L` frames, frames `k … k+L` give the tuple
//! `(u_k, y_k, y_{k+L})` when the same value was held on frames
//! `k … k+L−1` and nothing broke on arrival at `k+1 … k+L`; otherwise the
//! tuple is dropped and counted ([`Values::Held`], a simulation's policy).
//! A real log's values are measured per pair and vary all the time: with
//! [`Values::Mean`] the tuple's command is the mean of the values of its
//! `L` pairs, and only a pair without a value (a gap) breaks it.

use std::collections::VecDeque;

/// What happened to the frames pushed so far.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ValueTupleStats {
    /// Frames pushed.
    pub frames: u64,
    /// Tuples handed on.
    pub tuples: u64,
    /// Dropped: the value changed inside the interval.
    pub dropped_command_change: u64,
    /// Dropped: no valid command was held.
    pub dropped_no_command: u64,
    /// Dropped: a frame inside arrived broken (a contact, a dropped pair).
    pub dropped_broken: u64,
}

/// How the values of a tuple's frames make its command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Values {
    /// One value held on every frame of the interval (else dropped).
    Held,
    /// The mean of the frames' values (measured velocities).
    Mean,
}

/// Buffers frames (images, or any payload `T`) and hands each valid tuple
/// on.
pub struct ValueTuples<T = Vec<f32>> {
    interval: usize,
    values: Values,
    window: VecDeque<(T, Option<Vec<f64>>, bool)>,
    spare: Vec<T>,
    stats: ValueTupleStats,
}

impl<T: Default> ValueTuples<T> {
    /// Tuples `interval ≥ 1` frames apart.
    pub fn new(interval: usize, values: Values) -> Self {
        ValueTuples {
            interval: interval.max(1),
            values,
            window: VecDeque::new(),
            spare: Vec::new(),
            stats: ValueTupleStats::default(),
        }
    }

    /// What happened so far.
    pub fn stats(&self) -> &ValueTupleStats {
        &self.stats
    }

    /// A buffer for the next payload (reused from frames that left).
    pub fn buffer(&mut self) -> T {
        self.spare.pop().unwrap_or_default()
    }

    /// Push frame `k`: its image, the value held after it and whether it
    /// arrived broken; a valid tuple ending at it goes to `sink(u, y0, y1)`.
    pub fn push(
        &mut self,
        payload: T,
        value: Option<&[f64]>,
        broken: bool,
        mut sink: impl FnMut(&[f64], &T, &T),
    ) {
        self.stats.frames += 1;
        if self.window.len() == self.interval + 1
            && let Some((old, _, _)) = self.window.pop_front()
        {
            self.spare.push(old);
        }
        self.window
            .push_back((payload, value.map(<[f64]>::to_vec), broken));
        if self.window.len() < self.interval + 1 {
            return;
        }
        let u = match self.command() {
            Ok(u) => u,
            Err(Drop::NoCommand) => {
                self.stats.dropped_no_command += 1;
                return;
            }
            Err(Drop::Change) => {
                self.stats.dropped_command_change += 1;
                return;
            }
        };
        if self.window.iter().skip(1).any(|f| f.2) {
            self.stats.dropped_broken += 1;
            return;
        }
        sink(&u, &self.window[0].0, &self.window[self.interval].0);
        self.stats.tuples += 1;
    }

    /// The command of the tuple in the window.
    fn command(&self) -> Result<Vec<f64>, Drop> {
        let held: Vec<&Vec<f64>> = self
            .window
            .iter()
            .take(self.interval)
            .map(|f| f.1.as_ref().ok_or(Drop::NoCommand))
            .collect::<Result<_, _>>()?;
        match self.values {
            Values::Held if held.iter().all(|v| *v == held[0]) => Ok(held[0].clone()),
            Values::Held => Err(Drop::Change),
            Values::Mean => {
                let n = held.len() as f64;
                Ok((0..held[0].len())
                    .map(|a| held.iter().map(|v| v[a]).sum::<f64>() / n)
                    .collect())
            }
        }
    }
}

enum Drop {
    NoCommand,
    Change,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames carry their index as their one cell, so each tuple names the
    /// frames it spans.
    fn run(
        interval: usize,
        values: &[Option<f64>],
        broken: &[bool],
    ) -> (Vec<(f64, f32, f32)>, ValueTupleStats) {
        let mut t = ValueTuples::new(interval, Values::Held);
        let mut out = Vec::new();
        for (k, (v, &b)) in values.iter().zip(broken).enumerate() {
            let v = v.map(|x| vec![x]);
            t.push(vec![k as f32], v.as_deref(), b, |u, y0, y1| {
                out.push((u[0], y0[0], y1[0]))
            });
        }
        (out, t.stats().clone())
    }

    #[test]
    fn a_tuple_needs_one_value_held_and_nothing_broken() {
        let s = Some;
        let (out, st) = run(
            2,
            &[s(0.5), s(0.5), s(0.5), s(0.2), s(0.2), None, s(0.2)],
            &[false; 7],
        );
        // (0,2): 0.5 held on 0,1 → kept; (1,3): 0.5 on 1,2 → kept;
        // (2,4): 0.5 then 0.2 → change; (3,5): 0.2 on 3,4 → kept;
        // (4,6): 0.2 then none → no command
        assert_eq!(out, [(0.5, 0.0, 2.0), (0.5, 1.0, 3.0), (0.2, 3.0, 5.0)]);
        assert_eq!((st.dropped_command_change, st.dropped_no_command), (1, 1));
        let (out, st) = run(1, &[s(1.0), s(1.0), s(1.0)], &[false, true, false]);
        assert_eq!(out, [(1.0, 1.0, 2.0)]);
        assert_eq!(st.dropped_broken, 1);
        assert_eq!(st.frames, 3);
    }

    #[test]
    fn measured_values_are_averaged_and_only_a_gap_breaks_a_tuple() {
        let mut t = ValueTuples::new(2, Values::Mean);
        let mut out = Vec::new();
        for (k, v) in [Some(1.0), Some(2.0), None, Some(4.0), Some(6.0), Some(0.0)]
            .iter()
            .enumerate()
        {
            let v = v.map(|x| vec![x]);
            t.push(k as u32, v.as_deref(), false, |u, a, b| {
                out.push((u[0], *a, *b))
            });
        }
        assert_eq!(out, [(1.5, 0, 2), (5.0, 3, 5)]);
        assert_eq!(t.stats().dropped_no_command, 2);
    }
}
