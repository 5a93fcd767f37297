//! Greedy best-first search on the distance to the goal. A child whose
//! predicted image is a near-duplicate of one already seen — the same
//! coarse signature: the image averaged over 64 blocks of cells and
//! quantised to 1/64 of its value range — is not queued again.

use super::{Budget, Image, Limits, Problem, Search, Stop};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

/// The coarse signature of an image (module docs).
fn signature(im: &Image, lo: f32, hi: f32) -> Vec<u8> {
    let n = im.y.len();
    let blocks = n.clamp(1, 64);
    let span = (hi - lo).max(1e-12);
    (0..blocks)
        .map(|b| {
            let (s, e) = (
                b * n / blocks,
                ((b + 1) * n / blocks).max(b * n / blocks + 1),
            );
            let m = im.y[s..e].iter().sum::<f32>() / (e - s) as f32;
            (((m - lo) / span) * 64.0).clamp(0.0, 255.0) as u8
        })
        .collect()
}

/// Best-first on `d(prediction, goal)`, ties by insertion order.
pub(super) fn search(p: &Problem, limits: Limits) -> Search {
    let mut budget = Budget::new(limits);
    if let Some(stop) = budget.take() {
        return budget.done(None, stop);
    }
    if p.to_goal(&p.start) <= p.eps {
        return budget.done(Some(Vec::new()), Stop::Found);
    }
    let lo = p
        .start
        .y
        .iter()
        .chain(&p.goal.y)
        .copied()
        .fold(f32::MAX, f32::min);
    let hi = p
        .start
        .y
        .iter()
        .chain(&p.goal.y)
        .copied()
        .fold(f32::MIN, f32::max);
    let mut seen = HashSet::new();
    seen.insert(signature(&p.start, lo, hi));
    // (distance in 1e-9 units, order, plan)
    let mut queue: BinaryHeap<Reverse<(u64, usize, Vec<usize>)>> = BinaryHeap::new();
    queue.push(Reverse((0, 0, Vec::new())));
    let mut order = 1usize;
    while let Some(Reverse((_, _, plan))) = queue.pop() {
        if plan.len() >= limits.max_depth {
            continue;
        }
        let image = p.predict(&plan);
        for c in 0..p.maps.len() {
            if let Some(stop) = budget.take() {
                return budget.done(None, stop);
            }
            let child = image.after(&p.maps[c]);
            let d = p.to_goal(&child);
            let mut cp = plan.clone();
            cp.push(c);
            if d <= p.eps {
                return budget.done(Some(cp), Stop::Found);
            }
            if seen.insert(signature(&child, lo, hi)) {
                queue.push(Reverse(((d * 1e9) as u64, order, cp)));
                order += 1;
            }
        }
    }
    budget.done(None, Stop::Depth)
}
