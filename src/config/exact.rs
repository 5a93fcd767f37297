//! Fixed-length arrays read exactly. Serde reads `[T; N]` from the first N
//! elements of a longer array and drops the rest without a word, so
//! `commands = [[1, 0, 5]]` would be read as `[1, 0]` and a 3×3 matrix as
//! its top-left 2×2. Each fixed-length field of the config files is read
//! through [`opt`] (or [`req`]), which first checks every array's length
//! against the field's type ([`Shaped`]).

use serde::de::{DeserializeOwned, Error};
use serde::{Deserialize, Deserializer};

/// A type whose fixed-size arrays a TOML value must match in length.
pub trait Shaped {
    /// `Err` names the first array whose length differs ("has 3 elements
    /// where exactly 2 are expected").
    fn check(v: &toml::Value) -> Result<(), String>;
}

impl Shaped for f64 {
    fn check(_: &toml::Value) -> Result<(), String> {
        Ok(())
    }
}

impl Shaped for i64 {
    fn check(_: &toml::Value) -> Result<(), String> {
        Ok(())
    }
}

impl<T: Shaped, const N: usize> Shaped for [T; N] {
    fn check(v: &toml::Value) -> Result<(), String> {
        let Some(a) = v.as_array() else {
            return Ok(()); // not an array: serde says what is wrong
        };
        if a.len() != N {
            return Err(format!(
                "`{}` has {} element(s) where exactly {N} are expected",
                short(v),
                a.len()
            ));
        }
        a.iter().try_for_each(T::check)
    }
}

impl<T: Shaped> Shaped for Vec<T> {
    fn check(v: &toml::Value) -> Result<(), String> {
        v.as_array()
            .map_or(Ok(()), |a| a.iter().try_for_each(T::check))
    }
}

/// The value as written, at most 60 characters.
fn short(v: &toml::Value) -> String {
    let s = v.to_string();
    if s.chars().count() <= 60 {
        s
    } else {
        s.chars().take(57).collect::<String>() + "..."
    }
}

/// A required field of shape `T`.
pub fn req<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Shaped + DeserializeOwned,
{
    let v = toml::Value::deserialize(d)?;
    T::check(&v).map_err(D::Error::custom)?;
    T::deserialize(v).map_err(D::Error::custom)
}

/// An optional field of shape `T` (use with `#[serde(default)]`).
pub fn opt<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Shaped + DeserializeOwned,
{
    req(d).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Debug)]
    struct F {
        #[serde(default, deserialize_with = "opt")]
        pair: Option<[f64; 2]>,
        #[serde(default, deserialize_with = "req")]
        pairs: Vec<[[f64; 2]; 2]>,
    }

    fn parse(text: &str) -> Result<F, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }

    #[test]
    fn arrays_of_the_wrong_length_are_refused_not_cut() {
        let f = parse("pair = [1.0, 2.0]\npairs = [[[1.0, 0.0], [0.0, 1.0]]]\n").unwrap();
        assert_eq!(f.pair, Some([1.0, 2.0]));
        assert_eq!(f.pairs.len(), 1);
        assert!(parse("").unwrap().pair.is_none());
        let e = parse("pair = [1.0, 2.0, 3.0]\n").unwrap_err();
        assert!(
            e.contains("`[1.0, 2.0, 3.0]` has 3 element(s) where exactly 2 are expected"),
            "{e}"
        );
        let e =
            parse("pairs = [[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]]\n").unwrap_err();
        assert!(e.contains("has 3 element(s) where exactly 2"), "{e}");
        let e = parse("pair = [1.0]\n").unwrap_err();
        assert!(e.contains("has 1 element(s)"), "{e}");
    }
}
