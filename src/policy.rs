//! Exploration: pick a command from the alphabet at random and hold it for
//! a random duration (the paper's "commands held fixed over [t1, t2]").

use rand::RngExt;

/// The random-hold exploration policy.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RandomHold {
    /// Number of commands in the alphabet.
    pub n_commands: usize,
    /// Shortest hold, in frames (≥ 1).
    pub min_frames: usize,
    /// Longest hold, in frames (≥ min_frames).
    pub max_frames: usize,
}

impl RandomHold {
    /// The next command index and how many frames to hold it.
    pub fn next(&self, rng: &mut impl RngExt) -> (usize, usize) {
        let j = rng.random_range(0..self.n_commands);
        let k = rng.random_range(self.min_frames..=self.max_frames);
        (j, k)
    }
}
