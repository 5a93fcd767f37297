//! Exploration: pick a command from the alphabet at random and hold it for
//! a random duration (the paper's "commands held fixed over [t1, t2]"), or
//! pick the least-tried command so far ([`Balanced`]: every command gets
//! its share of a short run), or, for held-out evaluation, hold every
//! command in turn for a fixed time; or, for continuous commands, draw a
//! command value over the robot's limits and hold it ([`ContinuousHold`]).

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

/// The command held for the fewest frames so far (ties broken at random),
/// held for a random duration: random holds as [`RandomHold`], with every
/// command's share of the frames equal to within one hold. An agent that
/// chooses how it explores can balance its commands; a random choice
/// leaves some with few tuples in a short run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Balanced {
    /// Shortest hold, in frames (≥ 1).
    pub min_frames: usize,
    /// Longest hold, in frames (≥ min_frames).
    pub max_frames: usize,
    /// Frames each command was held so far (its length is the alphabet's).
    pub held: Vec<u64>,
}

impl Balanced {
    /// A balanced policy over `n_commands` commands, none tried yet.
    pub fn new(n_commands: usize, min_frames: usize, max_frames: usize) -> Self {
        Balanced {
            min_frames,
            max_frames,
            held: vec![0; n_commands],
        }
    }

    /// The next command index and how many frames to hold it.
    pub fn next(&mut self, rng: &mut impl RngExt) -> (usize, usize) {
        let least = self.held.iter().copied().min().unwrap_or(0);
        let ties: Vec<usize> = (0..self.held.len())
            .filter(|&j| self.held[j] == least)
            .collect();
        let j = ties[rng.random_range(0..ties.len())];
        let k = rng.random_range(self.min_frames..=self.max_frames);
        self.held[j] += k as u64;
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

/// Continuous exploration: a command value drawn uniformly over the
/// robot's normalised limits `[−1, 1]²` (the dynamics scale it to the
/// robot's speeds), held for a random duration as [`RandomHold`]; with
/// probability `still` the hold is a stop (`u = 0`), as real robots stop.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ContinuousHold {
    /// Shortest hold, in frames (≥ 1).
    pub min_frames: usize,
    /// Longest hold, in frames (≥ min_frames).
    pub max_frames: usize,
    /// The probability that a hold is a stop, in `[0, 1]`.
    pub still: f64,
}

impl ContinuousHold {
    /// The next command value and how many frames to hold it.
    pub fn next(&self, rng: &mut impl RngExt) -> ([f64; 2], usize) {
        let u = if rng.random_range(0.0..1.0) < self.still {
            [0.0, 0.0]
        } else {
            [rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0)]
        };
        (u, rng.random_range(self.min_frames..=self.max_frames))
    }
}

/// What a policy holds: a command of the alphabet, or a command value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Held {
    /// The index of a command of the alphabet.
    Index(usize),
    /// A command value (normalised, as the alphabet's entries).
    Value([f64; 2]),
}

/// A policy the simulator can run.
#[derive(Clone, Debug, PartialEq)]
pub enum Policy {
    /// Random commands, random holds.
    RandomHold(RandomHold),
    /// All commands in turn, fixed holds.
    Cycle(Cycle),
    /// The least-tried command next, random holds.
    Balanced(Balanced),
    /// Continuous command values, random holds.
    Continuous(ContinuousHold),
}

impl Policy {
    /// The next command (index or value) and how many frames to hold it.
    pub fn next(&mut self, rng: &mut impl RngExt) -> (Held, usize) {
        let index = |(j, k)| (Held::Index(j), k);
        match self {
            Policy::RandomHold(p) => index(p.next(rng)),
            Policy::Cycle(p) => index(p.next(rng)),
            Policy::Balanced(p) => index(p.next(rng)),
            Policy::Continuous(p) => {
                let (u, k) = p.next(rng);
                (Held::Value(u), k)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn balanced_keeps_every_command_within_one_hold() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let mut p = Balanced::new(9, 20, 60);
        let mut first = Vec::new();
        for step in 0..500 {
            let (j, k) = p.next(&mut rng);
            assert!((20..=60).contains(&k));
            if step < 9 {
                first.push(j);
            }
            let (lo, hi) = (p.held.iter().min().unwrap(), p.held.iter().max().unwrap());
            assert!(hi - lo <= 60, "step {step}: {:?}", p.held);
        }
        first.sort();
        assert_eq!(first, (0..9).collect::<Vec<_>>(), "each command once first");
    }

    #[test]
    fn continuous_values_cover_the_limits_and_stop_as_often_as_asked() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(4);
        let p = ContinuousHold {
            min_frames: 3,
            max_frames: 9,
            still: 0.2,
        };
        let draws: Vec<([f64; 2], usize)> = (0..4000).map(|_| p.next(&mut rng)).collect();
        let stops = draws.iter().filter(|(u, _)| *u == [0.0, 0.0]).count();
        assert!((700..900).contains(&stops), "{stops} stops of 4000");
        for axis in 0..2 {
            let v: Vec<f64> = draws.iter().map(|(u, _)| u[axis]).collect();
            assert!(v.iter().all(|x| (-1.0..=1.0).contains(x)));
            assert!(v.iter().any(|&x| x > 0.95) && v.iter().any(|&x| x < -0.95));
            let quarter = v.iter().filter(|&&x| x > 0.0 && x < 0.5).count();
            assert!(
                (700..900).contains(&quarter),
                "axis {axis}: {quarter} in (0, 0.5)"
            );
        }
        assert!(draws.iter().all(|(_, k)| (3..=9).contains(k)));
    }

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
