//! Model files: `run` writes model.npz, `analyse` reproduces the run's
//! tables and structure from it alone, `fit` learns from any data, and the
//! Python example reads a model with plain NumPy.

mod common;
use common::{bin, fixture, ok};
use std::path::Path;
use std::process::Command;

#[test]
fn analyse_reproduces_the_runs_tables_and_structure() {
    let d = tempfile::tempdir().unwrap();
    let run = d.path().join("run");
    ok([
        "run",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([run.to_str().unwrap().to_string()]));
    let model = run.join("model.npz");
    assert!(model.is_file());
    let an = d.path().join("an");
    ok([
        "analyse",
        model.to_str().unwrap(),
        "--out",
        an.to_str().unwrap(),
    ]);
    for f in ["distance.csv", "anti_distance.csv"] {
        assert_eq!(
            std::fs::read(run.join(f)).unwrap(),
            std::fs::read(an.join(f)).unwrap(),
            "{f}"
        );
    }
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, b) = (
        read(&run.join("summary.json")),
        read(&an.join("summary.json")),
    );
    for k in [
        "commands",
        "null_commands",
        "redundant_groups",
        "reversible_pairs",
        "method",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    for (m, x) in a["methods"].as_object().unwrap() {
        for k in [
            "distance",
            "anti_distance",
            "identity_distance",
            "reversible_pairs",
        ] {
            assert_eq!(x[k], b["methods"][m][k], "{m} {k}");
        }
    }
    // another method and a bad flag
    ok([
        "analyse",
        model.to_str().unwrap(),
        "--out",
        an.to_str().unwrap(),
        "--method",
        "weighted",
    ]);
    let st = bin()
        .args([
            "analyse",
            model.to_str().unwrap(),
            "--out",
            an.to_str().unwrap(),
            "--contrast",
            "0.5",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("--contrast 0.5"));
    let st = bin()
        .args(["analyse", fixture("small.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("not an .npz"));
}

#[test]
fn predict_with_a_saved_model_equals_predicting_after_learning() {
    let d = tempfile::tempdir().unwrap();
    let small = fixture("small.toml");
    let small = small.to_str().unwrap();
    let run = d.path().join("run");
    ok(["run", small, "--quiet", "--out", run.to_str().unwrap()]);
    let model = run.join("model.npz");
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let cmds = "0,1 1,0 -1,1 0,1";
    ok([
        "predict",
        small,
        "--commands",
        cmds,
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    ok([
        "predict",
        small,
        "--commands",
        cmds,
        "--quiet",
        "--out",
        b.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
    ]);
    for f in ["prediction.json", "prediction.png"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // a model of another experiment is refused by name
    let cam = d.path().join("cam");
    ok([
        "run",
        fixture("camera-small.toml").to_str().unwrap(),
        "--quiet",
        "--out",
        cam.to_str().unwrap(),
    ]);
    let st = bin()
        .args(["predict", small, "--commands", "0,1", "--quiet", "--out"])
        .arg(d.path().join("c"))
        .arg("--model")
        .arg(cam.join("model.npz"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("learned by experiment"));
}

#[test]
fn fit_rejects_bad_data_by_name() {
    let d = tempfile::tempdir().unwrap();
    let frames = d.path().join("f.npy");
    let cmds = d.path().join("c.csv");
    std::fs::write(&frames, b"not npy").unwrap();
    std::fs::write(&cmds, "1,2\n").unwrap();
    let out = d.path().join("out");
    let st = bin()
        .args([
            "fit",
            "--frames",
            frames.to_str().unwrap(),
            "--commands",
            cmds.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("f.npy") && err.contains("not a NumPy .npy file"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn the_python_example_fits_known_shifts() {
    if !common::have_numpy("the Python example") {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/fit_shifts.py");
    let st = Command::new("python3")
        .arg(script)
        .args(["--diffeolab", env!("CARGO_BIN_EXE_diffeolab"), "--out"])
        .arg(d.path())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&st.stdout);
    assert!(
        st.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_eq!(out.matches("on 100.0 % of cells").count(), 4, "{out}");
    assert!(out.contains("null commands: [[0, 0]]"), "{out}");
}

/// Frames of a scene on a 16 × 20 torus moved by a known shift per command
/// (command k of `SHIFTS` held 5 frames in turn), as frames.npy and
/// commands.csv in `dir`; `seed` picks the scene.
fn shifted_frames(dir: &Path, seed: u64, t: usize) -> (String, String) {
    use dds::diffeo::Diffeo;
    use dds::domain::Domain;
    use npyz::WriterBuilder;
    const SHIFTS: [(i32, i32); 3] = [(0, 0), (0, 2), (1, 0)];
    let d = Domain::new_2d(16, true, 20, true);
    let mut y = dds::synthetic::random_image(d, seed);
    let (mut values, mut rows) = (Vec::new(), String::from("v,w\n"));
    for k in 0..t {
        values.extend_from_slice(&y);
        let j = (k / 5) % SHIFTS.len();
        rows.push_str(&format!("{j},0\n"));
        let (dr, dc) = SHIFTS[j];
        y = Diffeo::translation(d, dr, dc).apply(&y);
    }
    let frames = dir.join(format!("frames{seed}.npy"));
    let f = std::fs::File::create(&frames).unwrap();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[t as u64, 16, 20])
        .writer(std::io::BufWriter::new(f))
        .begin_nd()
        .unwrap();
    w.extend(values).unwrap();
    w.finish().unwrap();
    let cmds = dir.join(format!("commands{seed}.csv"));
    std::fs::write(&cmds, rows).unwrap();
    (frames.display().to_string(), cmds.display().to_string())
}

#[test]
fn fit_states_of_two_recordings_merge_in_any_order_to_one_model() {
    let t = tempfile::tempdir().unwrap();
    let d = |s: &str| t.path().join(s).display().to_string();
    let fit = |seed: u64, extra: &[&str]| {
        let (frames, cmds) = shifted_frames(t.path(), seed, 90);
        let (out, state) = (d(&format!("fit{seed}")), d(&format!("state{seed}.npz")));
        let mut args = vec![
            "fit",
            "--frames",
            &frames,
            "--commands",
            &cmds,
            "--wrap",
            "both",
        ];
        args.extend(["--search-radius", "2,3", "--out", &out, "--state", &state]);
        args.extend(extra);
        ok(&args);
        state
    };
    let (a, b) = (fit(1, &[]), fit(2, &[]));
    ok(["merge", &a, &b, "--out", &d("ab")]);
    ok(["merge", &b, &a, "--out", &d("ba")]);
    for f in ["model.npz", "state.npz", "summary.json", "distance.csv"] {
        let x = std::fs::read(Path::new(&d("ab")).join(f)).unwrap();
        assert!(
            x == std::fs::read(Path::new(&d("ba")).join(f)).unwrap(),
            "{f}"
        );
    }
    let s: serde_json::Value = common::read(&Path::new(&d("ab")).join("summary.json"));
    let one: serde_json::Value = common::read(&Path::new(&d("fit1")).join("summary.json"));
    let counts = |v: &serde_json::Value| -> Vec<u64> {
        serde_json::from_value(v["counts"].clone()).unwrap()
    };
    let both: Vec<u64> = counts(&one).iter().map(|c| 2 * c).collect();
    assert_eq!(counts(&s), both, "the counts of both recordings add up");
    assert_eq!(s["frames"], 180);
    assert_eq!(s["null_commands"], serde_json::json!([[0, 0]]));
    // the fit report says why (issue 31)
    let md = std::fs::read_to_string(Path::new(&d("fit1")).join("report.md")).unwrap();
    assert!(
        md.contains("## Why this structure")
            && md.contains("at least the contrast: those are null")
            && md.contains("**Reversible pairs.**"),
        "{md}"
    );
    // another search radius: refused, naming the settings
    let c = fit(3, &["--interval", "2"]);
    let st = bin()
        .args(["merge", &a, &c, "--out", &d("ac")])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{e}");
    assert!(
        e.contains("other settings") && e.contains("tuple_interval_frames"),
        "{e}"
    );
}

/// The layouts README (Model files) and `src/state_file.rs` document,
/// read with plain NumPy from the files `run` writes: every array's name,
/// shape and dtype, and the meta JSON.
#[test]
fn model_and_state_layouts_read_from_numpy_as_documented() {
    if !common::have_numpy("the model.npz and state layouts from NumPy") {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let run = d.path().join("run");
    let state = d.path().join("state.npz");
    ok([
        "run",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--out",
        run.to_str().unwrap(),
        "--state",
        state.to_str().unwrap(),
    ]);
    const CHECK: &str = r#"
import json, sys
import numpy as np
m = np.load(sys.argv[1])
s = np.load(sys.argv[2])
def want(z, name, shape, dtype):
    a = z[name]
    assert a.shape == shape, (name, a.shape, shape)
    assert a.dtype == np.dtype(dtype), (name, a.dtype, dtype)
    return a
n, dims = m["commands"].shape
H, W = (int(x) for x in m["domain_shape"])
want(m, "commands", (n, dims), "float64")
want(m, "domain_shape", (2,), "int64")
want(m, "domain_wraps", (2,), "uint8")
phi = want(m, "phi", (n, H, W, 2), "int32")
assert (phi >= 0).all() and (phi[..., 0] < H).all() and (phi[..., 1] < W).all()
for k in ["gamma", "certainty", "gamma_inverse", "certainty_inverse"]:
    want(m, k, (n, H, W), "float32")
want(m, "phi_inverse", (n, H, W, 2), "int32")
want(m, "flow", (n, H, W, 2), "float32")
counts = want(m, "counts", (n,), "uint64")
assert (counts > 0).all()
assert list(want(m, "format_version", (1,), "int64")) == [1]
assert m["meta"].shape == (1,) and m["meta"].dtype.kind == "U"
meta = json.loads(str(m["meta"][0]))
assert meta["experiment"] == "small", meta
# the state: sums (n, H, W, 2R+1, 2C+1) float32 for the f32 learner
sums = s["sums"]
assert sums.dtype == np.float32 and sums.ndim == 5, (sums.dtype, sums.shape)
assert sums.shape[:3] == (n, H, W) and sums.shape[3] % 2 == 1 and sums.shape[4] % 2 == 1, sums.shape
want(s, "counts", (n,), "uint64")
assert (s["counts"] == counts).all()
want(s, "inverse_sums", sums.shape, "float32")
want(s, "inverse_counts", (n,), "uint64")
assert (s["commands"] == m["commands"]).all() and s["commands"].dtype == np.float64
assert (s["domain_shape"] == m["domain_shape"]).all() and s["domain_wraps"].dtype == np.uint8
t = s["trajectory"]
assert t.dtype == np.float32 and t.ndim == 2 and t.shape[1] == 2 and t.shape[0] > 0, t.shape
assert s["sample_readings"].dtype == np.float32 and s["sample_readings"].ndim == 1
assert list(want(s, "format_version", (1,), "int64")) == [1]
smeta = json.loads(str(s["meta"][0]))
assert smeta["format"] == "diffeolab-state", smeta
# the README's example
mean_cost = sums / s["counts"][:, None, None, None, None]
assert np.isfinite(mean_cost).all() and (mean_cost >= 0).all()
print("layouts ok", n, H, W, sums.shape)
"#;
    let st = Command::new("python3")
        .args(["-c", CHECK])
        .arg(run.join("model.npz"))
        .arg(&state)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&st.stdout);
    assert!(
        st.status.success() && out.contains("layouts ok"),
        "{out}\n{}",
        String::from_utf8_lossy(&st.stderr)
    );
}

/// A state records its inputs' paths normalised (issue 31): the same fit
/// named by absolute or by relative paths writes the same state, so a
/// merge does not depend on how its shards were named.
#[test]
fn states_record_the_same_path_however_the_inputs_are_named() {
    let t = tempfile::tempdir().unwrap();
    let (frames, cmds) = shifted_frames(t.path(), 1, 90);
    let state = |name: &str, frames: &str, cmds: &str| {
        let st = bin()
            .current_dir(t.path())
            .args([
                "fit",
                "--frames",
                frames,
                "--commands",
                cmds,
                "--wrap",
                "both",
            ])
            .args(["--search-radius", "2,3", "--out", name, "--state"])
            .arg(format!("{name}.npz"))
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        std::fs::read(t.path().join(format!("{name}.npz"))).unwrap()
    };
    let abs = state("abs", &frames, &cmds);
    let file = |p: &str| {
        Path::new(p)
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string()
    };
    let rel = state("rel", &format!("./{}", file(&frames)), &file(&cmds));
    assert!(
        abs == rel,
        "the states differ by how their inputs were named"
    );
}
