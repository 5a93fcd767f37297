//! A small ROS 2 bag writer for tests: rosbag2 SQLite3 storage and CDR
//! (little-endian XCDR1) messages, and the MIT CARMEN log as messages.

use rusqlite::Connection;
use std::path::Path;

/// A CDR message being written (alignment from the end of the header).
struct W(Vec<u8>);

impl W {
    fn new() -> Self {
        W(vec![0, 1, 0, 0])
    }
    fn align(&mut self, n: usize) {
        while !(self.0.len() - 4).is_multiple_of(n) {
            self.0.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend(v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.align(4);
        self.0.extend(v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend(v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.0.extend(s.as_bytes());
        self.0.push(0);
    }
    fn header(&mut self, t: f64, frame: &str) {
        let s = t.floor();
        self.u32(s as u32);
        self.u32(((t - s) * 1e9).round() as u32 % 1_000_000_000);
        self.string(frame);
    }
}

/// A `sensor_msgs/msg/LaserScan`.
pub fn laser_scan(t: f64, angles: [f32; 2], range_max: f32, ranges: &[f32]) -> Vec<u8> {
    let mut w = W::new();
    w.header(t, "laser");
    w.f32(angles[0]);
    w.f32(angles[1]);
    w.f32((angles[1] - angles[0]) / (ranges.len() as f32 - 1.0));
    w.f32(0.0);
    w.f32(0.0);
    w.f32(0.0);
    w.f32(range_max);
    w.u32(ranges.len() as u32);
    for r in ranges {
        w.f32(*r);
    }
    w.u32(0);
    w.0
}

/// A `nav_msgs/msg/Odometry` with a planar pose and a twist.
pub fn odometry(t: f64, pose: [f64; 3], twist: [f64; 2]) -> Vec<u8> {
    let mut w = W::new();
    w.header(t, "odom");
    w.string("base_link");
    for v in [
        pose[0],
        pose[1],
        0.0,
        0.0,
        0.0,
        (pose[2] / 2.0).sin(),
        (pose[2] / 2.0).cos(),
    ] {
        w.f64(v);
    }
    for _ in 0..36 {
        w.f64(0.0);
    }
    for v in [twist[0], 0.0, 0.0, 0.0, 0.0, twist[1]] {
        w.f64(v);
    }
    for _ in 0..36 {
        w.f64(0.0);
    }
    w.0
}

/// A `geometry_msgs/msg/Twist`.
pub fn twist(v: f64, w_: f64) -> Vec<u8> {
    let mut w = W::new();
    for x in [v, 0.0, 0.0, 0.0, 0.0, w_] {
        w.f64(x);
    }
    w.0
}

/// Write a rosbag2 directory `dir` (SQLite3 storage): `topics` are
/// (name, type); `messages` are (topic index, receive time ns, CDR data).
pub fn write_sqlite(dir: &Path, topics: &[(&str, &str)], messages: &[(usize, i64, Vec<u8>)]) {
    std::fs::create_dir_all(dir).unwrap();
    let db = dir.join("bag_0.db3");
    let c = Connection::open(&db).unwrap();
    c.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB NOT NULL);
         BEGIN;",
    )
    .unwrap();
    for (i, (name, ty)) in topics.iter().enumerate() {
        c.execute(
            "INSERT INTO topics VALUES (?1, ?2, ?3, 'cdr', '')",
            (i as i64 + 1, name, ty),
        )
        .unwrap();
    }
    for (topic, t, data) in messages {
        c.execute(
            "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)",
            (*topic as i64 + 1, t, data),
        )
        .unwrap();
    }
    c.execute_batch("COMMIT;").unwrap();
    let mut yaml = String::from(
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  compression_format: ''\n  relative_file_paths:\n  - bag_0.db3\n  topics_with_message_count:\n",
    );
    for (name, ty) in topics {
        yaml += &format!(
            "  - message_count: 0\n    topic_metadata:\n      name: {name}\n      type: {ty}\n      serialization_format: cdr\n"
        );
    }
    std::fs::write(dir.join("metadata.yaml"), yaml).unwrap();
}

/// The FLASER scans of a CARMEN log: (time, ranges, pose).
pub fn carmen_scans(clf: &Path) -> Vec<(f64, Vec<f32>, [f64; 3])> {
    std::fs::read_to_string(clf)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("FLASER "))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            let n: usize = f[1].parse().unwrap();
            let r = f[2..2 + n]
                .iter()
                .map(|x| x.parse::<f64>().unwrap() as f32)
                .collect();
            let p = |k: usize| f[2 + n + k].parse::<f64>().unwrap();
            (p(6), r, [p(3), p(4), p(5)])
        })
        .collect()
}
