//! Sub-cell flows: a learned map refined below the cell size, for long-term
//! prediction.
//!
//! A [`crate::diffeo::Diffeo`] moves whole cells. Composing it `h` times also
//! composes its rounding: a rotation of 5.7 rows per step learned as 6 is
//! 2.2 rows off after 8 steps, and on a population code whose kernel is
//! narrower than a cell that is a full miss. A [`Flow`] keeps, per cell, the
//! continuous pull-back displacement: the learned integer displacement plus
//! a sub-cell correction read off the learner's own cost landscape around
//! the argmin ([`refine`]). Powers follow the field from position to
//! position (bilinear interpolation of the displacements), and an image is
//! sampled at the resulting positions (bilinear interpolation of the
//! values). Same conventions as [`crate::diffeo`]: `φ(x) = x + d(x)` is the
//! *source* of `x`, and `φ^{k+1}(x) = φ^k(x) + d(φ^k(x))`.
//!
//! Uncertainty stays with the integer maps (Γ of [`Diffeo::power`]); a flow
//! only sharpens where the known cells' values come from.
//!
//! [`Diffeo::power`]: crate::diffeo::Diffeo::power

use crate::diffeo::Diffeo;
use crate::domain::{Axis, Domain};

/// A continuous pull-back displacement field on a domain, in cells
/// (row, column).
#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    domain: Domain,
    disp: Vec<[f32; 2]>,
}

/// The sub-cell position of a minimum from three costs along one axis at
/// displacements −1, 0, +1 (`c0` the chosen one): the equiangular (V) fit,
/// exact for a cost that grows linearly away from the true displacement,
/// as the mean absolute difference of a shifted signal does. 0 when a side
/// is missing, when `c0` is not the lowest of the three, or when the
/// landscape is flat. In [−½, ½].
///
/// ```
/// use dds::flow::refine;
/// // a V with its tip at +0.25: costs |d − 0.25| at d = −1, 0, 1
/// assert!((refine(Some(1.25), 0.25, Some(0.75)) - 0.25).abs() < 1e-6);
/// assert_eq!(refine(None, 0.0, Some(1.0)), 0.0);
/// ```
pub fn refine(c_minus: Option<f64>, c0: f64, c_plus: Option<f64>) -> f32 {
    let (Some(a), Some(b)) = (c_minus, c_plus) else {
        return 0.0;
    };
    if c0 > a || c0 > b {
        return 0.0;
    }
    let den = 2.0 * (a.max(b) - c0);
    if den <= 0.0 || !den.is_finite() {
        return 0.0;
    }
    (((a - b) / den) as f32).clamp(-0.5, 0.5)
}

/// The flow of a learned map refined by its cost landscape: `cost(i, dr,
/// dc)` is the learner's mean cost of displacement `(dr, dc)` at cell `i`
/// (`None` outside the window or the domain). Each axis of each cell's
/// integer displacement gets the [`refine`] correction of its two
/// neighbours along that axis.
pub fn refined(map: &Diffeo, cost: impl Fn(usize, i32, i32) -> Option<f64>) -> Flow {
    let d = map.domain();
    let disp = (0..d.len())
        .map(|i| {
            let (dr, dc) = d.displacement(i, map.map()[i] as usize);
            let Some(c0) = cost(i, dr, dc) else {
                return [dr as f32, dc as f32];
            };
            let er = refine(cost(i, dr - 1, dc), c0, cost(i, dr + 1, dc));
            let ec = refine(cost(i, dr, dc - 1), c0, cost(i, dr, dc + 1));
            [dr as f32 + er, dc as f32 + ec]
        })
        .collect();
    Flow { domain: d, disp }
}

fn wrap_or_clamp(axis: Axis, x: f32) -> f32 {
    let n = axis.len as f32;
    if axis.wraps {
        x.rem_euclid(n)
    } else {
        x.clamp(0.0, n - 1.0)
    }
}

/// The two cells and the weight of the second for linear interpolation at
/// `x` along `axis` (`x` already wrapped or clamped).
fn lerp_cells(axis: Axis, x: f32) -> (usize, usize, f32) {
    let n = axis.len;
    let i0 = (x.floor() as usize).min(n - 1);
    let t = x - i0 as f32;
    let i1 = if axis.wraps {
        (i0 + 1) % n
    } else {
        (i0 + 1).min(n - 1)
    };
    (i0, i1, t)
}

/// Bilinear interpolation of per-cell values at a continuous position.
fn bilinear<T: Copy>(
    d: Domain,
    p: [f32; 2],
    at: impl Fn(usize) -> T,
    mix: impl Fn(T, T, f32) -> T,
) -> T {
    let r = wrap_or_clamp(d.rows, p[0]);
    let c = wrap_or_clamp(d.cols, p[1]);
    let (r0, r1, tr) = lerp_cells(d.rows, r);
    let (c0, c1, tc) = lerp_cells(d.cols, c);
    let top = mix(at(d.cell(r0, c0)), at(d.cell(r0, c1)), tc);
    let bottom = mix(at(d.cell(r1, c0)), at(d.cell(r1, c1)), tc);
    mix(top, bottom, tr)
}

impl Flow {
    /// A flow from explicit displacements (one `[dr, dc]` per cell).
    pub fn new(domain: Domain, disp: Vec<[f32; 2]>) -> Flow {
        assert_eq!(disp.len(), domain.len(), "one displacement per cell");
        Flow { domain, disp }
    }

    /// The integer displacements of a map, as a flow.
    pub fn from_diffeo(m: &Diffeo) -> Flow {
        let d = m.domain();
        let disp = (0..d.len())
            .map(|i| {
                let (dr, dc) = d.displacement(i, m.map()[i] as usize);
                [dr as f32, dc as f32]
            })
            .collect();
        Flow { domain: d, disp }
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The displacement of each cell.
    pub fn displacements(&self) -> &[[f32; 2]] {
        &self.disp
    }

    /// The displacement at a continuous position (bilinear).
    pub fn displacement_at(&self, p: [f32; 2]) -> [f32; 2] {
        bilinear(
            self.domain,
            p,
            |i| self.disp[i],
            |a, b, t| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])],
        )
    }

    /// One application at a continuous position: `x + d(x)` (wrapped or
    /// clamped to the domain).
    pub fn step(&self, p: [f32; 2]) -> [f32; 2] {
        let v = self.displacement_at(p);
        [
            wrap_or_clamp(self.domain.rows, p[0] + v[0]),
            wrap_or_clamp(self.domain.cols, p[1] + v[1]),
        ]
    }

    /// The source positions of `φ^h`: where each cell's value comes from
    /// after `h` applications (h = 0: the cells themselves).
    pub fn positions(&self, h: usize) -> Vec<[f32; 2]> {
        let d = self.domain;
        (0..d.len())
            .map(|i| {
                let (r, c) = d.coords(i);
                let mut p = [r as f32, c as f32];
                for _ in 0..h {
                    p = self.step(p);
                }
                p
            })
            .collect()
    }

    /// An image sampled at source positions (bilinear): the prediction
    /// `y'[i] = y(positions[i])`.
    pub fn sample(domain: Domain, y: &[f32], positions: &[[f32; 2]]) -> Vec<f32> {
        assert_eq!(
            y.len(),
            domain.len(),
            "image size must equal the domain size"
        );
        positions
            .iter()
            .map(|&p| bilinear(domain, p, |i| y[i], |a, b, t| a + t * (b - a)))
            .collect()
    }
}

/// Bilinear sampling at fixed positions, precomputed: four source cells
/// and weights per output cell, so sampling many images at the same
/// positions (a held-out evaluation) is a gather. Gives exactly
/// [`Flow::sample`]'s values up to float rounding.
#[derive(Clone, Debug)]
pub struct Sampler {
    idx: Vec<[u32; 4]>,
    w: Vec<[f32; 4]>,
}

impl Sampler {
    /// A sampler of `domain` images at `positions`.
    pub fn new(domain: Domain, positions: &[[f32; 2]]) -> Sampler {
        let mut idx = Vec::with_capacity(positions.len());
        let mut w = Vec::with_capacity(positions.len());
        for &p in positions {
            let r = wrap_or_clamp(domain.rows, p[0]);
            let c = wrap_or_clamp(domain.cols, p[1]);
            let (r0, r1, tr) = lerp_cells(domain.rows, r);
            let (c0, c1, tc) = lerp_cells(domain.cols, c);
            idx.push([
                domain.cell(r0, c0) as u32,
                domain.cell(r0, c1) as u32,
                domain.cell(r1, c0) as u32,
                domain.cell(r1, c1) as u32,
            ]);
            w.push([
                (1.0 - tr) * (1.0 - tc),
                (1.0 - tr) * tc,
                tr * (1.0 - tc),
                tr * tc,
            ]);
        }
        Sampler { idx, w }
    }

    /// Sample `y`.
    pub fn apply(&self, y: &[f32]) -> Vec<f32> {
        self.idx
            .iter()
            .zip(&self.w)
            .map(|(i, w)| {
                w[0] * y[i[0] as usize]
                    + w[1] * y[i[1] as usize]
                    + w[2] * y[i[2] as usize]
                    + w[3] * y[i[3] as usize]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_flows_apply_like_their_maps() {
        let d = Domain::new_2d(9, true, 11, false);
        let m = Diffeo::translation(d, 2, 0).then(&Diffeo::translation(d, 0, 1));
        let f = Flow::from_diffeo(&m);
        let y = crate::synthetic::random_image(d, 4);
        // inside the bounded axis the flow reproduces the map exactly
        let p3 = f.positions(3);
        let pred = Flow::sample(d, &y, &p3);
        let m3 = m.power(3).apply(&y);
        for i in 0..d.len() {
            let (_, c) = d.coords(i);
            if c >= 3 {
                assert_eq!(pred[i], m3[i], "cell {i}");
            }
        }
    }

    #[test]
    fn sub_cell_steps_add_up_where_rounded_ones_do_not() {
        // a rotation of 0.4 rows per step on a ring: after 5 steps, 2 rows
        let d = Domain::new_2d(20, true, 1, false);
        let f = Flow::new(d, vec![[-0.4, 0.0]; d.len()]);
        let p = f.positions(5);
        for (i, q) in p.iter().enumerate() {
            let want = (i as f32 - 2.0).rem_euclid(20.0);
            assert!((q[0] - want).abs() < 1e-4, "cell {i}: {q:?}");
        }
        let y: Vec<f32> = (0..20).map(|i| (i as f32 * 0.3).sin()).collect();
        let pred = Flow::sample(d, &y, &p);
        for i in 0..20 {
            assert!((pred[i] - y[(i + 18) % 20]).abs() < 1e-4);
        }
    }

    #[test]
    fn the_sampler_matches_direct_sampling() {
        let d = Domain::new_2d(7, true, 9, false);
        let f = Flow::new(
            d,
            (0..d.len())
                .map(|i| [(i % 5) as f32 * 0.37 - 0.8, 0.61])
                .collect(),
        );
        let p = f.positions(3);
        let y = crate::synthetic::random_image(d, 8);
        let a = Flow::sample(d, &y, &p);
        let b = Sampler::new(d, &p).apply(&y);
        for (x, z) in a.iter().zip(&b) {
            assert!((x - z).abs() < 1e-5);
        }
    }

    /// A tip exactly on a side (the chosen cost ties with a neighbour) is
    /// the half-way point towards it; the doc-test's cases, which `--lib`
    /// runs skip.
    #[test]
    fn refine_at_the_ends_and_without_a_side() {
        assert_eq!(refine(Some(1.0), 1.0, Some(2.0)), -0.5);
        assert_eq!(refine(Some(2.0), 1.0, Some(1.0)), 0.5);
        assert!((refine(Some(1.25), 0.25, Some(0.75)) - 0.25).abs() < 1e-6);
        assert_eq!(refine(None, 0.0, Some(1.0)), 0.0);
        assert_eq!(refine(Some(1.0), 0.0, None), 0.0);
        assert_eq!(
            refine(Some(f64::INFINITY), 0.0, Some(1.0)),
            0.0,
            "not finite"
        );
    }

    /// `refined` reads each axis's correction from the two neighbours along
    /// that axis: a landscape with its tip at (+0.25, −0.375) from the
    /// learned displacement (1, −1).
    #[test]
    fn refined_corrects_each_axis_from_its_own_neighbours() {
        let d = Domain::new_2d(6, false, 7, false);
        let map = Diffeo::translation(d, -1, 1); // pull from (r + 1, c − 1)
        let f = refined(&map, |i, dr, dc| {
            let (r, c) = d.coords(i);
            if !(1..=4).contains(&r) || !(1..=5).contains(&c) {
                return None; // only inner cells have a landscape
            }
            Some(2.0 * (dr as f64 - 1.25).abs() + 3.0 * (dc as f64 + 1.375).abs())
        });
        let inner = d.cell(2, 3);
        let [a, b] = f.displacements()[inner];
        assert!(
            (a - 1.25).abs() < 1e-6 && (b + 1.375).abs() < 1e-6,
            "{a} {b}"
        );
        // no cost at the chosen displacement: the integer displacement
        assert_eq!(f.displacements()[d.cell(0, 3)], [1.0, -1.0]);
    }

    /// A step past a bounded axis stops at its last cell (n − 1), and below
    /// 0 at 0; a wrapping axis wraps.
    #[test]
    fn steps_clamp_on_bounded_axes_and_wrap_on_circles() {
        let d = Domain::new_2d(3, true, 4, false);
        let f = Flow::new(d, vec![[2.5, 10.0]; 12]);
        assert_eq!(f.step([0.0, 0.0]), [2.5, 3.0]);
        assert_eq!(f.step([1.0, 2.0]), [0.5, 3.0]);
        let f = Flow::new(d, vec![[-1.0, -10.0]; 12]);
        assert_eq!(f.step([0.0, 2.0]), [2.0, 0.0]);
    }

    #[test]
    fn refine_finds_the_tip_of_a_v() {
        for s in [-0.5f64, -0.3, 0.0, 0.1, 0.45] {
            let c = |d: f64| (d - s).abs() * 3.0 + 0.2;
            let r = refine(Some(c(-1.0)), c(0.0), Some(c(1.0)));
            assert!((r as f64 - s).abs() < 1e-6, "{s}: {r}");
        }
        assert_eq!(refine(Some(0.0), 1.0, Some(2.0)), 0.0, "not a minimum");
        assert_eq!(refine(Some(1.0), 1.0, Some(1.0)), 0.0, "flat");
    }

    /// The learner's own cost landscape recovers a motion of 0.3 cells a
    /// step, which the integer map rounds to 0; over 5 steps the flow
    /// predicts the 1.5-cell motion, the map predicts none.
    #[test]
    fn learner_flows_recover_sub_cell_motion() {
        use crate::estimator::{DdsEstimator, SearchWindow};
        let n = 64;
        let d = Domain::new_1d(n, true);
        let signal = |x: f32, k: u64| {
            let p = k as f32 * 0.7;
            (std::f32::consts::TAU * x / n as f32 * 3.0 + p).sin()
                + 0.5 * (std::f32::consts::TAU * x / n as f32 * 5.0 + 2.0 * p).cos()
        };
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 3 }, 1).unwrap();
        for k in 0..40 {
            let y0: Vec<f32> = (0..n).map(|x| signal(x as f32, k)).collect();
            let y1: Vec<f32> = (0..n).map(|x| signal(x as f32 - 0.3, k)).collect();
            est.update(0, &y0, &y1);
        }
        let phi = est.estimate(0).unwrap();
        let f = est.flow(0, &phi).unwrap();
        let mean: f32 = f.displacements().iter().map(|v| v[1]).sum::<f32>() / n as f32;
        assert!((mean + 0.3).abs() < 0.05, "mean displacement {mean}");
        let y0: Vec<f32> = (0..n).map(|x| signal(x as f32, 99)).collect();
        let truth: Vec<f32> = (0..n).map(|x| signal(x as f32 - 1.5, 99)).collect();
        let flow_pred = Flow::sample(d, &y0, &f.positions(5));
        let int_pred = phi.power(5).apply(&y0);
        let err = |p: &[f32]| {
            p.iter()
                .zip(&truth)
                .map(|(a, b)| (a - b).abs())
                .sum::<f32>()
        };
        assert!(
            err(&flow_pred) < 0.2 * err(&int_pred),
            "{} vs {}",
            err(&flow_pred),
            err(&int_pred)
        );
    }
}
