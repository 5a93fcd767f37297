//! Planning in observation space with learned maps (after Censi, Nilsson,
//! Murray, "Motion planning in observations space with learned
//! diffeomorphism models", ICRA 2013).
//!
//! A plan is a sequence of commands, each held for one tuple interval. Its
//! prediction from `y0` composes the learned maps with
//! [`Diffeo::then`](crate::diffeo::Diffeo::then) (Γ transported and
//! diffused), applied to `y0` with zero uncertainty. A plan reaches the
//! goal when the [`distance`] between its prediction and the goal `y1` is
//! at most the tolerance `ε` of the [`Problem`].
//!
//! Five planners ([`Planner`]): breadth-first over all sequences;
//! bidirectional (forward from `y0`, backward from `y1` with the inverse
//! maps); `structure`, bidirectional over canonical sequences only
//! ([`Canon`]: the learned structure prunes both trees); `structure-bfs`,
//! breadth-first over canonical sequences (the pruning alone, for
//! comparison); and greedy best-first.
//! [`nearest`] sweeps the canonical sequences for the plan nearest a goal
//! (the tolerance of a goal without a known true plan).
//! All stop at the [`Limits`]; why they stopped is a [`Stop`]. A node is
//! one predicted image evaluated; every planner counts them the same way.

mod bfs;
mod bidirectional;
mod canonical;
mod distance;
mod greedy;
mod nearest;

pub use canonical::Canon;
pub use distance::{distance, gain};
pub use nearest::{Nearest, nearest};

use crate::diffeo::Diffeo;
use std::time::Instant;

/// An observation with its uncertainty Γ (zero for a real observation).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Values per cell.
    pub y: Vec<f32>,
    /// Uncertainty per cell (larger = less certain).
    pub gamma: Vec<f32>,
}

impl Image {
    /// A real observation: no uncertainty.
    pub fn certain(y: Vec<f32>) -> Image {
        let gamma = vec![0.0; y.len()];
        Image { y, gamma }
    }

    /// The image after `map`: `Γ_out(i) = Γ_φ(i) + Γ_in(φ(i))`.
    pub fn after(&self, map: &Diffeo) -> Image {
        let (y, gamma) = map.apply_uncertain(&self.y, &self.gamma);
        Image { y, gamma }
    }
}

/// A planning problem: learned maps, a start and a goal observation.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// φ_j per command.
    pub maps: &'a [Diffeo],
    /// φ_j⁻¹ per command (learned or computed), for backward search.
    pub inverses: &'a [Diffeo],
    /// The start observation `y0`.
    pub start: Image,
    /// The goal observation `y1`.
    pub goal: Image,
    /// The tolerance ε of the goal test.
    pub eps: f64,
    /// The scale τ of Γ in the distance (e.g. [`crate::learner::Model::tau`]).
    pub tau: f32,
}

impl Problem<'_> {
    /// The prediction of `plan` from the start: the maps composed with
    /// `then`, applied to `y0`.
    pub fn predict(&self, plan: &[usize]) -> Image {
        let d = self.maps[0].domain();
        let maps: Vec<&Diffeo> = plan.iter().map(|&j| &self.maps[j]).collect();
        self.start.after(&crate::predict::sequence(d, &maps))
    }

    /// The distance of an image from the goal.
    pub fn to_goal(&self, im: &Image) -> f64 {
        distance(im, &self.goal, self.tau)
    }

    /// The tolerance of a benchmark case whose goal was reached by
    /// executing `truth`: `1.01 ×` the error under the model of the
    /// canonical form of `truth` ([`Canon::form`]).
    ///
    /// The learned structure says the two are the same plan, and the
    /// canonical form is how the model itself writes it: without the null
    /// commands, whose learned maps are the identity only up to noise and
    /// add their Γ (which changes the distance's weights). With the raw
    /// true plan's error, a plan holding a null command put its canonical
    /// form, all that the structured planners search, just outside ε. The
    /// canonical form is a sequence of every planner's search space (at
    /// most as long as `truth`), so each has a plan that passes.
    ///
    /// ```
    /// use dds::{diffeo::Diffeo, domain::Domain};
    /// use dds::plan::{Canon, Image, Problem};
    /// use dds::structure::Structure;
    /// let d = Domain::new_1d(4, true);
    /// // a null command: the identity, uncertain at cell 3
    /// let null = Diffeo::from_parts(d, vec![0, 1, 2, 3], vec![0.0, 0.0, 0.0, 9.0]);
    /// let maps = [null];
    /// // the robot stood still; the sensor's noise moved cell 3
    /// let (y0, y1) = (vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1.0, 2.0, 3.4]);
    /// let p = Problem {
    ///     maps: &maps, inverses: &maps, start: Image::certain(y0),
    ///     goal: Image::certain(y1), eps: 0.0, tau: 1.0,
    /// };
    /// let s = Structure { null_commands: vec![0], redundant_groups: vec![], reversible_pairs: vec![] };
    /// let eps = p.tolerance(&[0], &Canon::new(1, &s, &[]));
    /// // the canonical form of [0] is the empty plan: it passes (with the
    /// // raw plan's error, 1.01 × 0.013, it would not: d = 0.1)
    /// assert!(p.to_goal(&p.start) <= eps);
    /// assert!(p.to_goal(&p.start) > 1.01 * p.to_goal(&p.predict(&[0])));
    /// ```
    pub fn tolerance(&self, truth: &[usize], canon: &Canon) -> f64 {
        1.01 * self.to_goal(&self.predict(&canon.form(truth)))
    }

    /// Whether `plan`'s prediction passes the goal test.
    pub fn reaches(&self, plan: &[usize]) -> bool {
        self.to_goal(&self.predict(plan)) <= self.eps
    }
}

/// Search limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Longest plan considered.
    pub max_depth: usize,
    /// Most nodes (predicted images) evaluated.
    pub max_nodes: usize,
    /// Wall-clock budget, seconds (the only limit that is not
    /// reproducible; set it generously).
    pub max_seconds: f64,
}

/// Why a search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// A plan passed the goal test.
    Found,
    /// The search space up to the depth limit was exhausted without a
    /// plan (every sequence for the breadth-first planners; for greedy,
    /// every image that is not a near-duplicate).
    Depth,
    /// The node limit was hit.
    Nodes,
    /// The time limit was hit.
    Time,
}

impl Stop {
    /// Whether a limit (nodes or time) cut the search short.
    pub fn limit_hit(self) -> bool {
        matches!(self, Stop::Nodes | Stop::Time)
    }
}

/// The result of a search.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// The plan found, first command first.
    pub plan: Option<Vec<usize>>,
    /// Nodes (predicted images) evaluated.
    pub nodes: usize,
    /// Why it stopped.
    pub stop: Stop,
}

/// A planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Planner {
    /// Breadth-first over all sequences.
    Bfs,
    /// Forward from `y0` and backward from `y1`, connecting the trees.
    Bidirectional,
    /// Bidirectional over canonical sequences only ([`Canon`]), the
    /// backward tree two levels deep.
    Structure,
    /// Best-first on the distance to the goal, near-duplicates collapsed.
    Greedy,
    /// Breadth-first over canonical sequences only: what the pruning
    /// alone saves against [`Planner::Bfs`].
    StructureBfs,
}

impl Planner {
    /// All planners, for reports.
    pub const ALL: [Planner; 5] = [
        Planner::Bfs,
        Planner::Bidirectional,
        Planner::Structure,
        Planner::Greedy,
        Planner::StructureBfs,
    ];

    /// The name used in experiment files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Planner::Bfs => "bfs",
            Planner::Bidirectional => "bidirectional",
            Planner::Structure => "structure",
            Planner::Greedy => "greedy",
            Planner::StructureBfs => "structure-bfs",
        }
    }

    /// The planner of a name.
    pub fn from_name(s: &str) -> Option<Planner> {
        Planner::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// Plan with `planner`; `canon` is the learned structure (only
/// [`Planner::Structure`] and [`Planner::StructureBfs`] use it).
pub fn plan(planner: Planner, p: &Problem, canon: &Canon, limits: Limits) -> Search {
    let all = Canon::free(p.maps.len());
    match planner {
        Planner::Bfs => bfs::search(p, &all, limits),
        Planner::StructureBfs => bfs::search(p, canon, limits),
        Planner::Bidirectional => {
            bidirectional::search(p, &all, bidirectional::BACKWARD_LEVELS, limits)
        }
        Planner::Structure => {
            bidirectional::search(p, canon, bidirectional::STRUCTURE_BACKWARD_LEVELS, limits)
        }
        Planner::Greedy => greedy::search(p, limits),
    }
}

/// Counts nodes and checks the limits.
struct Budget {
    limits: Limits,
    started: Instant,
    nodes: usize,
}

impl Budget {
    fn new(limits: Limits) -> Budget {
        Budget {
            limits,
            started: Instant::now(),
            nodes: 0,
        }
    }

    /// Count one node; `Some(stop)` when a limit is hit.
    fn take(&mut self) -> Option<Stop> {
        if self.nodes >= self.limits.max_nodes {
            return Some(Stop::Nodes);
        }
        if self.nodes.is_multiple_of(64)
            && self.started.elapsed().as_secs_f64() > self.limits.max_seconds
        {
            return Some(Stop::Time);
        }
        self.nodes += 1;
        None
    }

    fn done(&self, plan: Option<Vec<usize>>, stop: Stop) -> Search {
        Search {
            plan,
            nodes: self.nodes,
            stop,
        }
    }
}

#[cfg(test)]
mod tests;
