//! A command of the alphabet: its two values, `u = (u0, u1)`.
//!
//! One place for how a command is written: `{}` gives `(a, b)` (reports,
//! tables, plots), `{:#}` gives `[a, b]` (as in the experiment files), and
//! a precision, `{:.3}`, gives short values: integers as integers, others
//! to that many decimals with trailing zeros dropped.
//!
//! ```
//! use dds::command::Command;
//! let u = Command::from([-1.0, 0.5]);
//! assert_eq!(u.to_string(), "(-1, 0.5)");
//! assert_eq!(format!("{u:#}"), "[-1, 0.5]");
//! assert_eq!(format!("{:.3}", Command([1.0 / 3.0, 2.0])), "(0.333, 2)");
//! assert_eq!(u.values(), [-1.0, 0.5]);
//! ```

use std::fmt;

/// A command: its two values.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(transparent)
)]
pub struct Command(pub [f64; 2]);

impl Command {
    /// Its values.
    pub fn values(self) -> [f64; 2] {
        self.0
    }
}

impl From<[f64; 2]> for Command {
    fn from(u: [f64; 2]) -> Self {
        Command(u)
    }
}

impl From<&[f64; 2]> for Command {
    fn from(u: &[f64; 2]) -> Self {
        Command(*u)
    }
}

impl From<Command> for [f64; 2] {
    fn from(u: Command) -> Self {
        u.0
    }
}

/// One value to `decimals` decimals, trailing zeros dropped; integers (below
/// 10^15) as integers.
fn short(v: f64, decimals: usize) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b] = self.0;
        let (open, close) = if f.alternate() {
            ('[', ']')
        } else {
            ('(', ')')
        };
        match f.precision() {
            Some(p) => write!(f, "{open}{}, {}{close}", short(a, p), short(b, p)),
            None => write!(f, "{open}{a}, {b}{close}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_as_the_reports_write_it() {
        let u = Command([0.0, -1.0]);
        assert_eq!(u.to_string(), "(0, -1)");
        assert_eq!(format!("{u:#}"), "[0, -1]");
        assert_eq!(
            format!("{}", Command([0.25, 1e20])),
            "(0.25, 100000000000000000000)"
        );
        assert_eq!(format!("{:.3}", Command([-0.0, 0.1])), "(0, 0.1)");
        assert_eq!(format!("{:.3}", Command([-0.0004, 2.5])), "(-0, 2.5)");
        assert_eq!(format!("{:#.3}", Command([0.12345, 7.0])), "[0.123, 7]");
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serialises_as_its_two_values() {
        let u = Command([0.5, -1.0]);
        let text = serde_json::to_string(&u).unwrap();
        assert_eq!(text, "[0.5,-1.0]");
        assert_eq!(serde_json::from_str::<Command>(&text).unwrap(), u);
        assert!(serde_json::from_str::<Command>("[0.5]").is_err());
        assert!(serde_json::from_str::<Command>("{\"0\": 0.5}").is_err());
    }
}
