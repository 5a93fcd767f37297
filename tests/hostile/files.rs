//! Hostile binary input files: `.npy` frames, `model.npz` and learner
//! states forged from a real run's files (issue 32: header-length bombs,
//! truncation, Fortran order, compressed archives, non-finite or
//! inconsistent arrays, metadata that disagrees with the arrays, a state
//! given twice). Each case has its own exit status; a refusal is exit 2
//! with one error line naming the file and what is wrong, never a panic.

use crate::common::{bin, fixture};
use dds::learn::LearnerState;
use diffeolab::model_file::ModelFile;
use diffeolab::state_file::StateFile;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Address space of each case, KiB (4 GiB, as the probe ran).
const MEMORY_LIMIT_KB: u64 = 4 << 20;

/// A run of small.toml (300 s) with its model and state, made once.
fn base() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let t = tempfile::tempdir().unwrap();
        let (code, err) = exit(&[
            "run",
            fixture("small.toml").to_str().unwrap(),
            "--set",
            "duration_s=300",
            "--quiet",
            "--state",
            t.path().join("st.npz").to_str().unwrap(),
            "--out",
            t.path().join("run").to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{err}");
        t
    })
    .path()
}

fn model() -> PathBuf {
    base().join("run/model.npz")
}

fn state() -> PathBuf {
    base().join("st.npz")
}

/// Run the binary under the address-space limit: exit code and stderr;
/// a panic or abort fails the test.
fn exit(args: &[&str]) -> (Option<i32>, String) {
    let st = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KB}; exec \"$0\" \"$@\""))
        .arg(bin().get_program())
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr).to_string();
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "{args:?}: {err}"
    );
    assert!(
        !matches!(st.status.code(), Some(101) | None),
        "{args:?}: {err}"
    );
    (st.status.code(), err)
}

/// Exit 2 with one `error:` line naming each of `names`; the line.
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

fn accepted(args: &[&str]) -> String {
    let (code, err) = exit(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A version-1 `.npy` of raw little-endian `data`.
fn npy(descr: &str, fortran: bool, shape: &[u64], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let tuple = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let order = if fortran { "True" } else { "False" };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {tuple}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend_from_slice(&(h.len() as u16).to_le_bytes());
    v.extend_from_slice(h.as_bytes());
    v.extend_from_slice(data);
    v
}

/// The descr, shape and C-order data bytes of a version-1 `.npy`.
fn parse_npy(b: &[u8]) -> (String, Vec<u64>, Vec<u8>) {
    let f = npyz::NpyFile::new(b).unwrap();
    let at = 10 + u16::from_le_bytes([b[8], b[9]]) as usize;
    let descr = f.dtype().descr().trim_matches('\'').to_string();
    (descr, f.shape().to_vec(), b[at..].to_vec())
}

/// `data` (C order, `item` bytes each) in Fortran order.
fn to_fortran(shape: &[u64], item: usize, data: &[u8]) -> Vec<u8> {
    let n = data.len() / item;
    let mut out = vec![0u8; data.len()];
    for c in 0..n {
        let (mut rest, mut f, mut stride) = (c, 0usize, 1usize);
        let mut index = vec![0usize; shape.len()];
        for j in (0..shape.len()).rev() {
            index[j] = rest % shape[j] as usize;
            rest /= shape[j] as usize;
        }
        for j in 0..shape.len() {
            f += index[j] * stride;
            stride *= shape[j] as usize;
        }
        out[f * item..(f + 1) * item].copy_from_slice(&data[c * item..(c + 1) * item]);
    }
    out
}

/// Copy the archive `src` to `dst`, each entry through `edit` (which drops
/// it by returning nothing), stored or deflated.
fn rewrite_npz(
    src: &Path,
    dst: &Path,
    deflate: bool,
    mut edit: impl FnMut(&str, Vec<u8>) -> Vec<u8>,
) {
    use std::io::{Read, Write};
    let mut a = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    let method = if deflate {
        zip::CompressionMethod::Deflated
    } else {
        zip::CompressionMethod::Stored
    };
    for i in 0..a.len() {
        let mut e = a.by_index(i).unwrap();
        let name = e.name().unwrap().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        let bytes = edit(&name, bytes);
        if bytes.is_empty() {
            continue;
        }
        let opts = zip::write::SimpleFileOptions::default().compression_method(method);
        w.start_file(name.as_str(), opts).unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
}

/// A copy of the run's state, changed by `f`.
fn forged_state(dir: &Path, name: &str, f: impl FnOnce(&mut StateFile)) -> PathBuf {
    let mut st = StateFile::read(&state()).unwrap();
    f(&mut st);
    let p = dir.join(name);
    st.write(&p).unwrap();
    p
}

/// A copy of the run's model, changed by `f`.
fn forged_model(dir: &Path, name: &str, f: impl FnOnce(&mut ModelFile)) -> PathBuf {
    let mut m = ModelFile::read(&model()).unwrap();
    f(&mut m);
    let p = dir.join(name);
    m.write(&p).unwrap();
    p
}

/// The state's forward counts changed by `f` (the sums kept).
fn with_counts(st: &mut StateFile, f: impl FnOnce(&mut Vec<u64>)) {
    let (p, d, n) = (
        st.state.params().clone(),
        st.state.domain(),
        st.state.n_commands(),
    );
    let (mut fw, inv) = st.state.clone().into_statistics();
    f(&mut fw.counts);
    st.state = LearnerState::new(p, d, n, fw, inv).unwrap();
}

/// Frames of a scene moved by a known shift per command, C order, and
/// their commands (`dims` values a row, the first the command's index).
fn shifted(t: usize, dims: usize) -> (Vec<f32>, String) {
    use dds::diffeo::Diffeo;
    use dds::domain::Domain;
    let shifts = [(0, 0), (0, 2), (1, 0)];
    let d = Domain::new_2d(12, true, 14, true);
    let mut y = dds::synthetic::random_image(d, 5);
    let (mut values, mut rows) = (Vec::new(), String::new());
    for k in 0..t {
        values.extend_from_slice(&y);
        let j = (k / 5) % shifts.len();
        let row: Vec<String> = (0..dims)
            .map(|c| if c == 0 { j.to_string() } else { "0.5".into() })
            .collect();
        rows.push_str(&(row.join(",") + "\n"));
        let (dr, dc) = shifts[j];
        y = Diffeo::translation(d, dr, dc).apply(&y);
    }
    (values, rows)
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn fit_args<'a>(frames: &'a Path, commands: &'a Path, out: &'a Path) -> Vec<&'a str> {
    vec![
        "fit",
        "--frames",
        s(frames),
        "--commands",
        s(commands),
        "--wrap",
        "both",
        "--search-radius",
        "3,3",
        "--out",
        s(out),
    ]
}

#[test]
fn npy_lengths_are_checked_against_the_file_before_allocating() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let c = d.join("c.csv");
    std::fs::write(&c, "0,0\n0,0\n").unwrap();
    // an 11-byte v2 .npy whose header claims 0xfffffff0 bytes
    let mut bomb = b"\x93NUMPY\x02\x00".to_vec();
    bomb.extend_from_slice(&0xffff_fff0u32.to_le_bytes());
    bomb.push(b'{');
    let f = d.join("bomb.npy");
    std::fs::write(&f, &bomb).unwrap();
    let out = d.join("o");
    refused(
        &fit_args(&f, &c, &out),
        &["bomb.npy", "4294967280", "truncated"],
    );
    // the same bomb as an array of a model
    let m = d.join("bomb.npz");
    rewrite_npz(&model(), &m, false, |n, b| {
        if n == "phi.npy" { bomb.clone() } else { b }
    });
    refused(
        &["analyse", s(&m), "--out", s(&out)],
        &["bomb.npz", "`phi`", "4294967280"],
    );
    // a truncated data part says how much was promised and how much is there
    let (values, _) = shifted(10, 2);
    let mut cut = npy("<f4", false, &[10, 12, 14], &f32_bytes(&values));
    cut.truncate(cut.len() - 100);
    std::fs::write(&f, &cut).unwrap();
    refused(
        &fit_args(&f, &c, &out),
        &[
            "bomb.npy",
            "truncated: header says 6720 bytes of data",
            "file has 6620",
        ],
    );
    assert!(!out.exists());
}

#[test]
fn fortran_order_and_float64_frames_fit_like_c_order_float32() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let (values, rows) = shifted(150, 2);
    let c = d.join("c.csv");
    std::fs::write(&c, rows).unwrap();
    let shape = [150, 12, 14];
    let plain = f32_bytes(&values);
    let f64s: Vec<u8> = values
        .iter()
        .flat_map(|&x| (x as f64).to_le_bytes())
        .collect();
    let cases = [
        ("c.npy", npy("<f4", false, &shape, &plain)),
        (
            "fortran.npy",
            npy("<f4", true, &shape, &to_fortran(&shape, 4, &plain)),
        ),
        ("f64.npy", npy("<f8", false, &shape, &f64s)),
        (
            "f64_fortran.npy",
            npy("<f8", true, &shape, &to_fortran(&shape, 8, &f64s)),
        ),
    ];
    let mut tables = Vec::new();
    for (name, bytes) in cases {
        let f = d.join(name);
        std::fs::write(&f, bytes).unwrap();
        let out = d.join(format!("out-{name}"));
        accepted(&fit_args(&f, &c, &out));
        tables.push(std::fs::read(out.join("distance.csv")).unwrap());
    }
    assert!(tables.iter().all(|t| *t == tables[0]), "tables differ");
    let m = ModelFile::read(&d.join("out-c.npy/model.npz")).unwrap();
    assert_eq!(m.commands.len(), 3);
}

#[test]
fn fortran_order_and_compressed_models_analyse_like_the_stored_c_order_one() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let fortran = d.join("fortran.npz");
    rewrite_npz(&model(), &fortran, false, |_, b| {
        let (descr, shape, data) = parse_npy(&b);
        if descr.starts_with("<U") {
            return b;
        }
        let item: usize = descr[2..].parse().unwrap();
        npy(&descr, true, &shape, &to_fortran(&shape, item, &data))
    });
    let compressed = d.join("compressed.npz");
    rewrite_npz(&model(), &compressed, true, |_, b| b);
    let run = base().join("run");
    for m in [&fortran, &compressed] {
        let out = d.join(m.file_stem().unwrap());
        accepted(&["analyse", s(m), "--out", s(&out)]);
        for f in ["distance.csv", "anti_distance.csv"] {
            let same = std::fs::read(run.join(f)).unwrap() == std::fs::read(out.join(f)).unwrap();
            assert!(same, "{}: {f} differs", m.display());
        }
    }
}

#[test]
fn fortran_order_sums_merge_like_c_order_ones() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let fortran = d.join("fortran.npz");
    rewrite_npz(&state(), &fortran, false, |n, b| {
        if n != "sums.npy" && n != "inverse_sums.npy" {
            return b;
        }
        let (descr, shape, data) = parse_npy(&b);
        npy(&descr, true, &shape, &to_fortran(&shape, 4, &data))
    });
    let (a, b) = (d.join("a"), d.join("b"));
    accepted(&["merge", s(&state()), "--out", s(&a), "--quiet"]);
    accepted(&["merge", s(&fortran), "--out", s(&b), "--quiet"]);
    for f in ["distance.csv", "state.npz", "model.npz"] {
        let same = std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap();
        assert!(same, "{f} differs");
    }
}

/// `analyse` a copy of the run's model changed by `forge`: exit 2 naming
/// the copy and `names`.
fn analyse_refused(forge: impl FnOnce(&mut ModelFile), names: &[&str]) {
    let t = tempfile::tempdir().unwrap();
    let p = forged_model(t.path(), "forged.npz", forge);
    let out = t.path().join("a");
    let mut all = vec!["forged.npz"];
    all.extend(names);
    refused(&["analyse", s(&p), "--out", s(&out)], &all);
    assert!(!out.exists());
}

#[test]
fn a_model_with_a_non_finite_flow_is_refused_by_predict() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let nan_flow = forged_model(d, "nan_flow.npz", |m| {
        let f = &mut m.flows.as_mut().unwrap()[1];
        let mut disp = f.displacements().to_vec();
        disp[7] = [f32::NAN, f32::INFINITY];
        *f = dds::flow::Flow::new(f.domain(), disp);
    });
    let out = d.join("p");
    refused(
        &[
            "predict",
            s(&fixture("small.toml")),
            "--model",
            s(&nan_flow),
            "--set",
            "duration_s=300",
            "--commands",
            "0,1 0,1",
            "--out",
            s(&out),
        ],
        &["nan_flow.npz", "`flow`", "command 1, cell 7"],
    );
    assert!(!out.exists());
}

#[test]
fn a_model_with_a_command_twice_is_refused() {
    analyse_refused(
        |m| m.commands[1] = m.commands[0].clone(),
        &["`commands`", "commands 0 and 1 are both"],
    );
}

#[test]
fn a_model_with_a_non_finite_command_is_refused() {
    analyse_refused(|m| m.commands[2][1] = f64::INFINITY, &["`commands`", "inf"]);
}

#[test]
fn a_model_with_a_command_of_no_tuples_is_refused() {
    analyse_refused(|m| m.counts[3] = 0, &["`counts`", "command 3", "0 tuples"]);
}

#[test]
fn a_model_with_a_non_finite_margin_is_refused() {
    analyse_refused(|m| m.certainty[0][4] = f32::NAN, &["`certainty`", "cell 4"]);
}

#[test]
fn predict_with_a_model_steps_by_the_models_own_interval() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let m = ModelFile::read(&model()).unwrap();
    let k = m.meta["learner"]["tuple_interval_frames"].as_u64().unwrap();
    assert!(k >= 2, "{k}");
    let half = forged_model(d, "half.npz", |m| {
        m.meta["learner"]["tuple_interval_frames"] = (k / 2).into()
    });
    let out = d.join("p");
    let err = accepted(&[
        "predict",
        s(&fixture("small.toml")),
        "--model",
        s(&half),
        "--set",
        "duration_s=300",
        "--commands",
        "0,1 0,1",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert!(
        err.contains(&format!("tuple interval of {} frames", k / 2)),
        "{err}"
    );
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("prediction.json")).unwrap())
            .unwrap();
    assert_eq!(p["step_frames"].as_u64(), Some(k / 2));
    let bad = forged_model(d, "bad.npz", |m| {
        m.meta["learner"]["tuple_interval_frames"] = 0.into()
    });
    refused(
        &[
            "predict",
            s(&fixture("small.toml")),
            "--model",
            s(&bad),
            "--set",
            "duration_s=300",
            "--commands",
            "0,1",
            "--out",
            s(&d.join("q")),
        ],
        &["bad.npz", "tuple_interval_frames"],
    );
}

/// Merge a copy of the run's state changed by `forge`: exit 2 naming the
/// copy and `names`, nothing written.
fn merge_refused(forge: impl FnOnce(&mut StateFile), names: &[&str]) {
    let t = tempfile::tempdir().unwrap();
    let p = forged_state(t.path(), "forged.npz", forge);
    let out = t.path().join("m");
    let mut all = vec!["forged.npz"];
    all.extend(names);
    refused(&["merge", s(&p), "--out", s(&out), "--quiet"], &all);
    assert!(!out.exists());
}

#[test]
fn a_state_of_a_raw_encoding_for_a_population_code_is_refused() {
    merge_refused(
        |f| f.meta["encoding"] = serde_json::json!({"kind": "raw"}),
        &["meta.encoding.kind", "popcode"],
    );
}

#[test]
fn a_shard_index_beyond_its_count_is_refused() {
    merge_refused(
        |f| f.meta["source"]["shard"] = serde_json::json!({"index": 5, "count": 3}),
        &["shard.index 5 of 3"],
    );
}

#[test]
fn a_shard_count_beyond_the_clis_is_refused_and_missing_shards_are_summarised() {
    merge_refused(
        |f| f.meta["source"]["shard"] = serde_json::json!({"index": 0, "count": 10_000_000}),
        &["shard.count 10000000", "4096"],
    );
    let t = tempfile::tempdir().unwrap();
    let p = forged_state(t.path(), "part.npz", |f| {
        f.meta["source"]["shard"] = serde_json::json!({"index": 1, "count": 4000})
    });
    let err = accepted(&["merge", s(&p), "--out", s(&t.path().join("m")), "--quiet"]);
    let note = err
        .lines()
        .find(|l| l.starts_with("note: merging"))
        .unwrap();
    assert!(note.contains("missing 0/4000, 2–3999/4000)"), "{note}");
    assert!(note.len() < 200, "{note}");
}

#[test]
fn a_state_of_other_commands_is_refused() {
    merge_refused(
        |f| f.commands.iter_mut().flatten().for_each(|x| *x *= 2.0),
        &["`commands`", "alphabet"],
    );
}

#[test]
fn a_state_on_another_domain_than_its_experiment_text_is_refused() {
    merge_refused(
        |f| {
            let text = f.meta["source"]["experiment_text"].as_str().unwrap();
            assert!(text.contains("cells = 48"));
            f.meta["source"]["experiment_text"] = text.replace("cells = 48", "cells = 64").into();
        },
        &["domain", "45×48", "45×64"],
    );
}

#[test]
fn a_state_with_sums_but_no_count_is_refused() {
    merge_refused(
        |f| {
            with_counts(f, |c| c[2] = 0);
            f.meta["tuples"]["tuples"] = f.state.forward().counts.iter().sum::<u64>().into();
        },
        &["`counts`", "command 2", "non-zero `sums`"],
    );
}

#[test]
fn a_state_whose_tuple_count_disagrees_with_its_counts_is_refused() {
    merge_refused(
        |f| with_counts(f, |c| c[2] -= 1),
        &["meta.tuples.tuples", "adds up to"],
    );
}

#[test]
fn a_state_whose_sample_is_not_one_observation_is_refused() {
    merge_refused(
        |f| f.sample_readings.truncate(3),
        &["`sample_readings`", "3 values", "90 readings"],
    );
}

#[test]
fn a_state_without_a_sample_observation_merges() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let empty = forged_state(d, "empty.npz", |f| f.sample_readings.clear());
    let out = d.join("m");
    accepted(&["merge", s(&empty), "--out", s(&out), "--quiet"]);
    assert!(out.join("model.npz").is_file());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        !report.contains("scan_popcode.png"),
        "links a plot it did not draw"
    );
    // no array at all: the same
    let dropped = d.join("dropped.npz");
    rewrite_npz(&empty, &dropped, false, |n, b| match n {
        "sample_readings.npy" => Vec::new(),
        _ => b,
    });
    let out2 = d.join("m2");
    accepted(&["merge", s(&dropped), "--out", s(&out2), "--quiet"]);
}

#[test]
fn the_same_statistics_twice_are_refused_whatever_the_names() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let copy = d.join("copy.npz");
    std::fs::copy(state(), &copy).unwrap();
    let out = d.join("m");
    let st = state();
    let twice = ["merge", s(&st), s(&st), "--out", s(&out)];
    refused(&twice, &["st.npz", "same learned statistics", "once"]);
    refused(
        &["merge", s(&st), s(&copy), "--out", s(&out)],
        &["copy.npz", "same learned statistics"],
    );
    // other metadata, the same sums
    let renamed = forged_state(d, "renamed.npz", |f| f.meta["note"] = "another".into());
    refused(
        &["merge", s(&renamed), s(&st), "--out", s(&out)],
        &["renamed.npz", "same learned statistics"],
    );
    assert!(!out.exists());
}

#[test]
fn fit_takes_commands_of_any_dimension_and_names_a_bad_contrast() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let (values, _) = shifted(150, 1);
    let f = d.join("f.npy");
    std::fs::write(&f, npy("<f4", false, &[150, 12, 14], &f32_bytes(&values))).unwrap();
    for dims in [1, 3, 500] {
        let (_, rows) = shifted(150, dims);
        let c = d.join(format!("c{dims}.csv"));
        std::fs::write(&c, rows).unwrap();
        let out = d.join(format!("o{dims}"));
        let st = d.join(format!("st{dims}.npz"));
        let mut args = fit_args(&f, &c, &out);
        args.extend(["--state", s(&st)]);
        accepted(&args);
        let m = ModelFile::read(&out.join("model.npz")).unwrap();
        assert_eq!(m.commands.len(), 3);
        assert!(m.commands.iter().all(|u| u.len() == dims), "{dims}");
        let back = StateFile::read(&st).unwrap();
        assert_eq!(back.commands, m.commands);
    }
    let c = d.join("c1.csv");
    let out = d.join("inf");
    let mut args = fit_args(&f, &c, &out);
    args.extend(["--contrast", "inf"]);
    refused(&args, &["--contrast inf", "(1, 1e6]"]);
}
