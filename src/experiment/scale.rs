//! The tuple interval adapted to the motion: learn at the experiment's
//! `learner.tuple_interval_s` and, while the motion of some command leaves
//! the search window ([`dds::learn::scale`]: most of its map's certainty on
//! the window's edge) and `learner.adapt_interval` is on, halve the
//! interval (whole frames, at least one) and learn the same data again.
//! A run whose motion fits the window learns once, exactly as without
//! adaptation.
//!
//! Noise is not motion. The edge fractions are read against the still
//! command's (the command whose value is zero, when the alphabet has one:
//! [`reference`]), which noise puts on the edge as much as any other; and a
//! halving that does not move certainty off the edge (the mean edge share
//! of the commands that left did not fall by [`MIN_DROP`]) is undone: a
//! motion that leaves the window halves with the interval, noise does not.
//! The result is then the longer interval's, and `interval_tries` ends with
//! it again. The interval is one for all commands, so every table still
//! compares maps of the same time step.
//!
//! Also the words that tell a user, in `summary.json` and the report, when
//! the motion leaves the window and which key to change.

use crate::command::Command;
use crate::config::Single;
use crate::experiment::pipeline::{self, Outcome, RunError};
use crate::experiment::stages::{self, Stage};
use dds::learn::scale::{self, EDGE_MAJORITY};

/// The least fall of the mean edge share (of the commands whose motion
/// left the window) that shows a halving helped: below it the certainty on
/// the edge is not the motion's, and the halving is undone.
pub const MIN_DROP: f64 = 0.05;

/// The no-motion reference: the edge fraction of the still command (the
/// command whose value is zero), if the alphabet has one.
pub fn reference(alphabet: &[[f64; 2]], fractions: &[f64]) -> Option<f64> {
    let j = alphabet.iter().position(|c| c[0] == 0.0 && c[1] == 0.0)?;
    fractions.get(j).copied()
}

/// The commands (indices) whose motion leaves the window, read against the
/// still command's edge fraction ([`reference`]).
pub fn leaving(alphabet: &[[f64; 2]], fractions: &[f64]) -> Vec<usize> {
    scale::leaving_beyond(fractions, reference(alphabet, fractions).unwrap_or(0.0))
}

/// The mean edge share, above the reference, of commands `js`.
fn mean_excess(alphabet: &[[f64; 2]], fractions: &[f64], js: &[usize]) -> f64 {
    let r = reference(alphabet, fractions).unwrap_or(0.0);
    let sum: f64 = js.iter().map(|&j| scale::excess(fractions[j], r)).sum();
    sum / js.len().max(1) as f64
}

/// Learn with `attempt` at `exp`'s interval, then at halved intervals
/// while the motion leaves the window (adaptation on). Returns the
/// experiment as last learned (its `interval_frames` adapted), what
/// `attempt` returned, and the outcome, whose `interval_tries` lists the
/// intervals learned at.
pub fn adapt<T, E>(
    exp: &Single,
    mut attempt: impl FnMut(&Single) -> Result<(T, Outcome), E>,
) -> Result<(Single, T, Outcome), E> {
    let a = &exp.alphabet;
    let mut exp = exp.clone();
    let mut tries = Vec::new();
    let mut before: Option<(Single, T, Outcome, Vec<usize>)> = None;
    loop {
        let start = stages::snapshot();
        let (extra, mut o) = attempt(&exp)?;
        tries.push(exp.interval_frames);
        if let Some((e, x, mut p, left)) = before.take()
            && mean_excess(a, &o.window_edge, &left)
                > mean_excess(a, &p.window_edge, &left) - MIN_DROP
        {
            // The halving did not move certainty off the edge: not motion.
            tries.push(e.interval_frames);
            p.interval_tries = tries;
            return Ok((e, x, p));
        }
        let left = leaving(a, &o.window_edge);
        if !exp.adapt_interval || left.is_empty() || exp.interval_frames == 1 {
            o.interval_tries = tries;
            return Ok((exp, extra, o));
        }
        // a discarded attempt: all its time was spent adapting the interval
        stages::recharge_since(&start, Stage::Adaptation);
        let halved = (exp.interval_frames / 2).max(1);
        before = Some((exp.clone(), extra, o, left));
        exp.interval_frames = halved;
    }
}

/// Simulate and learn ([`pipeline::run`]) at an interval adapted to the
/// motion: the outcome of the last attempt (its `interval_tries` say which
/// intervals were learned at).
pub fn run(exp: &Single, mut progress: impl FnMut(u64)) -> Result<Outcome, RunError> {
    adapt(exp, |e| pipeline::run(e, &mut progress).map(|o| ((), o))).map(|(_, (), o)| o)
}

fn seconds(exp: &Single, frames: usize) -> f64 {
    frames as f64 / exp.scenario.rate_hz
}

/// The commands whose motion leaves the window, with their edge fractions.
fn leaving_text(exp: &Single, o: &Outcome, js: &[usize]) -> String {
    let v: Vec<String> = js
        .iter()
        .map(|&j| {
            format!(
                "{} ({:.0} %)",
                Command(exp.alphabet[j]),
                100.0 * o.window_edge[j]
            )
        })
        .collect();
    v.join(", ")
}

/// What a user should know about the search window, if anything: the
/// interval was adapted, or the motion still leaves the window (and the
/// key to change).
pub fn advice(exp: &Single, o: &Outcome) -> Option<String> {
    let leaving = leaving(&exp.alphabet, &o.window_edge);
    let first = o
        .interval_tries
        .first()
        .copied()
        .unwrap_or(exp.interval_frames);
    let undone = o.interval_tries.len() > 1 && o.interval_tries.last() == Some(&first);
    let adapted = (o.interval_tries.len() > 1).then(|| {
        if undone {
            format!(
                "the tuple interval was halved to {} frames and back to {} frames (`learner.adapt_interval`): the halving did not move certainty off the search window's edge, so that certainty is not the motion's (sensor noise, most likely)",
                o.interval_tries[o.interval_tries.len() - 2],
                first
            )
        } else {
            format!(
                "the tuple interval was adapted from {} s to {} s ({} → {} frames; `learner.adapt_interval`): at the longer intervals the motion left the search window",
                seconds(exp, first),
                seconds(exp, exp.interval_frames),
                first,
                exp.interval_frames
            )
        }
    });
    if leaving.is_empty() {
        return adapted;
    }
    let r = [exp.window.rows, exp.window.cols];
    let yardstick = match reference(&exp.alphabet, &o.window_edge) {
        Some(e) => format!(
            "beyond the still command's {:.0} % (what noise alone puts there)",
            100.0 * e
        ),
        None => "(no still command in the alphabet to tell noise from motion)".to_string(),
    };
    let mut s = format!(
        "the motion over one tuple leaves the search window (radius {r:?} cells) for {}: more than {:.0} % of the edge share {yardstick} sits on the window's edge, so those maps understate the motion",
        leaving_text(exp, o, &leaving),
        100.0 * EDGE_MAJORITY
    );
    let fix = if undone {
        format!(
            "; halving the interval did not help: widen `learner.search_radius_cells` (now {r:?})"
        )
    } else if exp.adapt_interval && exp.interval_frames == 1 {
        format!(
            "; even one frame per tuple is too long: widen `learner.search_radius_cells` (now {r:?})"
        )
    } else if exp.adapt_interval {
        format!("; widen `learner.search_radius_cells` (now {r:?})")
    } else {
        format!(
            "; set `learner.adapt_interval = true` (a run with `--shards` or `--state` never adapts: its state must merge with states learned at the configured interval), or shorten `learner.tuple_interval_s` (now {} s, try {} s), or widen `learner.search_radius_cells` (now {r:?})",
            seconds(exp, exp.interval_frames),
            seconds(exp, (exp.interval_frames / 2).max(1))
        )
    };
    s.push_str(&fix);
    if let Some(a) = adapted {
        s = format!("{a}; {s}");
    }
    Some(s)
}

/// The commands of `exp` (by value) whose motion leaves the window.
pub fn leaving_commands(exp: &Single, o: &Outcome) -> Vec<[f64; 2]> {
    leaving(&exp.alphabet, &o.window_edge)
        .into_iter()
        .map(|j| exp.alphabet[j])
        .collect()
}
