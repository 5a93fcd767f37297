//! How raw sensor readings become the image the learner sees: the
//! population code for range-finders (Section V), or the readings as they
//! are, on the sensor's own 1D or 2D domain (camera, field sampler).

use crate::domain::Domain;
use crate::popcode::PopCode;

/// An observation encoding.
#[derive(Clone, Debug, PartialEq)]
pub enum Encoding {
    /// 1D readings → 2D population-code image.
    PopCode(PopCode),
    /// Readings used as they are, on this domain (`domain.len()` readings).
    Raw(Domain),
}

impl Encoding {
    /// The domain of the encoded image.
    pub fn domain(&self) -> Domain {
        match self {
            Encoding::PopCode(p) => p.domain(),
            Encoding::Raw(d) => *d,
        }
    }

    /// Encode readings into `out`.
    pub fn encode(&self, readings: &[f32], out: &mut Vec<f32>) {
        match self {
            Encoding::PopCode(p) => p.encode(readings, out),
            Encoding::Raw(d) => {
                assert_eq!(
                    readings.len(),
                    d.len(),
                    "reading count must match the domain"
                );
                out.clear();
                out.extend_from_slice(readings);
            }
        }
    }
}
