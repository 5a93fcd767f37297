//! Exploration: pick a command from the alphabet at random and hold it for
//! a random duration (the paper's "commands held fixed over [t1, t2]"), or,
//! for held-out evaluation, hold every command in turn for a fixed time.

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

/// Every command in turn, in a random order per round, each held for
/// `frames` frames: long holds for evaluating long-term prediction.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cycle {
    /// Number of commands in the alphabet.
    pub n_commands: usize,
    /// Hold of each command, in frames.
    pub frames: usize,
    /// The rest of the current round.
    #[serde(skip)]
    pub queue: Vec<usize>,
}

impl Cycle {
    /// The next command index and how many frames to hold it.
    pub fn next(&mut self, rng: &mut impl RngExt) -> (usize, usize) {
        if self.queue.is_empty() {
            let mut order: Vec<usize> = (0..self.n_commands).collect();
            // Fisher–Yates with the simulation's RNG
            for i in (1..order.len()).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            self.queue = order;
        }
        (self.queue.pop().expect("refilled above"), self.frames)
    }
}

/// A policy the simulator can run.
#[derive(Clone, Debug, PartialEq)]
pub enum Policy {
    /// Random commands, random holds.
    RandomHold(RandomHold),
    /// All commands in turn, fixed holds.
    Cycle(Cycle),
}

impl Policy {
    /// The next command index and how many frames to hold it.
    pub fn next(&mut self, rng: &mut impl RngExt) -> (usize, usize) {
        match self {
            Policy::RandomHold(p) => p.next(rng),
            Policy::Cycle(p) => p.next(rng),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn cycle_visits_every_command_each_round() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        let mut p = Cycle {
            n_commands: 5,
            frames: 7,
            queue: vec![],
        };
        for _ in 0..3 {
            let mut seen: Vec<usize> = (0..5)
                .map(|_| p.next(&mut rng))
                .map(|(j, k)| {
                    assert_eq!(k, 7);
                    j
                })
                .collect();
            seen.sort();
            assert_eq!(seen, vec![0, 1, 2, 3, 4]);
        }
    }
}
