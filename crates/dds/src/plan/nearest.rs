//! The plan whose prediction is nearest a goal: breadth-first over every
//! sequence a [`Canon`] allows up to the depth limit, the empty plan
//! included. It gives a goal the user chose (no true plan known) its
//! tolerance: `ε = 1.01 ×` the nearest prediction's distance, the same
//! rule as the benchmark's with "the true plan" replaced by "the best plan
//! the model knows".

use super::{Budget, Canon, Limits, Problem, Stop};

/// The nearest plan found.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    /// The plan (first command first); the shortest of the nearest.
    pub plan: Vec<usize>,
    /// Its prediction's distance to the goal.
    pub distance: f64,
    /// Nodes (predicted images) evaluated.
    pub nodes: usize,
    /// [`Stop::Depth`] when every sequence up to the depth limit was
    /// seen, else the limit that cut the sweep short.
    pub stop: Stop,
}

/// Sweep every canonical sequence up to `limits.max_depth` (module docs).
///
/// ```
/// use dds::{diffeo::Diffeo, domain::Domain};
/// use dds::plan::{Canon, Image, Limits, Problem, Stop, nearest};
/// let d = Domain::new_1d(8, true);
/// let maps = [Diffeo::translation(d, 0, 1), Diffeo::translation(d, 0, -1)];
/// let y: Vec<f32> = (0..8).map(|i| (i * i % 7) as f32).collect();
/// let goal = Image::certain(maps[0].apply(&maps[0].apply(&y)));
/// let p = Problem { maps: &maps, inverses: &maps, start: Image::certain(y),
///     goal, eps: 0.0, tau: 1.0 };
/// let limits = Limits { max_depth: 3, max_nodes: 1000, max_seconds: 60.0 };
/// let n = nearest(&p, &Canon::free(2), limits);
/// assert_eq!((n.plan, n.distance, n.stop), (vec![0, 0], 0.0, Stop::Depth));
/// ```
pub fn nearest(p: &Problem, canon: &Canon, limits: Limits) -> Nearest {
    let mut budget = Budget::new(limits);
    let mut best = (p.to_goal(&p.start), Vec::new());
    let mut level: Vec<Vec<usize>> = vec![Vec::new()];
    let mut stop = Stop::Depth;
    'depth: for _ in 0..limits.max_depth {
        let mut next = Vec::new();
        for plan in &level {
            let image = p.predict(plan);
            for c in 0..p.maps.len() {
                if !canon.allows(plan.last().copied(), c) {
                    continue;
                }
                if let Some(s) = budget.take() {
                    stop = s;
                    break 'depth;
                }
                let d = p.to_goal(&image.after(&p.maps[c]));
                let mut child = plan.clone();
                child.push(c);
                if d < best.0 {
                    best = (d, child.clone());
                }
                next.push(child);
            }
        }
        level = next;
    }
    Nearest {
        plan: best.1,
        distance: best.0,
        nodes: budget.nodes,
        stop,
    }
}
