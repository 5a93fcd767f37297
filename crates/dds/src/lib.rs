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
//! ```
//! use dds::domain::Domain;
//! use dds::learner::{Learner, LearnerParams};
//! use dds::structure::Method;
//!
//! // A ring of 60 sensels; the alphabet is "turn left", "turn right",
//! // "stay". Here the frames are made up; yours come from your robot.
//! let d = Domain::new_1d(60, true);
//! let scene = |t: f32| -> Vec<f32> {
//!     (0..60).map(|i| ((i as f32 * 0.31 + t).sin() * 3.0 + (i as f32 * 0.07).cos()).abs()).collect()
//! };
//! let turn = [2i32, -2, 0]; // cells per step of each command
//! let params = LearnerParams { search_radius: [0, 4], ..Default::default() };
//! let mut learner = params.check(d, turn.len()).unwrap().learner();
//! for k in 0..300 {
//!     let y0 = scene(k as f32 * 0.37);
//!     for (j, &s) in turn.iter().enumerate() {
//!         // y1[i] = y0[i + s]: the pull-back of command j.
//!         let y1: Vec<f32> = (0..60).map(|i| y0[(i as i32 + s).rem_euclid(60) as usize]).collect();
//!         learner.update(j, &y0, &y1);
//!     }
//! }
//! let model = learner.finish().unwrap();
//! let s = model.structure(Method::Paper, 4.0).unwrap();
//! assert_eq!(s.null_commands, vec![2]);
//! assert_eq!(s.reversible_pairs, vec![(0, 1)]);
//! ```

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod command;
pub mod diffeo;
pub mod domain;
pub mod encoding;
pub mod flow;
pub mod learn;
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
