//! `--set KEY=VALUE` overrides: a dotted key into the experiment file or,
//! with the prefix `scenario.`, into its scenario file, and a TOML value
//! (`[5, 5]`, `"u8"`, `0.2`, `true`; a bare word that is not TOML is taken
//! as a string). They are applied to the parsed table before it is
//! deserialised, so they are checked exactly like the file; an error they
//! cause names the flag.

use super::error::ConfigError;
use std::path::Path;

/// The file an override applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The experiment file (each run of a combined experiment; a sweep's
    /// base experiment).
    Experiment,
    /// Its scenario file (key prefix `scenario.`).
    Scenario,
}

/// One `--set KEY=VALUE`, parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The flag as given: `KEY=VALUE`.
    pub flag: String,
    /// The file it applies to.
    pub target: Target,
    /// The dotted key inside that file, split.
    pub path: Vec<String>,
    /// The value.
    pub value: toml::Value,
}

impl Override {
    /// Parse `KEY=VALUE`; a malformed flag is a [`ConfigError::Flag`].
    pub fn parse(flag: &str) -> Result<Override, ConfigError> {
        let bad = |m: &str| ConfigError::Flag {
            flag: flag.to_string(),
            message: m.to_string(),
        };
        let (key, value) = flag
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE, e.g. --set duration_s=300"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty; expected KEY=VALUE"));
        }
        let mut path: Vec<String> = key.split('.').map(|s| s.trim().to_string()).collect();
        if path.iter().any(|s| s.is_empty()) {
            return Err(bad("a dotted key has an empty part"));
        }
        if path.iter().any(|s| s.contains(['[', ']', '"', '\'', ' '])) {
            return Err(bad(
                "a key is dotted names (e.g. learner.search_radius_cells); indexing and quoting are not supported",
            ));
        }
        let target = if path[0] == "scenario" {
            path.remove(0);
            if path.is_empty() {
                return Err(bad(
                    "`scenario` alone is the scenario file's path; give a key inside it (scenario.robot.max_linear) or edit the file",
                ));
            }
            Target::Scenario
        } else {
            Target::Experiment
        };
        Ok(Override {
            flag: flag.to_string(),
            target,
            path,
            value: parse_value(value.trim()),
        })
    }

    /// Parse every flag, in order.
    pub fn parse_all(flags: &[String]) -> Result<Vec<Override>, ConfigError> {
        flags.iter().map(|f| Override::parse(f)).collect()
    }

    /// The dotted key inside its file.
    pub fn key(&self) -> String {
        self.path.join(".")
    }

    /// Set the value in `table`, creating missing tables on the way.
    pub fn apply(&self, table: &mut toml::Table) -> Result<(), ConfigError> {
        let mut t = table;
        for (k, part) in self.path[..self.path.len() - 1].iter().enumerate() {
            let entry = t
                .entry(part.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = match entry {
                toml::Value::Table(inner) => inner,
                other => {
                    return Err(ConfigError::Flag {
                        flag: self.flag.clone(),
                        message: format!(
                            "`{}` is a {}, not a table",
                            self.path[..=k].join("."),
                            other.type_str()
                        ),
                    });
                }
            };
        }
        t.insert(self.path[self.path.len() - 1].clone(), self.value.clone());
        Ok(())
    }

    /// Whether an error about `key` (`learner.search_radius_cells[0]`) is
    /// about this override's key.
    pub fn covers(&self, key: &str) -> bool {
        let own = self.key();
        key == own
            || key
                .strip_prefix(own.as_str())
                .is_some_and(|rest| rest.starts_with(['.', '[']))
    }
}

/// A value as TOML; a bare word that is not TOML is a string.
fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("the key just written"),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// The overrides of `target`.
pub fn of(overrides: &[Override], target: Target) -> Vec<&Override> {
    overrides.iter().filter(|o| o.target == target).collect()
}

/// An error of `file` caused by an override names the flag: the last of
/// `overrides` whose key covers the error's key, or lies inside the table
/// the error is about (`policy.min_hold_s` for an error about `policy`).
pub fn attribute(e: ConfigError, file: &Path, overrides: &[&Override]) -> ConfigError {
    let flag = match &e {
        ConfigError::Invalid { file: f, key, .. } if f == file => overrides
            .iter()
            .rev()
            .find(|o| o.covers(key) || o.key().starts_with(&format!("{key}.")))
            .map(|o| o.flag.clone()),
        _ => None,
    };
    match flag {
        Some(flag) => ConfigError::Override {
            flag,
            error: Box::new(e),
        },
        None => e,
    }
}

/// The flags as given, for the record ([`super::Single::overrides`]).
pub fn flags(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(|o| o.flag.clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(flag: &str) -> Override {
        Override::parse(flag).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn values_are_toml_and_bare_words_are_strings() {
        let o = parsed("learner.search_radius_cells=[5,5]");
        assert_eq!(o.target, Target::Experiment);
        assert_eq!(o.path, ["learner", "search_radius_cells"]);
        assert_eq!(o.value.to_string(), "[5, 5]");
        assert_eq!(parsed("duration_s=300").value, toml::Value::Integer(300));
        assert_eq!(parsed("x=0.2").value, toml::Value::Float(0.2));
        assert_eq!(parsed("x=true").value, toml::Value::Boolean(true));
        assert_eq!(parsed("x=\"u8\"").value, toml::Value::String("u8".into()));
        assert_eq!(parsed("x=u8").value, toml::Value::String("u8".into()));
        assert!(parsed("x=nan").value.as_float().unwrap().is_nan());
        assert_eq!(parsed("x=a=b").value, toml::Value::String("a=b".into()));
        let s = parsed("scenario.robot.max_linear=0.2");
        assert_eq!(s.target, Target::Scenario);
        assert_eq!(s.key(), "robot.max_linear");
    }

    #[test]
    fn malformed_flags_are_clear_errors() {
        for (flag, want) in [
            ("duration_s", "expected KEY=VALUE"),
            ("=3", "the key is empty"),
            ("learner..x=3", "empty part"),
            ("sensor.occlusions[0].range=3", "indexing"),
            ("scenario=x.toml", "give a key inside it"),
        ] {
            let e = Override::parse(flag).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("--set {flag}: ")) && e.contains(want),
                "{e}"
            );
        }
    }

    #[test]
    fn applying_sets_nested_keys_and_refuses_a_non_table() {
        let mut t: toml::Table = "seed = 3\n[learner]\nimages = \"f32\"\n".parse().unwrap();
        parsed("learner.images=u8").apply(&mut t).unwrap();
        parsed("policy.min_hold_s=1.5").apply(&mut t).unwrap();
        assert_eq!(t["learner"]["images"].as_str(), Some("u8"));
        assert_eq!(t["policy"]["min_hold_s"].as_float(), Some(1.5));
        let e = parsed("seed.x=1").apply(&mut t).unwrap_err().to_string();
        assert_eq!(e, "--set seed.x=1: `seed` is a integer, not a table");
    }

    #[test]
    fn errors_are_attributed_by_key() {
        let o = parsed("learner.search_radius_cells=[500,5]");
        assert!(o.covers("learner.search_radius_cells[0]"));
        assert!(o.covers("learner.search_radius_cells"));
        assert!(!o.covers("learner.search_radius_cells_x"));
        assert!(!o.covers("learner"));
    }
}
