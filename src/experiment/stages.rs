//! Wall time per stage of a run: simulation, log, encoding, learning,
//! finishing, interval adaptation, structure, prediction, plots, files.
//! It goes into `summary.json` (`timings`), report.md's Timings section and
//! `bench run`; it is the one thing a run writes that is not reproducible.
//!
//! The clock is per thread and exclusive: [`enter`] a stage and the time
//! until its guard drops is charged to it, minus the time of the stages
//! entered inside it (held-out frames simulated during prediction count as
//! simulation, not prediction). Nothing a stage computes depends on the
//! clock. Work a run hands to other threads (the learner's rayon flushes)
//! is charged to the stage waiting for it; stages run on other threads
//! entirely (parallel shards) are not seen and fall into `other`.
//!
//! ```
//! use diffeolab::experiment::stages::{self, Stage};
//! let start = stages::snapshot();
//! {
//!     let _sim = stages::enter(Stage::Simulation);
//!     std::thread::sleep(std::time::Duration::from_millis(20));
//!     let _plots = stages::enter(Stage::Plots);
//!     std::thread::sleep(std::time::Duration::from_millis(20));
//! }
//! let t = stages::since(&start);
//! assert!(t.seconds(Stage::Simulation) >= 0.02 && t.seconds(Stage::Plots) >= 0.02);
//! assert!(t.seconds(Stage::Simulation) < t.total_s, "exclusive of the nested stage");
//! ```

use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::marker::PhantomData;
use std::time::Instant;

/// A stage of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The simulator: physics, ray casting, sensor noise.
    Simulation,
    /// Writing or reading a log.
    Log,
    /// The population code, and the tuple bookkeeping around it.
    Encoding,
    /// The learner's update: buffer copies and kernel flushes.
    Learning,
    /// The learner's finish: aggregation, argmin, inverses, flows,
    /// certainty.
    Finishing,
    /// Interval adaptation (attempts at a longer interval, discarded) and
    /// the window measurement.
    Adaptation,
    /// Tables and structure.
    Structure,
    /// Held-out prediction.
    Prediction,
    /// Plots.
    Plots,
    /// Result files (tables, model.npz, report).
    Files,
}

/// Stages, in the order they are listed; `other` follows them.
pub const ALL: [Stage; 10] = [
    Stage::Simulation,
    Stage::Log,
    Stage::Encoding,
    Stage::Learning,
    Stage::Finishing,
    Stage::Adaptation,
    Stage::Structure,
    Stage::Prediction,
    Stage::Plots,
    Stage::Files,
];

impl Stage {
    /// The name in `summary.json` and `bench run`.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Simulation => "simulation",
            Stage::Log => "log",
            Stage::Encoding => "encoding",
            Stage::Learning => "learning",
            Stage::Finishing => "finishing",
            Stage::Adaptation => "adaptation",
            Stage::Structure => "structure",
            Stage::Prediction => "prediction",
            Stage::Plots => "plots",
            Stage::Files => "files",
        }
    }

    /// What it covers, for the report.
    pub fn what(self) -> &'static str {
        match self {
            Stage::Simulation => "physics, ray casting, sensor noise",
            Stage::Log => "log writing and reading",
            Stage::Encoding => "population code, tuples",
            Stage::Learning => "buffer copies, kernel flushes",
            Stage::Finishing => "aggregation, argmin, inverses, flows, certainty",
            Stage::Adaptation => "interval adaptation, window measurement",
            Stage::Structure => "tables and structure",
            Stage::Prediction => "held-out prediction",
            Stage::Plots => "plots",
            Stage::Files => "tables, model.npz, report",
        }
    }

    fn index(self) -> usize {
        ALL.iter().position(|&s| s == self).expect("listed")
    }
}

struct Clock {
    secs: [f64; ALL.len()],
    /// Entered stages, innermost last, with when they last resumed.
    stack: Vec<(Stage, Instant)>,
}

thread_local! {
    static CLOCK: RefCell<Clock> = const {
        RefCell::new(Clock {
            secs: [0.0; ALL.len()],
            stack: Vec::new(),
        })
    };
}

/// A stage entered; dropping it leaves the stage. Not `Send`: it belongs
/// to the thread's clock.
#[must_use = "the stage lasts until the guard drops"]
pub struct Guard(PhantomData<*const ()>);

/// Enter `stage` until the guard drops (the enclosing stage pauses).
pub fn enter(stage: Stage) -> Guard {
    let now = Instant::now();
    CLOCK.with_borrow_mut(|c| {
        if let Some(&(top, t)) = c.stack.last() {
            c.secs[top.index()] += (now - t).as_secs_f64();
        }
        c.stack.push((stage, now));
    });
    Guard(PhantomData)
}

impl Drop for Guard {
    fn drop(&mut self) {
        let now = Instant::now();
        CLOCK.with_borrow_mut(|c| {
            if let Some((s, t)) = c.stack.pop() {
                c.secs[s.index()] += (now - t).as_secs_f64();
            }
            if let Some(top) = c.stack.last_mut() {
                top.1 = now;
            }
        });
    }
}

/// `f` run inside `stage`.
pub fn time<T>(stage: Stage, f: impl FnOnce() -> T) -> T {
    let _g = enter(stage);
    f()
}

/// Every item of `iter` produced inside `stage`.
pub fn timed<I: Iterator>(stage: Stage, iter: I) -> impl Iterator<Item = I::Item> {
    let mut iter = iter;
    std::iter::from_fn(move || time(stage, || iter.next()))
}

/// The thread's clock now: pass it to [`since`].
#[derive(Clone, Debug)]
pub struct Snapshot {
    at: Instant,
    secs: [f64; ALL.len()],
}

/// The clock now (the stages still entered are charged up to now).
pub fn snapshot() -> Snapshot {
    let now = Instant::now();
    CLOCK.with_borrow_mut(|c| {
        if let Some(top) = c.stack.last_mut() {
            c.secs[top.0.index()] += (now - top.1).as_secs_f64();
            top.1 = now;
        }
        Snapshot {
            at: now,
            secs: c.secs,
        }
    })
}

/// Charge everything the stages took since `start` to `stage` instead (an
/// attempt whose result is discarded: its whole time was adaptation).
pub fn recharge_since(start: &Snapshot, stage: Stage) {
    let now = snapshot();
    CLOCK.with_borrow_mut(|c| {
        let mut moved = 0.0;
        for (k, v) in c.secs.iter_mut().enumerate() {
            let d = now.secs[k] - start.secs[k];
            *v -= d;
            moved += d;
        }
        c.secs[stage.index()] += moved;
    });
}

/// One stage's wall time and its share of the total.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    /// The stage's name ([`Stage::name`], or `other`).
    pub stage: String,
    /// Wall time, s.
    pub seconds: f64,
    /// Its share of `total_s`.
    pub share: f64,
}

/// Wall time per stage between two moments: summary.json's `timings`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Always false: wall times differ run to run.
    pub reproducible: bool,
    /// Every stage, then `other` (the time in none of them).
    pub stages: Vec<StageTime>,
    /// Wall time from start to end, s.
    pub total_s: f64,
}

/// The stages' times since `start`, up to now.
pub fn since(start: &Snapshot) -> Timings {
    let now = snapshot();
    let total_s = (now.at - start.at).as_secs_f64();
    let secs: Vec<f64> = (0..ALL.len())
        .map(|k| (now.secs[k] - start.secs[k]).max(0.0))
        .collect();
    let other = (total_s - secs.iter().sum::<f64>()).max(0.0);
    let share = |s: f64| if total_s > 0.0 { s / total_s } else { 0.0 };
    let stages = ALL
        .iter()
        .map(|s| s.name())
        .chain(["other"])
        .zip(secs.into_iter().chain([other]))
        .map(|(stage, seconds)| StageTime {
            stage: stage.to_string(),
            seconds: round(seconds),
            share: round(share(seconds)),
        })
        .collect();
    Timings {
        reproducible: false,
        stages,
        total_s: round(total_s),
    }
}

fn round(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

impl Timings {
    /// Seconds of `stage`.
    pub fn seconds(&self, stage: Stage) -> f64 {
        self.stages
            .iter()
            .find(|s| s.stage == stage.name())
            .map_or(0.0, |s| s.seconds)
    }

    /// The table of the report and `bench run`: stage, what it covers,
    /// seconds, share. A stage under half a millisecond (one the run never
    /// entered: a real log's simulation) is left out; `summary.json` has
    /// every stage.
    pub fn table(&self) -> String {
        let mut s = String::from("| stage | covers | seconds | share |\n|---|---|---:|---:|\n");
        for t in self.stages.iter().filter(|t| t.seconds >= 5e-4) {
            let what = ALL
                .iter()
                .find(|x| x.name() == t.stage)
                .map_or("everything else", |x| x.what());
            s.push_str(&format!(
                "| {} | {what} | {:.3} | {:.1} % |\n",
                t.stage,
                t.seconds,
                100.0 * t.share
            ));
        }
        s.push_str(&format!("| total | | {:.3} | 100 % |\n", self.total_s));
        s
    }

    /// `json` (a pretty-printed JSON object, as summary.json) with a
    /// `"timings"` line first: one line, so that `grep -v '"timings"'`
    /// gives back `json` byte for byte and two runs compare with it.
    pub fn insert_into(&self, json: &str) -> String {
        let line = serde_json::to_string(self).expect("timings serialise");
        match json.strip_prefix("{\n") {
            Some(rest) => format!("{{\n  \"timings\": {line},\n{rest}"),
            None => json.to_string(),
        }
    }
}

/// `text` without its `"timings"` line ([`Timings::insert_into`]): what a
/// byte-for-byte comparison of two summary.json files compares.
pub fn without_timings(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with("  \"timings\": "))
        .map(|l| format!("{l}\n"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_stage_is_exclusive_and_shares_add_up() {
        let start = snapshot();
        {
            let _a = enter(Stage::Prediction);
            std::thread::sleep(std::time::Duration::from_millis(30));
            time(Stage::Simulation, || {
                std::thread::sleep(std::time::Duration::from_millis(30))
            });
        }
        let t = since(&start);
        let (p, s) = (t.seconds(Stage::Prediction), t.seconds(Stage::Simulation));
        assert!((0.03..0.055).contains(&p), "prediction {p}");
        assert!((0.03..0.055).contains(&s), "simulation {s}");
        let sum: f64 = t.stages.iter().map(|s| s.seconds).sum();
        assert!((sum - t.total_s).abs() < 1e-3, "{sum} vs {}", t.total_s);
        assert_eq!(t.stages.len(), ALL.len() + 1);
        assert!(!t.reproducible);
    }

    #[test]
    fn recharged_attempt_counts_as_adaptation() {
        let start = snapshot();
        time(Stage::Learning, || {
            std::thread::sleep(std::time::Duration::from_millis(20))
        });
        recharge_since(&start, Stage::Adaptation);
        let t = since(&start);
        assert_eq!(t.seconds(Stage::Learning), 0.0);
        assert!(t.seconds(Stage::Adaptation) >= 0.02);
    }

    #[test]
    fn the_timings_line_comes_out_whole() {
        let json = "{\n  \"experiment\": \"x\",\n  \"seed\": 1\n}\n";
        let t = since(&snapshot());
        let with = t.insert_into(json);
        assert!(
            with.starts_with("{\n  \"timings\": {\"reproducible\":false,"),
            "{with}"
        );
        let v: serde_json::Value = serde_json::from_str(&with).unwrap();
        assert_eq!(v["timings"]["stages"][0]["stage"], "simulation");
        assert_eq!(without_timings(&with), json);
    }
}
