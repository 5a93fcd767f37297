//! `diffeolab bench learn` and `bench sim`: learner and simulator throughput.

use anyhow::{Result, bail};
use diffeolab::bench::{self, LearnBench};
use diffeolab::bench_sim::SimBench;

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
