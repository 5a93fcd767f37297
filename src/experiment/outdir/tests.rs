//! The refusals that the binary's tests cannot safely try on the real
//! filesystem: `--out /` and the paths that resolve to the root are
//! refused by the path alone, before anything is opened.

use super::*;

#[test]
fn the_root_is_refused_by_its_path() {
    for given in ["/", "//", "/.", "/tmp/..", "/../.."] {
        let p = resolve(Path::new(given)).unwrap();
        assert_eq!(p, Path::new("/"), "{given}");
        let e = refuse_precious(&p).unwrap_err();
        assert!(e.contains("is the root directory"), "{given}: {e}");
    }
    // a directory below it is not refused for being the root
    let d = tempfile::tempdir().unwrap();
    let p = resolve(&d.path().join("out")).unwrap();
    assert_eq!(refuse_precious(&p), Ok(()), "{}", p.display());
}
