//! diffeolab: learning diffeomorphism models of robotic sensorimotor
//! cascades (A. Censi, "Learning diffeomorphism models of robotic
//! sensorimotor cascades", ICRA 2012).
//!
//! Conventions used everywhere:
//! * φ is a pull-back: after command j, `y_{k+1}[i] ≈ y_k[φ_j(i)]`.
//! * Γ is uncertainty: larger means less certain; cells that depend on what
//!   the sensor could not see end up with large Γ.
//! * Composition "a then b" is [`diffeo::Diffeo::then`].

pub mod bench;
pub mod bounded;
pub mod diffeo;
pub mod domain;
pub mod dynamics;
pub mod encoding;
pub mod estimator;
pub mod estimator_u8;
pub mod experiment;
pub mod flow;
pub mod logfile;
pub mod nuisance;
pub mod odometry;
pub mod plot;
pub mod policy;
pub mod popcode;
pub mod predict;
pub mod reallog;
pub mod sensor;
pub mod sim;
pub mod structure;
pub mod synthetic;
pub mod tuples;
pub mod world;
