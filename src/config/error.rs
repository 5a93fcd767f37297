//! The configuration error and its two helpers: a leaf, it imports nothing
//! else of the crate but the bounded reader's error.

use std::path::{Path, PathBuf};

/// A configuration error: file, key, value and the fix. Its message is
/// complete on one line: it has no [`std::error::Error::source`], so
/// `{:#}` (anyhow's chain) does not print the cause twice.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read (the OS error).
    Read {
        /// File.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not a regular file, too large, or not UTF-8.
    File {
        /// File.
        file: PathBuf,
        /// What is wrong.
        problem: crate::bounded::BoundedError,
    },
    /// TOML syntax, unknown key or wrong type (the parser names line and key).
    Parse {
        /// File.
        file: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// A value out of range or inconsistent.
    Invalid {
        /// File.
        file: PathBuf,
        /// Dotted key.
        key: String,
        /// The value found.
        value: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A malformed `--set` flag.
    Flag {
        /// The flag as given.
        flag: String,
        /// What is wrong.
        message: String,
    },
    /// An error caused by a `--set` flag.
    Override {
        /// The flag as given.
        flag: String,
        /// The error, as the file would give it.
        error: Box<ConfigError>,
    },
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigError::Read { file, source } => {
                write!(f, "{}: cannot read: {source}", file.display())
            }
            ConfigError::File { file, problem } => write!(f, "{}: {problem}", file.display()),
            ConfigError::Parse { file, message } => write!(f, "{}: {message}", file.display()),
            ConfigError::Invalid {
                file,
                key,
                value,
                message,
            } => write!(f, "{}: {key} = {value}: {message}", file.display()),
            ConfigError::Flag { flag, message } => write!(f, "--set {flag}: {message}"),
            ConfigError::Override { flag, error } => write!(f, "--set {flag}: {error}"),
        }
    }
}

impl std::error::Error for ConfigError {}

/// A value out of range or inconsistent: file, dotted key, value, what is wrong.
pub fn invalid(
    file: &Path,
    key: &str,
    value: impl std::fmt::Display,
    message: impl Into<String>,
) -> ConfigError {
    ConfigError::Invalid {
        file: file.to_path_buf(),
        key: key.to_string(),
        value: value.to_string(),
        message: message.into(),
    }
}

/// A number as a user wrote it, short: 1e308 rather than 309 digits.
pub fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}
