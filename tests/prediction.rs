//! Long-term prediction with uncertainty on a camera with a limited field
//! of view (the paper's Fig. 3 claim), through the library.

use diffeolab::experiment::check::{self, Experiment};
use diffeolab::experiment::pipeline;
use std::path::Path;

fn load(name: &str) -> check::Single {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    match check::load_experiment(&p)
        .and_then(diffeolab::experiment::real::measure)
        .unwrap_or_else(|e| panic!("{e}"))
    {
        Experiment::Single(s) => *s,
        Experiment::Combined { .. } => panic!("a single experiment"),
    }
}

/// Rotating left (u = (0, 1)), new content enters the view from the left
/// (high pixel indices; pixel 0 looks right). After 8 steps the prediction
/// is certain on the right, the side the view turns away from, and
/// uncertain on the left, and the uncertain part grows with the horizon.
#[test]
fn camera_rotation_is_certain_where_it_turns_away_and_not_where_it_turns_to() {
    let exp = load("camera-small.toml");
    let o = pipeline::run(&exp, |_| {}).unwrap();
    let left = &o.maps[0]; // (0, 1): counter-clockwise
    let per_step = exp.prediction.as_ref().unwrap().known_per_step;
    let n = left.domain().len();
    let mut prev = 0;
    for h in [1, 2, 4, 8] {
        let g = left.power(h).gamma().to_vec();
        let uncertain: Vec<bool> = g.iter().map(|&x| x > h as f32 * per_step).collect();
        let count = uncertain.iter().filter(|&&u| u).count();
        assert!(
            count > prev,
            "uncertain cells must grow with the horizon: {count} at h = {h}"
        );
        prev = count;
        if h == 8 {
            let right = uncertain[..n / 2].iter().filter(|&&u| u).count();
            let leftside = uncertain[n / 2..].iter().filter(|&&u| u).count();
            assert_eq!(right, 0, "the right half stays certain: Γ = {g:?}");
            assert!(
                leftside >= n / 4,
                "the left half is uncertain: {leftside} of {}",
                n / 2
            );
        }
    }
    // the other way round for the clockwise rotation
    let g = o.maps[1].power(8).gamma().to_vec();
    assert!(
        g[..n / 4].iter().all(|&x| x > 8.0 * per_step),
        "rotating right, the right edge is unknown: {g:?}"
    );
    assert!(g[n / 2..].iter().all(|&x| x <= 8.0 * per_step));
    // and the model beats "nothing changes" on the cells it claims to know
    let p = o.prediction.as_ref().unwrap();
    let moving: Vec<_> = p.stats.iter().filter(|s| s.command != 2).collect();
    // both rotations, at every horizon the experiment asks for
    let horizons = exp.prediction.as_ref().unwrap().horizons.len();
    assert_eq!(moving.len(), 2 * horizons, "{:?}", p.stats);
    for s in moving {
        assert!(s.samples > 0 && s.error < s.baseline_error, "{s:?}");
    }
}
