//! Breadth-first search over the sequences a [`Canon`] allows (all of them
//! for [`Canon::free`]). Nodes keep only their parent and command; a
//! node's image is recomputed from the start when it is expanded, so
//! memory stays small and each child costs one map application.

use super::{Budget, Canon, Image, Limits, Problem, Search, Stop};

struct Node {
    parent: usize,
    command: usize,
}

fn plan_of(nodes: &[Node], mut k: usize) -> Vec<usize> {
    let mut plan = Vec::new();
    while k != 0 {
        plan.push(nodes[k].command);
        k = nodes[k].parent;
    }
    plan.reverse();
    plan
}

/// Breadth-first, shortest plans first, commands in alphabet order.
pub(super) fn search(p: &Problem, canon: &Canon, limits: Limits) -> Search {
    let mut budget = Budget::new(limits);
    if let Some(stop) = budget.take() {
        return budget.done(None, stop);
    }
    if p.to_goal(&p.start) <= p.eps {
        return budget.done(Some(Vec::new()), Stop::Found);
    }
    let mut nodes = vec![Node {
        parent: 0,
        command: usize::MAX,
    }];
    let mut level = vec![0usize];
    for _depth in 0..limits.max_depth {
        let mut next = Vec::new();
        for &k in &level {
            let plan = plan_of(&nodes, k);
            let image: Image = p.predict(&plan);
            let last = plan.last().copied();
            for c in 0..p.maps.len() {
                if !canon.allows(last, c) {
                    continue;
                }
                if let Some(stop) = budget.take() {
                    return budget.done(None, stop);
                }
                let child = image.after(&p.maps[c]);
                nodes.push(Node {
                    parent: k,
                    command: c,
                });
                let id = nodes.len() - 1;
                if p.to_goal(&child) <= p.eps {
                    return budget.done(Some(plan_of(&nodes, id)), Stop::Found);
                }
                next.push(id);
            }
        }
        level = next;
    }
    budget.done(None, Stop::Depth)
}
