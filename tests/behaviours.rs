//! Behaviours users rely on that had no test of their own (issue 30,
//! "Behaviours with no test", items 3–5): the sweep's nuisance maps end
//! to end and `sweep --check`; what `merge` refuses; which commands adapt
//! the tuple interval when the motion leaves the search window; and item
//! 9's `DIFFEOLAB_MEMORY_LIMIT` through the CLI.

mod common;
#[path = "behaviours/interval.rs"]
mod interval;
#[path = "behaviours/memory.rs"]
mod memory;
#[path = "behaviours/merge.rs"]
mod merge;
#[path = "behaviours/sweep.rs"]
mod sweep;

use std::path::Path;

/// `p` as a `&str` argument.
fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Run the binary with `args`; its exit code and stderr.
fn exit(args: &[&str]) -> (Option<i32>, String) {
    let o = common::bin().args(args).output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Run `args`, require exit 2 with one `error:` line naming every one of
/// `names`; that line.
fn refused(args: &[&str], names: &[&str]) -> String {
    let (code, err) = exit(args);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error: ")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    for n in names {
        assert!(lines[0].contains(n), "does not name {n}: {}", lines[0]);
    }
    lines[0].to_string()
}
