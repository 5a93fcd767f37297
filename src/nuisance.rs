//! Representation nuisances (paper Section VI): reparametrisations of the
//! commands, of the observations and of the sensel domain that a
//! bootstrapping agent should tolerate, and the negative controls it should
//! not.
//!
//! * **Commands**, `u' = f(u)` for an injective `f` on the alphabet: a
//!   permutation of the labels, a nonlinear map per axis, a linear mixing.
//!   The learner sees only the new values; the expected structure maps
//!   through `f` ([`Relabeling::structure`]).
//! * **Observations**, `ρ' = g(ρ)` applied to every reading: monotone `g`
//!   (log, square root, square, nearness `1/ρ`, affine) are nuisances; a
//!   non-monotone `g` (fold, sine) is a negative control. The population
//!   code is then built over `g([min_range, max_range])` ([`ObservationMap::range`]).
//! * **Domain**: the beam directions warped by a smooth monotone `α`
//!   (non-uniform beam spacing, see
//!   [`RangeFinder`](crate::sensor::range_finder::RangeFinder)), a nuisance;
//!   a random permutation of the sensels, a negative control.
//!
//! Everything here is a plain value: no I/O, no configuration format.

use crate::structure::Structure;
use rand::{SeedableRng, seq::SliceRandom};

/// What a nuisance acts on, and whether it is a negative control (a change
/// the model class is *not* expected to tolerate).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A reparametrisation of the commands.
    Commands,
    /// A reparametrisation of the observation values.
    Observations,
    /// A smooth reparametrisation of the sensel domain.
    Domain,
    /// A negative control.
    Control,
}

impl Kind {
    /// The name used in files: "commands", "observations", "domain", "control".
    pub fn name(self) -> &'static str {
        match self {
            Kind::Commands => "commands",
            Kind::Observations => "observations",
            Kind::Domain => "domain",
            Kind::Control => "control",
        }
    }
}

/// An injective map of one command axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisMap {
    /// `u`.
    Identity,
    /// `exp(u)`: not odd, no zero.
    Exp,
    /// `u + u²/2`: not odd, increasing on [-1, 1].
    Quadratic,
    /// `u³`.
    Cube,
}

impl AxisMap {
    /// Every axis map.
    pub const ALL: [AxisMap; 4] = [
        AxisMap::Identity,
        AxisMap::Exp,
        AxisMap::Quadratic,
        AxisMap::Cube,
    ];

    /// Apply to one value.
    pub fn apply(self, u: f64) -> f64 {
        match self {
            AxisMap::Identity => u,
            AxisMap::Exp => u.exp(),
            AxisMap::Quadratic => u + 0.5 * u * u,
            AxisMap::Cube => u * u * u,
        }
    }

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            AxisMap::Identity => "identity",
            AxisMap::Exp => "exp",
            AxisMap::Quadratic => "quadratic",
            AxisMap::Cube => "cube",
        }
    }

    /// The formula, for reports.
    pub fn formula(self) -> &'static str {
        match self {
            AxisMap::Identity => "u",
            AxisMap::Exp => "exp(u)",
            AxisMap::Quadratic => "u + u²/2",
            AxisMap::Cube => "u³",
        }
    }

    /// Look up by name.
    pub fn from_name(s: &str) -> Option<AxisMap> {
        AxisMap::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// A map of command values, `u' = f(u)`.
#[derive(Clone, Debug, PartialEq)]
pub enum CommandMap {
    /// Command `j` of the alphabet gets the label of command `p[j]`.
    Permute(Vec<usize>),
    /// One map per axis.
    PerAxis([AxisMap; 2]),
    /// `u' = M u`.
    Linear([[f64; 2]; 2]),
}

impl CommandMap {
    /// The new value of command `j` of `alphabet`.
    pub fn apply(&self, alphabet: &[[f64; 2]], j: usize) -> [f64; 2] {
        let u = alphabet[j];
        match self {
            CommandMap::Permute(p) => alphabet[p[j]],
            CommandMap::PerAxis([a, b]) => [a.apply(u[0]), b.apply(u[1])],
            CommandMap::Linear(m) => [
                m[0][0] * u[0] + m[0][1] * u[1],
                m[1][0] * u[0] + m[1][1] * u[1],
            ],
        }
    }

    /// A one-line description.
    pub fn describe(&self, alphabet: &[[f64; 2]]) -> String {
        match self {
            CommandMap::Permute(p) => {
                let moved = p.iter().enumerate().filter(|(j, k)| j != *k).count();
                format!(
                    "labels permuted ({moved} of {} commands relabelled)",
                    alphabet.len()
                )
            }
            CommandMap::PerAxis([a, b]) => {
                format!(
                    "u' = ({}, {})",
                    a.formula().replace('u', "u₁"),
                    b.formula().replace('u', "u₂")
                )
            }
            CommandMap::Linear(m) => format!(
                "u' = [[{}, {}], [{}, {}]] u",
                m[0][0], m[0][1], m[1][0], m[1][1]
            ),
        }
    }
}

/// Two commands that `f` sends to the same value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("commands {a:?} and {b:?} both map to {value:?}: the map is not injective on the alphabet")]
pub struct NotInjective {
    /// First command.
    pub a: [f64; 2],
    /// Second command.
    pub b: [f64; 2],
    /// Their common image.
    pub value: [f64; 2],
}

/// An alphabet relabelled by a [`CommandMap`]: the new values, sorted, and
/// where each old command went.
#[derive(Clone, Debug, PartialEq)]
pub struct Relabeling {
    /// The new alphabet, sorted by (u₁, u₂): the learner never sees the old
    /// order.
    pub alphabet: Vec<[f64; 2]>,
    /// `index[j]`: the position in the new alphabet of old command `j`.
    pub index: Vec<usize>,
}

impl Relabeling {
    /// Relabel `alphabet` through `f`.
    pub fn new(f: &CommandMap, alphabet: &[[f64; 2]]) -> Result<Relabeling, NotInjective> {
        let values: Vec<[f64; 2]> = (0..alphabet.len()).map(|j| f.apply(alphabet, j)).collect();
        let cmp = |a: &[f64; 2], b: &[f64; 2]| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]));
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&x, &y| cmp(&values[x], &values[y]));
        for w in order.windows(2) {
            if cmp(&values[w[0]], &values[w[1]]).is_eq() {
                return Err(NotInjective {
                    a: alphabet[w[0].min(w[1])],
                    b: alphabet[w[0].max(w[1])],
                    value: values[w[0]],
                });
            }
        }
        let mut index = vec![0; values.len()];
        for (new, &old) in order.iter().enumerate() {
            index[old] = new;
        }
        Ok(Relabeling {
            alphabet: order.iter().map(|&j| values[j]).collect(),
            index,
        })
    }

    /// A structure over the old alphabet, expressed over the new one.
    pub fn structure(&self, s: &Structure) -> Structure {
        Structure {
            null_commands: s.null_commands.iter().map(|&j| self.index[j]).collect(),
            redundant_groups: s
                .redundant_groups
                .iter()
                .map(|g| g.iter().map(|&j| self.index[j]).collect())
                .collect(),
            reversible_pairs: s
                .reversible_pairs
                .iter()
                .map(|&(j, k)| (self.index[j], self.index[k]))
                .collect(),
        }
        .canonical()
    }
}

/// A map of observation values, `ρ' = g(ρ)`. Non-finite readings stay
/// non-finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObservationMap {
    /// `ln ρ` (needs ρ > 0).
    Log,
    /// `√ρ` (needs ρ ≥ 0).
    Sqrt,
    /// `ρ²` (needs ρ ≥ 0 to be monotone).
    Square,
    /// Nearness `1/ρ` (needs ρ > 0); decreasing.
    Nearness,
    /// `scale·ρ + offset`, `scale ≠ 0`.
    Affine {
        /// Scale.
        scale: f64,
        /// Offset.
        offset: f64,
    },
    /// `|ρ − at|`: folds the range at `at` (not monotone: a control).
    Fold {
        /// The fold point.
        at: f64,
    },
    /// `sin(2πρ / period)` (not monotone: a control).
    Sine {
        /// The period.
        period: f64,
    },
}

impl ObservationMap {
    /// Apply to one reading.
    pub fn apply(self, r: f32) -> f32 {
        if !r.is_finite() {
            return r;
        }
        let r = r as f64;
        (match self {
            ObservationMap::Log => r.ln(),
            ObservationMap::Sqrt => r.sqrt(),
            ObservationMap::Square => r * r,
            ObservationMap::Nearness => 1.0 / r,
            ObservationMap::Affine { scale, offset } => scale * r + offset,
            ObservationMap::Fold { at } => (r - at).abs(),
            ObservationMap::Sine { period } => (std::f64::consts::TAU * r / period).sin(),
        }) as f32
    }

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            ObservationMap::Log => "log",
            ObservationMap::Sqrt => "sqrt",
            ObservationMap::Square => "square",
            ObservationMap::Nearness => "nearness",
            ObservationMap::Affine { .. } => "affine",
            ObservationMap::Fold { .. } => "fold",
            ObservationMap::Sine { .. } => "sine",
        }
    }

    /// Whether `g` is strictly monotone on `[lo, hi]`.
    pub fn is_monotone_on(self, lo: f64, hi: f64) -> bool {
        match self {
            ObservationMap::Log | ObservationMap::Nearness => lo > 0.0,
            ObservationMap::Sqrt | ObservationMap::Square => lo >= 0.0,
            ObservationMap::Affine { scale, .. } => scale != 0.0,
            ObservationMap::Fold { at } => at <= lo || at >= hi,
            ObservationMap::Sine { period } => {
                // monotone between consecutive extrema, a half period apart
                let q = period.abs() / 4.0;
                let k = ((lo - q) / (2.0 * q)).floor();
                hi <= q + (k + 1.0) * 2.0 * q
            }
        }
    }

    /// Whether `g` is defined (finite) on all of `[lo, ∞)`.
    pub fn is_defined_from(self, lo: f64) -> bool {
        match self {
            ObservationMap::Log | ObservationMap::Nearness => lo > 0.0,
            ObservationMap::Sqrt => lo >= 0.0,
            ObservationMap::Sine { period } => period != 0.0 && period.is_finite(),
            _ => true,
        }
    }

    /// `g([lo, hi])`, the interval the population code spans (for a
    /// non-monotone `g`, found on a fine grid plus the endpoints).
    pub fn range(self, lo: f32, hi: f32) -> [f32; 2] {
        let n = 4096;
        let (mut a, mut b) = (f32::INFINITY, f32::NEG_INFINITY);
        for k in 0..=n {
            let r = lo + (hi - lo) * k as f32 / n as f32;
            let v = self.apply(r);
            a = a.min(v);
            b = b.max(v);
        }
        if let ObservationMap::Fold { at } = self
            && (lo as f64) < at
            && at < hi as f64
        {
            a = 0.0;
        }
        [a, b]
    }

    /// The formula, for reports.
    pub fn formula(self) -> String {
        match self {
            ObservationMap::Log => "ρ' = ln ρ".into(),
            ObservationMap::Sqrt => "ρ' = √ρ".into(),
            ObservationMap::Square => "ρ' = ρ²".into(),
            ObservationMap::Nearness => "ρ' = 1/ρ (nearness)".into(),
            ObservationMap::Affine { scale, offset } => format!("ρ' = {scale}·ρ + {offset}"),
            ObservationMap::Fold { at } => format!("ρ' = |ρ − {at}| (not monotone)"),
            ObservationMap::Sine { period } => format!("ρ' = sin(2πρ/{period}) (not monotone)"),
        }
    }
}

/// A map of the sensel domain.
#[derive(Clone, Debug, PartialEq)]
pub enum DomainMap {
    /// Beam directions warped by `α(θ) = θ + w·(fov/2π)·sin(2πθ/fov)`,
    /// |w| < 1 (smooth and monotone).
    BeamWarp(f32),
    /// Reading `i` becomes reading `p[i]` of the sensor (a control: the
    /// neighbourhoods of the domain are destroyed).
    Permute(Vec<usize>),
}

impl DomainMap {
    /// Apply a sensel permutation to one observation (a beam warp acts in
    /// the sensor and leaves readings alone).
    pub fn apply(&self, readings: &[f32]) -> Vec<f32> {
        match self {
            DomainMap::BeamWarp(_) => readings.to_vec(),
            DomainMap::Permute(p) => p.iter().map(|&k| readings[k]).collect(),
        }
    }
}

/// One nuisance.
#[derive(Clone, Debug, PartialEq)]
pub enum Nuisance {
    /// On the commands.
    Commands(CommandMap),
    /// On the observation values.
    Observations(ObservationMap),
    /// On the sensel domain.
    Domain(DomainMap),
}

impl Nuisance {
    /// Its kind: a monotone observation map or a smooth domain warp is a
    /// nuisance; a non-monotone map on `[lo, hi]` (the sensor's range) or a
    /// sensel permutation is a negative control.
    pub fn kind(&self, lo: f64, hi: f64) -> Kind {
        match self {
            Nuisance::Commands(_) => Kind::Commands,
            Nuisance::Observations(g) if g.is_monotone_on(lo, hi) => Kind::Observations,
            Nuisance::Observations(_) => Kind::Control,
            Nuisance::Domain(DomainMap::BeamWarp(_)) => Kind::Domain,
            Nuisance::Domain(DomainMap::Permute(_)) => Kind::Control,
        }
    }

    /// A one-line description.
    pub fn describe(&self, alphabet: &[[f64; 2]]) -> String {
        match self {
            Nuisance::Commands(f) => f.describe(alphabet),
            Nuisance::Observations(g) => g.formula(),
            Nuisance::Domain(DomainMap::BeamWarp(w)) => {
                format!(
                    "beam directions α(θ) = θ + {w}·(fov/2π)·sin(2πθ/fov) (spacing ratio {:.2})",
                    (1.0 + w.abs()) / (1.0 - w.abs())
                )
            }
            Nuisance::Domain(DomainMap::Permute(p)) => {
                format!("the {} sensels randomly permuted", p.len())
            }
        }
    }
}

/// A random permutation of `0..n` (never the identity when `n ≥ 2`).
pub fn random_permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let mut p: Vec<usize> = (0..n).collect();
    loop {
        p.shuffle(&mut rng);
        if n < 2 || p.iter().enumerate().any(|(i, &k)| i != k) {
            return p;
        }
    }
}

/// Spearman's rank correlation of two equally long samples (ties get their
/// mean rank). `None` when either sample is constant or shorter than 2.
pub fn spearman(a: &[f64], b: &[f64]) -> Option<f64> {
    assert_eq!(a.len(), b.len(), "samples of equal length");
    if a.len() < 2 {
        return None;
    }
    let ranks = |x: &[f64]| {
        let mut o: Vec<usize> = (0..x.len()).collect();
        o.sort_by(|&i, &j| x[i].total_cmp(&x[j]));
        let mut r = vec![0.0; x.len()];
        let mut s = 0;
        while s < o.len() {
            let mut e = s;
            while e + 1 < o.len() && x[o[e + 1]] == x[o[s]] {
                e += 1;
            }
            let mean = (s + e) as f64 / 2.0;
            for &i in &o[s..=e] {
                r[i] = mean;
            }
            s = e + 1;
        }
        r
    };
    let (ra, rb) = (ranks(a), ranks(b));
    let m = (a.len() - 1) as f64 / 2.0;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in ra.iter().zip(&rb) {
        sab += (x - m) * (y - m);
        saa += (x - m) * (x - m);
        sbb += (y - m) * (y - m);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// The entries `m[j][k]`, `j < k`, of a symmetric table over the old
/// alphabet, and the matching entries of a table over a relabelled one.
pub fn aligned_upper(
    base: &[Vec<f64>],
    other: &[Vec<f64>],
    index: &[usize],
) -> (Vec<f64>, Vec<f64>) {
    let n = base.len();
    let mut a = Vec::new();
    let mut b = Vec::new();
    for j in 0..n {
        for k in j + 1..n {
            a.push(base[j][k]);
            b.push(other[index[j]][index[k]]);
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canonical() -> Vec<[f64; 2]> {
        let mut v = vec![];
        for a in [-1.0, 0.0, 1.0] {
            for b in [-1.0, 0.0, 1.0] {
                v.push([a, b]);
            }
        }
        v
    }

    #[test]
    fn relabeling_sorts_and_maps_structure() {
        let a = canonical();
        let mix = CommandMap::Linear([[1.0, -1.0], [1.0, 1.0]]);
        let r = Relabeling::new(&mix, &a).unwrap();
        // (1, 1) ↦ (0, 2); (-1, -1) ↦ (0, -2)
        let j = a.iter().position(|u| *u == [1.0, 1.0]).unwrap();
        assert_eq!(r.alphabet[r.index[j]], [0.0, 2.0]);
        assert!(r.alphabet.windows(2).all(|w| w[0] < w[1]));
        let k = a.iter().position(|u| *u == [-1.0, -1.0]).unwrap();
        let s = Structure {
            null_commands: vec![4],
            redundant_groups: vec![],
            reversible_pairs: vec![(k, j)],
        };
        let m = r.structure(&s);
        assert_eq!(r.alphabet[m.null_commands[0]], [0.0, 0.0]);
        let (x, y) = m.reversible_pairs[0];
        assert!(x < y);
        assert_eq!(r.alphabet[x], [0.0, -2.0]);
        assert_eq!(r.alphabet[y], [0.0, 2.0]);
    }

    #[test]
    fn a_singular_map_is_refused() {
        let a = canonical();
        let e = Relabeling::new(&CommandMap::Linear([[1.0, 1.0], [1.0, 1.0]]), &a).unwrap_err();
        assert_eq!(e.value, [-1.0, -1.0]);
        let sq = AxisMap::ALL
            .into_iter()
            .all(|m| Relabeling::new(&CommandMap::PerAxis([m, m]), &a).is_ok());
        assert!(sq, "every axis map is injective on {{-1, 0, 1}}");
    }

    #[test]
    fn observation_maps_ranges_and_monotonicity() {
        let (lo, hi) = (0.05f32, 8.0f32);
        let n = ObservationMap::Nearness;
        assert_eq!(n.range(lo, hi), [1.0 / 8.0, 20.0]);
        assert!(n.is_monotone_on(0.05, 8.0));
        let f = ObservationMap::Fold { at: 2.0 };
        assert!(!f.is_monotone_on(0.05, 8.0));
        assert!(f.is_monotone_on(2.0, 8.0));
        assert_eq!(f.range(lo, hi), [0.0, 6.0]);
        let s = ObservationMap::Sine { period: 40.0 };
        // quarter period 10: increasing on [-10, 10]
        assert!(s.is_monotone_on(0.05, 8.0));
        assert!(!ObservationMap::Sine { period: 4.0 }.is_monotone_on(0.05, 8.0));
        assert!(ObservationMap::Log.apply(f32::NAN).is_nan());
        assert_eq!(
            ObservationMap::Affine {
                scale: -2.0,
                offset: 1.0
            }
            .range(0.0, 8.0),
            [-15.0, 1.0]
        );
    }

    #[test]
    fn spearman_known_values() {
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]), Some(1.0));
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]), Some(-1.0));
        assert_eq!(spearman(&[1.0, 1.0], &[1.0, 2.0]), None);
        // ties: ranks (0.5, 0.5, 2) vs (0, 1, 2)
        let r = spearman(&[1.0, 1.0, 2.0], &[1.0, 2.0, 3.0]).unwrap();
        assert!((r - 0.866_025).abs() < 1e-5, "{r}");
    }

    #[test]
    fn permutations_are_seeded_and_not_trivial() {
        let p = random_permutation(9, 3);
        assert_eq!(p, random_permutation(9, 3));
        assert_ne!(p, (0..9).collect::<Vec<_>>());
        let mut s = p.clone();
        s.sort();
        assert_eq!(s, (0..9).collect::<Vec<_>>());
    }
}
