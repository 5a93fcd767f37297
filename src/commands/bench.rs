//! `diffeolab bench learn`: learner throughput.

use anyhow::{Result, bail};
use diffeolab::bench::{self, LearnBench};

/// Run the benchmark on `threads` worker threads (all cores if `None`),
/// print its line; whether its check passed.
pub fn learn(setup: &LearnBench, threads: Option<usize>) -> Result<bool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            bail!("--threads 0: give at least 1 thread");
        }
        pool = pool.num_threads(t);
    }
    let pool = pool.build()?;
    let r = pool.install(|| bench::learn(setup))?;
    println!("{r}");
    Ok(r.check_ok)
}
