//! The command space of a continuous-command model: one axis per command
//! component, each cut into bins by increasing edges, and the exact
//! (fixed-point) sums of the commands that fell into each bin.

use std::fmt;

/// At most this many bins in a space (the product over the axes): each bin
/// holds a discrete learner's statistics, `cells × window` sums.
pub const MAX_BINS: usize = 1024;

/// Command values and edges lie in `[−MAX_ABS, MAX_ABS]` (so that the
/// fixed-point sums of 2^29 tuples per bin cannot overflow an `i64`).
pub const MAX_ABS: f64 = 16384.0;

/// The step of the fixed-point command sums: 2^−20 (about 10^−6).
pub const QUANTUM: f64 = 1.0 / (1u64 << 20) as f64;

/// Why a space, an axis or a command was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// An axis needs at least two edges.
    #[error("axis {axis}: {found} edge(s); give at least 2 (one bin)")]
    FewEdges {
        /// Which axis.
        axis: usize,
        /// How many edges.
        found: usize,
    },
    /// Edges that are not finite, not strictly increasing or too large.
    #[error(
        "axis {axis}: edge {index} = {value}; edges must be finite, strictly increasing and within ±{MAX_ABS}"
    )]
    Edge {
        /// Which axis.
        axis: usize,
        /// Which edge.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// No axes, or more bins than [`MAX_BINS`].
    #[error("{axes} axes with {bins} bins in all; give 1 axis or more and at most {MAX_BINS} bins")]
    Size {
        /// Axes given.
        axes: usize,
        /// The product of their bin counts (saturated).
        bins: usize,
    },
    /// A command with the wrong number of values.
    #[error("a command of {found} value(s) for a {expected}-dimensional command space")]
    Dimension {
        /// Values given.
        found: usize,
        /// The space's dimension.
        expected: usize,
    },
    /// A command value that is NaN or infinite.
    #[error("command value {index} is {value}; commands must be finite")]
    NotFinite {
        /// Which component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A command value outside the space's range.
    #[error("command value {index} = {value} lies outside [{lo}, {hi}], the range of the data")]
    Outside {
        /// Which component.
        index: usize,
        /// Its value.
        value: f64,
        /// The lowest edge.
        lo: f64,
        /// The highest edge.
        hi: f64,
    },
}

/// One axis of a command space: bins `[e_k, e_{k+1})`, the last one closed.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisBins {
    edges: Vec<f64>,
}

impl AxisBins {
    /// An axis from its edges (axis number 0 in errors).
    ///
    /// ```
    /// use dds::continuous::AxisBins;
    /// let a = AxisBins::new(vec![-1.0, 0.0, 1.0]).unwrap();
    /// assert_eq!(a.len(), 2);
    /// assert_eq!(a.bin(-1.0), Some(0));
    /// assert_eq!(a.bin(0.0), Some(1));
    /// assert_eq!(a.bin(1.0), Some(1)); // the last bin is closed
    /// assert_eq!(a.bin(1.5), None);
    /// assert!(AxisBins::new(vec![0.0, 0.0]).is_err());
    /// ```
    pub fn new(edges: Vec<f64>) -> Result<Self, SpaceError> {
        Self::checked(0, edges)
    }

    fn checked(axis: usize, edges: Vec<f64>) -> Result<Self, SpaceError> {
        if edges.len() < 2 {
            return Err(SpaceError::FewEdges {
                axis,
                found: edges.len(),
            });
        }
        for (index, &value) in edges.iter().enumerate() {
            let increasing = index == 0 || value > edges[index - 1];
            if !(value.is_finite() && value.abs() <= MAX_ABS && increasing) {
                return Err(SpaceError::Edge { axis, index, value });
            }
        }
        Ok(AxisBins { edges })
    }

    /// `n` bins of equal width over `[lo, hi]`.
    pub fn uniform(lo: f64, hi: f64, n: usize) -> Result<Self, SpaceError> {
        let n = n.max(1);
        let edges = (0..=n)
            .map(|k| lo + (hi - lo) * k as f64 / n as f64)
            .collect();
        Self::new(edges)
    }

    /// Up to `n` bins holding about equal shares of `values` (the finite
    /// ones; edges at their quantiles, repeated edges merged), so that
    /// dense parts of the command distribution get narrow bins. A value
    /// that repeats a lot (a robot standing still) gets a bin of its own
    /// when it fills more than one share. All values equal: one bin of
    /// width `2·10^−6·max(1, |v|)` around it. `None` when no value is finite.
    ///
    /// ```
    /// use dds::continuous::AxisBins;
    /// let v: Vec<f64> = (0..100).map(|k| k as f64).collect();
    /// let a = AxisBins::quantiles(&v, 4).unwrap();
    /// assert_eq!(a.edges(), &[0.0, 25.0, 50.0, 75.0, 99.0]);
    /// ```
    pub fn quantiles(values: &[f64], n: usize) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let (lo, hi) = (v[0], v[v.len() - 1]);
        if lo == hi {
            let eps = 1e-6 * lo.abs().max(1.0);
            return Self::new(vec![lo - eps, hi + eps]).ok();
        }
        let n = n.max(1);
        let mut edges = vec![lo];
        for k in 1..n {
            let last = *edges.last().unwrap();
            let mut e = v[k * v.len() / n];
            if e <= last {
                // a repeated value fills this share: it gets its own bin
                e = v[v.partition_point(|&x| x <= last).min(v.len() - 1)];
            }
            if e > last && e < hi {
                edges.push(e);
            }
        }
        edges.push(hi);
        Self::new(edges).ok()
    }

    /// The edges.
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.edges.len() - 1
    }

    /// Always false: an axis has at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The lowest and the highest edge.
    pub fn range(&self) -> [f64; 2] {
        [self.edges[0], self.edges[self.edges.len() - 1]]
    }

    /// The bin of `x`, `None` outside the range (or NaN).
    pub fn bin(&self, x: f64) -> Option<usize> {
        let [lo, hi] = self.range();
        if !(lo..=hi).contains(&x) {
            return None;
        }
        let k = self.edges.partition_point(|&e| e <= x);
        Some(k.saturating_sub(1).min(self.len() - 1))
    }

    /// The width of the bin of `x` (`None` outside the range).
    pub fn width_at(&self, x: f64) -> Option<f64> {
        let k = self.bin(x)?;
        Some(self.edges[k + 1] - self.edges[k])
    }

    /// These edges with `extra` ones inside the range added (e.g. a sign
    /// deadband, so that the still command gets bins of its own).
    pub fn with_edges(&self, extra: &[f64]) -> Result<Self, SpaceError> {
        let [lo, hi] = self.range();
        let mut e = self.edges.clone();
        e.extend(extra.iter().copied().filter(|&x| x > lo && x < hi));
        e.sort_by(f64::total_cmp);
        e.dedup();
        Self::new(e)
    }

    /// The mean width of the bins.
    pub fn mean_width(&self) -> f64 {
        let [lo, hi] = self.range();
        (hi - lo) / self.len() as f64
    }
}

/// The command space: one [`AxisBins`] per command component; bins are
/// numbered row-major (the last axis fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct CommandSpace {
    axes: Vec<AxisBins>,
}

impl CommandSpace {
    /// A space from its axes: at least one, at most [`MAX_BINS`] bins.
    pub fn new(axes: Vec<AxisBins>) -> Result<Self, SpaceError> {
        let axes = axes
            .into_iter()
            .enumerate()
            .map(|(k, a)| AxisBins::checked(k, a.edges))
            .collect::<Result<Vec<_>, _>>()?;
        let bins = axes.iter().fold(1usize, |p, a| p.saturating_mul(a.len()));
        if axes.is_empty() || bins > MAX_BINS {
            return Err(SpaceError::Size {
                axes: axes.len(),
                bins,
            });
        }
        Ok(CommandSpace { axes })
    }

    /// The axes.
    pub fn axes(&self) -> &[AxisBins] {
        &self.axes
    }

    /// The number of command components.
    pub fn dim(&self) -> usize {
        self.axes.len()
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.axes.iter().map(AxisBins::len).product()
    }

    /// Always false: a space has at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Check a command: its dimension, finite values.
    pub fn check(&self, u: &[f64]) -> Result<(), SpaceError> {
        if u.len() != self.dim() {
            return Err(SpaceError::Dimension {
                found: u.len(),
                expected: self.dim(),
            });
        }
        match u.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(SpaceError::NotFinite {
                index,
                value: u[index],
            }),
            None => Ok(()),
        }
    }

    /// The bin of a command.
    ///
    /// ```
    /// use dds::continuous::{AxisBins, CommandSpace};
    /// let s = CommandSpace::new(vec![
    ///     AxisBins::uniform(-1.0, 1.0, 2).unwrap(),
    ///     AxisBins::uniform(0.0, 3.0, 3).unwrap(),
    /// ]).unwrap();
    /// assert_eq!(s.len(), 6);
    /// assert_eq!(s.bin(&[0.5, 2.5]).unwrap(), 5);
    /// assert!(s.bin(&[0.5, 3.5]).is_err());
    /// assert!(s.bin(&[0.5]).is_err());
    /// ```
    pub fn bin(&self, u: &[f64]) -> Result<usize, SpaceError> {
        self.check(u)?;
        let mut b = 0;
        for (index, (a, &value)) in self.axes.iter().zip(u).enumerate() {
            let [lo, hi] = a.range();
            let k = a.bin(value).ok_or(SpaceError::Outside {
                index,
                value,
                lo,
                hi,
            })?;
            b = b * a.len() + k;
        }
        Ok(b)
    }

    /// A bin's index along each axis.
    pub fn coords(&self, mut b: usize) -> Vec<usize> {
        let mut c = vec![0; self.dim()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            c[k] = b % a.len();
            b /= a.len();
        }
        c
    }

    /// The centre of a bin.
    pub fn centre(&self, b: usize) -> Vec<f64> {
        self.coords(b)
            .iter()
            .zip(&self.axes)
            .map(|(&k, a)| 0.5 * (a.edges[k] + a.edges[k + 1]))
            .collect()
    }
}

impl fmt::Display for CommandSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let axes: Vec<String> = self
            .axes
            .iter()
            .map(|a| {
                let [lo, hi] = a.range();
                format!("[{lo}, {hi}] in {} bins", a.len())
            })
            .collect();
        write!(f, "{}", axes.join(" × "))
    }
}

/// A command value in fixed point (steps of [`QUANTUM`]): sums of these
/// are exact, so states learned apart add to the bit whatever the order.
pub fn quantise(x: f64) -> i64 {
    (x / QUANTUM).round() as i64
}

/// A fixed-point sum back to a value.
pub fn dequantise(q: i64) -> f64 {
    q as f64 * QUANTUM
}
