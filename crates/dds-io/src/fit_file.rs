//! What `fit` records: its settings (what must agree between fit states to
//! merge them) and the model file of a fitted model, built in one place so
//! that `diffeolab fit` and the Python package's `fit` write the same bytes.

use crate::model_file::{LAYOUT, ModelFile};
use dds::fit::Wrap;
use dds::learn::{Aggregation, Model};
use serde_json::{Value, json};

/// The settings of one `fit`, as stored in its state's and model's `meta`.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSettings {
    /// Search radius (rows, columns), cells.
    pub search_radius: [usize; 2],
    /// Frames per tuple.
    pub interval: usize,
    /// Frames were 8-bit (the exact 8-bit learner).
    pub u8: bool,
    /// Which axes wrap.
    pub wrap: Wrap,
    /// Fewest tuples a command needs.
    pub min_tuples: u64,
    /// The structure's table method (its name).
    pub method: String,
    /// The structure rule's contrast.
    pub contrast: f64,
    /// How costs are pooled over neighbouring cells (`fit` of the CLI:
    /// none; recorded only when active, so the CLI's bytes stay the same).
    pub aggregation: Aggregation,
}

impl FitSettings {
    /// As JSON (the `settings` of a fit state's `meta.source`).
    pub fn json(&self) -> Value {
        let mut v = json!({
            "search_radius_cells": self.search_radius,
            "tuple_interval_frames": self.interval,
            "images": if self.u8 { "u8" } else { "f32" },
            "wrap": format!("{:?}", self.wrap),
            "min_tuples": self.min_tuples,
            "method": self.method,
            "contrast": self.contrast,
        });
        if let Aggregation::Box { radius } | Aggregation::Gaussian { radius } = self.aggregation {
            v["aggregation"] = json!(self.aggregation.name());
            v["aggregation_radius_cells"] = json!(radius);
        }
        v
    }
}

/// The model file of a model fitted with `settings` (as
/// [`FitSettings::json`]) from `source` (where the data came from).
pub fn fit_model_file(
    alphabet: &[Vec<f64>],
    model: &Model,
    settings: &Value,
    source: Value,
) -> ModelFile {
    let mut meta = json!({
        "format": "diffeolab-model",
        "source": source,
        "encoding": {"kind": "raw", "domain": model.domain},
        "learner": {
            "search_radius_cells": settings["search_radius_cells"],
            "tuple_interval_frames": settings["tuple_interval_frames"],
            "images": settings["images"],
        },
        "structure": {"method": settings["method"], "contrast": settings["contrast"]},
        "tau": model.tau(),
        "layout": LAYOUT,
    });
    for key in ["aggregation", "aggregation_radius_cells"] {
        if let Some(v) = settings.get(key) {
            meta["learner"][key] = v.clone();
        }
    }
    ModelFile {
        commands: alphabet.to_vec(),
        maps: model.maps.clone(),
        certainty: model.certainty.clone(),
        inverses: model.inverses.clone().zip(model.inverse_certainty.clone()),
        flows: model.flows.clone(),
        counts: model.counts.clone(),
        meta,
        geometry: Vec::new(),
    }
}
