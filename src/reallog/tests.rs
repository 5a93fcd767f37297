//! Tests of the real-log readers: formats, and damaged or hostile input.

mod reading {
    use super::super::*;
    use std::path::Path;

    fn flaser(n: usize) -> String {
        let r: Vec<String> = (0..n)
            .map(|i| format!("{:.2}", 1.0 + i as f64 * 0.1))
            .collect();
        format!(
            "FLASER {n} {} 1.0 2.0 0.5 1.0 2.0 0.5 100.25 host 100.3",
            r.join(" ")
        )
    }

    fn read(text: &str, f: Format) -> Vec<Result<Scan, ReadError>> {
        Reader::new(Path::new("t.log"), text.as_bytes(), f, None, 80.0).collect()
    }

    /// A reading is valid when `0 < r < no_return_at` (80 here): 0, a
    /// negative reading, exactly `no_return_at` and above are invalid
    /// (NaN); just inside both ends is kept as written. BreezySLAM
    /// millimetres the same way: 0 (no return) is invalid.
    #[test]
    fn readings_at_zero_below_and_at_no_return_at_are_invalid() {
        let line =
            "FLASER 7 0 -0.5 1e-6 79.99 80 80.01 2.5 1.0 2.0 0.5 1.0 2.0 0.5 100.25 host 100.3\n";
        let s = read(line, Format::Carmen).remove(0).unwrap();
        let valid: Vec<bool> = s.ranges.iter().map(|r| !r.is_nan()).collect();
        assert_eq!(valid, [false, false, true, true, false, false, true]);
        assert_eq!((s.ranges[2], s.ranges[3], s.ranges[6]), (1e-6, 79.99, 2.5));
        let mut f: Vec<String> = vec!["1000".into(), "0".into(), "0".into(), "0".into()];
        f.extend((0..20).map(|_| "0".to_string()));
        f.extend(["0", "1500", "80000", "79990"].map(String::from));
        let s = read(&(f.join(" ") + "\n"), Format::BreezySlam)
            .remove(0)
            .unwrap();
        assert_eq!(s.ranges.len(), 4);
        assert!(
            s.ranges[0].is_nan() && s.ranges[2].is_nan(),
            "{:?}",
            s.ranges
        );
        assert_eq!((s.ranges[1], s.ranges[3]), (1.5, 79.99));
    }

    #[test]
    fn reads_flaser_and_marks_no_return() {
        let text = format!(
            "# comment\n{}\nODOM 1 2 0.5 0 0 0 100.2 host 100.2\n{}\n",
            flaser(3),
            flaser(3).replace("1.10", "81.91")
        );
        let scans: Vec<Scan> = read(&text, Format::Carmen)
            .into_iter()
            .map(|s| s.unwrap())
            .collect();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].ranges, vec![1.0, 1.1, 1.2]);
        assert!(scans[1].ranges[1].is_nan());
        assert_eq!(scans[0].odometry, Odometry::Pose([1.0, 2.0, 0.5]));
        assert_eq!(scans[1].line, 4);
        assert_eq!(scans[0].t, 100.25);
    }

    #[test]
    fn reads_breezyslam() {
        let fields: Vec<String> = (0..24).map(|i| i.to_string()).collect();
        let line = format!("5000000 1 {} 0 1500 0 2500", fields[3..24].join(" "))
            .replacen(" 3 ", " 9 ", 1);
        let scans: Vec<Scan> = read(&format!("{line}\n{line}\n"), Format::BreezySlam)
            .into_iter()
            .map(|s| s.unwrap())
            .collect();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].t, 5.0);
        // fields 24.. are the ranges in mm: 1500 0 2500
        assert_eq!(scans[0].ranges.len(), 3);
        assert_eq!(scans[0].ranges[0], 1.5);
        assert!(scans[0].ranges[1].is_nan());
        assert_eq!(scans[0].odometry, Odometry::Ticks([9.0, 4.0]));
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let good = flaser(4);
        let cases = [
            (
                format!("{good}\n{}\n", good.replacen("FLASER 4", "FLASER 5", 1)),
                2,
                "FLASER announces 5 ranges but has only 4 values",
            ),
            (
                format!("{good}\n{}\n", good.replacen("1.20", "x1.2", 1)),
                2,
                "not a number",
            ),
            (
                format!("{good}\n{}\n", &good[..good.len() - 20]),
                2,
                "FLASER announces 4 ranges but has only 1 values",
            ),
            (
                format!("{}\n", good.replacen("FLASER", "bogus", 1)),
                1,
                "\"bogus\" is not a CARMEN message name",
            ),
            (format!("{good}\nFLAS\n"), 2, "a FLAS line with no fields"),
        ];
        for (text, line, what) in cases {
            let e = read(&text, Format::Carmen)
                .into_iter()
                .find_map(|r| r.err())
                .expect("an error");
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("t.log:{line}:")) && msg.contains(what),
                "{msg}"
            );
        }
    }
}

mod hostile {
    use super::super::*;
    use std::path::Path;

    fn first_error(text: &[u8], beams: Option<usize>) -> String {
        Reader::new(Path::new("t.log"), text, Format::Carmen, beams, 80.0)
            .find_map(|r| r.err())
            .expect("an error")
            .to_string()
    }

    fn flaser(t: f64) -> String {
        format!("FLASER 3 1.0 1.1 1.2 1.0 2.0 0.5 1.0 2.0 0.5 {t} host {t}\n")
    }

    #[test]
    fn a_scan_back_in_time_is_dropped_and_counted_and_equal_times_pass() {
        let text = format!(
            "{}{}{}{}",
            flaser(2.0),
            flaser(2.0),
            flaser(1.5),
            flaser(3.0)
        );
        let mut r = Reader::new(
            Path::new("t.log"),
            text.as_bytes(),
            Format::Carmen,
            None,
            80.0,
        );
        let lines: Vec<u64> = r.by_ref().map(|s| s.unwrap().line).collect();
        assert_eq!(lines, [1, 2, 4]);
        let rep = r.report();
        assert_eq!((rep.scans_time_back, rep.first_time_back), (1, Some(3)));
        assert_eq!((rep.time_steps, rep.time_steps_not_forward), (3, 2));
        // with a period, the scans are evenly spaced and none is dropped
        let r = Reader::new(
            Path::new("t.log"),
            text.as_bytes(),
            Format::Carmen,
            None,
            80.0,
        )
        .period(Some(0.25));
        let times: Vec<f64> = r.map(|s| s.unwrap().t).collect();
        assert_eq!(times, [0.0, 0.25, 0.5, 0.75]);
        let e = first_error(flaser(f64::INFINITY).replace("inf", "inf").as_bytes(), None);
        assert!(e.contains("t.log:1:") && e.contains("not finite"), "{e}");
    }

    #[test]
    fn short_flaser_lines_say_how_many_values() {
        let e = first_error(
            b"FLASER 5 1.0 1.1 1.0 2.0 0.5 1.0 2.0 0.5 7.0 host 7.0\n",
            None,
        );
        assert_eq!(
            e,
            "t.log:1: FLASER announces 5 ranges but has only 2 values (before the 9 fields that follow the ranges; truncated line?)"
        );
        let e = first_error(b"FLASER 1000000000 1.0\n", None);
        assert!(
            e.contains("t.log:1: beam count 1000000000 is not an integer in [1, 100000]"),
            "{e}"
        );
    }

    #[test]
    fn beam_count_mismatch_names_both_sides() {
        let e = first_error(flaser(1.0).as_bytes(), Some(100_000_000));
        assert_eq!(
            e,
            "t.log:1: the log's scans have 3 beams; log.beams = 100000000"
        );
        let text = format!(
            "{}FLASER 2 1.0 1.1 1.0 2.0 0.5 1.0 2.0 0.5 3.0 host 3.0\n",
            flaser(1.0)
        );
        let e = first_error(text.as_bytes(), None);
        assert_eq!(e, "t.log:2: 2 beams where the log's earlier scans have 3");
    }

    #[test]
    fn two_laser_messages_per_scan_are_detected_and_choosable() {
        let robot = "ROBOTLASER1 0 -1.57 3.14 0.01 80 0.1 0 3 1.0 1.1 1.2 0 0 0 0 1.0 2.0 0.5 0 0 0 0 0 1.0 host 1.0\n";
        let text = format!("{}{robot}", flaser(1.0));
        let e = first_error(text.as_bytes(), None);
        assert!(
            e.starts_with("t.log:2: a ROBOTLASER1 message after FLASER messages (first at line 1)")
                && e.contains("log.laser = \"FLASER\" or \"ROBOTLASER1\""),
            "{e}"
        );
        for (laser, line) in [(Laser::Flaser, 1), (Laser::RobotLaser1, 2)] {
            let scans: Vec<Scan> =
                Reader::new(Path::new("t"), text.as_bytes(), Format::Carmen, None, 80.0)
                    .laser(Some(laser))
                    .map(|s| s.unwrap())
                    .collect();
            assert_eq!(scans.len(), 1);
            assert_eq!(scans[0].line, line);
        }
        // a short ROBOTLASER1 line
        let e = first_error(b"ROBOTLASER1 0 -1.57 3.14 0.01 80 0.1 0 300 1.0 1.1 1.2 0 0 0 0 1.0 2.0 0.5 0 0 0 0 0 1.0 host 1.0\n", None);
        assert_eq!(
            e,
            "t.log:1: ROBOTLASER1 announces 300 ranges but has only 3 values (before the 15 fields that follow the ranges; truncated line?)"
        );
    }

    #[test]
    fn breezyslam_beam_count_is_bounded() {
        let line = format!("{}\n", vec!["1"; 24 + MAX_BEAMS + 1].join(" "));
        let e = Reader::new(
            Path::new("b.dat"),
            line.as_bytes(),
            Format::BreezySlam,
            None,
            80.0,
        )
        .find_map(|r| r.err())
        .expect("an error")
        .to_string();
        assert!(
            e.starts_with("b.dat:1: 100025 fields where a scan of 100001 beams"),
            "{e}"
        );
    }

    #[test]
    fn bytes_devices_and_missing_files() {
        let text = format!("{}FLASER 3 1.0 xx", flaser(1.0));
        let mut bytes = text.into_bytes();
        let n = bytes.len();
        bytes[n - 2] = 0xff;
        let e = first_error(&bytes, None);
        assert!(
            e.starts_with("t.log: line 2, byte ") && e.contains("not UTF-8"),
            "{e}"
        );
        let e = Reader::open(Path::new("/dev/zero"), Format::Carmen, None, 80.0)
            .err()
            .expect("refused")
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: not a regular file (it is a device); give a file"
        );
        let e = Reader::open(Path::new("/nonexistent/x.clf"), Format::Carmen, None, 80.0)
            .err()
            .expect("missing");
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(e.to_string().matches("No such file").count(), 1, "{e}");
    }
}

mod any_carmen {
    use super::super::*;
    use std::path::Path;

    fn read(text: &str, laser: Option<Laser>) -> (Vec<Scan>, ReadReport) {
        let mut r = Reader::new(
            Path::new("t.log"),
            text.as_bytes(),
            Format::Carmen,
            None,
            80.0,
        )
        .laser(laser);
        let scans = r.by_ref().map(|s| s.unwrap()).collect();
        (scans, r.report().clone())
    }

    const LOG: &str = "PARAM robot_width 0.5 0 host 0\n\
        SYNC 1 host 1\n\
        ODOM 0 0 0 0 0 0 1.0 host 1.0\n\
        FLASER 2 1.0 2.0 5 5 0 5 5 0 1.0 host 1.0\n\
        NEFF 120.5 1.2 host 1.2\n\
        RAWLASER1 0 -1.5 3.0 0.01 80 0.1 0 2 1.0 90.0 0 1.5 host 1.5\n\
        ODOM 1 0 0.2 0 0 0 2.0 host 2.0\n\
        FLASER 2 1.0 2.0 6 5 0 6 5 0 2.0 host 2.0\n\
        TRUEPOS 0 0 0 0 0 0 2.0 host 2.0\n";

    #[test]
    fn unused_messages_are_skipped_and_counted() {
        let (scans, rep) = read(LOG, None);
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[1].odometry, Odometry::Pose([6.0, 5.0, 0.0]));
        let count = |m: &std::collections::BTreeMap<String, u64>, k: &str| m.get(k).copied();
        assert_eq!(count(&rep.read, "FLASER"), Some(2));
        for (k, n) in [
            ("PARAM", 1),
            ("SYNC", 1),
            ("NEFF", 1),
            ("ODOM", 2),
            ("RAWLASER1", 1),
            ("TRUEPOS", 1),
        ] {
            assert_eq!(count(&rep.skipped, k), Some(n), "{k}: {rep:?}");
        }
        assert_eq!(rep.angles, None);
    }

    #[test]
    fn raw_laser_scans_take_their_poses_from_odom_lines() {
        let (scans, rep) = read(LOG, Some(Laser::RawLaser1));
        assert_eq!(scans.len(), 1);
        // halfway between the ODOM lines at t = 1 and t = 2
        assert_eq!(scans[0].odometry, Odometry::Pose([0.5, 0.0, 0.1]));
        assert_eq!(scans[0].line, 6);
        assert!(scans[0].ranges[1].is_nan(), "90 m is beyond no_return_at");
        assert_eq!(rep.angles, Some([-1.5, 1.5]));
        assert!((rep.fov_deg().unwrap() - 3f64.to_degrees()).abs() < 1e-4);
        assert_eq!(rep.read.get("ODOM"), Some(&2));
        assert_eq!(rep.skipped.get("FLASER"), Some(&2));
        assert!(rep.commands_from.contains("ODOM"), "{}", rep.commands_from);
        // FLASER scans with ODOM poses: the ODOM pose at their time
        let mut r = Reader::new(Path::new("t"), LOG.as_bytes(), Format::Carmen, None, 80.0)
            .pose_from(Some(PoseFrom::Odom));
        let s: Vec<Scan> = r.by_ref().map(|s| s.unwrap()).collect();
        assert_eq!(s[1].odometry, Odometry::Pose([1.0, 0.0, 0.2]));
    }

    #[test]
    fn laser_angles_must_stay_the_same() {
        let a = "RAWLASER1 0 -1.5 3.0 0.01 80 0.1 0 2 1.0 2.0 0 1.0 host 1.0\n";
        let b = "RAWLASER1 0 -1.0 3.0 0.01 80 0.1 0 2 1.0 2.0 0 2.0 host 2.0\n";
        let text = format!("ODOM 0 0 0 0 0 0 0.5 host 0.5\n{a}{b}");
        let e = Reader::new(
            Path::new("t.log"),
            text.as_bytes(),
            Format::Carmen,
            None,
            80.0,
        )
        .laser(Some(Laser::RawLaser1))
        .find_map(|r| r.err())
        .unwrap()
        .to_string();
        assert!(e.starts_with("t.log:3: beams from -1 to 2 rad, where the scans before (from line 2) span -1.5 to 1.5 rad"), "{e}");
        let e = Reader::new(Path::new("t.log"), a.as_bytes(), Format::Carmen, None, 80.0)
            .laser(Some(Laser::RawLaser1))
            .pose_from(Some(PoseFrom::Laser))
            .find_map(|r| r.err())
            .unwrap()
            .to_string();
        assert!(e.contains("a RAWLASER1 line has no pose"), "{e}");
    }
}
