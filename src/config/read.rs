//! Reading a config file's text and parsing its TOML, errors on one line.

use super::error::ConfigError;
use super::overrides::Override;
use std::path::Path;

/// A config file's text, read with [`crate::bounded::read_text`]: a regular
/// file of at most [`crate::bounded::MAX_CONFIG_BYTES`] of UTF-8.
pub(crate) fn read_config_text(path: &Path) -> Result<String, ConfigError> {
    use crate::bounded::{BoundedError, MAX_CONFIG_BYTES, read_text};
    read_text(path, MAX_CONFIG_BYTES).map_err(|e| match e {
        BoundedError::Io(source) => ConfigError::Read {
            file: path.to_path_buf(),
            source,
        },
        problem => ConfigError::File {
            file: path.to_path_buf(),
            problem,
        },
    })
}

pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: one_line_toml_error(&e, text),
    })
}

/// A TOML error on one line: "line L, column C: `the line`: what is wrong".
pub(crate) fn one_line_toml_error(e: &toml::de::Error, text: &str) -> String {
    let what = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return what;
    };
    let at = span.start.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |p| p + 1);
    let line_end = text[at..].find('\n').map_or(text.len(), |p| at + p);
    let line_no = text[..at].matches('\n').count() + 1;
    let column = text[line_start..at].chars().count() + 1;
    let shown: String = text[line_start..line_end]
        .trim()
        .chars()
        .take(120)
        .collect();
    format!("line {line_no}, column {column}: `{shown}`: {what}")
}

/// Parse `text` with `overrides` applied to its table first. Without
/// overrides this is [`parse_toml`]. With them, a deserialisation error
/// (unknown key, wrong type, missing key) that the file alone does not
/// have names the first flag that brings it in.
pub(crate) fn parse_toml_with<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
    overrides: &[&Override],
) -> Result<T, ConfigError> {
    if overrides.is_empty() {
        return parse_toml(path, text);
    }
    let base: toml::Table = parse_toml(path, text)?;
    let mut table = base.clone();
    for o in overrides {
        o.apply(&mut table)?;
    }
    let e = match from_table::<T>(path, table) {
        Ok(t) => return Ok(t),
        Err(e) => e,
    };
    if from_table::<T>(path, base.clone()).is_err() {
        return Err(e);
    }
    let mut table = base;
    for o in overrides {
        o.apply(&mut table)?;
        if let Err(e) = from_table::<T>(path, table.clone()) {
            return Err(ConfigError::Override {
                flag: o.flag.clone(),
                error: Box::new(e),
            });
        }
    }
    Err(e)
}

/// Deserialise a table; the error on one line, naming the file.
fn from_table<T: serde::de::DeserializeOwned>(
    path: &Path,
    table: toml::Table,
) -> Result<T, ConfigError> {
    table
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::Parse {
            file: path.to_path_buf(),
            message: e.message().trim().replace('\n', "; "),
        })
}
