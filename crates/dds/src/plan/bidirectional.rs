//! Bidirectional breadth-first search: forward from `y0` with the maps,
//! backward from `y1` with the inverse maps, alternating one level each.
//! A forward image within ε of a backward image joins the two halves at
//! once, one within [`JOIN_FACTOR`] × ε after the level (nearest first,
//! at most the level's size); a joined plan is accepted only when its own
//! forward prediction passes the goal test (the inverses are approximate),
//! and each join tried counts as a node. The backward tree stops after
//! `backward_levels` levels (every forward node is compared with every
//! backward one, so its size bounds the cost per node); the forward tree
//! then goes on alone.
//!
//! Both trees extend only by the commands a [`Canon`] allows: all of them
//! for [`Planner::Bidirectional`](super::Planner::Bidirectional), the
//! canonical sequences for [`Planner::Structure`](super::Planner::Structure).
//! A backward node's commands are in execution order, so prepending `c`
//! is allowed when `c` may start a sequence and may be followed by the
//! node's first command; a join is tried only when the seam is canonical
//! too, so every plan tried is a sequence the `Canon` allows.

use super::{Budget, Canon, Image, Limits, Problem, Search, Stop};

/// Levels of the backward tree of [`Planner::Bidirectional`](super::Planner::Bidirectional).
pub const BACKWARD_LEVELS: usize = 1;

/// Levels of the backward tree of [`Planner::Structure`](super::Planner::Structure):
/// canonical trees are smaller, so the backward tree can be deeper for the
/// same cost per forward node.
pub const STRUCTURE_BACKWARD_LEVELS: usize = 2;

/// Two halves whose images are within ε are joined at once; those within
/// `JOIN_FACTOR × ε` are a *near* join, tried after their level, nearest
/// first and at most as many as the level has nodes: the backward half is
/// predicted through approximate inverses, so the meeting images of a good
/// plan need not be within ε of each other. Every joined plan is accepted
/// only when its forward prediction passes the goal test itself.
pub const JOIN_FACTOR: f64 = 2.0;

/// One side's node: its commands (in execution order) and its image
/// (empty once no longer needed).
type Side = Vec<(Vec<usize>, Image)>;

/// What one search is allowed to do.
struct Rules<'c> {
    canon: &'c Canon,
    backward_levels: usize,
}

impl Rules<'_> {
    /// Whether `c` may extend `plan` forward (appended) or backward
    /// (prepended).
    fn extends(&self, plan: &[usize], c: usize, backward: bool) -> bool {
        if backward {
            self.canon.allows(None, c)
                && plan.first().is_none_or(|&f| self.canon.allows(Some(c), f))
        } else {
            self.canon.allows(plan.last().copied(), c)
        }
    }

    /// Whether the seam of `front` then `back` is canonical.
    fn joins(&self, front: &[usize], back: &[usize]) -> bool {
        match (front.last(), back.first()) {
            (Some(&l), Some(&f)) => self.canon.allows(Some(l), f),
            _ => true,
        }
    }
}

/// Forward and backward over the sequences `canon` allows, alternating
/// levels, the backward tree at most `backward_levels` deep.
pub(super) fn search(p: &Problem, canon: &Canon, backward_levels: usize, limits: Limits) -> Search {
    let rules = Rules {
        canon,
        backward_levels,
    };
    let mut budget = Budget::new(limits);
    if let Some(stop) = budget.take() {
        return budget.done(None, stop);
    }
    if p.to_goal(&p.start) <= p.eps {
        return budget.done(Some(Vec::new()), Stop::Found);
    }
    let mut fwd: Side = vec![(Vec::new(), p.start.clone())];
    let mut bwd: Side = vec![(Vec::new(), p.goal.clone())];
    let (mut f_level, mut b_level) = (vec![0usize], vec![0usize]);
    let (mut fd, mut bd) = (0usize, 0usize);
    while fd + bd < limits.max_depth {
        let backward = bd < rules.backward_levels && bd < fd;
        let (grow, level, other) = if backward {
            (&mut bwd, &mut b_level, with_images(&fwd))
        } else {
            (&mut fwd, &mut f_level, with_images(&bwd))
        };
        // forward images are kept only while the backward tree still
        // grows and must be compared with them
        let keep = backward || bd < rules.backward_levels;
        let step = Level {
            rules: &rules,
            backward,
            keep,
            other: &other,
        };
        nearest_first(p, grow, level, &other);
        let mut near = Vec::new();
        match step.grow(p, &mut budget, grow, level, &mut near) {
            Ok(next) => {
                if let Some(done) = try_near(p, &mut budget, near, next.len()) {
                    return done;
                }
                *level = next;
            }
            Err(done) => return done,
        }
        if backward {
            bd += 1;
        } else {
            fd += 1;
        }
    }
    budget.done(None, Stop::Depth)
}

/// One level of one tree.
struct Level<'a> {
    rules: &'a Rules<'a>,
    backward: bool,
    keep: bool,
    other: &'a [(Vec<usize>, Image)],
}

impl Level<'_> {
    /// Grow the nodes `level` of `side` by one command; the new level, or
    /// the finished search.
    fn grow(
        &self,
        p: &Problem,
        budget: &mut Budget,
        side: &mut Side,
        level: &[usize],
        near: &mut Vec<(f64, Vec<usize>)>,
    ) -> Result<Vec<usize>, Search> {
        let mut next = Vec::new();
        for &k in level {
            let (plan, mut image) = side[k].clone();
            if image.y.is_empty() {
                image = p.predict(&plan);
            }
            for c in 0..p.maps.len() {
                if !self.rules.extends(&plan, c, self.backward) {
                    continue;
                }
                if let Some(stop) = budget.take() {
                    return Err(budget.done(None, stop));
                }
                let (child_plan, child) = if self.backward {
                    let mut s = vec![c];
                    s.extend_from_slice(&plan);
                    (s, image.after(&p.inverses[c]))
                } else {
                    let mut s = plan.clone();
                    s.push(c);
                    (s, image.after(&p.maps[c]))
                };
                if let Some(found) = self.join(p, budget, &child_plan, &child, near) {
                    return Err(budget.done(Some(found), Stop::Found));
                }
                let child = if self.keep {
                    child
                } else {
                    Image {
                        y: vec![],
                        gamma: vec![],
                    }
                };
                side.push((child_plan, child));
                next.push(side.len() - 1);
            }
        }
        Ok(next)
    }

    /// A plan joining `image` (of `plan`) with a node of the other tree
    /// that passes the forward goal test: the other tree's images within
    /// ε are candidates, tried nearest first; those within
    /// [`JOIN_FACTOR`] × ε go to `near`, tried after the level.
    fn join(
        &self,
        p: &Problem,
        budget: &mut Budget,
        plan: &[usize],
        image: &Image,
        near: &mut Vec<(f64, Vec<usize>)>,
    ) -> Option<Vec<usize>> {
        let mut candidates: Vec<(f64, usize)> = Vec::new();
        for (k, (op, oim)) in self.other.iter().enumerate() {
            if plan.len() + op.len() > budget.limits.max_depth {
                continue;
            }
            let (front, back) = self.halves(plan, op);
            if !self.rules.joins(front, back) {
                continue;
            }
            let d = super::distance(image, oim, p.tau);
            if d <= p.eps {
                candidates.push((d, k));
            } else if d <= JOIN_FACTOR * p.eps {
                near.push((d, front.iter().chain(back).copied().collect()));
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, k) in candidates {
            let (front, back) = self.halves(plan, &self.other[k].0);
            let joined: Vec<usize> = front.iter().chain(back).copied().collect();
            if budget.take().is_some() {
                return None;
            }
            if p.reaches(&joined) {
                return Some(joined);
            }
        }
        None
    }

    /// The forward and backward halves of a join of `plan` (this tree's)
    /// with `other` (the other tree's).
    fn halves<'p>(&self, plan: &'p [usize], other: &'p [usize]) -> (&'p [usize], &'p [usize]) {
        if self.backward {
            (other, plan)
        } else {
            (plan, other)
        }
    }
}

/// Orders a level (still breadth-first: the level is complete before the
/// next) so that the nodes nearest any image of the other tree grow
/// first; ties and nodes without an image keep their order.
fn nearest_first(p: &Problem, side: &Side, level: &mut [usize], other: &[(Vec<usize>, Image)]) {
    let key = |k: usize| -> f64 {
        let im = &side[k].1;
        if im.y.is_empty() {
            return f64::INFINITY;
        }
        other
            .iter()
            .map(|(_, o)| super::distance(im, o, p.tau))
            .fold(f64::INFINITY, f64::min)
    };
    let mut keyed: Vec<(f64, usize)> = level.iter().map(|&k| (key(k), k)).collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (slot, (_, k)) in level.iter_mut().zip(keyed) {
        *slot = k;
    }
}

/// After a level without a plan: the near joins of the level, nearest
/// first, at most `count` of them (so a level's cost at most doubles).
fn try_near(
    p: &Problem,
    budget: &mut Budget,
    mut near: Vec<(f64, Vec<usize>)>,
    count: usize,
) -> Option<Search> {
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    for (_, joined) in near.into_iter().take(count) {
        if let Some(stop) = budget.take() {
            return Some(budget.done(None, stop));
        }
        if p.reaches(&joined) {
            return Some(budget.done(Some(joined), Stop::Found));
        }
    }
    None
}

/// The nodes of a side that carry an image.
fn with_images(side: &Side) -> Vec<(Vec<usize>, Image)> {
    side.iter()
        .filter(|(_, im)| !im.y.is_empty())
        .cloned()
        .collect()
}
