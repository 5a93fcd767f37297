//! The tuple interval adapted to the motion: learn at the experiment's
//! `learner.tuple_interval_s` and, while the motion of some command leaves
//! the search window ([`dds::learn::scale`]: most of its map's certainty on
//! the window's edge) and `learner.adapt_interval` is on, halve the
//! interval (whole frames, at least one) and learn the same data again.
//! A run whose motion fits the window learns once, exactly as without
//! adaptation. The interval is one for all commands, so every table still
//! compares maps of the same time step.
//!
//! Also the words that tell a user, in `summary.json` and the report, when
//! the motion leaves the window and which key to change.

use crate::command::Command;
use crate::config::Single;
use crate::experiment::pipeline::{self, Outcome, RunError};
use crate::experiment::stages::{self, Stage};
use dds::learn::scale::{self, EDGE_MAJORITY};

/// Learn with `attempt` at `exp`'s interval, then at halved intervals
/// while the motion leaves the window (adaptation on). Returns the
/// experiment as last learned (its `interval_frames` adapted), what
/// `attempt` returned, and the outcome, whose `interval_tries` lists the
/// intervals learned at.
pub fn adapt<T, E>(
    exp: &Single,
    mut attempt: impl FnMut(&Single) -> Result<(T, Outcome), E>,
) -> Result<(Single, T, Outcome), E> {
    let mut exp = exp.clone();
    let mut tries = Vec::new();
    loop {
        let start = stages::snapshot();
        let (extra, mut o) = attempt(&exp)?;
        tries.push(exp.interval_frames);
        let leaving = scale::leaving(&o.window_edge);
        if !exp.adapt_interval || leaving.is_empty() || exp.interval_frames == 1 {
            o.interval_tries = tries;
            return Ok((exp, extra, o));
        }
        // a discarded attempt: all its time was spent adapting the interval
        stages::recharge_since(&start, Stage::Adaptation);
        exp.interval_frames = (exp.interval_frames / 2).max(1);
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
    let leaving = scale::leaving(&o.window_edge);
    let first = o
        .interval_tries
        .first()
        .copied()
        .unwrap_or(exp.interval_frames);
    let adapted = (o.interval_tries.len() > 1).then(|| {
        format!(
            "the tuple interval was adapted from {} s to {} s ({} → {} frames; `learner.adapt_interval`): at the longer intervals the motion left the search window",
            seconds(exp, first),
            seconds(exp, exp.interval_frames),
            first,
            exp.interval_frames
        )
    });
    if leaving.is_empty() {
        return adapted;
    }
    let r = [exp.window.rows, exp.window.cols];
    let mut s = format!(
        "the motion over one tuple leaves the search window (radius {r:?} cells) for {}: more than {:.0} % of their maps' certainty sits on the window's edge, so those maps understate the motion",
        leaving_text(exp, o, &leaving),
        100.0 * EDGE_MAJORITY
    );
    let fix = if exp.adapt_interval {
        format!(
            "; even one frame per tuple is too long: widen `learner.search_radius_cells` (now {r:?})"
        )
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
    scale::leaving(&o.window_edge)
        .into_iter()
        .map(|j| exp.alphabet[j])
        .collect()
}
