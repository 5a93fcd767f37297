//! The flow at any command from the flows learned per bin: a
//! certainty-weighted local-linear regression in command space.
//!
//! For a query command `u`, bin `b` (mean command `ū_b`, learned flow
//! `d_b`, certainty `c_b`) gets the kernel weight
//! `k_b = exp(−½ Σ_a ((ū_b,a − u_a) / h_a)²)` (`h_a` the bandwidth on axis
//! `a`), and at cell `i` the weight `w_b,i = k_b · c_b,i`. Per cell the
//! displacement is fitted as `d(ū) ≈ a_i + B_i (ū − u)` by weighted least
//! squares: `a_i` is the flow at `u`, `B_i` its derivative in `u` there —
//! at the zero command, the generator fields of the small motions (one per
//! command axis, as in the bilinear models of Censi and Murray). A cell no
//! bin is certain of (all `c_b,i = 0`) falls back to the kernel weights
//! alone. Where the bins near `u` do not span an axis (fewer distinct means
//! than needed), that axis's slope is dropped (a local constant along it).

/// One bin's learned flow, as the fit sees it.
pub struct BinFlow<'a> {
    /// The mean command of the bin's tuples.
    pub mean: &'a [f64],
    /// The learned displacement per cell, `[dr, dc]`.
    pub disp: &'a [[f32; 2]],
    /// The learner's margin per cell (larger = more certain, ≥ 0).
    pub certainty: &'a [f32],
}

/// The local fit at one command.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalFit {
    /// The displacement per cell at the query command.
    pub disp: Vec<[f32; 2]>,
    /// Its derivative per cell: `slope[i][a]` is `∂d_i/∂u_a` (`[dr, dc]`),
    /// zero along axes the bins near `u` do not span.
    pub slope: Vec<Vec<[f32; 2]>>,
    /// The kernel weight of each bin (same order as given).
    pub kernel: Vec<f64>,
}

/// Kernel weights below this fraction of the largest are dropped.
const NEGLIGIBLE: f64 = 1e-9;

/// Kernel weights of the bins at `u` (bandwidth `h` per axis).
pub fn kernel(bins: &[BinFlow<'_>], u: &[f64], h: &[f64]) -> Vec<f64> {
    let k: Vec<f64> = bins
        .iter()
        .map(|b| {
            let q: f64 = b
                .mean
                .iter()
                .zip(u)
                .zip(h)
                .map(|((m, x), h)| ((m - x) / h).powi(2))
                .sum();
            (-0.5 * q).exp()
        })
        .collect();
    let top = k.iter().cloned().fold(0.0, f64::max);
    k.into_iter()
        .map(|w| if w >= NEGLIGIBLE * top { w } else { 0.0 })
        .collect()
}

/// The axes along which the weighted bins' means vary (a slope can be
/// fitted along them).
fn spanned_axes(bins: &[BinFlow<'_>], kernel: &[f64], dim: usize) -> Vec<usize> {
    (0..dim)
        .filter(|&a| {
            let mut vals = bins
                .iter()
                .zip(kernel)
                .filter(|(_, k)| **k > 0.0)
                .map(|(b, _)| b.mean[a]);
            let first = vals.next();
            first.is_some_and(|f| vals.any(|v| (v - f).abs() > 1e-12 * f.abs().max(1.0)))
        })
        .collect()
}

/// The certainty-weighted local-linear fit at `u` (see the module doc).
/// `bins` must not be empty, all of one domain size and of dimension
/// `u.len()`.
pub fn local_fit(bins: &[BinFlow<'_>], u: &[f64], h: &[f64]) -> LocalFit {
    let kern = kernel(bins, u, h);
    let axes = spanned_axes(bins, &kern, u.len());
    let cells = bins[0].disp.len();
    let mut disp = Vec::with_capacity(cells);
    let mut slope = Vec::with_capacity(cells);
    for i in 0..cells {
        let certain = bins
            .iter()
            .zip(&kern)
            .any(|(b, k)| *k > 0.0 && b.certainty[i] > 0.0);
        let w: Vec<f64> = bins
            .iter()
            .zip(&kern)
            .map(|(b, k)| {
                if certain {
                    k * b.certainty[i] as f64
                } else {
                    *k
                }
            })
            .collect();
        let (a, s) = cell_fit(bins, &w, u, &axes, i);
        disp.push(a);
        let mut full = vec![[0.0f32; 2]; u.len()];
        for (&ax, v) in axes.iter().zip(s) {
            full[ax] = v;
        }
        slope.push(full);
    }
    LocalFit {
        disp,
        slope,
        kernel: kern,
    }
}

/// Weighted least squares of one cell's displacement on `[1, ū − u]`
/// restricted to `axes`; the local constant where that system is singular.
fn cell_fit(
    bins: &[BinFlow<'_>],
    w: &[f64],
    u: &[f64],
    axes: &[usize],
    i: usize,
) -> ([f32; 2], Vec<[f32; 2]>) {
    let p = axes.len() + 1;
    let mut m = vec![0.0f64; p * p];
    let mut rhs = vec![[0.0f64; 2]; p];
    let mut x = vec![0.0f64; p];
    for (b, &wb) in bins.iter().zip(w) {
        if wb <= 0.0 {
            continue;
        }
        x[0] = 1.0;
        for (k, &a) in axes.iter().enumerate() {
            x[k + 1] = b.mean[a] - u[a];
        }
        let d = b.disp[i];
        for r in 0..p {
            for c in 0..p {
                m[r * p + c] += wb * x[r] * x[c];
            }
            rhs[r][0] += wb * x[r] * d[0] as f64;
            rhs[r][1] += wb * x[r] * d[1] as f64;
        }
    }
    if m[0] <= 0.0 {
        return ([0.0, 0.0], vec![[0.0, 0.0]; axes.len()]);
    }
    match solve(m.clone(), rhs.clone(), p) {
        Some(sol) => {
            let a = [sol[0][0] as f32, sol[0][1] as f32];
            let s = sol[1..]
                .iter()
                .map(|v| [v[0] as f32, v[1] as f32])
                .collect();
            (a, s)
        }
        None => {
            let a = [(rhs[0][0] / m[0]) as f32, (rhs[0][1] / m[0]) as f32];
            (a, vec![[0.0, 0.0]; axes.len()])
        }
    }
}

/// Solve `m · s = rhs` (`p × p`, two right-hand sides) by Gaussian
/// elimination with partial pivoting; `None` when a pivot is negligible
/// against the matrix's scale (the bins do not determine the slopes).
fn solve(mut m: Vec<f64>, mut rhs: Vec<[f64; 2]>, p: usize) -> Option<Vec<[f64; 2]>> {
    let scale = (0..p).map(|k| m[k * p + k].abs()).fold(0.0, f64::max);
    for col in 0..p {
        let piv =
            (col..p).max_by(|&a, &b| m[a * p + col].abs().total_cmp(&m[b * p + col].abs()))?;
        if m[piv * p + col].abs() <= 1e-10 * scale {
            return None;
        }
        if piv != col {
            for c in 0..p {
                m.swap(piv * p + c, col * p + c);
            }
            rhs.swap(piv, col);
        }
        for r in col + 1..p {
            let f = m[r * p + col] / m[col * p + col];
            for c in col..p {
                m[r * p + c] -= f * m[col * p + c];
            }
            rhs[r][0] -= f * rhs[col][0];
            rhs[r][1] -= f * rhs[col][1];
        }
    }
    let mut s = vec![[0.0f64; 2]; p];
    for r in (0..p).rev() {
        let mut v = rhs[r];
        for c in r + 1..p {
            v[0] -= m[r * p + c] * s[c][0];
            v[1] -= m[r * p + c] * s[c][1];
        }
        s[r] = [v[0] / m[r * p + r], v[1] / m[r * p + r]];
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bin<'a>(mean: &'a [f64], disp: &'a [[f32; 2]], c: &'a [f32]) -> BinFlow<'a> {
        BinFlow {
            mean,
            disp,
            certainty: c,
        }
    }

    #[test]
    fn a_linear_field_is_fitted_exactly_between_and_beside_the_bins() {
        // d(u) = (0, 2u) at both cells; bins at u = −1, 0, 1.
        let means = [[-1.0], [0.0], [1.0]];
        let disps: Vec<Vec<[f32; 2]>> = means
            .iter()
            .map(|m| vec![[0.0, 2.0 * m[0] as f32]; 2])
            .collect();
        let c = [1.0f32, 1.0];
        let bins: Vec<BinFlow> = means
            .iter()
            .zip(&disps)
            .map(|(m, d)| bin(m, d, &c))
            .collect();
        for u in [-0.8, 0.3, 0.55] {
            let f = local_fit(&bins, &[u], &[0.5]);
            assert!(
                (f.disp[0][1] - 2.0 * u as f32).abs() < 1e-5,
                "{u}: {:?}",
                f.disp
            );
            assert!((f.slope[1][0][1] - 2.0).abs() < 1e-5);
        }
    }

    #[test]
    fn an_uncertain_bin_does_not_pull_the_fit() {
        // Cell 1 of the middle bin is garbage (displacement 9) but its
        // certainty is 0: the fit must ignore it. Without the certainty
        // weights it would be pulled far off.
        let means = [[-1.0], [0.0], [1.0]];
        let mut disps: Vec<Vec<[f32; 2]>> =
            means.iter().map(|m| vec![[0.0, m[0] as f32]; 2]).collect();
        disps[1][1] = [0.0, 9.0];
        let sure = [1.0f32, 1.0];
        let unsure = [1.0f32, 0.0];
        let cs = [&sure, &unsure, &sure];
        let bins: Vec<BinFlow> = means
            .iter()
            .zip(&disps)
            .zip(cs)
            .map(|((m, d), c)| bin(m, d, c))
            .collect();
        let f = local_fit(&bins, &[0.0], &[1.0]);
        assert!(f.disp[1][1].abs() < 1e-4, "{:?}", f.disp[1]);
        assert!(f.disp[0][1].abs() < 1e-4);
    }

    #[test]
    fn a_cell_no_bin_is_sure_of_falls_back_to_the_kernel_weights() {
        let means = [[0.0], [1.0]];
        let disps = [vec![[0.0f32, 0.0]], vec![[0.0f32, 1.0]]];
        let c = [0.0f32];
        let bins: Vec<BinFlow> = means
            .iter()
            .zip(&disps)
            .map(|(m, d)| bin(m, d, &c))
            .collect();
        let f = local_fit(&bins, &[0.5], &[1.0]);
        assert!((f.disp[0][1] - 0.5).abs() < 1e-5, "{:?}", f.disp);
    }

    #[test]
    fn an_axis_the_bins_do_not_span_gets_no_slope() {
        // All bins at u1 = 0: the slope along u1 is unknown, not invented.
        let means = [[-1.0, 0.0], [1.0, 0.0]];
        let disps = [vec![[-1.0f32, 0.0]], vec![[1.0f32, 0.0]]];
        let c = [1.0f32];
        let bins: Vec<BinFlow> = means
            .iter()
            .zip(&disps)
            .map(|(m, d)| bin(m, d, &c))
            .collect();
        let f = local_fit(&bins, &[0.0, 0.0], &[1.0, 1.0]);
        assert_eq!(f.slope[0][1], [0.0, 0.0]);
        assert!((f.slope[0][0][0] - 1.0).abs() < 1e-5);
    }
}
