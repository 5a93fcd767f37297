//! A sensor preset set from the command line against the scenario's own
//! keys: `--set scenario.sensor.preset=…` keeps every key the scenario file
//! writes beside the preset, and the user is told which ones.

use super::overrides::Override;
use std::path::Path;

/// The sensor keys a preset gives a value of its own.
pub const PRESET_KEYS: [&str; 10] = [
    "fov_deg",
    "rays",
    "min_range",
    "max_range",
    "noise_std",
    "noise_proportional",
    "dropout",
    "no_return",
    "angular_jitter_deg",
    "occlusions",
];

/// With `--set scenario.sensor.preset=…`: the keys of the scenario file's
/// `[sensor]` (text `text`) that a preset sets too and that no `--set`
/// gives, as `key = value`; each keeps the file's value over the preset's
/// (empty without a preset override).
pub fn preset_shadowed(text: &str, overrides: &[&Override]) -> Vec<String> {
    let sets = |k: &[&str]| overrides.iter().any(|o| o.path == k);
    if !sets(&["sensor", "preset"]) {
        return vec![];
    }
    let Ok(t) = text.parse::<toml::Table>() else {
        return vec![];
    };
    let Some(sensor) = t.get("sensor").and_then(|s| s.as_table()) else {
        return vec![];
    };
    PRESET_KEYS
        .iter()
        .filter(|k| !sets(&["sensor", k]))
        .filter_map(|k| sensor.get(*k).map(|v| format!("sensor.{k} = {v}")))
        .collect()
}

/// The warning for [`preset_shadowed`] keys of scenario file `path`.
pub fn preset_warning(path: &Path, overrides: &[&Override]) -> Option<String> {
    let text = super::read::read_config_text(path).ok()?;
    let keys = preset_shadowed(&text, overrides);
    (!keys.is_empty()).then(|| {
        format!(
            "--set scenario.sensor.preset: {} sets {} itself, which override the preset's own value{}; `--set scenario.sensor.KEY=…` for each, or remove it from the file, to use the preset's",
            path.display(),
            keys.join(", "),
            if keys.len() > 1 { "s" } else { "" }
        )
    })
}
