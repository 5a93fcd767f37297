//! `DIFFEOLAB_MEMORY_LIMIT` through the CLI (issue 30, item 9): the small
//! experiment's learner needs about 36 MB (the estimate, with the frames it keeps); a limit below that is refused
//! before anything is built, naming the estimate, the limit, where the
//! limit came from and the key to lower; a limit above it runs; a limit
//! that is not a size is refused naming the variable and the valid form.

use super::s;
use crate::common::{bin, fixture};

fn run(limit: &str, out: &std::path::Path) -> std::process::Output {
    let f = fixture("small.toml");
    bin()
        .env("DIFFEOLAB_MEMORY_LIMIT", limit)
        .args([
            "run",
            s(&f),
            "--quiet",
            "--set",
            "duration_s=60",
            "--out",
            s(out),
        ])
        .output()
        .unwrap()
}

#[test]
fn the_memory_limit_variable_bounds_the_learner() {
    let t = tempfile::tempdir().unwrap();
    for limit in ["1M", "30M"] {
        let out = t.path().join(limit);
        let o = run(limit, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{limit}: {err}");
        let line = err.lines().find(|l| l.starts_with("error: ")).unwrap();
        for want in [
            "learner.search_radius_cells",
            "(DIFFEOLAB_MEMORY_LIMIT)",
            "use a smaller window",
        ] {
            assert!(line.contains(want), "{limit}: {line}");
        }
        // the estimate lies between the two limits below and the one above
        let need: f64 = line
            .split("would need ")
            .nth(1)
            .unwrap()
            .split(" MB")
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(30.0 < need && need < 64.0, "{line}");
        // K, M, G are powers of 1024; the message counts MB of 10⁶ bytes
        let shown = if limit == "1M" { "1.0 MB" } else { "31.5 MB" };
        assert!(line.contains(&format!("the limit is {shown}")), "{line}");
        assert!(!out.exists(), "nothing written");
    }
    let out = t.path().join("64M");
    let o = run("64M", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").is_file());
    let f = fixture("small.toml");
    let o = bin()
        .env("DIFFEOLAB_MEMORY_LIMIT", "lots")
        .args(["run", s(&f), "--quiet", "--out", s(&t.path().join("x"))])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("DIFFEOLAB_MEMORY_LIMIT = \"lots\"") && err.contains("K, M, G or T"),
        "{err}"
    );
}
