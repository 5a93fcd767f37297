//! Bidirectional breadth-first search: forward from `y0` with the maps,
//! backward from `y1` with the inverse maps, alternating one level each.
//! A forward image within ε of a backward image joins the two halves; the
//! joined plan is accepted only when its own forward prediction passes the
//! goal test (the inverses are approximate). The backward tree stops after
//! [`BACKWARD_LEVELS`] levels (every forward node is compared with every
//! backward one, so its size bounds the cost per node); the forward tree
//! then goes on alone.

use super::{Budget, Image, Limits, Problem, Search, Stop};

/// Levels of the backward tree.
pub const BACKWARD_LEVELS: usize = 1;

/// One side's node: its commands (in execution order) and its image.
type Side = Vec<(Vec<usize>, Image)>;

/// Forward and backward, alternating levels.
pub(super) fn search(p: &Problem, limits: Limits) -> Search {
    let mut budget = Budget::new(limits);
    if let Some(stop) = budget.take() {
        return budget.done(None, stop);
    }
    let mut fwd: Side = vec![(Vec::new(), p.start.clone())];
    let mut bwd: Side = vec![(Vec::new(), p.goal.clone())];
    let (mut f_level, mut b_level) = (vec![0usize], vec![0usize]);
    if p.to_goal(&p.start) <= p.eps {
        return budget.done(Some(Vec::new()), Stop::Found);
    }
    let (mut fd, mut bd) = (0usize, 0usize);
    while fd + bd < limits.max_depth {
        let backward = bd < BACKWARD_LEVELS && bd < fd;
        let other = if backward {
            bwd_view(&fwd)
        } else {
            bwd_view(&bwd)
        };
        let grow = if backward { &mut bwd } else { &mut fwd };
        let level = if backward { &mut b_level } else { &mut f_level };
        let keep = !backward && bd < BACKWARD_LEVELS;
        let mut next = Vec::new();
        for &k in level.iter() {
            let (plan, mut image) = grow[k].clone();
            if image.y.is_empty() {
                image = p.predict(&plan);
            }
            for c in 0..p.maps.len() {
                if let Some(stop) = budget.take() {
                    return budget.done(None, stop);
                }
                let (child_plan, child) = if backward {
                    let mut s = vec![c];
                    s.extend_from_slice(&plan);
                    (s, image.after(&p.inverses[c]))
                } else {
                    let mut s = plan.clone();
                    s.push(c);
                    (s, image.after(&p.maps[c]))
                };
                if let Some(found) = join(p, &mut budget, &child_plan, &child, &other, backward) {
                    return budget.done(Some(found), Stop::Found);
                }
                // forward images are kept only while the backward tree
                // still grows and must be compared with them
                let child = if keep || backward {
                    child
                } else {
                    Image {
                        y: vec![],
                        gamma: vec![],
                    }
                };
                grow.push((child_plan, child));
                next.push(grow.len() - 1);
            }
        }
        *level = next;
        if backward {
            bd += 1;
        } else {
            fd += 1;
        }
    }
    budget.done(None, Stop::Depth)
}

/// The other side's nodes that carry an image.
fn bwd_view(side: &Side) -> Vec<(Vec<usize>, Image)> {
    side.iter()
        .filter(|(_, im)| !im.y.is_empty())
        .cloned()
        .collect()
}

/// A plan joining `image` (of `plan`) with a node of `other` that passes
/// the forward goal test.
fn join(
    p: &Problem,
    budget: &mut Budget,
    plan: &[usize],
    image: &Image,
    other: &[(Vec<usize>, Image)],
    backward: bool,
) -> Option<Vec<usize>> {
    for (op, oim) in other {
        if plan.len() + op.len() > budget.limits.max_depth {
            continue;
        }
        if super::distance(image, oim, p.tau) <= p.eps {
            let joined: Vec<usize> = if backward {
                op.iter().chain(plan).copied().collect()
            } else {
                plan.iter().chain(op).copied().collect()
            };
            if budget.take().is_some() {
                return None;
            }
            if p.reaches(&joined) {
                return Some(joined);
            }
        }
    }
    None
}
