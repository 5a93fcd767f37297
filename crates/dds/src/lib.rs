//! The DDS learner of A. Censi, "Learning diffeomorphism models of robotic
//! sensorimotor cascades" (ICRA 2012), as a library: no simulator, no I/O.
//!
//! Conventions used everywhere:
//! * φ is a pull-back: after command j, `y_{k+1}[i] ≈ y_k[φ_j(i)]`.
//! * Γ is uncertainty: larger means less certain; cells that depend on what
//!   the sensor could not see end up with large Γ.
//! * Composition "a then b" is [`diffeo::Diffeo::then`].
//! * The learner sees only observations and commands.
//!
//! # Your own frames and commands → a model → its structure
//!
//! Observations are `f32` images on a [`domain::Domain`] (1D or 2D, each
//! axis wrapping or bounded); commands are indices into your alphabet.
//! Feed each tuple "command `j` took `y0` to `y1`" to a learner, finish it
//! into a [`learner::Model`], and ask for the structure:
//!
//! (the example `crates/dds/examples/own_data.rs`, run here as a test):
//!
//! ```
#![doc = include_str!("../examples/own_data.rs")]
//! ```

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod command;
pub mod continuous;
pub mod diffeo;
pub mod domain;
pub mod encoding;
pub mod fit;
pub mod flow;
pub mod learn;
pub mod plan;
pub mod popcode;
pub mod predict;
pub mod structure;
#[cfg(feature = "synthetic")]
pub mod synthetic;
pub mod tuples;

/// The learner API (also `learn`).
pub use learn as learner;
/// The f32 learner (also `learn::estimator`).
pub use learn::estimator;
/// The exact 8-bit learner (also `learn::estimator_u8`).
pub use learn::estimator_u8;
