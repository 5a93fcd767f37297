//! The population code (paper Section V, Fig. 4c): a 1D vector of readings
//! becomes a 2D image. The readings are split into `rows` consecutive
//! groups (reading `i` goes to row `i · rows / readings`), one row each;
//! each of the `cells` columns has a centre `c_j` spread uniformly over the
//! readings' range `[lo, hi]`; a cell's activation is
//! `exp(-(y − c_j)² / 2σ²)`, with σ = 1% of the range by default. A row is
//! the mean of its readings' activations. The kernel is cut at 3σ.
//!
//! **Adaptive centres.** With [`Centres::Quantiles`] the cells are spread
//! uniformly over the empirical distribution of the readings instead of
//! their units: a reading `v` is first mapped to `F(v) ∈ [0, 1]`, `F` the
//! piecewise-linear CDF through quantile knots calibrated on data
//! ([`PopCode::calibrated`]), and `lo = 0`, `hi = 1`, σ are in those units.
//! A monotone change of units `g` then changes nothing: the knots of `g(ρ)`
//! are `g` of the knots of `ρ`, so `F_g(g(ρ)) = F(ρ)` (or `1 − F(ρ)`, a
//! mirrored code, for a decreasing `g`), up to interpolation inside one
//! knot interval. A value carried by many readings (a clamp at the maximum
//! range, an occluded beam) maps to the middle of its quantile levels.
//!
//! A reading that is not finite (an invalid or no-return reading of a real
//! log) or lies outside `[lo, hi]` activates
//! nothing: it never looks like an obstacle at the edge of the range.

use crate::domain::Domain;

/// Where the Gaussian kernel is cut, in σ.
pub const TRUNCATE: f32 = 3.0;

/// Population-code parameters (checked at the edge: `cells ≥ 1`,
/// `1 ≤ rows ≤ readings`, `hi > lo`, `sigma > 0`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// Where the cells' centres lie.
    pub centres: Centres,
}

/// Where a population code's cells lie.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Centres {
    /// Uniformly over `[lo, hi]` in the readings' units (the paper).
    Uniform,
    /// Uniformly over the readings' empirical CDF, given by its knots: the
    /// sorted values at the quantile levels `k / K`, `k = 0..=K`.
    Quantiles(Vec<f32>),
}

/// Quantile levels of a calibrated code.
pub const QUANTILE_LEVELS: usize = 4096;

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

    /// Centre of cell `j`, in code units (the readings' units for uniform
    /// centres, CDF levels for quantiles).
    pub fn center(&self, j: usize) -> f32 {
        self.lo + (j as f32 + 0.5) * (self.hi - self.lo) / self.cells as f32
    }

    /// A reading in code units: itself, or its CDF level for quantile
    /// centres (clamped to [0, 1]).
    pub fn coordinate(&self, v: f32) -> f32 {
        let Centres::Quantiles(q) = &self.centres else {
            return v;
        };
        if !v.is_finite() {
            return v;
        }
        let k = (q.len() - 1) as f32;
        let below = q.partition_point(|&x| x < v);
        let upto = q.partition_point(|&x| x <= v);
        if upto > below {
            // v is a knot (maybe of an atom): the middle of its levels
            return (below + upto - 1) as f32 / 2.0 / k;
        }
        if below == 0 {
            return 0.0;
        }
        if below == q.len() {
            return 1.0;
        }
        let (a, b) = (q[below - 1], q[below]);
        ((below - 1) as f32 + (v - a) / (b - a)) / k
    }

    /// A code coordinate back to the readings' units.
    pub fn reading(&self, t: f32) -> f32 {
        let Centres::Quantiles(q) = &self.centres else {
            return t;
        };
        let x = t.clamp(0.0, 1.0) * (q.len() - 1) as f32;
        let i = (x.floor() as usize).min(q.len() - 2);
        let f = x - i as f32;
        q[i] + f * (q[i + 1] - q[i])
    }

    /// This code with quantile centres calibrated on `samples` (non-finite
    /// values ignored): `lo = 0`, `hi = 1`, σ the same fraction of the
    /// range as before. `None` with fewer than two finite samples.
    pub fn calibrated(&self, samples: impl IntoIterator<Item = f32>) -> Option<PopCode> {
        let mut s: Vec<f32> = samples.into_iter().filter(|v| v.is_finite()).collect();
        if s.len() < 2 {
            return None;
        }
        s.sort_unstable_by(f32::total_cmp);
        let n = s.len() - 1;
        let k = QUANTILE_LEVELS;
        let knots = (0..=k)
            .map(|i| s[((i as u64 * n as u64 + k as u64 / 2) / k as u64) as usize])
            .collect();
        let fraction = self.sigma / (self.hi - self.lo);
        Some(PopCode {
            lo: 0.0,
            hi: 1.0,
            sigma: fraction,
            centres: Centres::Quantiles(knots),
            ..self.clone()
        })
    }

    /// Encode readings into an image (`rows × cells`, row-major) in `out`.
    ///
    /// ```
    /// use dds::popcode::{Centres, PopCode};
    /// let pc = PopCode { readings: 2, rows: 2, cells: 10, lo: 0.0, hi: 10.0, sigma: 0.1, wraps: false, centres: Centres::Uniform };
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
            let v = self.coordinate(v);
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
    /// active cell (in the readings' units), or `None` for a row with no
    /// activation.
    pub fn decode(&self, img: &[f32]) -> Vec<Option<f32>> {
        (0..self.rows())
            .map(|r| {
                let row = &img[r * self.cells..(r + 1) * self.cells];
                let (j, &m) = row
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))?;
                (m > 0.0).then(|| self.reading(self.center(j)))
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
            centres: Centres::Uniform,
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
            centres: Centres::Uniform,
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
            centres: Centres::Uniform,
        };
        let mut img = vec![];
        pc.encode(&[0.5, 0.5, 3.5, 8.5], &mut img);
        assert_eq!(pc.rows(), 2);
        assert!((img[0] - 1.0).abs() < 1e-6);
        assert!((img[10 + 3] - 0.5).abs() < 1e-6);
        assert!((img[10 + 8] - 0.5).abs() < 1e-6);
    }

    fn uniform(cells: usize, hi: f32, sigma: f32) -> PopCode {
        PopCode {
            readings: 1,
            rows: 1,
            cells,
            lo: 0.0,
            hi,
            sigma,
            wraps: false,
            centres: Centres::Uniform,
        }
    }

    fn code(pc: &PopCode, v: f32) -> Vec<f32> {
        let mut img = vec![];
        pc.encode(&[v], &mut img);
        img
    }

    /// A wide kernel (σ = one cell) activates the cells on both sides of
    /// the reading, each `exp(−d²/2σ²)`, up to 3σ and no further.
    #[test]
    fn a_wide_kernel_activates_both_sides_up_to_three_sigma() {
        // a range that does not start at 0: cell j's centre is 2.5 + j
        let pc = PopCode {
            lo: 2.0,
            hi: 12.0,
            ..uniform(10, 10.0, 1.0)
        };
        let img = code(&pc, 7.0);
        for (j, &v) in img.iter().enumerate() {
            let d = 7.0 - pc.center(j);
            let want = if d.abs() <= 3.0 {
                (-d * d / 2.0).exp()
            } else {
                0.0
            };
            assert!((v - want).abs() < 1e-6, "cell {j}: {v} vs {want}");
        }
        assert!(img[2] > 0.0 && img[7] > 0.0 && img[1] == 0.0 && img[8] == 0.0);
    }

    /// A calibrated code keeps σ as the same fraction of the range (0.1 of
    /// −2..8 is 0.01 of 0..1), and a reading between two knots maps
    /// linearly between their levels.
    #[test]
    fn calibration_keeps_sigma_as_a_fraction_and_interpolates_between_knots() {
        let pc = PopCode {
            lo: -2.0,
            hi: 8.0,
            ..uniform(10, 10.0, 0.1)
        };
        // 0, 2, 4, …, 8192 (one sample per level): knot k is 2k
        let q = pc
            .calibrated((0..=QUANTILE_LEVELS).map(|k| 2.0 * k as f32))
            .unwrap();
        assert!((q.sigma - 0.01).abs() < 1e-9, "{}", q.sigma);
        assert_eq!((q.lo, q.hi), (0.0, 1.0));
        let k = QUANTILE_LEVELS as f32;
        assert_eq!(q.coordinate(10.0), 5.0 / k);
        assert!((q.coordinate(10.5) - 5.25 / k).abs() < 1e-7);
        assert!((q.coordinate(201.5) - 100.75 / k).abs() < 1e-7);
    }

    /// A reading exactly at the maximum (or minimum) of the range is in
    /// range and activates the last (first) cell, half a cell from its
    /// centre; the next float beyond activates nothing.
    #[test]
    fn readings_exactly_at_the_ends_of_the_range() {
        let pc = uniform(8, 8.0, 0.25);
        let e2 = (-2.0f32).exp(); // d = 0.5 = 2σ
        let mut want = vec![0.0; 8];
        want[7] = e2;
        assert_eq!(code(&pc, 8.0), want);
        want.reverse();
        assert_eq!(code(&pc, 0.0), want);
        let above = f32::from_bits(8.0f32.to_bits() + 1);
        assert_eq!(code(&pc, above), vec![0.0; 8]);
        assert_eq!(code(&pc, -f32::MIN_POSITIVE), vec![0.0; 8]);
        assert_eq!(pc.decode(&code(&pc, 8.0)), vec![Some(7.5)]);
        assert_eq!(pc.decode(&code(&pc, 0.0)), vec![Some(0.5)]);
        assert_eq!(pc.decode(&code(&pc, above)), vec![None]);
        // with 3σ below half a cell, the ends fall in the cut: nothing
        assert_eq!(code(&uniform(8, 8.0, 0.1), 8.0), vec![0.0; 8]);
    }

    /// The kernel is cut at exactly 3σ: a centre at 3σ still reads
    /// `exp(-4.5)`, one further reads exactly 0 — also at the edges, where
    /// the window is clipped to the cells that exist.
    #[test]
    fn kernel_is_cut_at_three_sigma_also_at_the_edges() {
        let pc = uniform(8, 8.0, 0.5); // centres 0.5, 1.5, …; 3σ = 1.5
        let (e05, e45) = ((-0.5f32).exp(), (-4.5f32).exp());
        let e = |d: f32| (-d * d / 0.5).exp();
        // 2.0: centres 0.5 and 3.5 are exactly 3σ away, 4.5 is not
        assert_eq!(
            code(&pc, 2.0),
            vec![e45, e(0.5), e(0.5), e45, 0.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(code(&pc, 0.0), vec![e05, e45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(code(&pc, 8.0), vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, e45, e05]);
    }

    /// Quantile centres at their limits: readings below the calibrated
    /// minimum (above the maximum) are clamped to level 0 (1) and so
    /// activate the first (last) cell, as the minimum (maximum) does; a
    /// knot repeated at an end (few samples, many levels) maps to the middle
    /// of its levels; `reading` clamps its argument to [0, 1].
    #[test]
    fn quantile_coordinates_are_clamped_at_the_ends() {
        let base = PopCode {
            cells: 32,
            ..uniform(32, 1.0, 0.01)
        };
        // 4097 distinct samples: every knot is one sample
        let pc = base.calibrated((0..=4096).map(|i| i as f32)).unwrap();
        assert_eq!(pc.coordinate(0.0), 0.0);
        assert_eq!(pc.coordinate(4096.0), 1.0);
        assert_eq!(pc.coordinate(-5.0), 0.0);
        assert_eq!(pc.coordinate(1e9), 1.0);
        assert_eq!(pc.coordinate(2048.5), 2048.5 / 4096.0);
        assert!(pc.coordinate(f32::NAN).is_nan());
        assert_eq!(pc.reading(0.0), 0.0);
        assert_eq!(pc.reading(1.0), 4096.0);
        assert_eq!(pc.reading(-1.0), 0.0);
        assert_eq!(pc.reading(2.0), 4096.0);
        assert_eq!(code(&pc, 1e9), code(&pc, 4096.0));
        assert_eq!(code(&pc, -5.0), code(&pc, 0.0));
        assert!(code(&pc, 4096.0)[31] > 0.0);
        assert_eq!(code(&pc, f32::INFINITY), vec![0.0; 32]);
        // 100 samples over 4096 levels: the 21 lowest knots are all 1.0, so
        // the minimum sits in the middle of levels 0..=20, and the maximum
        // of 4076..=4096
        let pc = base.calibrated((1..=100).map(|i| i as f32)).unwrap();
        assert_eq!(pc.coordinate(1.0), 10.0 / 4096.0);
        assert_eq!(pc.coordinate(100.0), 4086.0 / 4096.0);
        assert_eq!(pc.coordinate(0.999), 0.0);
        assert_eq!(pc.coordinate(100.001), 1.0);
        assert!(base.calibrated([1.0, f32::NAN]).is_none());
    }

    #[test]
    fn quantile_code_is_invariant_to_monotone_maps() {
        let uniform = PopCode {
            readings: 6,
            rows: 6,
            cells: 32,
            lo: 0.0,
            hi: 8.0,
            sigma: 0.08,
            wraps: true,
            centres: Centres::Uniform,
        };
        // a skewed sample with an atom at the maximum range
        let samples: Vec<f32> = (0..5000)
            .map(|i| {
                let t = i as f32 / 5000.0;
                if i % 5 == 0 { 8.0 } else { 0.2 + 6.0 * t * t }
            })
            .collect();
        let pc = uniform.calibrated(samples.iter().copied()).unwrap();
        let y = [0.3f32, 1.0, 2.5, 4.0, 5.9, 8.0];
        let mut base = vec![];
        pc.encode(&y, &mut base);
        // the atom sits in the middle of its levels (the top 20 %)
        assert!(
            (pc.coordinate(8.0) - 0.9).abs() < 0.01,
            "{}",
            pc.coordinate(8.0)
        );
        for (g, flip) in [
            (Box::new(|v: f32| v.ln()) as Box<dyn Fn(f32) -> f32>, false),
            (Box::new(|v: f32| v * v), false),
            (Box::new(|v: f32| 1.0 / v), true),
        ] {
            let pg = uniform.calibrated(samples.iter().map(|&v| g(v))).unwrap();
            let yg: Vec<f32> = y.iter().map(|&v| g(v)).collect();
            let mut img = vec![];
            pg.encode(&yg, &mut img);
            for r in 0..6 {
                for j in 0..32 {
                    let jj = if flip { 31 - j } else { j };
                    let (a, b) = (base[r * 32 + j], img[r * 32 + jj]);
                    assert!((a - b).abs() < 0.02, "row {r} cell {j}: {a} vs {b}");
                }
            }
            // and decoding returns the reading in g's units, within half a cell
            let back = pg.decode(&img)[2].unwrap();
            let off = pg.coordinate(back) - pg.coordinate(g(2.5));
            assert!(off.abs() <= 0.5 / 32.0 + 1e-4, "{back} vs {}", g(2.5));
        }
    }
}
