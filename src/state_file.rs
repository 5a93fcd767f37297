//! Re-exported from the library crate [`dds_io`] (where the file format is
//! documented), so `diffeolab::state_file::…` keeps working.

pub use dds_io::state_file::*;
