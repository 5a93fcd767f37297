//! Discretised diffeomorphisms with uncertainty, and their algebra.
//!
//! # Conventions
//!
//! * **φ is a pull-back.** A [`Diffeo`] stores, for every cell `i`, the cell
//!   `φ(i)` whose *previous* value cell `i` takes: after the command,
//!   `y_{k+1}[i] ≈ y_k[φ(i)]`. [`Diffeo::apply`] implements exactly that.
//! * **Γ is uncertainty.** `gamma[i] ≥ 0`; larger means less certain. Cells
//!   whose value depends on what the sensor could not see end up with large Γ.
//! * **Composition "a then b"** is [`Diffeo::then`]: `a.then(&b)` is the map
//!   of applying `a` first and `b` second, so
//!   `a.then(&b).apply(y) == b.apply(&a.apply(y))`. With pull-backs this is
//!   `(a then b)(i) = a(b(i))`; the uncertainty is transported and diffused:
//!   `Γ(i) = Γ_b(i) + Γ_a(b(i))`.

use crate::domain::Domain;

/// A discretised diffeomorphism of a [`Domain`] with a per-cell uncertainty.
#[derive(Clone, Debug, PartialEq)]
pub struct Diffeo {
    domain: Domain,
    /// Pull-back map: `map[i] = φ(i)`.
    map: Vec<u32>,
    /// Uncertainty Γ per cell (larger = less certain).
    gamma: Vec<f32>,
}

impl Diffeo {
    /// The identity, with zero uncertainty.
    pub fn identity(domain: Domain) -> Self {
        Diffeo {
            domain,
            map: (0..domain.len() as u32).collect(),
            gamma: vec![0.0; domain.len()],
        }
    }

    /// A map from explicit pull-back indices and uncertainties.
    ///
    /// Panics if the lengths do not match the domain or an index is out of
    /// range: these are programming errors, not data errors.
    pub fn from_parts(domain: Domain, map: Vec<u32>, gamma: Vec<f32>) -> Self {
        assert_eq!(
            map.len(),
            domain.len(),
            "map length must equal the domain size"
        );
        assert_eq!(
            gamma.len(),
            domain.len(),
            "gamma length must equal the domain size"
        );
        assert!(
            map.iter().all(|&m| (m as usize) < domain.len()),
            "map indices must lie in the domain"
        );
        Diffeo { domain, map, gamma }
    }

    /// The pure translation by (dr, dc) cells: `y'[r, c] = y[r - dr, c - dc]`,
    /// i.e. the content moves by (+dr, +dc). Cells whose source falls off a
    /// bounded axis keep their own value and get uncertainty `f32::INFINITY`.
    ///
    /// ```
    /// use dds::{diffeo::Diffeo, domain::Domain};
    /// let d = Domain::new_1d(5, true);
    /// let shift = Diffeo::translation(d, 0, 1);
    /// assert_eq!(shift.apply(&[1.0, 2.0, 3.0, 4.0, 5.0]), vec![5.0, 1.0, 2.0, 3.0, 4.0]);
    /// ```
    pub fn translation(domain: Domain, dr: i32, dc: i32) -> Self {
        let mut map = Vec::with_capacity(domain.len());
        let mut gamma = Vec::with_capacity(domain.len());
        for i in 0..domain.len() {
            let (r, c) = domain.coords(i);
            match domain.offset(r, c, -dr, -dc) {
                Some(j) => {
                    map.push(j as u32);
                    gamma.push(0.0);
                }
                None => {
                    map.push(i as u32);
                    gamma.push(f32::INFINITY);
                }
            }
        }
        Diffeo { domain, map, gamma }
    }

    /// The domain this map acts on.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The pull-back indices: `map()[i] = φ(i)`.
    pub fn map(&self) -> &[u32] {
        &self.map
    }

    /// The uncertainty per cell.
    pub fn gamma(&self) -> &[f32] {
        &self.gamma
    }

    /// Apply the map to an image: `out[i] = y[φ(i)]`.
    pub fn apply(&self, y: &[f32]) -> Vec<f32> {
        assert_eq!(
            y.len(),
            self.map.len(),
            "image size must equal the domain size"
        );
        self.map.iter().map(|&m| y[m as usize]).collect()
    }

    /// Apply the map to an image carrying its own uncertainty. The value is
    /// pulled back and the uncertainty is transported and diffused:
    /// `Γ_out(i) = Γ_φ(i) + Γ_in(φ(i))`.
    pub fn apply_uncertain(&self, y: &[f32], gamma_in: &[f32]) -> (Vec<f32>, Vec<f32>) {
        assert_eq!(
            gamma_in.len(),
            self.map.len(),
            "gamma size must equal the domain size"
        );
        let out = self.apply(y);
        let g = self
            .map
            .iter()
            .zip(&self.gamma)
            .map(|(&m, &gm)| gm + gamma_in[m as usize])
            .collect();
        (out, g)
    }

    /// Composition "self then next": the map of applying `self` first and
    /// `next` second. `a.then(&b).apply(y) == b.apply(&a.apply(y))` exactly.
    ///
    /// ```
    /// use dds::{diffeo::Diffeo, domain::Domain};
    /// let d = Domain::new_1d(6, true);
    /// let a = Diffeo::translation(d, 0, 1);
    /// let b = Diffeo::translation(d, 0, 2);
    /// let y = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    /// assert_eq!(a.then(&b).apply(&y), b.apply(&a.apply(&y)));
    /// assert_eq!(a.then(&b), Diffeo::translation(d, 0, 3));
    /// ```
    pub fn then(&self, next: &Diffeo) -> Diffeo {
        assert_eq!(self.domain, next.domain, "maps must share a domain");
        let map = next.map.iter().map(|&b| self.map[b as usize]).collect();
        let gamma = next
            .map
            .iter()
            .zip(&next.gamma)
            .map(|(&b, &gb)| gb + self.gamma[b as usize])
            .collect();
        Diffeo {
            domain: self.domain,
            map,
            gamma,
        }
    }

    /// The map applied `k` times in a row (`k = 0` gives the identity).
    pub fn power(&self, k: usize) -> Diffeo {
        let mut acc = Diffeo::identity(self.domain);
        for _ in 0..k {
            acc = acc.then(self);
        }
        acc
    }

    /// The approximate inverse of the paper (Section II-B, footnote 1).
    ///
    /// For a pull-back φ, cell `l` takes its value from `φ(l)`, so the
    /// inverse ψ must send `φ(l)` back to `l`. Where several cells `l` share
    /// the same `φ(l)` their displacements are averaged, and so are their
    /// uncertainties. Cells that are not in the image of φ (holes: content
    /// that appears from nowhere, which no cell of φ explains) take the
    /// average displacement of their already-filled neighbours, filling
    /// inwards ring by ring, and Γ = ∞: nothing was learned about them.
    /// For a bijection this is exact: `φ.then(&φ.inverse())` is the
    /// identity.
    pub fn inverse(&self) -> Diffeo {
        let d = self.domain;
        let n = d.len();
        let mut sum = vec![(0.0f64, 0.0f64); n];
        let mut gsum = vec![0.0f64; n];
        let mut count = vec![0u32; n];
        for l in 0..n {
            let i = self.map[l] as usize;
            let (dr, dc) = d.displacement(i, l);
            sum[i].0 += dr as f64;
            sum[i].1 += dc as f64;
            gsum[i] += self.gamma[l] as f64;
            count[i] += 1;
        }
        let mut disp: Vec<Option<(f64, f64, f64)>> = (0..n)
            .map(|i| {
                (count[i] > 0).then(|| {
                    let k = count[i] as f64;
                    (sum[i].0 / k, sum[i].1 / k, gsum[i] / k)
                })
            })
            .collect();
        // Fill holes from filled neighbours, ring by ring (deterministic).
        let mut missing: Vec<usize> = (0..n).filter(|&i| disp[i].is_none()).collect();
        while !missing.is_empty() {
            let mut updates = Vec::new();
            for &i in &missing {
                let (r, c) = d.coords(i);
                let mut acc = (0.0, 0.0, 0.0);
                let mut k = 0.0;
                for (dr, dc) in [
                    (-1, 0),
                    (1, 0),
                    (0, -1),
                    (0, 1),
                    (-1, -1),
                    (-1, 1),
                    (1, -1),
                    (1, 1),
                ] {
                    if let Some(j) = d.offset(r, c, dr, dc)
                        && let Some((a, b, g)) = disp[j]
                    {
                        acc.0 += a;
                        acc.1 += b;
                        acc.2 += g;
                        k += 1.0;
                    }
                }
                if k > 0.0 {
                    updates.push((i, (acc.0 / k, acc.1 / k, acc.2 / k)));
                }
            }
            if updates.is_empty() {
                // Nothing maps anywhere near: fall back to the identity.
                for &i in &missing {
                    disp[i] = Some((0.0, 0.0, f64::INFINITY));
                }
                break;
            }
            for (i, v) in updates {
                disp[i] = Some(v);
            }
            missing.retain(|&i| disp[i].is_none());
        }
        let mut map = Vec::with_capacity(n);
        let mut gamma = Vec::with_capacity(n);
        for (i, v) in disp.iter().enumerate() {
            let (a, b, g) = v.expect("every cell filled");
            let (r, c) = d.coords(i);
            let dr = a.round() as i32;
            let dc = b.round() as i32;
            // Clamp on bounded axes so the result stays in the domain.
            let target = d
                .offset(r, c, dr, dc)
                .or_else(|| d.offset(r, c, dr, 0))
                .or_else(|| d.offset(r, c, 0, dc))
                .unwrap_or(i);
            map.push(target as u32);
            // a hole's displacement is interpolated, its certainty is not
            gamma.push(if count[i] == 0 {
                f32::INFINITY
            } else {
                g as f32
            });
        }
        Diffeo {
            domain: d,
            map,
            gamma,
        }
    }

    /// The distance D of the paper's eq. (3): the mean over cells of the
    /// geodesic distance between `φ1(i)` and `φ2(i)`, in cell units.
    pub fn distance(&self, other: &Diffeo) -> f64 {
        assert_eq!(self.domain, other.domain, "maps must share a domain");
        let total: f64 = self
            .map
            .iter()
            .zip(&other.map)
            .map(|(&a, &b)| self.domain.distance(a as usize, b as usize))
            .sum();
        total / self.map.len() as f64
    }

    /// The distance with per-cell certainty weights for each map: cell `i`
    /// counts `(wa[i] + wb[i]) / 2`, so a cell matters where either map is
    /// well determined and not at all where neither is (a product would keep
    /// only the cells both maps agree are informative, and hide a difference
    /// that one map sees and the other does not). Falls back to the
    /// unweighted distance when no cell has weight.
    pub fn distance_weighted_by(&self, other: &Diffeo, wa: &[f32], wb: &[f32]) -> f64 {
        assert_eq!(self.domain, other.domain, "maps must share a domain");
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.map.len() {
            let w = 0.5 * (wa[i] as f64 + wb[i] as f64);
            if w > 0.0 {
                num += w * self
                    .domain
                    .distance(self.map[i] as usize, other.map[i] as usize);
                den += w;
            }
        }
        if den > 0.0 {
            num / den
        } else {
            self.distance(other)
        }
    }

    /// The distance from the identity: the mean displacement, in cells.
    pub fn identity_distance(&self) -> f64 {
        let total: f64 = self
            .map
            .iter()
            .enumerate()
            .map(|(i, &a)| self.domain.distance(i, a as usize))
            .sum();
        total / self.map.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f32> {
        (0..n).map(|i| i as f32).collect()
    }

    /// `translation(dr, dc)` moves the content by `(+dr, +dc)`: cell
    /// `(r, c)` pulls from `(r − dr, c − dc)` (rows wrap here); a source off
    /// the bounded columns keeps the cell itself with Γ = ∞. (The doc-test
    /// says so too, but `cargo test --lib` and the mutation runs skip
    /// doc-tests.)
    #[test]
    fn translation_moves_the_content_by_plus_dr_dc() {
        let d = Domain::new_2d(4, true, 5, false);
        let t = Diffeo::translation(d, 1, 2);
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            if c >= 2 {
                assert_eq!(t.map()[i] as usize, ((r + 3) % 4) * 5 + c - 2, "cell {i}");
                assert_eq!(t.gamma()[i], 0.0);
            } else {
                assert_eq!(t.map()[i] as usize, i);
                assert_eq!(t.gamma()[i], f32::INFINITY);
            }
        }
        let y = ramp(20);
        assert_eq!(t.apply(&y)[5 + 3], y[1], "(1, 3) from (0, 1)");
    }

    /// A hole of the inverse takes the mean displacement of all eight
    /// neighbours and Γ = ∞ (nothing maps to it); a shared source averages
    /// the Γ of the cells that pull from it.
    #[test]
    fn a_hole_averages_its_eight_neighbours() {
        let d = Domain::new_2d(5, false, 5, false);
        let h = 2 * 5 + 2;
        let mut map: Vec<u32> = (0..25).collect();
        map[h] = h as u32 + 1; // the centre pulls from its right: nothing maps to it
        let gamma: Vec<f32> = (0..25).map(|i| i as f32 + 1.0).collect();
        let inv = Diffeo::from_parts(d, map, gamma.clone()).inverse();
        // (2, 3) is the source of itself and of the centre: the mean Γ
        let g23 = (gamma[h + 1] + gamma[h]) / 2.0;
        assert_eq!(inv.gamma()[h + 1], g23);
        assert_eq!(inv.gamma()[h], f32::INFINITY);
        assert_eq!(
            inv.map()[h] as usize,
            h,
            "mean displacement (0, -1/16): itself"
        );
    }

    /// A hole's displacement is the mean of its neighbours' column
    /// displacements, with their sign: on one wrapping row (or column), φ(l) = l − 1
    /// except φ(3) = 1, so cell 2 is a hole between cell 1 (mean of +1 and
    /// +2) and cell 3 (+1): (1.5 + 1)/2 = 1.25 rounds to +1, ψ(2) = 3.
    #[test]
    fn a_hole_takes_its_neighbours_mean_column_displacement() {
        // along the columns of one row, and along the rows of one column
        for d in [Domain::new_1d(8, true), Domain::new_2d(8, true, 1, false)] {
            let mut map: Vec<u32> = (0..8).map(|l| ((l + 7) % 8) as u32).collect();
            map[3] = 1;
            let inv = Diffeo::from_parts(d, map, vec![0.0; 8]).inverse();
            assert_eq!(inv.map()[1], 3, "1.5 rounds away from zero");
            assert_eq!(inv.map()[2], 3, "the hole");
            assert_eq!(inv.map()[4], 5);
        }
    }

    /// The weighted distance is the weighted mean `Σ w·d / Σ w`, cell `i`
    /// weighted by `(wa[i] + wb[i]) / 2`; with no weight anywhere it is the
    /// unweighted distance (not 0/0).
    #[test]
    fn weighted_distance_is_a_weighted_mean_and_falls_back_without_weights() {
        let d = Domain::new_1d(4, true);
        let a = Diffeo::identity(d);
        let b = Diffeo::from_parts(d, vec![0, 2, 2, 3], vec![0.0; 4]);
        // w = [1, 0.5, 0, 0]; only cell 1 differs, by one cell
        let w = a.distance_weighted_by(&b, &[1.0, 1.0, 0.0, 0.0], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(w, 0.5 / 1.5);
        assert_eq!(a.distance_weighted_by(&b, &[0.0; 4], &[0.0; 4]), 0.25);
        assert_eq!(a.distance(&b), 0.25);
    }

    #[test]
    fn identity_distance_is_the_mean_displacement() {
        let d = Domain::new_1d(6, true);
        assert_eq!(Diffeo::translation(d, 0, 2).identity_distance(), 2.0);
        assert_eq!(Diffeo::translation(d, 0, -3).identity_distance(), 3.0);
        let b = Diffeo::from_parts(d, vec![0, 1, 2, 3, 4, 0], vec![0.0; 6]);
        assert_eq!(
            b.identity_distance(),
            1.0 / 6.0,
            "5 → 0 across the seam: 1 cell"
        );
        assert_eq!(Diffeo::identity(d).identity_distance(), 0.0);
    }

    #[test]
    fn bijection_then_inverse_is_identity() {
        let d = Domain::new_2d(9, true, 7, true);
        let a = Diffeo::translation(d, 2, -3);
        let id = Diffeo::identity(d);
        assert_eq!(a.then(&a.inverse()).map(), id.map());
        assert_eq!(a.inverse().then(&a).map(), id.map());
    }

    #[test]
    fn permutation_inverse_is_exact() {
        let d = Domain::new_1d(5, false);
        let a = Diffeo::from_parts(d, vec![3, 0, 4, 1, 2], vec![0.0; 5]);
        let inv = a.inverse();
        assert_eq!(a.then(&inv).map(), Diffeo::identity(d).map());
    }

    #[test]
    fn inverse_fills_holes_by_interpolation() {
        // Content expands: cells 2 and 3 both pull from 2; nothing pulls
        // from... every source is hit except 4 → hole at 4.
        let d = Domain::new_1d(6, false);
        let a = Diffeo::from_parts(d, vec![0, 1, 2, 2, 3, 5], vec![0.0; 6]);
        let inv = a.inverse();
        // source 2 was used by cells 2 and 3: average displacement 0.5 → rounds to 1 (away from zero)
        assert_eq!(inv.map()[2], 3);
        // source 3 went to cell 4 (disp +1); source 5 to 5 (disp 0);
        // hole at 4 averages neighbours 3 (+1) and 5 (0) → 0.5 → 5.
        assert_eq!(inv.map()[4], 5);
    }

    #[test]
    fn then_equals_stepwise_application() {
        let d = Domain::new_2d(6, true, 5, false);
        let a = Diffeo::translation(d, 1, 1);
        let b = Diffeo::from_parts(
            d,
            (0..30).map(|i| ((i * 7) % 30) as u32).collect(),
            (0..30).map(|i| i as f32 * 0.1).collect(),
        );
        let y = ramp(30);
        assert_eq!(a.then(&b).apply(&y), b.apply(&a.apply(&y)));
        assert_eq!(b.then(&a).apply(&y), a.apply(&b.apply(&y)));
    }

    #[test]
    fn distance_zero_on_equal_and_symmetric() {
        let d = Domain::new_2d(8, true, 8, false);
        let a = Diffeo::translation(d, 1, 2);
        let b = Diffeo::translation(d, -2, 1);
        assert_eq!(a.distance(&a), 0.0);
        assert_eq!(a.distance(&b), b.distance(&a));
        assert!(a.distance(&b) > 0.0);
    }

    #[test]
    fn distance_wraps_around() {
        let d = Domain::new_1d(10, true);
        let a = Diffeo::translation(d, 0, 1);
        let b = Diffeo::translation(d, 0, -1);
        // each cell: sources differ by 2 cells the short way
        assert!((a.distance(&b) - 2.0).abs() < 1e-12);
        assert!((Diffeo::translation(d, 0, 9).identity_distance() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn uncertainty_is_transported_and_diffused() {
        let d = Domain::new_1d(4, true);
        let a = Diffeo::from_parts(d, vec![1, 2, 3, 0], vec![1.0, 2.0, 3.0, 4.0]);
        let b = Diffeo::from_parts(d, vec![3, 0, 1, 2], vec![0.5, 0.5, 0.5, 0.5]);
        let c = a.then(&b);
        // Γ_c(i) = Γ_b(i) + Γ_a(b(i))
        assert_eq!(c.gamma(), &[0.5 + 4.0, 0.5 + 1.0, 0.5 + 2.0, 0.5 + 3.0]);
        let (_, g) = a.apply_uncertain(&[0.0; 4], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(g, vec![1.0, 2.0, 3.0, 5.0]);
    }

    /// "a then b" on three cells, by hand. With pull-backs,
    /// `a.apply(y)[i] = y[a(i)]`, and then `b.apply(z)[i] = z[b(i)]`, so
    /// applying a, then b gives `y[a(b(i))]`: the map of `a.then(&b)` is
    /// `i ↦ a(b(i))`, not `b(a(i))`. The two maps do not commute, so the
    /// other order would give a different result.
    #[test]
    fn then_on_three_cells_by_hand() {
        let d = Domain::new_1d(3, true);
        let a = Diffeo::from_parts(d, vec![1, 2, 0], vec![0.0; 3]); // a rotation
        let b = Diffeo::from_parts(d, vec![0, 2, 1], vec![0.0; 3]); // a swap of cells 1, 2
        let y = [10.0, 20.0, 30.0];
        assert_eq!(a.apply(&y), vec![20.0, 30.0, 10.0]);
        assert_eq!(b.apply(&a.apply(&y)), vec![20.0, 10.0, 30.0]);
        // (a then b)(i) = a(b(i)): a(0), a(2), a(1) = 1, 0, 2
        assert_eq!(a.then(&b).map(), &[1, 0, 2]);
        assert_eq!(a.then(&b).apply(&y), vec![20.0, 10.0, 30.0]);
        // b then a is another map: b(a(i)) = b(1), b(2), b(0) = 2, 1, 0
        assert_eq!(b.then(&a).map(), &[2, 1, 0]);
        assert_eq!(b.then(&a).apply(&y), vec![30.0, 20.0, 10.0]);
    }

    /// Γ of the inverse: where several cells share a source, their Γ are
    /// averaged; a hole (content from nowhere) gets Γ = ∞.
    #[test]
    fn inverse_gamma_averages_shared_sources_and_fills_holes() {
        let d = Domain::new_1d(6, false);
        // cells 2 and 3 both pull from 2; nothing pulls from 4 (a hole)
        let a = Diffeo::from_parts(
            d,
            vec![0, 1, 2, 2, 3, 5],
            vec![1.0, 2.0, 3.0, 5.0, 7.0, 11.0],
        );
        let inv = a.inverse();
        assert_eq!(inv.map(), &[0, 1, 3, 4, 5, 5]);
        // source 2: mean of Γ(2) = 3 and Γ(3) = 5; source 3 ← cell 4 (7);
        // the hole 4 is unknown
        assert_eq!(inv.gamma(), &[1.0, 2.0, 4.0, 7.0, f32::INFINITY, 11.0]);
    }

    /// Holes fill ring by ring: a constant map (every cell pulls from one
    /// cell) leaves every other cell a hole; the rings carry the mean
    /// displacement outwards (every cell gets a map in the domain), the
    /// holes get Γ = ∞ and the one source the mean Γ. The identity
    /// fallback ("nothing maps anywhere near") is never reached on a
    /// domain: at least one cell is always in the image of φ and the grid
    /// is connected.
    #[test]
    fn inverse_of_a_constant_map_maps_everywhere_and_marks_holes() {
        for d in [
            Domain::new_2d(5, false, 7, false),
            Domain::new_2d(4, true, 6, true),
            Domain::new_1d(9, false),
        ] {
            let gamma: Vec<f32> = (0..d.len()).map(|i| (i % 4) as f32).collect();
            let mean = gamma.iter().map(|&g| g as f64).sum::<f64>() / d.len() as f64;
            let a = Diffeo::from_parts(d, vec![0; d.len()], gamma);
            let inv = a.inverse();
            for (i, &g) in inv.gamma().iter().enumerate() {
                if i == 0 {
                    assert!((g as f64 - mean).abs() < 1e-5, "{d:?}: {g} vs {mean}");
                } else {
                    assert_eq!(g, f32::INFINITY, "{d:?} cell {i}");
                }
            }
            assert!(inv.map().iter().all(|&m| (m as usize) < d.len()));
        }
    }

    /// On a bounded axis: the translation's cells whose source fell off the
    /// edge have Γ = ∞, and the inverse carries that ∞ to their source
    /// (averaged with a finite Γ, still ∞); a cell of the inverse whose
    /// displacement points off the edge is clamped into the domain.
    #[test]
    fn inverse_on_bounded_axes_carries_infinity_and_clamps() {
        let d = Domain::new_1d(5, false);
        let t = Diffeo::translation(d, 0, 1);
        assert_eq!(t.map(), &[0, 0, 1, 2, 3]);
        assert_eq!(t.gamma(), &[f32::INFINITY, 0.0, 0.0, 0.0, 0.0]);
        let inv = t.inverse();
        // source 0: cells 0 (disp 0, Γ ∞) and 1 (disp +1, Γ 0): mean 0.5 → 1, Γ ∞;
        // cell 4 is a hole: disp +1 from cell 3, off the edge → clamped to 4,
        // with Γ = ∞ (nothing maps to it)
        assert_eq!(inv.map(), &[1, 2, 3, 4, 4]);
        assert_eq!(inv.gamma(), &[f32::INFINITY, 0.0, 0.0, 0.0, f32::INFINITY]);
        // 2D corner: a displacement off both bounded axes keeps its row part
        // if that fits, else its column part, else stays put
        let d = Domain::new_2d(3, false, 3, false);
        // every cell pulls from (0, 0): the inverse sends (0, 0) by the mean
        // displacement (+1, +1) → (1, 1); the holes get the same displacement
        let a = Diffeo::from_parts(d, vec![0; 9], vec![0.0; 9]);
        let inv = a.inverse();
        assert_eq!(inv.map()[d.cell(0, 0)] as usize, d.cell(1, 1));
        // (2, 0): (+1, +1) falls off the rows; (+1, 0) too; (0, +1) fits
        assert_eq!(inv.map()[d.cell(2, 0)] as usize, d.cell(2, 1));
        // (0, 2): falls off the columns; (+1, 0) fits
        assert_eq!(inv.map()[d.cell(0, 2)] as usize, d.cell(1, 2));
        // (2, 2): nothing fits, stays
        assert_eq!(inv.map()[d.cell(2, 2)] as usize, d.cell(2, 2));
    }

    /// Content that appears from nowhere: a cell of the inverse outside the
    /// image of φ gets Γ = ∞, not the Γ of its neighbours, while its map is
    /// still interpolated from them.
    #[test]
    fn inverse_cells_outside_the_image_are_uncertain() {
        let d = Domain::new_1d(6, true);
        // cells 1 and 2 both pull from 1: nothing pulls from 2
        let phi = Diffeo::from_parts(d, vec![0, 1, 1, 3, 4, 5], vec![0.5; 6]);
        let inv = phi.inverse();
        assert_eq!(inv.gamma()[2], f32::INFINITY);
        for i in [0, 1, 3, 4, 5] {
            assert_eq!(inv.gamma()[i], 0.5, "cell {i} is in the image");
        }
        // source 1: cells 1 (disp 0) and 2 (disp +1), mean 0.5 → rounds to 1 → 2;
        // the hole 2 takes its neighbours' mean displacement (0.25 → 0)
        assert_eq!(inv.map()[1], 2);
        assert_eq!(inv.map()[2], 2);
    }

    #[test]
    fn power_matches_repeated_application() {
        let d = Domain::new_2d(5, true, 4, false);
        let a = Diffeo::translation(d, 1, 0);
        let y = ramp(20);
        let mut z = y.clone();
        for _ in 0..3 {
            z = a.apply(&z);
        }
        assert_eq!(a.power(3).apply(&y), z);
        assert_eq!(a.power(5).map(), Diffeo::identity(d).map());
    }
}
