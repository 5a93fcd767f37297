//! `search_window` in `summary.json`: whether the motion fits the search
//! window ([`dds::learn::scale`]), the tuple intervals tried when
//! `learner.adapt_interval` adapted it, and the advice of
//! [`crate::experiment::scale::advice`].

use super::{Cmd, CommandValue, per_command};
use crate::config::Single;
use crate::experiment::pipeline::Outcome;
use crate::experiment::scale;
use serde::{Deserialize, Serialize};

/// The search window's fit to the motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowSummary {
    /// Per command, the share of its map's certainty on the window's edge.
    pub edge_fraction: Vec<CommandValue>,
    /// The no-motion reference: the still command's edge fraction (what
    /// noise alone puts on the edge), `null` without a still command.
    #[serde(default)]
    pub no_motion_reference: Option<f64>,
    /// The commands whose motion leaves the window: more than 1/2 of the
    /// edge share above `no_motion_reference` ([`dds::learn::scale`]).
    pub leaving: Vec<Cmd>,
    /// Whether `learner.adapt_interval` was on.
    pub adapt_interval: bool,
    /// The tuple intervals learned at, frames, in order (the last is the
    /// result's).
    pub tuple_interval_frames_tried: Vec<usize>,
    /// What to do about it, naming the key to change (`null` when the
    /// motion fits and nothing was adapted).
    pub advice: Option<String>,
}

impl WindowSummary {
    /// The window summary of run `o` of `exp`.
    pub fn new(exp: &Single, o: &Outcome) -> Self {
        WindowSummary {
            edge_fraction: per_command(&exp.alphabet, &o.window_edge),
            no_motion_reference: scale::reference(&exp.alphabet, &o.window_edge),
            leaving: scale::leaving_commands(exp, o)
                .iter()
                .map(Cmd::from)
                .collect(),
            adapt_interval: exp.adapt_interval,
            tuple_interval_frames_tried: o.interval_tries.clone(),
            advice: scale::advice(exp, o),
        }
    }
}
