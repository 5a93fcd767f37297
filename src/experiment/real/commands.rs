//! From the first pass's velocities to the pairs' commands: discretised
//! with deadbands (from the training pairs unless given), settled, and
//! counted per canonical command.

use super::pass::Pass;
use crate::config::{RealLogSpec, canonical_commands};
use crate::odometry::{auto_deadband, discretize};

/// The pairs' commands: per pair its canonical command (`None`: a gap)
/// and whether it is settled.
pub(super) struct Commands {
    pub(super) deadband: [f64; 2],
    pub(super) from_data: bool,
    /// Per pair, the index of its command in the canonical commands.
    pub(super) canonical: Vec<Option<usize>>,
    /// Per pair, kept (not next to a command change).
    pub(super) settled: Vec<bool>,
}

/// Discretise the pairs' velocities; deadbands from the training pairs
/// unless given.
pub(super) fn commands(
    s: &RealLogSpec,
    pass: &Pass,
    max_gap_s: f64,
    holdout_from: u64,
) -> Commands {
    let (times, vels) = (&pass.times, &pass.vels);
    let ok_pair = |k: usize| {
        let dt = times[k + 1] - times[k];
        dt > 0.0 && dt <= max_gap_s && vels[k].is_some()
    };
    let train: Vec<[f64; 2]> = (0..vels.len())
        .filter(|&k| (k as u64) < holdout_from && ok_pair(k))
        .filter_map(|k| vels[k])
        .collect();
    let (deadband, from_data) = match s.deadband {
        Some(d) => (d, false),
        None => (auto_deadband(&train), true),
    };
    let canon = canonical_commands();
    let cmdv: Vec<Option<usize>> = (0..vels.len())
        .map(|k| {
            ok_pair(k).then(|| {
                let u = discretize(vels[k].expect("ok pair"), deadband);
                canon.iter().position(|c| *c == u).expect("canonical")
            })
        })
        .collect();
    let settle = s.settle_pairs;
    let settled = (0..cmdv.len())
        .map(|k| {
            k >= settle
                && k + settle < cmdv.len()
                && (k - settle..=k + settle).all(|m| cmdv[m] == cmdv[k])
        })
        .collect();
    Commands {
        deadband,
        from_data,
        canonical: cmdv,
        settled,
    }
}

/// Per canonical command its (training, held-out) settled pairs, and the
/// pairs dropped for a gap or next to a command change.
pub(super) struct Counts {
    pub(super) per: Vec<(u64, u64)>,
    pub(super) gaps: u64,
    pub(super) unsettled: u64,
}

pub(super) fn count_pairs(c: &Commands, holdout_from: u64) -> Counts {
    let mut per = vec![(0u64, 0u64); canonical_commands().len()];
    let (mut gaps, mut unsettled) = (0, 0);
    for (k, cmd) in c.canonical.iter().enumerate() {
        let Some(j) = *cmd else {
            gaps += 1;
            continue;
        };
        if !c.settled[k] {
            unsettled += 1;
            continue;
        }
        if (k as u64) < holdout_from {
            per[j].0 += 1;
        } else {
            per[j].1 += 1;
        }
    }
    Counts {
        per,
        gaps,
        unsettled,
    }
}
