//! Re-exported from the library crate [`dds_io`].

pub use dds_io::npy::*;
