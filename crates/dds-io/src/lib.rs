//! The files of the DDS learner ([`dds`]): the learned model as
//! `model.npz` ([`model_file`]) and the learner's sufficient statistics as
//! a state file ([`state_file`]), both NumPy archives readable with plain
//! `np.load`, and the checked `.npy` / `.npz` reading under them ([`npy`],
//! [`npz`]): every length a file states is checked against the bytes it
//! has before anything is allocated, and every zip entry's CRC-32 is
//! verified.
//!
//! The learner crate itself does no I/O; this crate is what a Rust user of
//! `dds` (or the Python package) adds to save and load what it learned.
//! Writing is deterministic: the same model gives the same bytes.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod fit_file;
pub mod model_file;
pub mod npy;
pub mod npz;
pub mod state_file;
