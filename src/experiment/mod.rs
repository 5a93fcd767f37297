//! The experiment layer: runs checked configs ([`crate::config`]) and
//! writes results. The core (simulator, learner) knows nothing of this.

pub mod analyse;
pub mod continuous;
pub mod curve;
pub mod curve_output;
pub mod detection;
pub mod fit;
pub mod outdir;
pub mod output;
pub mod parts;
pub mod pipeline;
pub mod plan;
pub mod real;
pub mod scale;
pub mod shards;
pub mod stages;
pub mod summary;
pub mod sweep;
pub mod sweep_output;

/// The checked configuration, under its former path.
pub mod check {
    pub use crate::config::*;
}

/// The TOML structures, under their former path.
pub mod config {
    pub use crate::config::file::*;
}
