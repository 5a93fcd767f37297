//! Tables and structure from a model file alone (`diffeolab analyse`).

use super::pipeline::Analysis;
use crate::model_file::ModelFile;
use dds::learn::Model;
use dds::structure::{self, Method, Structure};

/// The learner's model of a model file (Γ scale from its metadata).
pub fn model_of(m: &ModelFile) -> Model {
    m.model()
}

/// Tables and structure by every method the model supports (the
/// learned-inverse methods need its inverses), graded against `expected`
/// when given.
pub fn analyse(m: &ModelFile, contrast: f64, expected: Option<&Structure>) -> Vec<Analysis> {
    let model = model_of(m);
    Method::ALL
        .iter()
        .filter_map(|&method| {
            let tables = model.tables(method)?;
            let structure = structure::detect(&tables, contrast);
            Some(Analysis {
                method,
                matches_expected: expected.is_some_and(|e| *e == structure),
                tables,
                structure,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{check, pipeline};
    use std::path::Path;

    #[test]
    fn a_saved_model_gives_the_runs_tables_and_structure_exactly() {
        let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
        let loaded = check::load_experiment(&fixture).unwrap();
        let check::Experiment::Single(exp) = crate::experiment::real::measure(loaded).unwrap()
        else {
            panic!("single")
        };
        let o = pipeline::run(&exp, |_| {}).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("model.npz");
        crate::experiment::output::model_file(&exp, &o)
            .write(&p)
            .unwrap();
        let back = ModelFile::read(&p).unwrap();
        let got = analyse(&back, exp.contrast, Some(&exp.expected));
        assert_eq!(got.len(), o.analyses.len());
        for (a, b) in got.iter().zip(&o.analyses) {
            assert_eq!(a.method, b.method);
            assert_eq!(a.structure, b.structure);
            assert_eq!(a.matches_expected, b.matches_expected);
            let bits =
                |m: &Vec<Vec<f64>>| m.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&a.tables.distance),
                bits(&b.tables.distance),
                "{:?}",
                a.method
            );
            assert_eq!(bits(&a.tables.anti_distance), bits(&b.tables.anti_distance));
            assert_eq!(a.tables.identity, b.tables.identity);
        }
    }
}
