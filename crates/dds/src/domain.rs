//! The discretised sensel domain S: a 1D or 2D grid of cells, each axis
//! either wrapping (the angular axis of a 360° scan) or bounded.
//!
//! Cells are indexed in row-major order: cell `i = r * cols + c`. A 1D
//! domain is a grid with one row. Geodesic distances are measured in cell
//! units, Euclidean per axis, taking the short way round on wrapping axes.

/// One axis of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Axis {
    /// Number of cells along the axis.
    pub len: usize,
    /// Whether the axis wraps around (a circle) or has borders.
    pub wraps: bool,
}

/// A rectangular grid of cells, the discretised domain of a diffeomorphism.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Domain {
    /// The first (slow) axis: rows. For the population code, one row per
    /// range reading (the angular axis).
    pub rows: Axis,
    /// The second (fast, contiguous) axis: columns.
    pub cols: Axis,
}

impl Domain {
    /// A 2D domain.
    ///
    /// ```
    /// use dds::domain::Domain;
    /// let d = Domain::new_2d(4, true, 3, false);
    /// assert_eq!(d.len(), 12);
    /// assert_eq!(d.cell(1, 2), 5);
    /// ```
    pub fn new_2d(rows: usize, rows_wrap: bool, cols: usize, cols_wrap: bool) -> Self {
        assert!(rows > 0 && cols > 0, "a domain needs at least one cell");
        Domain {
            rows: Axis {
                len: rows,
                wraps: rows_wrap,
            },
            cols: Axis {
                len: cols,
                wraps: cols_wrap,
            },
        }
    }

    /// A 1D domain of `len` cells (one row).
    pub fn new_1d(len: usize, wraps: bool) -> Self {
        Self::new_2d(1, false, len, wraps)
    }

    /// The domain in words: `"90×64 (rows wrap, columns bounded)"`.
    pub fn describe(&self) -> String {
        let w = |a: Axis| if a.wraps { "wrap" } else { "bounded" };
        format!(
            "{}×{} (rows {}, columns {})",
            self.rows.len,
            self.cols.len,
            w(self.rows),
            w(self.cols)
        )
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.rows.len * self.cols.len
    }

    /// Always false: a domain has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index of cell (r, c).
    #[inline]
    pub fn cell(&self, r: usize, c: usize) -> usize {
        r * self.cols.len + c
    }

    /// (row, column) of cell `i`.
    #[inline]
    pub fn coords(&self, i: usize) -> (usize, usize) {
        (i / self.cols.len, i % self.cols.len)
    }

    /// The cell reached from (r, c) by the displacement (dr, dc), or `None`
    /// when it falls off a bounded axis.
    #[inline]
    pub fn offset(&self, r: usize, c: usize, dr: i32, dc: i32) -> Option<usize> {
        let r2 = step(self.rows, r, dr)?;
        let c2 = step(self.cols, c, dc)?;
        Some(self.cell(r2, c2))
    }

    /// Signed displacement (dr, dc) from cell `a` to cell `b`, the short way
    /// round on wrapping axes.
    pub fn displacement(&self, a: usize, b: usize) -> (i32, i32) {
        let (ra, ca) = self.coords(a);
        let (rb, cb) = self.coords(b);
        (axis_delta(self.rows, ra, rb), axis_delta(self.cols, ca, cb))
    }

    /// Geodesic distance between cells `a` and `b`, in cell units.
    ///
    /// ```
    /// use dds::domain::Domain;
    /// let d = Domain::new_2d(10, true, 10, false);
    /// // rows wrap: row 0 and row 9 are neighbours
    /// assert_eq!(d.distance(d.cell(0, 0), d.cell(9, 0)), 1.0);
    /// // columns do not wrap
    /// assert_eq!(d.distance(d.cell(0, 0), d.cell(0, 9)), 9.0);
    /// ```
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        let (dr, dc) = self.displacement(a, b);
        ((dr as f64).powi(2) + (dc as f64).powi(2)).sqrt()
    }
}

fn step(axis: Axis, x: usize, d: i32) -> Option<usize> {
    let n = axis.len as i64;
    let y = x as i64 + d as i64;
    if axis.wraps {
        Some(y.rem_euclid(n) as usize)
    } else if (0..n).contains(&y) {
        Some(y as usize)
    } else {
        None
    }
}

fn axis_delta(axis: Axis, from: usize, to: usize) -> i32 {
    let n = axis.len as i64;
    let mut d = to as i64 - from as i64;
    if axis.wraps {
        d = d.rem_euclid(n);
        if d > n / 2 {
            d -= n;
        }
    }
    d as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_displacement_takes_short_way() {
        let d = Domain::new_2d(8, true, 5, false);
        assert_eq!(d.displacement(d.cell(7, 0), d.cell(1, 0)), (2, 0));
        assert_eq!(d.displacement(d.cell(1, 0), d.cell(7, 0)), (-2, 0));
        assert_eq!(d.displacement(d.cell(0, 4), d.cell(0, 0)), (0, -4));
    }

    #[test]
    fn offsets_respect_borders() {
        let d = Domain::new_2d(4, true, 4, false);
        assert_eq!(d.offset(0, 0, -1, 0), Some(d.cell(3, 0)));
        assert_eq!(d.offset(0, 0, 0, -1), None);
        assert_eq!(d.offset(0, 3, 0, 1), None);
    }

    #[test]
    fn distance_is_symmetric() {
        let d = Domain::new_2d(7, true, 6, false);
        for a in 0..d.len() {
            for b in 0..d.len() {
                assert_eq!(d.distance(a, b), d.distance(b, a));
            }
        }
    }
}
