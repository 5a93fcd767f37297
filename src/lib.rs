//! diffeolab: learning diffeomorphism models of robotic sensorimotor
//! cascades (A. Censi, "Learning diffeomorphism models of robotic
//! sensorimotor cascades", ICRA 2012) — configs, experiments, real-log
//! readers, sweeps, outputs and plots, wiring the learner library [`dds`]
//! and the simulator [`sim`].
//!
//! Conventions used everywhere:
//! * φ is a pull-back: after command j, `y_{k+1}[i] ≈ y_k[φ_j(i)]`.
//! * Γ is uncertainty: larger means less certain; cells that depend on what
//!   the sensor could not see end up with large Γ.
//! * Composition "a then b" is [`diffeo::Diffeo::then`].

#![deny(unsafe_code)]

pub use ::sim::simulator as sim;
pub use ::sim::{bounded, dynamics, logfile, policy, sensor, world};
pub use dds::{
    command, diffeo, domain, encoding, estimator, estimator_u8, flow, popcode, predict, structure,
    synthetic, tuples,
};

pub mod bench;
pub mod bench_run;
pub mod bench_sim;
pub mod config;
pub mod experiment;
pub mod memory;
pub mod model_file;
pub(crate) mod npy;
pub(crate) mod npz;
pub mod nuisance;
pub mod odometry;
pub mod plot;
pub mod reallog;
pub mod sha256;
pub mod state_file;
