//! Does the motion fit the search window? A learned map can only say "as
//! far as the window reaches": when a command moves the image further than
//! the search radius, the argmin of the cells that see the motion sits on
//! the window's edge (the nearest candidate to the true source), and the
//! map — and every table built from it — understates the motion. This
//! module measures that from the learned maps alone.
//!
//! # The edge fraction
//! For map `φ_j` with argmin margins `w` (its certainty) and search radius
//! `(R, C)`, the edge fraction is the certainty-weighted share of the cells
//! whose displacement `(dr, dc)` lies on the window's edge, `|dr| = R` (if
//! `R > 0`) or `|dc| = C` (if `C > 0`):
//! `e_j = Σ_i w[i]·[φ_j(i) on the edge] / Σ_i w[i]`.
//! Weighting by the margin counts the cells where the argmin is determined
//! by the data: an uninformative cell's argmin is a guess that may fall
//! anywhere in the window, an informative cell's is the motion (or, past
//! the window, the edge). The fraction is dimensionless and invariant to
//! the scale of the costs.
//!
//! # The rule
//! Motion leaves the window for command `j` when `e_j > 1/2`: more of the
//! map's evidence sits on the edge than inside the window, so the map is
//! mostly the window's shape rather than the command's motion. A command
//! whose motion stays inside has its informative cells spread over the
//! displacements it causes and few on the edge; one that moves in parts of
//! the image beyond the radius (a rotation plus a translation, say) can put
//! a minority there and still be learned.
//!
//! # Noise is not motion: the no-motion reference
//! Sensor noise also puts certainty on the edge: where noise dominates the
//! costs, the argmin of an informative-looking cell wanders over the window,
//! and the window's rim holds most of its candidates. Noise does that for
//! every command alike, the still one included, whose true displacement is
//! zero. So the fraction is read against a no-motion reference `r` (the
//! edge fraction of a map whose command does not move the robot, when the
//! caller has one; 0 otherwise), as the share of the edge the reference
//! leaves unexplained:
//! `x_j = max(0, e_j − r) / (1 − r)`,
//! and motion leaves the window when `x_j > 1/2`. With `r = 0` this is the
//! plain rule; a command as much on the edge as the still one has `x = 0`.

use crate::diffeo::Diffeo;

/// The fraction of the evidence at or past the edge above which motion
/// leaves the window (a majority; see the module docs).
pub const EDGE_MAJORITY: f64 = 0.5;

/// The certainty-weighted share of the cells of `map` whose displacement
/// sits on the edge of the search window of radius `radius` (rows,
/// columns), in `[0, 1]`; 0 when no cell has weight or the window is a
/// single cell.
pub fn edge_fraction(map: &Diffeo, certainty: &[f32], radius: [usize; 2]) -> f64 {
    let d = map.domain();
    let (mut on_edge, mut total) = (0.0f64, 0.0f64);
    for (i, &src) in map.map().iter().enumerate() {
        let w = certainty.get(i).copied().unwrap_or(0.0).max(0.0) as f64;
        if w == 0.0 {
            continue;
        }
        let (dr, dc) = d.displacement(i, src as usize);
        total += w;
        if on_window_edge(dr, dc, radius) {
            on_edge += w;
        }
    }
    if total > 0.0 { on_edge / total } else { 0.0 }
}

/// Whether the displacement `(dr, dc)` lies on the edge of the window of
/// radius `radius` (an axis of radius 0 has no edge).
pub fn on_window_edge(dr: i32, dc: i32, radius: [usize; 2]) -> bool {
    let at = |d: i32, r: usize| r > 0 && d.unsigned_abs() as usize >= r;
    at(dr, radius[0]) || at(dc, radius[1])
}

/// The edge fraction of every map (one certainty vector per map).
pub fn edge_fractions(maps: &[Diffeo], certainty: &[Vec<f32>], radius: [usize; 2]) -> Vec<f64> {
    maps.iter()
        .zip(certainty)
        .map(|(m, w)| edge_fraction(m, w, radius))
        .collect()
}

/// The commands (indices) whose motion leaves the window: edge fraction
/// above [`EDGE_MAJORITY`] (no reference; see [`leaving_beyond`]).
pub fn leaving(fractions: &[f64]) -> Vec<usize> {
    leaving_beyond(fractions, 0.0)
}

/// The share of the edge that the no-motion reference `reference` leaves
/// unexplained, `max(0, e − r) / (1 − r)`, in `[0, 1]` (see the module
/// docs); 0 when the reference is the whole edge.
pub fn excess(fraction: f64, reference: f64) -> f64 {
    let r = reference.clamp(0.0, 1.0);
    if r >= 1.0 {
        return 0.0;
    }
    ((fraction - r).max(0.0) / (1.0 - r)).clamp(0.0, 1.0)
}

/// The commands (indices) whose motion leaves the window read against the
/// no-motion reference `reference`: [`excess`] above [`EDGE_MAJORITY`].
pub fn leaving_beyond(fractions: &[f64], reference: f64) -> Vec<usize> {
    (0..fractions.len())
        .filter(|&j| excess(fractions[j], reference) > EDGE_MAJORITY)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;

    #[test]
    fn a_translation_past_the_window_sits_on_its_edge() {
        let d = Domain::new_2d(12, true, 20, false);
        let w = vec![1.0f32; d.len()];
        // Clipped at the edge: displacement 3 in a window of radius 3.
        let clipped = Diffeo::translation(d, 3, 0);
        assert!(edge_fraction(&clipped, &w, [3, 3]) > 0.99);
        // Inside: displacement 2 of 3.
        let inside = Diffeo::translation(d, 2, 1);
        assert_eq!(edge_fraction(&inside, &w, [3, 3]), 0.0);
        assert_eq!(leaving(&[1.0, 0.0, 0.6, 0.5]), vec![0, 2]);
    }

    #[test]
    fn noise_on_the_edge_of_every_map_is_not_motion() {
        // Sensor noise: every command, the still one included, about 60 %
        // on the edge (issue 31: σ = 1 on the unicycle).
        let noisy = [0.65, 0.63, 0.60, 0.64, 0.65, 0.61];
        assert_eq!(leaving(&noisy), vec![0, 1, 2, 3, 4, 5]);
        assert!(leaving_beyond(&noisy, 0.65).is_empty());
        // Motion past the window still shows above the same reference.
        assert_eq!(leaving_beyond(&[0.65, 0.99, 0.7], 0.65), vec![1]);
        assert_eq!(excess(0.5, 0.0), 0.5);
        assert!((excess(0.8, 0.6) - 0.5).abs() < 1e-12);
        assert_eq!(excess(0.3, 0.6), 0.0);
        assert_eq!(excess(1.0, 1.0), 0.0);
    }

    #[test]
    fn weights_decide_and_a_zero_radius_axis_has_no_edge() {
        let d = Domain::new_1d(30, true);
        let m = Diffeo::translation(d, 0, 4);
        assert!(edge_fraction(&m, &vec![1.0; 30], [0, 4]) > 0.99);
        assert_eq!(edge_fraction(&m, &vec![1.0; 30], [0, 5]), 0.0);
        // No weight anywhere: nothing is known to be on the edge.
        assert_eq!(edge_fraction(&m, &vec![0.0; 30], [0, 4]), 0.0);
        // Half the weight on edge cells.
        let id = Diffeo::identity(d);
        let mixed: Vec<u32> = (0..30u32)
            .map(|i| {
                if i < 15 {
                    m.map()[i as usize]
                } else {
                    id.map()[i as usize]
                }
            })
            .collect();
        let mixed = Diffeo::from_parts(d, mixed, vec![0.0; 30]);
        let f = edge_fraction(&mixed, &vec![1.0; 30], [0, 4]);
        assert!((f - 0.5).abs() < 1e-12, "{f}");
    }
}
