//! f32 values written as f64 (as `serde_json::json!` writes them: the
//! f64 of the f32, e.g. `0.05000000074505806`); `null` (a non-finite
//! value) read back as +∞.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Values that widen to f64 for writing.
pub trait Wide: Sized {
    /// As written.
    type Out: Serialize + for<'de> Deserialize<'de>;
    /// Widen.
    fn widen(&self) -> Self::Out;
    /// Back.
    fn narrow(o: Self::Out) -> Self;
}

impl Wide for f32 {
    type Out = Option<f64>;
    fn widen(&self) -> Option<f64> {
        Some(*self as f64)
    }
    fn narrow(o: Option<f64>) -> f32 {
        o.map_or(f32::INFINITY, |v| v as f32)
    }
}

impl<T: Wide> Wide for Vec<T> {
    type Out = Vec<T::Out>;
    fn widen(&self) -> Self::Out {
        self.iter().map(Wide::widen).collect()
    }
    fn narrow(o: Self::Out) -> Self {
        o.into_iter().map(T::narrow).collect()
    }
}

pub fn serialize<T: Wide, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    v.widen().serialize(s)
}

pub fn deserialize<'de, T: Wide, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    T::Out::deserialize(d).map(T::narrow)
}
