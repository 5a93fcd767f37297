//! Tests of sweep files: every rule's error, bounds, mapped values.

use super::*;

fn error(variant: &str) -> String {
    let d = tempfile::tempdir().unwrap();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/unicycle.toml");
    let p = d.path().join("s.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"s\"\nexperiment = \"{}\"\n[[variant]]\nname = \"v\"\n{variant}\n",
            base.display()
        ),
    )
    .unwrap();
    match load_sweep(&p, None) {
        Err(e) => e.to_string(),
        Ok(_) => "(accepted)".into(),
    }
}

#[test]
fn coefficients_are_finite_and_bounded() {
    let cases = [
        (
            "commands = { linear = [[1e308, 0], [0, 1]] }",
            "variant[0].commands.linear[0][0] = 1e308: ",
        ),
        (
            "commands = { linear = [[1, 0], [0, nan]] }",
            "variant[0].commands.linear[1][1] = NaN: variant \"v\": must be a finite number",
        ),
        (
            "observations = { map = \"affine\", scale = 1e308 }",
            "variant[0].observations.scale = 1e308: ",
        ),
        (
            "observations = { map = \"affine\", scale = 1e-300 }",
            "variant[0].observations.scale = 0.000000",
        ),
        (
            "observations = { map = \"affine\", scale = 1, offset = -inf }",
            "variant[0].observations.offset = -inf",
        ),
        (
            "observations = { map = \"fold\", at = 1e300 }",
            "variant[0].observations.at",
        ),
        (
            "observations = { map = \"sine\", period = 1e-300 }",
            "variant[0].observations.period",
        ),
        (
            "domain = { beam_warp = nan }",
            "variant[0].domain.beam_warp = NaN",
        ),
    ];
    for (variant, want) in cases {
        let e = error(variant);
        assert!(e.contains("s.toml: ") && e.contains(want), "{variant}: {e}");
    }
    assert_eq!(
        error("commands = { linear = [[1, -1], [1, 1]] }"),
        "(accepted)"
    );
}

#[test]
fn mapped_values_must_be_finite() {
    // a big but valid coefficient on a mixing that maps commands far
    // beyond the bound is reported with the command
    let e = error("commands = { linear = [[1e6, 1e6], [0, 1]] }");
    assert!(
        e.contains("variant[0].commands")
            && e.contains("command [-1.0, -1.0] maps to [-2000000.0, -1.0]"),
        "{e}"
    );
}

#[test]
fn sweep_files_are_read_bounded() {
    let e = load_sweep(Path::new("/dev/zero"), None)
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        e,
        "/dev/zero: cannot read: not a regular file (it is a device); give a file"
    );
    assert!(!is_sweep_file(Path::new("/dev/zero")));
}
