//! A world that moves: pedestrians and boxes through the command line.

mod common;
use common::{bin, fixture};

/// Simulate the small experiment with `set` overrides on `threads` threads;
/// the log's bytes.
fn simulate(dir: &std::path::Path, name: &str, threads: &str, set: &[&str]) -> Vec<u8> {
    let out = dir.join(name);
    let mut cmd = bin();
    cmd.env("RAYON_NUM_THREADS", threads).args([
        "simulate",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--seed",
        "2",
        "--set",
        "duration_s=120",
    ]);
    for s in set {
        cmd.args(["--set", s]);
    }
    let st = cmd.arg("--out").arg(&out).output().unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    std::fs::read(out).unwrap()
}

#[test]
fn pedestrians_are_seen_logged_and_deterministic_across_threads() {
    let dir = tempfile::tempdir().unwrap();
    let movers = [
        "scenario.world.movers=8",
        "scenario.world.mover_speed=1.0",
        "scenario.world.boxes=2",
    ];
    let one = simulate(dir.path(), "one.jsonl", "1", &movers);
    let two = simulate(dir.path(), "two.jsonl", "2", &movers);
    assert!(one == two, "same seed, 1 or 2 threads: the same log");
    let still = simulate(dir.path(), "still.jsonl", "2", &[]);
    let text = String::from_utf8(one).unwrap();
    let still = String::from_utf8(still).unwrap();
    let contacts = |t: &str| t.matches("\"contact\":true").count();
    // the same seed without movers already has contacts (976 of 3600
    // frames, with the walls and obstacles); the movers add theirs
    let (with, without) = (contacts(&text), contacts(&still));
    assert!(
        without > 0 && with > without,
        "contacts with the movers: {with} frames, without: {without}"
    );
    // the robot's own path starts the same; the readings do not: the
    // sensor sees the pedestrians
    let readings = |t: &str, k: usize| {
        let line = t.lines().nth(1 + k).unwrap().to_string();
        line[line.find("\"y\"").unwrap()..].to_string()
    };
    assert_ne!(readings(&text, 0), readings(&still, 0));
}

#[test]
fn mover_keys_are_checked() {
    let st = bin()
        .args([
            "simulate",
            fixture("small.toml").to_str().unwrap(),
            "--quiet",
            "--set",
            "scenario.world.movers=-1",
            "--out",
            "/nonexistent/x.jsonl",
        ])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("world.movers") && err.contains("[0, 200]"),
        "{err}"
    );
}

#[test]
fn camera_2d_simulates_images_and_checks_its_keys() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("cam.jsonl");
    let st = bin()
        .args([
            "simulate",
            fixture("camera-2d-small.toml").to_str().unwrap(),
            "--quiet",
            "--set",
            "duration_s=2",
            "--out",
        ])
        .arg(&log)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(&log).unwrap();
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(header["readings"], 24 * 16);
    for (key, value, valid) in [
        ("scenario.sensor.image", "[1, 16]", "[2, 1000]"),
        ("scenario.sensor.mount_height", "3.0", "2.4"),
        ("scenario.sensor.fov_deg", "175.0", "(0, 170)"),
    ] {
        let st = bin()
            .args([
                "simulate",
                fixture("camera-2d-small.toml").to_str().unwrap(),
                "--quiet",
                "--set",
                &format!("{key}={value}"),
                "--out",
            ])
            .arg(&log)
            .output()
            .unwrap();
        assert!(!st.status.success(), "{key}={value}");
        let err = String::from_utf8_lossy(&st.stderr);
        let short = key.trim_start_matches("scenario.");
        assert!(err.contains(short) && err.contains(valid), "{key}: {err}");
    }
}
