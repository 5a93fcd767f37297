//! Checks of continuous commands: `learner.commands = "continuous"`, its
//! bins, the continuous policy and the expected directions.

use super::error::{ConfigError, invalid, num};
use super::file::{CommandsKey, ExperimentFile};
use std::path::Path;

/// Bins per command axis when `learner.command_bins` is left out.
pub const DEFAULT_BINS: [usize; 2] = [5, 5];
/// The most bins per axis.
pub const MAX_BINS_PER_AXIS: usize = 64;
/// The fraction of a continuous policy's holds that are a stop, by default.
pub const DEFAULT_STILL_FRACTION: f64 = 0.1;
/// The sign alphabet a simulation's values are compared with: a value is
/// 0 within this of zero (the middle third of [-1, 1]), else its sign.
pub const SIMULATION_SIGN_DEADBAND: f64 = 1.0 / 3.0;

/// A checked continuous-command experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Continuous {
    /// Bins per command axis.
    pub bins: [usize; 2],
    /// A simulation's policy draws values (`policy.kind = "continuous"`);
    /// else it holds the alphabet's commands.
    pub policy: bool,
    /// The fraction of the continuous policy's holds that are a stop.
    pub still_fraction: f64,
    /// The expected null directions (sign patterns).
    pub null: Vec<Vec<i8>>,
    /// The expected reversible pairs of directions (None: not judged, as
    /// for a real log whose robot may never back up).
    pub reversible: Option<Vec<[Vec<i8>; 2]>>,
}

/// Whether `learner.commands = "continuous"`.
pub fn is_continuous(f: &ExperimentFile) -> bool {
    let l = f.learner.as_ref();
    matches!(
        l.and_then(|l| l.commands.as_ref()),
        Some(CommandsKey::Continuous)
    )
}

/// The continuous settings of an experiment (None: discrete commands),
/// and the refusal of every key that would have no effect.
pub fn continuous(p: &Path, f: &ExperimentFile) -> Result<Option<Continuous>, ConfigError> {
    let kind = f.policy.as_ref().and_then(|x| x.kind.as_deref());
    let still = f.policy.as_ref().and_then(|x| x.still_fraction);
    let e = f.expected.clone().unwrap_or_default();
    let bins_given = f.learner.as_ref().and_then(|l| l.command_bins);
    if !is_continuous(f) {
        let stray = [
            (
                "policy.kind",
                (kind == Some("continuous")).then(|| "\"continuous\"".to_string()),
            ),
            ("policy.still_fraction", still.map(num)),
            ("learner.command_bins", bins_given.map(|b| format!("{b:?}"))),
            ("expected.null", e.null.as_ref().map(|v| format!("{v:?}"))),
            (
                "expected.reversible",
                e.reversible.as_ref().map(|v| format!("{v:?}")),
            ),
        ];
        if let Some((key, Some(v))) = stray.into_iter().find(|(_, v)| v.is_some()) {
            return Err(invalid(
                p,
                key,
                v,
                "applies with learner.commands = \"continuous\" only",
            ));
        }
        return Ok(None);
    }
    let policy = kind == Some("continuous");
    if !(e.null_commands.is_empty()
        && e.reversible_pairs.is_empty()
        && e.redundant_groups.is_empty())
    {
        return Err(invalid(
            p,
            "expected.null_commands",
            "(given)",
            "continuous commands are judged as directions: give expected.null = [[0, 0]] and expected.reversible = [[[1, 0], [-1, 0]], …]",
        ));
    }
    if still.is_some() && !policy {
        return Err(invalid(
            p,
            "policy.still_fraction",
            num(still.unwrap_or(0.0)),
            "applies with policy.kind = \"continuous\" only",
        ));
    }
    let still_fraction = still.unwrap_or(DEFAULT_STILL_FRACTION);
    super::keys::experiment::POLICY_STILL_FRACTION.real(p, still_fraction)?;
    let mut bins = DEFAULT_BINS;
    if let Some(b) = bins_given {
        for (k, &n) in b.iter().enumerate() {
            bins[k] = super::keys::experiment::LEARNER_COMMAND_BINS.int_at(p, k, n)?;
        }
    }
    let null = e.null.unwrap_or_default();
    let mut null_out = Vec::new();
    for (k, d) in null.iter().enumerate() {
        null_out.push(direction(p, &format!("expected.null[{k}]"), d)?);
    }
    let reversible = match &e.reversible {
        None => None,
        Some(r) => {
            let mut v = Vec::new();
            for (k, [a, b]) in r.iter().enumerate() {
                v.push([
                    direction(p, &format!("expected.reversible[{k}][0]"), a)?,
                    direction(p, &format!("expected.reversible[{k}][1]"), b)?,
                ]);
            }
            Some(v)
        }
    };
    Ok(Some(Continuous {
        bins,
        policy,
        still_fraction,
        null: null_out,
        reversible,
    }))
}

fn direction(p: &Path, key: &str, d: &[i64; 2]) -> Result<Vec<i8>, ConfigError> {
    if d.iter().any(|x| !(-1..=1).contains(x)) {
        return Err(invalid(
            p,
            key,
            format!("{d:?}"),
            "a direction is a sign pattern: entries -1, 0 or 1",
        ));
    }
    Ok(d.iter().map(|&x| x as i8).collect())
}
