//! The population code (paper Section V, Fig. 4c): a 1D vector of readings
//! becomes a 2D image. The readings are split into `rows` consecutive
//! groups (reading `i` goes to row `i · rows / readings`), one row each;
//! each of the `cells` columns has a centre `c_j` spread uniformly over the
//! readings' range `[lo, hi]`; a cell's activation is
//! `exp(-(y − c_j)² / 2σ²)`, with σ = 1% of the range by default. A row is
//! the mean of its readings' activations. The kernel is cut at 3σ.
//!
//! A reading that is not finite (an invalid or no-return reading of a real
//! log, see [`crate::reallog`]) or lies outside `[lo, hi]` activates
//! nothing: it never looks like an obstacle at the edge of the range.

use crate::domain::Domain;
use serde::Serialize;

/// Where the Gaussian kernel is cut, in σ.
pub const TRUNCATE: f32 = 3.0;

/// Population-code parameters (checked at the edge: `cells ≥ 1`,
/// `1 ≤ rows ≤ readings`, `hi > lo`, `sigma > 0`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PopCode {
    /// Number of readings in an observation.
    pub readings: usize,
    /// Rows of the image (groups of consecutive readings).
    pub rows: usize,
    /// Cells per row (resolution over the range).
    pub cells: usize,
    /// Lower end of the range.
    pub lo: f32,
    /// Upper end of the range.
    pub hi: f32,
    /// Kernel width σ, same units as the readings.
    pub sigma: f32,
    /// Whether the readings' index wraps (360° scan): then rows wrap.
    pub wraps: bool,
}

impl PopCode {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The 2D domain of the code: rows (wrapping like the readings) ×
    /// cells (bounded).
    pub fn domain(&self) -> Domain {
        Domain::new_2d(self.rows(), self.wraps, self.cells, false)
    }

    /// The row of reading `i`.
    pub fn row_of(&self, i: usize) -> usize {
        i * self.rows / self.readings
    }

    /// The readings of row `r`, as a range of indices.
    pub fn readings_of(&self, r: usize) -> std::ops::Range<usize> {
        let start = (r * self.readings).div_ceil(self.rows);
        let end = ((r + 1) * self.readings).div_ceil(self.rows);
        start..end
    }

    /// Centre of cell `j`.
    pub fn center(&self, j: usize) -> f32 {
        self.lo + (j as f32 + 0.5) * (self.hi - self.lo) / self.cells as f32
    }

    /// Encode readings into an image (`rows × cells`, row-major) in `out`.
    ///
    /// ```
    /// use diffeolab::popcode::PopCode;
    /// let pc = PopCode { readings: 2, rows: 2, cells: 10, lo: 0.0, hi: 10.0, sigma: 0.1, wraps: false };
    /// let mut img = vec![];
    /// pc.encode(&[2.5, 7.5], &mut img);
    /// let peak = |r: usize| (0..10).max_by(|&a, &b| img[r * 10 + a].total_cmp(&img[r * 10 + b])).unwrap();
    /// assert_eq!((peak(0), peak(1)), (2, 7));
    /// ```
    pub fn encode(&self, y: &[f32], out: &mut Vec<f32>) {
        assert_eq!(y.len(), self.readings, "reading count must match the code");
        out.clear();
        out.resize(self.rows() * self.cells, 0.0);
        let width = (self.hi - self.lo) / self.cells as f32;
        // The kernel is cut at TRUNCATE σ: beyond it a cell reads exactly 0,
        // so cells far from every reading carry no information (all costs
        // tie, and the learner leaves them in place) instead of 1e-10 tails
        // whose noise the argmin would fit.
        let reach = (TRUNCATE * self.sigma / width).ceil() as i64 + 1;
        let k = -0.5 / (self.sigma * self.sigma);
        for (idx, &v) in y.iter().enumerate() {
            if !(v.is_finite() && v >= self.lo && v <= self.hi) {
                continue;
            }
            let row = self.row_of(idx);
            let w = 1.0 / self.readings_of(row).len() as f32;
            let base = row * self.cells;
            let centre = ((v - self.lo) / width - 0.5).round() as i64;
            let lo = (centre - reach).max(0);
            let hi = (centre + reach).min(self.cells as i64 - 1);
            for j in lo..=hi {
                let d = v - self.center(j as usize);
                if d.abs() > TRUNCATE * self.sigma {
                    continue;
                }
                out[base + j as usize] += w * (k * d * d).exp();
            }
        }
    }

    /// Decode an image back to one reading per row: the centre of the most
    /// active cell, or `None` for a row with no activation.
    pub fn decode(&self, img: &[f32]) -> Vec<Option<f32>> {
        (0..self.rows())
            .map(|r| {
                let row = &img[r * self.cells..(r + 1) * self.cells];
                let (j, &m) = row
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))?;
                (m > 0.0).then(|| self.center(j))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_at_the_right_cell() {
        let pc = PopCode {
            readings: 8,
            rows: 8,
            cells: 64,
            lo: 0.0,
            hi: 8.0,
            sigma: 0.08,
            wraps: true,
        };
        let y: Vec<f32> = (0..8).map(|i| 0.3 + i as f32 * 0.95).collect();
        let mut img = vec![];
        pc.encode(&y, &mut img);
        for (r, &v) in y.iter().enumerate() {
            let row = &img[r * 64..(r + 1) * 64];
            let j = (0..64).max_by(|&a, &b| row[a].total_cmp(&row[b])).unwrap();
            assert_eq!(j, (v / 0.125) as usize, "reading {v}");
            assert!((row[j] - (-(v - pc.center(j)).powi(2) / (2.0 * 0.0064)).exp()).abs() < 1e-6);
        }
        let back = pc.decode(&img);
        for (r, &v) in y.iter().enumerate() {
            assert!((back[r].unwrap() - v).abs() <= 0.0625 + 1e-6);
        }
    }

    #[test]
    fn invalid_readings_activate_nothing_and_rows_need_not_divide() {
        let pc = PopCode {
            readings: 5,
            rows: 2,
            cells: 10,
            lo: 0.0,
            hi: 10.0,
            sigma: 0.1,
            wraps: false,
        };
        assert_eq!(
            (0..5).map(|i| pc.row_of(i)).collect::<Vec<_>>(),
            vec![0, 0, 0, 1, 1]
        );
        assert_eq!(pc.readings_of(0), 0..3);
        assert_eq!(pc.readings_of(1), 3..5);
        let mut img = vec![];
        pc.encode(&[f32::NAN, 12.0, 0.5, 9.5, f32::INFINITY], &mut img);
        assert!(
            (img[0] - 1.0 / 3.0).abs() < 1e-6,
            "one valid reading of three"
        );
        assert!((img[10 + 9] - 0.5).abs() < 1e-6);
        assert_eq!(img.iter().filter(|&&v| v > 1e-3).count(), 2);
    }

    #[test]
    fn grouped_rows_average_activations() {
        let pc = PopCode {
            readings: 4,
            rows: 2,
            cells: 10,
            lo: 0.0,
            hi: 10.0,
            sigma: 0.1,
            wraps: false,
        };
        let mut img = vec![];
        pc.encode(&[0.5, 0.5, 3.5, 8.5], &mut img);
        assert_eq!(pc.rows(), 2);
        assert!((img[0] - 1.0).abs() < 1e-6);
        assert!((img[10 + 3] - 0.5).abs() < 1e-6);
        assert!((img[10 + 8] - 0.5).abs() < 1e-6);
    }
}
