//! The experiment layer: reads TOML configs, checks them once, runs them,
//! and writes results. The core (simulator, learner) knows nothing of this.

pub mod analyse;
pub mod check;
pub mod config;
pub mod fit;
pub mod outdir;
pub mod output;
pub mod pipeline;
pub mod real;
pub mod summary;
pub mod sweep;
pub mod sweep_output;
