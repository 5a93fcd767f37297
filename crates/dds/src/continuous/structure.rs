//! The structure of a continuous command space: null directions,
//! reversible directions and redundant directions, by the discrete rules
//! applied to the model evaluated at probe commands.
//!
//! The probes are the sign patterns `s ∈ {−1, 0, 1}^d` (for `d ≤ 4`; for
//! larger `d` the axes alone, `0` and `±e_a`) scaled per axis:
//! `u = (s_a · r_a)`, `r_a` half the largest magnitude the data cover on
//! axis `a`. A probe the data do not cover (a robot that never backs up has
//! no `(−1, 0)`) is left out and listed with the reason. On the probes'
//! maps φ_u and certainties the rules of [`crate::structure`] decide — the
//! same threshold-free rules, the same contrast, the same
//! [`crate::structure::explain`] explanation — so a direction is null when
//! its map is indistinguishable from doing nothing, and two directions are
//! reversible when each is the other's best reverser. The directions are
//! reported as sign patterns, the language of the experiment files'
//! `[expected]` (`null = [[0, 0]]`, `reversible = [[[1, 0], [-1, 0]]]`).

use super::model::{ContinuousModel, RangeError};
use crate::learn::Model;
use crate::structure::{Method, Structure, Tables};

/// The probes and what the rules found among them.
#[derive(Clone, Debug)]
pub struct ContinuousStructure {
    /// The probe directions (sign patterns) evaluated, in table order.
    pub directions: Vec<Vec<i8>>,
    /// Their command values.
    pub commands: Vec<Vec<f64>>,
    /// Probes left out, with the reason.
    pub skipped: Vec<(Vec<i8>, String)>,
    /// The tables over the probes (certainty-weighted method).
    pub tables: Tables,
    /// The structure over the probes (indices into `directions`).
    pub structure: Structure,
    /// The probes' discrete model (maps, certainties).
    pub model: Model,
}

impl ContinuousStructure {
    /// The null directions.
    pub fn null_directions(&self) -> Vec<Vec<i8>> {
        let s = &self.structure;
        s.null_commands
            .iter()
            .map(|&j| self.directions[j].clone())
            .collect()
    }

    /// The reversible pairs of directions.
    pub fn reversible_directions(&self) -> Vec<[Vec<i8>; 2]> {
        let s = &self.structure;
        s.reversible_pairs
            .iter()
            .map(|&(a, b)| [self.directions[a].clone(), self.directions[b].clone()])
            .collect()
    }

    /// The redundant groups of directions.
    pub fn redundant_directions(&self) -> Vec<Vec<Vec<i8>>> {
        let s = &self.structure;
        s.redundant_groups
            .iter()
            .map(|g| g.iter().map(|&j| self.directions[j].clone()).collect())
            .collect()
    }
}

/// The sign patterns probed for a `d`-dimensional space.
pub fn probe_directions(d: usize) -> Vec<Vec<i8>> {
    if d <= 4 {
        let mut all = vec![vec![]];
        for _ in 0..d {
            all = all
                .into_iter()
                .flat_map(|p: Vec<i8>| {
                    [-1i8, 0, 1].into_iter().map(move |s| {
                        let mut q = p.clone();
                        q.push(s);
                        q
                    })
                })
                .collect();
        }
        all
    } else {
        let mut all = vec![vec![0i8; d]];
        for a in 0..d {
            for s in [-1i8, 1] {
                let mut q = vec![0i8; d];
                q[a] = s;
                all.push(q);
            }
        }
        all
    }
}

/// The probe scale per axis: half the largest magnitude the kept bins'
/// mean commands reach on it, where the data cover values near there (some
/// kept bin's mean within a quarter of that largest magnitude of it); data
/// that sit only at zero and the extremes of an axis — a discrete
/// alphabet's values, as a discrete policy sends them — have no bin there,
/// and the axis is probed at the covered magnitude nearest to the half.
pub fn probe_scale(model: &ContinuousModel) -> Vec<f64> {
    (0..model.space().dim())
        .map(|a| {
            let mags: Vec<f64> = model.bin_commands().iter().map(|u| u[a].abs()).collect();
            let m = mags.iter().cloned().fold(0.0, f64::max);
            let half = 0.5 * m;
            if mags.iter().any(|&x| (x - half).abs() <= 0.25 * m) {
                return half;
            }
            mags.iter()
                .cloned()
                .filter(|&x| x > 0.0)
                .min_by(|x, y| (x - half).abs().total_cmp(&(y - half).abs()))
                .unwrap_or(half)
        })
        .collect()
}

/// The structure at the probes of `scale` (per axis; [`probe_scale`] by
/// default) with the dimensionless `contrast`; `None` when fewer than two
/// probes are covered.
pub fn structure(
    model: &ContinuousModel,
    scale: &[f64],
    contrast: f64,
) -> Option<ContinuousStructure> {
    let mut directions = Vec::new();
    let mut commands = Vec::new();
    let mut skipped = Vec::new();
    let mut maps = Vec::new();
    let mut certainty = Vec::new();
    let mut flows = Vec::new();
    for s in probe_directions(model.space().dim()) {
        let u: Vec<f64> = s.iter().zip(scale).map(|(&s, r)| s as f64 * r).collect();
        match model.at(&u) {
            Ok(at) => {
                directions.push(s);
                commands.push(u);
                maps.push(at.map);
                certainty.push(at.certainty);
                flows.push(at.flow);
            }
            Err(e) => skipped.push((s, reason(&e))),
        }
    }
    if directions.len() < 2 {
        return None;
    }
    let n = directions.len();
    let probe_model = Model {
        domain: model.domain(),
        maps,
        certainty,
        inverses: None,
        inverse_certainty: None,
        flows: Some(flows),
        still_cost: vec![model.bin_model().tau() as f64; n],
        counts: vec![0; n],
        learner_bytes: 0,
    };
    let tables = probe_model.tables(Method::Weighted)?;
    let structure = crate::structure::detect(&tables, contrast).canonical();
    Some(ContinuousStructure {
        directions,
        commands,
        skipped,
        tables,
        structure,
        model: probe_model,
    })
}

fn reason(e: &RangeError) -> String {
    match e {
        RangeError::Space(_) => "outside the range of the data".into(),
        RangeError::Uncovered { count, .. } => {
            format!("its bin has {count} tuple(s): the data do not cover it")
        }
    }
}
