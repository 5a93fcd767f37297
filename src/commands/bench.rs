//! `diffeolab bench learn` and `bench sim`: learner and simulator
//! throughput; `bench run`: an experiment end to end, stage by stage.

use super::args::RunArgs;
use anyhow::{Context, Result, bail};
use diffeolab::bench::{self, LearnBench};
use diffeolab::bench_run::RunBench;
use diffeolab::bench_sim::SimBench;
use diffeolab::experiment::stages::Timings;
use diffeolab::experiment::summary::Summary;
use std::path::Path;

/// A pool of `threads` worker threads (all cores if `None`).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            bail!("--threads 0: give at least 1 thread");
        }
        pool = pool.num_threads(t);
    }
    Ok(pool.build()?)
}

/// Run the simulator benchmark on `threads` worker threads, print its line.
pub fn sim(setup: &SimBench, threads: Option<usize>) -> Result<bool> {
    let r = pool(threads)?.install(|| diffeolab::bench_sim::sim(setup))?;
    println!("{r}");
    Ok(true)
}

/// Run the benchmark on `threads` worker threads (all cores if `None`),
/// print its line; whether its check passed.
pub fn learn(setup: &LearnBench, threads: Option<usize>) -> Result<bool> {
    let r = pool(threads)?.install(|| bench::learn(setup))?;
    println!("{r}");
    Ok(r.check_ok)
}

/// Run the experiment of `a` (into a scratch directory, removed after,
/// unless `--out` is given) and print each run's stages and its end-to-end
/// time against the kernel-only time; false when `--check` fails.
pub fn run(mut a: RunArgs) -> Result<bool> {
    let scratch =
        a.results.out.is_none().then(|| {
            std::env::temp_dir().join(format!("diffeolab-bench-run-{}", std::process::id()))
        });
    let dir = a
        .results
        .out
        .get_or_insert_with(|| scratch.clone().expect("set"))
        .clone();
    let ran = super::run::run(a);
    let printed = ran.as_ref().ok().map(|_| print_runs(&dir));
    if let Some(s) = &scratch {
        let _ = std::fs::remove_dir_all(s);
    }
    let ok = ran?;
    printed.expect("ran")?;
    Ok(ok)
}

/// Print the runs written into `dir`: one, or a combined experiment's.
fn print_runs(dir: &Path) -> Result<()> {
    let top = read_json(&dir.join("summary.json"))?;
    let runs: Vec<std::path::PathBuf> = match top["runs"].as_array() {
        Some(rs) => rs
            .iter()
            .map(|r| dir.join(r["experiment"].as_str().unwrap_or_default()))
            .collect(),
        None => vec![dir.to_path_buf()],
    };
    let threads = rayon::current_num_threads();
    let mut total = (0.0, 0.0);
    for d in &runs {
        let p = d.join("summary.json");
        let v = read_json(&p)?;
        let sum: Summary =
            serde_json::from_value(v.clone()).with_context(|| p.display().to_string())?;
        let t: Timings = serde_json::from_value(v["timings"].clone())
            .with_context(|| format!("{}: timings", p.display()))?;
        let b = RunBench::new(&sum, t, threads);
        total.0 += b.timings.total_s;
        total.1 += b.kernel_only_s();
        println!("{}", b.report());
    }
    if runs.len() > 1 {
        let t: Timings = serde_json::from_value(top["timings"].clone())
            .with_context(|| format!("{}: timings", dir.join("summary.json").display()))?;
        println!(
            "all: end_to_end_s={:.3} kernel_only_s={:.3} end_to_end_over_kernel={:.1}",
            t.total_s,
            total.1,
            if total.1 > 0.0 {
                t.total_s / total.1
            } else {
                0.0
            }
        );
    }
    Ok(())
}

fn read_json(p: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(p).with_context(|| p.display().to_string())?;
    serde_json::from_str(&text).with_context(|| p.display().to_string())
}
