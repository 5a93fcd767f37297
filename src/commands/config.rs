//! `diffeolab config keys [SECTION]`: every configuration key with its
//! type, default, valid range and meaning, from the table the checks take
//! their ranges from ([`diffeolab::config::keys`]).

use anyhow::{Result, bail};
use clap::{Subcommand, ValueEnum};
use diffeolab::config::keys;

/// `config` subcommands.
#[derive(Subcommand)]
pub enum ConfigCommand {
    /// Print every key of the experiment, scenario and sweep files: type,
    /// default, valid values, meaning. The ranges are the ones the checks
    /// apply (one table serves both).
    Keys {
        /// Only this section: experiment (the top-level keys), sweep,
        /// world, robot, sensor, policy, popcode, learner, structure,
        /// expected, paper, prediction, planning, log, odometry, variant, …
        section: Option<String>,
        /// text (default) or markdown (the tables of docs/config-keys.md).
        #[arg(long, value_enum, default_value_t = KeysFormat::Text)]
        format: KeysFormat,
    },
}

/// How `config keys` writes.
#[derive(Clone, Copy, ValueEnum)]
pub enum KeysFormat {
    /// One key a line.
    Text,
    /// Markdown tables.
    Markdown,
}

/// Run a `config` subcommand.
pub fn config(c: ConfigCommand) -> Result<bool> {
    match c {
        ConfigCommand::Keys { section, format } => {
            let selected = match keys::select(section.as_deref()) {
                Ok(k) => k,
                Err(e) => bail!("config keys: {e}"),
            };
            let format = match format {
                KeysFormat::Text => keys::Format::Text,
                KeysFormat::Markdown => keys::Format::Markdown,
            };
            print!("{}", keys::render(&selected, format));
            Ok(true)
        }
    }
}
