//! diffeolab's simulator: seeded polygon worlds with walking pedestrians
//! and pushable boxes on rapier2d physics, unicycle, car-like and
//! differential-drive robots, range-finder, camera, 2D camera and
//! field-sampler sensors, the exploration policy, and the simulation log
//! format. It
//! depends on the learner library only for the sensel domain.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod bounded;
pub mod dynamics;
pub mod logfile;
pub mod physics;
pub mod policy;
mod raycast;
pub mod sensor;
pub mod simulator;
pub mod world;
