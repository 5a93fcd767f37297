//! Canonical command sequences under the learned structure.
//!
//! Plans that the structure says are equivalent are searched once:
//! 1. a redundant command is replaced by its group's representative (the
//!    smallest index); null commands are dropped (they do nothing);
//! 2. a command immediately followed by its reverser is removed (the pair
//!    does nothing);
//! 3. commuting commands stand in a fixed order: an adjacent commuting pair
//!    `(a, b)` appears only as `a < b`.
//!
//! A sequence is canonical when no rule applies; [`Canon::form`] applies
//! them until none does, [`Canon::allows`] is the same test on the last
//! command and a candidate next one, so a breadth-first search that only
//! extends by allowed commands enumerates exactly the canonical sequences.

use crate::structure::Structure;

/// The pruning rules of a learned structure (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Canon {
    rep: Vec<usize>,
    null: Vec<bool>,
    reverser: Vec<Option<usize>>,
    commute: Vec<Vec<bool>>,
}

impl Canon {
    /// No structure: every sequence is canonical.
    pub fn free(n: usize) -> Canon {
        Canon {
            rep: (0..n).collect(),
            null: vec![false; n],
            reverser: vec![None; n],
            commute: vec![vec![false; n]; n],
        }
    }

    /// The rules of a detected structure and its commuting pairs (indices
    /// into an alphabet of `n` commands).
    pub fn new(n: usize, s: &Structure, commuting: &[(usize, usize)]) -> Canon {
        let mut c = Canon::free(n);
        for &j in &s.null_commands {
            c.null[j] = true;
        }
        for g in &s.redundant_groups {
            let r = *g.iter().min().expect("groups are not empty");
            for &j in g {
                c.rep[j] = r;
            }
        }
        for &(a, b) in &s.reversible_pairs {
            c.reverser[c.rep[a]] = Some(c.rep[b]);
            c.reverser[c.rep[b]] = Some(c.rep[a]);
        }
        for &(a, b) in commuting {
            let (a, b) = (c.rep[a], c.rep[b]);
            c.commute[a][b] = true;
            c.commute[b][a] = true;
        }
        c
    }

    /// Commands a canonical sequence may contain.
    pub fn moves(&self) -> Vec<usize> {
        (0..self.rep.len())
            .filter(|&j| !self.null[j] && self.rep[j] == j)
            .collect()
    }

    /// Whether `next` may follow `last` (`None`: the start) in a canonical
    /// sequence.
    pub fn allows(&self, last: Option<usize>, next: usize) -> bool {
        if self.null[next] || self.rep[next] != next {
            return false;
        }
        match last {
            None => true,
            Some(l) => self.reverser[l] != Some(next) && !(self.commute[l][next] && l > next),
        }
    }

    /// Whether a whole sequence is canonical.
    pub fn is_canonical(&self, seq: &[usize]) -> bool {
        let mut last = None;
        seq.iter().all(|&c| {
            let ok = self.allows(last, c);
            last = Some(c);
            ok
        })
    }

    /// The canonical form of a sequence: the rules applied until none does.
    ///
    /// ```
    /// use dds::plan::Canon;
    /// use dds::structure::Structure;
    /// let s = Structure {
    ///     null_commands: vec![0],
    ///     redundant_groups: vec![],
    ///     reversible_pairs: vec![(1, 2)],
    /// };
    /// let c = Canon::new(4, &s, &[(1, 3)]);
    /// // null dropped, 1 then 2 cancels, 3 and 1 commute into order
    /// assert_eq!(c.form(&[3, 1, 0, 1, 2, 3]), vec![1, 3, 3]);
    /// ```
    pub fn form(&self, seq: &[usize]) -> Vec<usize> {
        let mut s: Vec<usize> = seq
            .iter()
            .map(|&j| self.rep[j])
            .filter(|&j| !self.null[j])
            .collect();
        loop {
            // cancellations first, with a stack (a pair revealed by one
            // removal cancels too), then one ordering pass
            let mut kept: Vec<usize> = Vec::with_capacity(s.len());
            for &c in &s {
                match kept.last() {
                    Some(&l) if self.reverser[l] == Some(c) => {
                        kept.pop();
                    }
                    _ => kept.push(c),
                }
            }
            let mut changed = kept.len() != s.len();
            s = kept;
            for k in 1..s.len() {
                let (a, b) = (s[k - 1], s[k]);
                if self.commute[a][b] && a > b && self.reverser[a] != Some(b) {
                    s.swap(k - 1, k);
                    changed = true;
                }
            }
            if !changed {
                return s;
            }
        }
    }
}
