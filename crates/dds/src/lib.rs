//! The DDS learner of A. Censi, "Learning diffeomorphism models of robotic
//! sensorimotor cascades" (ICRA 2012), as a library: no simulator, no I/O.
//!
//! Conventions used everywhere:
//! * φ is a pull-back: after command j, `y_{k+1}[i] ≈ y_k[φ_j(i)]`.
//! * Γ is uncertainty: larger means less certain; cells that depend on what
//!   the sensor could not see end up with large Γ.
//! * Composition "a then b" is [`diffeo::Diffeo::then`].
//! * The learner sees only observations and commands.

pub mod diffeo;
pub mod domain;
pub mod encoding;
pub mod estimator;
pub mod estimator_u8;
pub mod flow;
pub mod learner;
pub mod popcode;
pub mod predict;
pub mod structure;
#[cfg(feature = "synthetic")]
pub mod synthetic;
pub mod tuples;
