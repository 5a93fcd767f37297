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

use rayon::prelude::*;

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
///
/// Cells are fitted in parallel (each on its own, so the result does not
/// depend on the thread count), each with a scratch buffer of
/// `O((d + 1)²)` numbers reused across the cells of a thread: no
/// allocation per cell or per bin beyond the cell's slope.
pub fn local_fit(bins: &[BinFlow<'_>], u: &[f64], h: &[f64]) -> LocalFit {
    let kern = kernel(bins, u, h);
    let axes = spanned_axes(bins, &kern, u.len());
    // the bins the kernel reaches, in the given order (the others weigh 0)
    let near: Vec<(&BinFlow<'_>, f64)> = bins
        .iter()
        .zip(&kern)
        .filter(|(_, k)| **k > 0.0)
        .map(|(b, &k)| (b, k))
        .collect();
    let cells = bins[0].disp.len();
    let fitted: Vec<([f32; 2], Vec<[f32; 2]>)> = (0..cells)
        .into_par_iter()
        .map_init(
            || Scratch::new(axes.len() + 1),
            |s, i| {
                let certain = near.iter().any(|(b, _)| b.certainty[i] > 0.0);
                let a = cell_fit(&near, certain, u, &axes, i, s);
                let mut full = vec![[0.0f32; 2]; u.len()];
                for (&ax, v) in axes.iter().zip(&s.slope) {
                    full[ax] = *v;
                }
                (a, full)
            },
        )
        .collect();
    let (disp, slope) = fitted.into_iter().unzip();
    LocalFit {
        disp,
        slope,
        kernel: kern,
    }
}

/// One thread's buffers for [`cell_fit`] (`p` unknowns).
struct Scratch {
    p: usize,
    m: Vec<f64>,
    rhs: Vec<[f64; 2]>,
    x: Vec<f64>,
    sol: Vec<[f64; 2]>,
    /// The fitted slopes of the last cell, one per fitted axis.
    slope: Vec<[f32; 2]>,
}

impl Scratch {
    fn new(p: usize) -> Self {
        Scratch {
            p,
            m: vec![0.0; p * p],
            rhs: vec![[0.0; 2]; p],
            x: vec![0.0; p],
            sol: vec![[0.0; 2]; p],
            slope: vec![[0.0; 2]; p - 1],
        }
    }
}

/// Weighted least squares of one cell's displacement on `[1, ū − u]`
/// restricted to `axes`, over the `near` bins with their kernel weights
/// (times each bin's certainty at the cell when some bin is `certain` of
/// it); the local constant where that system is singular. Returns the
/// displacement; the slopes are left in `s.slope`.
fn cell_fit(
    near: &[(&BinFlow<'_>, f64)],
    certain: bool,
    u: &[f64],
    axes: &[usize],
    i: usize,
    s: &mut Scratch,
) -> [f32; 2] {
    let p = s.p;
    s.m.fill(0.0);
    s.rhs.fill([0.0; 2]);
    s.slope.fill([0.0; 2]);
    for &(b, k) in near {
        let wb = if certain {
            k * b.certainty[i] as f64
        } else {
            k
        };
        if wb <= 0.0 {
            continue;
        }
        s.x[0] = 1.0;
        for (k, &a) in axes.iter().enumerate() {
            s.x[k + 1] = b.mean[a] - u[a];
        }
        let d = b.disp[i];
        for r in 0..p {
            for c in 0..p {
                s.m[r * p + c] += wb * s.x[r] * s.x[c];
            }
            s.rhs[r][0] += wb * s.x[r] * d[0] as f64;
            s.rhs[r][1] += wb * s.x[r] * d[1] as f64;
        }
    }
    let (m0, rhs0) = (s.m[0], s.rhs[0]);
    if m0 <= 0.0 {
        return [0.0, 0.0];
    }
    if solve(&mut s.m, &mut s.rhs, &mut s.sol, p) {
        for (o, v) in s.slope.iter_mut().zip(&s.sol[1..]) {
            *o = [v[0] as f32, v[1] as f32];
        }
        [s.sol[0][0] as f32, s.sol[0][1] as f32]
    } else {
        [(rhs0[0] / m0) as f32, (rhs0[1] / m0) as f32]
    }
}

/// Solve `m · sol = rhs` (`p × p`, two right-hand sides) in place by
/// Gaussian elimination with partial pivoting; false when a pivot is
/// negligible against the matrix's scale (the bins do not determine the
/// slopes).
fn solve(m: &mut [f64], rhs: &mut [[f64; 2]], sol: &mut [[f64; 2]], p: usize) -> bool {
    let scale = (0..p).map(|k| m[k * p + k].abs()).fold(0.0, f64::max);
    for col in 0..p {
        let Some(piv) =
            (col..p).max_by(|&a, &b| m[a * p + col].abs().total_cmp(&m[b * p + col].abs()))
        else {
            return false;
        };
        if m[piv * p + col].abs() <= 1e-10 * scale {
            return false;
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
    for r in (0..p).rev() {
        let mut v = rhs[r];
        for c in r + 1..p {
            v[0] -= m[r * p + c] * sol[c][0];
            v[1] -= m[r * p + c] * sol[c][1];
        }
        sol[r] = [v[0] / m[r * p + r], v[1] / m[r * p + r]];
    }
    true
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
