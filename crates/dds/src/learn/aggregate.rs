//! Spatial cost aggregation before the argmin, as in stereo matching:
//! each candidate displacement's cost at a cell is replaced by the
//! weighted mean of the same displacement's cost over the neighbouring
//! cells (a box or a Gaussian window), so the choice at a cell pools the
//! evidence of the cells around it. Neighbouring cells of a
//! diffeomorphism move almost alike, so pooling trades a little
//! resolution of φ for many more samples per decision; it is what makes
//! the maps usable from minutes of data.
//!
//! It applies when a map is estimated, to the summed costs: learner
//! states keep the raw sums, so shards still merge exactly.
//!
//! Neighbours outside the domain (on a bounded axis) do not count. A
//! neighbour whose source under the displacement is outside the domain has
//! no cost of its own: the cell's own cost stands in for it, so every
//! displacement is judged on the same neighbours with the same weights (a
//! mean over fewer neighbours would favour the displacements that leave
//! out the neighbours with large costs). The filter is
//! separable (rows, then columns), each output summed in a fixed order
//! by one thread, so the result does not depend on the thread count.

use crate::domain::{Axis, Domain};
use rayon::prelude::*;

/// How costs are pooled over neighbouring cells before the argmin.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Aggregation {
    /// Each cell alone (the paper's plain argmin).
    #[default]
    None,
    /// Equal weights over `(2·rows + 1) × (2·cols + 1)` cells.
    Box {
        /// Radius in cells (rows, columns).
        radius: [usize; 2],
    },
    /// Gaussian weights, σ = radius / 2 along each axis, cut at the radius.
    Gaussian {
        /// Radius in cells (rows, columns).
        radius: [usize; 2],
    },
}

impl Aggregation {
    /// The largest radius allowed on an axis.
    pub const MAX_RADIUS: usize = 16;

    /// The name in configs and reports: `none`, `box`, `gaussian`.
    pub fn name(&self) -> &'static str {
        match self {
            Aggregation::None => "none",
            Aggregation::Box { .. } => "box",
            Aggregation::Gaussian { .. } => "gaussian",
        }
    }

    /// The 1-D weights along axis `k` (0 rows, 1 columns), from −radius to
    /// +radius; `None` for no aggregation.
    fn weights(&self, k: usize) -> Option<Vec<f64>> {
        match *self {
            Aggregation::None => None,
            Aggregation::Box { radius } => Some(vec![1.0; 2 * radius[k] + 1]),
            Aggregation::Gaussian { radius } => {
                let r = radius[k] as i64;
                let sigma = (radius[k] as f64 / 2.0).max(0.5);
                Some(
                    (-r..=r)
                        .map(|d| (-((d * d) as f64) / (2.0 * sigma * sigma)).exp())
                        .collect(),
                )
            }
        }
    }

    /// Whether it changes anything (a radius of 0 on both axes does not).
    pub fn is_active(&self) -> bool {
        match *self {
            Aggregation::None => false,
            Aggregation::Box { radius } | Aggregation::Gaussian { radius } => radius != [0, 0],
        }
    }
}

/// One 1-D pass of a weighted mean along `axis` (stride `stride` between
/// neighbours, `len` cells), on (weighted sum, weight) pairs.
fn pass(
    input: &[(f64, f64)],
    n_offsets: usize,
    domain: Domain,
    along_rows: bool,
    w: &[f64],
) -> Vec<(f64, f64)> {
    let r = (w.len() / 2) as i32;
    let axis: Axis = if along_rows { domain.rows } else { domain.cols };
    let mut out = vec![(0.0, 0.0); input.len()];
    out.par_chunks_mut(n_offsets)
        .enumerate()
        .for_each(|(i, cell)| {
            let (row, col) = domain.coords(i);
            for (k, &wk) in w.iter().enumerate() {
                let d = k as i32 - r;
                let x = if along_rows { row } else { col };
                let Some(y) = super::estimator::step_axis(axis, x, d) else {
                    continue;
                };
                let j = if along_rows {
                    y * domain.cols.len + col
                } else {
                    row * domain.cols.len + y
                };
                let src = &input[j * n_offsets..(j + 1) * n_offsets];
                for (o, v) in cell.iter_mut().enumerate() {
                    v.0 += wk * src[o].0;
                    v.1 += wk * src[o].1;
                }
            }
        });
    out
}

/// The aggregated cost of every cell `i` and storage offset `o`, at
/// `[i · n_offsets + o]` (`None` where the cell has no source under the
/// offset, or no neighbour with a cost); `cost(i, o)` is the summed cost,
/// `None` where the source is outside the domain. `None` for no
/// aggregation.
pub(crate) fn aggregated(
    agg: &Aggregation,
    domain: Domain,
    n_offsets: usize,
    cost: impl Fn(usize, usize) -> Option<f64> + Sync,
) -> Option<Vec<Option<f64>>> {
    if !agg.is_active() {
        return None;
    }
    let (wr, wc) = (agg.weights(0)?, agg.weights(1)?);
    let n = domain.len();
    let mut base = vec![(0.0, 0.0); n * n_offsets];
    base.par_chunks_mut(n_offsets)
        .enumerate()
        .for_each(|(i, cell)| {
            for (o, v) in cell.iter_mut().enumerate() {
                if let Some(c) = cost(i, o) {
                    *v = (c, 1.0);
                }
            }
        });
    let rows = pass(&base, n_offsets, domain, true, &wr);
    let both = pass(&rows, n_offsets, domain, false, &wc);
    // the weight of every in-domain neighbour, whatever the offset
    let ones = vec![(1.0, 1.0); n];
    let full = pass(&pass(&ones, 1, domain, true, &wr), 1, domain, false, &wc);
    Some(
        both.into_iter()
            .zip(base)
            .enumerate()
            .map(|(k, ((s, w), (own, has)))| {
                let total = full[k / n_offsets].1;
                (has > 0.0).then(|| (s + (total - w) * own) / total)
            })
            .collect(),
    )
}

/// The neighbours of every cell along `axis` with the weights `w`: per
/// cell, (weight, neighbour) in weight order, the neighbours off a bounded
/// axis left out.
fn neighbours(axis: Axis, w: &[f64]) -> Vec<Vec<(f64, usize)>> {
    let r = (w.len() / 2) as i32;
    (0..axis.len)
        .map(|x| {
            w.iter()
                .enumerate()
                .filter_map(|(k, &wk)| {
                    super::estimator::step_axis(axis, x, k as i32 - r).map(|y| (wk, y))
                })
                .collect()
        })
        .collect()
}

/// [`pass`] on one offset's plane (`n_offsets` = 1), one thread, with the
/// neighbours looked up once per row or column: each output is summed over
/// the same neighbours in the same order, so it is bitwise [`pass`]'s.
fn plane_pass(
    input: &[(f64, f64)],
    domain: Domain,
    along_rows: bool,
    w: &[f64],
) -> Vec<(f64, f64)> {
    let cols = domain.cols.len;
    let mut out = vec![(0.0, 0.0); input.len()];
    if along_rows {
        for (row, nb) in neighbours(domain.rows, w).iter().enumerate() {
            let dst = &mut out[row * cols..(row + 1) * cols];
            for &(wk, y) in nb {
                let src = &input[y * cols..(y + 1) * cols];
                for (v, s) in dst.iter_mut().zip(src) {
                    v.0 += wk * s.0;
                    v.1 += wk * s.1;
                }
            }
        }
    } else {
        let nbs = neighbours(domain.cols, w);
        for (dst, src) in out.chunks_exact_mut(cols).zip(input.chunks_exact(cols)) {
            for (v, nb) in dst.iter_mut().zip(&nbs) {
                for &(wk, y) in nb {
                    v.0 += wk * src[y].0;
                    v.1 += wk * src[y].1;
                }
            }
        }
    }
    out
}

/// As [`aggregated`], computed one offset's plane at a time (in cache,
/// without the per-entry options), with the same arithmetic in the same
/// order for every entry, so the result is bitwise the same: at
/// `[o · cells + i]`, the aggregated cost as f32, or `f32::INFINITY` where
/// [`aggregated`] has `None`. `cost(o, r, c)` is the summed cost of offset
/// `o` at cell (r, c), `None` where its source is outside the domain.
pub(crate) fn aggregated_planes(
    agg: &Aggregation,
    domain: Domain,
    n_offsets: usize,
    cost: impl Fn(usize, usize, usize) -> Option<f64> + Sync,
) -> Option<Vec<f32>> {
    if !agg.is_active() {
        return None;
    }
    let (wr, wc) = (agg.weights(0)?, agg.weights(1)?);
    let n = domain.len();
    let ones = vec![(1.0, 1.0); n];
    let full = plane_pass(&plane_pass(&ones, domain, true, &wr), domain, false, &wc);
    let mut out = vec![f32::INFINITY; n * n_offsets];
    out.par_chunks_mut(n).enumerate().for_each(|(o, plane)| {
        let mut base = vec![(0.0, 0.0); n];
        for (i, v) in base.iter_mut().enumerate() {
            let (r, c) = domain.coords(i);
            if let Some(x) = cost(o, r, c) {
                *v = (x, 1.0);
            }
        }
        let both = plane_pass(&plane_pass(&base, domain, true, &wr), domain, false, &wc);
        for (i, v) in plane.iter_mut().enumerate() {
            let ((s, w), (own, has)) = (both[i], base[i]);
            if has > 0.0 {
                let total = full[i].1;
                *v = ((s + (total - w) * own) / total) as f32;
            }
        }
    });
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize) -> Domain {
        Domain::new_2d(1, false, n, false)
    }

    #[test]
    fn a_box_averages_the_neighbours_in_the_domain() {
        // 1 × 4 cells, one offset; cell 3 has no cost
        let d = line(4);
        let c = [1.0, 2.0, 6.0, 0.0];
        let a = Aggregation::Box { radius: [0, 1] };
        let out = aggregated(&a, d, 1, |i, _| (i < 3).then(|| c[i])).unwrap();
        assert_eq!(out[0], Some(1.5), "off the domain does not count");
        assert_eq!(out[1], Some(3.0));
        // the neighbour without a cost counts with the cell's own: (2 + 6 + 6) / 3
        assert_eq!(out[2], Some(14.0 / 3.0));
        assert_eq!(out[3], None, "a cell without the cost keeps none");
    }

    #[test]
    fn planes_equal_the_per_cell_aggregation_bitwise() {
        // wrapping rows, bounded columns (the population code's domain);
        // offsets whose source leaves the columns have no cost
        let d = Domain::new_2d(9, true, 7, false);
        let no = 5;
        let cost = |o: usize, r: usize, c: usize| {
            let src = c as i64 + o as i64 - 2;
            (0..7).contains(&src).then(|| {
                // magnitudes apart, so that another summation order rounds otherwise
                let x = ((r * 31 + c * 17 + o * 7) % 23) as f64;
                x * 0.37 * 10f64.powi(3 * ((r + 2 * c) % 5) as i32) + (r as f64).sqrt()
            })
        };
        for a in [
            Aggregation::Box { radius: [3, 2] },
            Aggregation::Gaussian { radius: [2, 3] },
            Aggregation::Box { radius: [0, 1] },
        ] {
            let cells = aggregated(&a, d, no, |i, o| {
                let (r, c) = d.coords(i);
                cost(o, r, c)
            })
            .unwrap();
            let planes = aggregated_planes(&a, d, no, cost).unwrap();
            for i in 0..d.len() {
                for o in 0..no {
                    let want = cells[i * no + o].map_or(f32::INFINITY, |v| v as f32);
                    let got = planes[o * d.len() + i];
                    assert_eq!(got.to_bits(), want.to_bits(), "{a:?} cell {i} offset {o}");
                }
            }
        }
    }

    #[test]
    fn none_and_zero_radius_change_nothing() {
        let d = line(3);
        assert!(aggregated(&Aggregation::None, d, 1, |_, _| Some(1.0)).is_none());
        let zero = Aggregation::Gaussian { radius: [0, 0] };
        assert!(aggregated(&zero, d, 1, |_, _| Some(1.0)).is_none());
    }

    #[test]
    fn a_gaussian_weighs_the_centre_most_and_wraps_on_a_wrapping_axis() {
        let d = Domain::new_2d(5, true, 1, false);
        let a = Aggregation::Gaussian { radius: [2, 0] };
        let out = aggregated(&a, d, 1, |i, _| Some(if i == 0 { 10.0 } else { 0.0 })).unwrap();
        let v: Vec<f64> = out.iter().map(|x| x.unwrap()).collect();
        assert!(v[0] > v[1] && v[1] > v[2], "{v:?}");
        assert!((v[1] - v[4]).abs() < 1e-12, "wraps: {v:?}");
        assert!(
            (v.iter().sum::<f64>() - 10.0).abs() < 1e-9,
            "weights sum to 1: {v:?}"
        );
    }
}
