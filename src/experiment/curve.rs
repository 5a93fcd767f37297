//! Learning curves and grids: one experiment run at every cell of up to
//! two axes (each a dotted `--set` key and its values: training
//! duration, movers, speed, noise…) × a list of seeds.
//!
//! Per cell it counts the seeds whose structure matches the expected one
//! and measures the held-out one-step prediction error relative to
//! "nothing changes" (see [`relative_error`]). The runs go in parallel
//! (rayon); the results are collected in grid order, so they do not depend
//! on the number of threads or on which run ends first.

use super::pipeline::{self, Outcome, RunError};
use crate::config::Single;
use rayon::prelude::*;

/// The most axes of a grid.
pub const MAX_AXES: usize = 2;

/// The most runs (cells × seeds) of one grid.
pub const MAX_RUNS: usize = 10_000;

/// One axis: a dotted override key and its values (TOML, as for `--set`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Axis {
    /// The key, as given (`duration_s`, `scenario.world.movers`).
    pub key: String,
    /// Its values, as given.
    pub values: Vec<String>,
}

/// Why a grid specification is bad (a message naming the flag).
#[derive(Debug, thiserror::Error)]
#[error("{flag} {given}: {message}")]
pub struct GridError {
    /// The flag.
    pub flag: &'static str,
    /// What was given.
    pub given: String,
    /// What is wrong and what is valid.
    pub message: String,
}

fn grid_error(flag: &'static str, given: &str, message: impl Into<String>) -> GridError {
    GridError {
        flag,
        given: given.to_string(),
        message: message.into(),
    }
}

/// Split `s` at the commas outside brackets (`[5,5],[7,7]` is two items).
fn split_top(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth) = (Vec::new(), String::new(), 0i32);
    for c in s.chars() {
        match c {
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur).trim().to_string());
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

impl Axis {
    /// Parse `KEY=V1,V2,...` (commas inside brackets belong to a value).
    pub fn parse(flag: &'static str, given: &str) -> Result<Axis, GridError> {
        let (key, values) = given
            .split_once('=')
            .ok_or_else(|| grid_error(flag, given, "expected KEY=V1,V2,..."))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(grid_error(flag, given, "the key is empty"));
        }
        let values = split_top(values);
        if values.iter().any(|v| v.is_empty()) {
            return Err(grid_error(flag, given, "a value is empty"));
        }
        let mut seen = values.clone();
        seen.sort();
        seen.dedup();
        if seen.len() != values.len() {
            return Err(grid_error(flag, given, "a value is repeated"));
        }
        Ok(Axis {
            key: key.to_string(),
            values,
        })
    }

    /// The duration axis of `--durations 60,120,...` (seconds).
    pub fn durations(given: &str) -> Result<Axis, GridError> {
        let axis = Axis::parse("--durations", &format!("duration_s={given}"))?;
        for v in &axis.values {
            if !v.parse::<f64>().is_ok_and(|d| d.is_finite() && d > 0.0) {
                return Err(grid_error(
                    "--durations",
                    given,
                    format!("`{v}` is not a positive number of seconds"),
                ));
            }
        }
        Ok(axis)
    }

    /// `KEY=VALUE` for value `i`, as `--set` takes it.
    pub fn set(&self, i: usize) -> String {
        format!("{}={}", self.key, self.values[i])
    }

    /// The values as numbers, if every one is.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.values
            .iter()
            .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect()
    }
}

/// Parse seeds: `1-10`, `3`, `1,4,7`, `1-3,11-20` (each at most once).
pub fn parse_seeds(given: &str) -> Result<Vec<u64>, GridError> {
    let bad = |m: String| grid_error("--seeds", given, m);
    let mut seeds = Vec::new();
    for item in given.split(',').map(str::trim) {
        let num = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| bad(format!("`{s}` is not a seed (0 ≤ seed < 2^64)")))
        };
        let (a, b) = match item.split_once('-') {
            Some((a, b)) => (num(a)?, num(b)?),
            None => (num(item)?, num(item)?),
        };
        if a > b || b - a >= MAX_RUNS as u64 {
            return Err(bad(format!(
                "`{item}` is not a range A-B with A ≤ B and at most {MAX_RUNS} seeds"
            )));
        }
        seeds.extend(a..=b);
    }
    let mut sorted = seeds.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != seeds.len() {
        return Err(bad("a seed is given twice".into()));
    }
    Ok(seeds)
}

/// A grid: axes and seeds.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    /// One or two axes; the first is the outer (rows of a heat map).
    pub axes: Vec<Axis>,
    /// The seeds of every cell.
    pub seeds: Vec<u64>,
}

impl Grid {
    /// A checked grid: one or two axes of distinct keys, at least one
    /// seed, at most [`MAX_RUNS`] runs.
    pub fn new(axes: Vec<Axis>, seeds: Vec<u64>) -> Result<Grid, GridError> {
        let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
        let shown = keys.join(", ");
        if axes.is_empty() || axes.len() > MAX_AXES {
            return Err(grid_error(
                "--axis",
                &shown,
                format!(
                    "give one or two axes (--durations counts as one), not {}",
                    axes.len()
                ),
            ));
        }
        if axes.len() == 2 && keys[0] == keys[1] {
            return Err(grid_error(
                "--axis",
                &shown,
                "the two axes have the same key",
            ));
        }
        let g = Grid { axes, seeds };
        if g.seeds.is_empty() || g.cells().len() * g.seeds.len() > MAX_RUNS {
            return Err(grid_error(
                "--seeds",
                &g.seeds.len().to_string(),
                format!("cells × seeds must be between 1 and {MAX_RUNS}"),
            ));
        }
        Ok(g)
    }

    /// Every cell as indices into the axes' values, first axis outer.
    pub fn cells(&self) -> Vec<Vec<usize>> {
        let mut cells = vec![vec![]];
        for a in &self.axes {
            cells = cells
                .into_iter()
                .flat_map(|c| {
                    (0..a.values.len()).map(move |i| {
                        let mut c = c.clone();
                        c.push(i);
                        c
                    })
                })
                .collect();
        }
        cells
    }

    /// The `--set` flags of a cell.
    pub fn sets(&self, cell: &[usize]) -> Vec<String> {
        self.axes.iter().zip(cell).map(|(a, &i)| a.set(i)).collect()
    }
}

/// What a grid keeps of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// The seed.
    pub seed: u64,
    /// Whether the structure found equals the expected one (false when
    /// the run failed).
    pub matched: bool,
    /// How the structure found differs from the expected one ("as
    /// expected" when it matches; the error when the run failed).
    pub difference: String,
    /// Held-out one-step error relative to "nothing changes"
    /// ([`relative_error`]); `None` without held-out prediction.
    pub relative_error: Option<f64>,
    /// Why the run failed (a command without tuples, a blocked start…).
    pub error: Option<String>,
}

/// The held-out one-step prediction error relative to "nothing changes":
/// Σ_j n_j e_j / Σ_j n_j b_j over every command j at horizon 1, with e_j
/// the mean error on known cells, b_j that of "nothing changes" on the
/// same cells and n_j the held-out samples. 1 is no better than
/// predicting that nothing changes; lower is better.
pub fn relative_error(o: &Outcome) -> Option<f64> {
    let p = o.prediction.as_ref()?;
    let (mut e, mut b) = (0.0, 0.0);
    for s in p.stats.iter().filter(|s| s.horizon == 1) {
        e += s.samples as f64 * s.error;
        b += s.samples as f64 * s.baseline_error;
    }
    (b > 0.0 && e.is_finite()).then_some(e / b)
}

/// What one run of `exp` found.
pub fn record(exp: &Single, r: Result<Outcome, RunError>) -> RunRecord {
    match r {
        Ok(o) => RunRecord {
            seed: exp.seed,
            matched: o.matches_expected,
            difference: super::sweep_output::difference(&o.structure, &exp.expected, &exp.alphabet),
            relative_error: relative_error(&o),
            error: None,
        },
        Err(e) => RunRecord {
            seed: exp.seed,
            matched: false,
            difference: format!("run failed: {e}"),
            relative_error: None,
            error: Some(e.to_string()),
        },
    }
}

/// Run every experiment of `jobs` (in parallel) and keep its record, in
/// the order of `jobs`. `progress` gets increments of frames.
pub fn run_all(jobs: &[Single], progress: &(dyn Fn(u64) + Sync)) -> Vec<RunRecord> {
    jobs.par_iter()
        .map(|exp| {
            let mut last = 0u64;
            let r = super::scale::run(exp, |k| {
                progress(k.saturating_sub(last));
                last = k;
            });
            record(exp, r)
        })
        .collect()
}

/// The frames of every job (for a progress bar).
pub fn total_frames(jobs: &[Single]) -> u64 {
    jobs.iter().map(pipeline::total_frames).sum()
}

/// One cell's results.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellResult {
    /// The value of each axis, as given.
    pub values: Vec<String>,
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// Seeds whose structure matched.
    pub matched: usize,
    /// `matched / seeds`.
    pub fraction: f64,
    /// Mean of the seeds' relative one-step errors (those that have one).
    pub relative_error_mean: Option<f64>,
    /// Per seed, in `seeds` order.
    pub runs: Vec<RunRecord>,
}

impl CellResult {
    /// The cell of axis values `values` from its runs.
    pub fn new(values: Vec<String>, runs: Vec<RunRecord>) -> CellResult {
        let matched = runs.iter().filter(|r| r.matched).count();
        let rel: Vec<f64> = runs.iter().filter_map(|r| r.relative_error).collect();
        CellResult {
            values,
            seeds: runs.iter().map(|r| r.seed).collect(),
            matched,
            fraction: matched as f64 / runs.len().max(1) as f64,
            relative_error_mean: (!rel.is_empty())
                .then(|| rel.iter().sum::<f64>() / rel.len() as f64),
            runs,
        }
    }
}

/// Group the records of every cell × seed (cells outer, in
/// [`Grid::cells`] order) into cells.
pub fn cells(g: &Grid, records: Vec<RunRecord>) -> Vec<CellResult> {
    let mut it = records.into_iter();
    g.cells()
        .iter()
        .map(|c| {
            let values = g
                .axes
                .iter()
                .zip(c)
                .map(|(a, &i)| a.values[i].clone())
                .collect();
            CellResult::new(values, it.by_ref().take(g.seeds.len()).collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_ranges_and_lists() {
        assert_eq!(parse_seeds("1-3,7").unwrap(), vec![1, 2, 3, 7]);
        assert_eq!(parse_seeds("5").unwrap(), vec![5]);
        assert!(parse_seeds("3-1").is_err());
        assert!(
            parse_seeds("1-3,2")
                .unwrap_err()
                .to_string()
                .contains("twice")
        );
        assert!(
            parse_seeds("x")
                .unwrap_err()
                .to_string()
                .contains("--seeds x")
        );
    }

    #[test]
    fn axes_split_outside_brackets() {
        let a = Axis::parse("--axis", "learner.search_radius_cells=[5,5],[7,7]").unwrap();
        assert_eq!(a.values, vec!["[5,5]", "[7,7]"]);
        assert_eq!(a.set(1), "learner.search_radius_cells=[7,7]");
        assert!(Axis::parse("--axis", "k=1,,2").is_err());
        assert!(Axis::parse("--axis", "k=1,1").is_err());
        assert!(Axis::durations("60,-5").is_err());
        assert_eq!(
            Axis::durations("60,120").unwrap().numbers(),
            Some(vec![60.0, 120.0])
        );
    }

    #[test]
    fn cells_are_the_product_first_axis_outer() {
        let a = Axis::parse("--axis", "a=1,2").unwrap();
        let b = Axis::parse("--axis", "b=x,y,z").unwrap();
        let g = Grid::new(vec![a.clone(), b], vec![1, 2]).unwrap();
        let c = g.cells();
        assert_eq!(c.len(), 6);
        assert_eq!(c[1], vec![0, 1]);
        assert_eq!(g.sets(&c[4]), vec!["a=2", "b=y"]);
        assert!(Grid::new(vec![a.clone(), a.clone()], vec![1]).is_err());
        assert!(Grid::new(vec![a.clone(), a.clone(), a], vec![1]).is_err());
        assert!(Grid::new(vec![], vec![1]).is_err());
    }

    #[test]
    fn a_cell_counts_its_matches_and_averages_errors() {
        let r = |seed, matched, rel| RunRecord {
            seed,
            matched,
            difference: String::new(),
            relative_error: rel,
            error: None,
        };
        let c = CellResult::new(
            vec!["60".into()],
            vec![
                r(1, true, Some(0.5)),
                r(2, false, None),
                r(3, true, Some(0.7)),
            ],
        );
        assert_eq!((c.matched, c.seeds.clone()), (2, vec![1, 2, 3]));
        assert!((c.fraction - 2.0 / 3.0).abs() < 1e-12);
        assert!((c.relative_error_mean.unwrap() - 0.6).abs() < 1e-12);
    }
}
