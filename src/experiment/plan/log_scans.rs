//! Start and goal observations from a real log's scans (`plan --log
//! --start-scan/--goal-scan`, `servo`, and the real-log benchmark). Each
//! scan is encoded with the model's own encoding exactly as a real-log run
//! encodes its frames ([`crate::experiment::real::frames`], then
//! [`Encoding::encode`]).
//!
//! The log's odometry poses only grade: the *motion a plan's commands
//! would produce* is the composition of each command's mean relative pose
//! over one tuple interval of the log's training part (the pairs the
//! learner was given that command for), compared with the true relative
//! pose between the start and goal scans. Half a step (the agreement
//! radius) is half the largest mean translation and half the largest mean
//! rotation of one command over one interval, as in simulation
//! ([`super::cases::half_step`]).

use crate::config::RealLog;
use crate::dynamics::Pose;
use crate::encoding::Encoding;
use crate::experiment::output::row_angles;
use crate::odometry::CommandModel;
use crate::popcode::PopCode;
use crate::sensor::RangeFinder;
use dds::tuples::NO_COMMAND;
use std::collections::BTreeMap;

/// What a log holds apart from its scans' readings: one entry per scan.
pub struct Track {
    /// The odometry pose of each scan (the origin when the log has none).
    pub poses: Vec<Pose>,
    /// The command of pair (k, k + 1) ([`NO_COMMAND`] when dropped).
    pub commands: Vec<usize>,
    /// Whether the log carries poses (unicycle odometry whose poses are
    /// not all the origin).
    pub has_poses: bool,
    /// The first held-out scan.
    pub holdout_from: u64,
}

/// A relative pose `b` seen from `a` (in `a`'s frame): x forward, y left.
pub fn relative(a: &Pose, b: &Pose) -> [f64; 3] {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (s, c) = a.theta.sin_cos();
    [c * dx + s * dy, -s * dx + c * dy, wrap(b.theta - a.theta)]
}

/// An angle in (−π, π].
fn wrap(t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let w = (t + pi).rem_euclid(std::f64::consts::TAU) - pi;
    if w <= -pi {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

/// `a then b` for relative poses (b expressed in a's end frame).
fn compose(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let (s, c) = a[2].sin_cos();
    [
        a[0] + c * b[0] - s * b[1],
        a[1] + s * b[0] + c * b[1],
        wrap(a[2] + b[2]),
    ]
}

/// Translation and rotation between two relative poses.
pub fn motion_error(a: [f64; 3], b: [f64; 3]) -> (f64, f64) {
    ((a[0] - b[0]).hypot(a[1] - b[1]), wrap(a[2] - b[2]).abs())
}

/// Refuse a scan index the log does not have, naming its scan count.
pub fn check_scan(flag: &str, index: u64, log: &RealLog) -> Result<(), String> {
    let n = log.stats.scans;
    if index >= n {
        return Err(format!(
            "{flag} {index}: {} has {n} scans; give a scan index from 0 to {}",
            log.path.display(),
            n.saturating_sub(1)
        ));
    }
    Ok(())
}

/// Refuse a log of another sensor than the model's: the model's
/// population code reads `pc.readings` beams, and its rows' mean beam
/// directions (`row_angles`, model.npz `row_angle_rad`, when stored) give
/// its field of view; the log's beams and field of view must be the same.
/// `model` names the model file, `log_sensor` is the log's range-finder.
pub fn check_sensor(
    model: &str,
    pc: &PopCode,
    row_angles: Option<&[f64]>,
    log: &RealLog,
    log_sensor: &RangeFinder,
) -> Result<(), String> {
    let beams = log.stats.beams;
    let model_fov = row_angles.and_then(|a| fov_of(pc, a, log_sensor));
    let fov_differs = model_fov.is_some_and(|f| (f - log.fov_deg).abs() > 0.01);
    if pc.readings == beams && !fov_differs {
        return Ok(());
    }
    let fov = model_fov.map_or("an unrecorded field of view".to_string(), |f| {
        format!("{f:.2}°")
    });
    Err(format!(
        "{}: a log of another sensor: {beams} beams over {:.2}°, the model {model} was learned from {} beams over {fov}; give a log of the model's sensor, or a model learned from this log",
        log.path.display(),
        log.fov_deg,
        pc.readings
    ))
}

/// The field of view (degrees) whose rows have the mean directions
/// `angles`: a row's direction is linear in the field of view, so it is
/// the angles' span over the span at one radian.
fn fov_of(pc: &PopCode, angles: &[f64], sensor: &RangeFinder) -> Option<f64> {
    let unit = RangeFinder {
        fov: 1.0,
        rays: pc.readings,
        mount: [0.0; 3],
        beam_warp: 0.0,
        ..sensor.clone()
    };
    let at_one = row_angles(pc, &unit);
    let (n, m) = (angles.len(), at_one.len());
    if n < 2 || n != m {
        return None;
    }
    let span_one = (at_one[m - 1] - at_one[0]) as f64;
    (span_one.abs() > 0.0).then(|| ((angles[n - 1] - angles[0]) / span_one).to_degrees())
}

/// Stream the log once: its [`Track`], and the scans at `wanted`
/// encoded by `enc`.
pub fn read(
    log: &RealLog,
    enc: &Encoding,
    wanted: &[u64],
) -> Result<(Track, BTreeMap<u64, Vec<f32>>), String> {
    let mut track = Track {
        poses: Vec::new(),
        commands: Vec::new(),
        has_poses: false,
        holdout_from: log.holdout_from,
    };
    let mut obs = BTreeMap::new();
    let frames = crate::experiment::real::frames(log).map_err(|e| e.to_string())?;
    for f in frames {
        let f = f.map_err(|e| e.to_string())?;
        if wanted.contains(&f.index) {
            let mut y = Vec::new();
            enc.encode(&f.readings, &mut y);
            obs.insert(f.index, y);
        }
        track.has_poses |= f.pose.x != 0.0 || f.pose.y != 0.0 || f.pose.theta != 0.0;
        track.poses.push(f.pose);
        track.commands.push(f.command);
    }
    track.has_poses &= matches!(log.model, CommandModel::Unicycle);
    if let Some(k) = wanted.iter().find(|k| !obs.contains_key(k)) {
        return Err(format!(
            "{}: scan {k} was not read (the log gave {} scans)",
            log.path.display(),
            track.poses.len()
        ));
    }
    Ok((track, obs))
}

/// Each command's mean motion over one tuple interval, from the training
/// part, and half a step.
#[derive(Clone, Debug)]
pub struct Motions {
    /// Per command: the mean relative pose, or `None` without tuples.
    pub per_command: Vec<Option<[f64; 3]>>,
    /// Tuples behind each mean.
    pub tuples: Vec<usize>,
    /// Half a step (m, rad).
    pub half_step: (f64, f64),
}

impl Motions {
    /// From the training scans `k < holdout_from` whose `interval` pairs
    /// all carry the same command (`n` commands).
    pub fn of(track: &Track, n: usize, interval: usize) -> Motions {
        let mut sum = vec![[0.0f64; 3]; n];
        let mut tuples = vec![0usize; n];
        let end = (track.holdout_from as usize).min(track.poses.len());
        for k in 0..end.saturating_sub(interval) {
            let c = track.commands[k];
            if c == NO_COMMAND || c >= n || track.commands[k..k + interval].iter().any(|&x| x != c)
            {
                continue;
            }
            let r = relative(&track.poses[k], &track.poses[k + interval]);
            for (s, v) in sum[c].iter_mut().zip(r) {
                *s += v;
            }
            tuples[c] += 1;
        }
        let per_command: Vec<Option<[f64; 3]>> = sum
            .iter()
            .zip(&tuples)
            .map(|(s, &t)| (t > 0).then(|| s.map(|v| v / t as f64)))
            .collect();
        let mut best = (0.0f64, 0.0f64);
        for m in per_command.iter().flatten() {
            best.0 = best.0.max(m[0].hypot(m[1]));
            best.1 = best.1.max(m[2].abs());
        }
        Motions {
            per_command,
            tuples,
            half_step: (best.0 / 2.0, best.1 / 2.0),
        }
    }

    /// The motion `plan` would produce (`None` if a command has no mean).
    pub fn of_plan(&self, plan: &[usize]) -> Option<[f64; 3]> {
        plan.iter().try_fold([0.0; 3], |acc, &c| {
            self.per_command
                .get(c)
                .copied()
                .flatten()
                .map(|m| compose(acc, m))
        })
    }

    /// Whether `plan`'s motion agrees with `truth` within half a step;
    /// with the motion and its error.
    pub fn grade(&self, plan: &[usize], truth: [f64; 3]) -> Graded {
        let motion = self.of_plan(plan);
        let error = motion.map(|m| motion_error(m, truth));
        Graded {
            motion,
            error,
            agrees: error.is_some_and(|(t, r)| t <= self.half_step.0 && r <= self.half_step.1),
        }
    }
}

/// A plan's motion graded against the log.
#[derive(Clone, Copy, Debug)]
pub struct Graded {
    /// The motion the plan's commands would produce.
    pub motion: Option<[f64; 3]>,
    /// Its translation and rotation error.
    pub error: Option<(f64, f64)>,
    /// Within half a step.
    pub agrees: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, theta: f64) -> Pose {
        Pose { x, y, theta }
    }

    #[test]
    fn relative_poses_compose_back() {
        let (a, b, c) = (
            pose(1.0, 2.0, 0.5),
            pose(1.5, 2.4, 1.2),
            pose(0.7, 3.0, -2.9),
        );
        let ab = relative(&a, &b);
        let bc = relative(&b, &c);
        let ac = relative(&a, &c);
        let (t, r) = motion_error(compose(ab, bc), ac);
        assert!(t < 1e-12 && r < 1e-12, "{t} {r}");
        // forward along the heading is +x
        let f = relative(
            &pose(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            &pose(0.0, 1.0, 1.0),
        );
        assert!((f[0] - 1.0).abs() < 1e-12 && f[1].abs() < 1e-12);
    }

    #[test]
    fn motions_are_the_training_means_at_the_interval() {
        // command 0 moves 1 m forward per pair, command 1 turns 0.5 rad;
        // scans from 6 on are held out and must not count
        let mut poses = vec![pose(0.0, 0.0, 0.0)];
        let commands = vec![0, 0, 1, 1, NO_COMMAND, 0, 1, 1, 0];
        for &c in &commands {
            let p = *poses.last().unwrap();
            let m = match c {
                0 => [1.0, 0.0, 0.0],
                1 => [0.0, 0.0, 0.5],
                _ => [5.0, 5.0, 0.0],
            };
            let r = compose(relative(&pose(0.0, 0.0, 0.0), &p), m);
            poses.push(pose(r[0], r[1], r[2]));
        }
        let track = Track {
            poses,
            commands: commands.into_iter().chain([NO_COMMAND]).collect(),
            has_poses: true,
            holdout_from: 6,
        };
        let m = Motions::of(&track, 2, 1);
        assert_eq!(m.tuples, vec![2, 2]);
        let f = m.per_command[0].unwrap();
        assert!((f[0] - 1.0).abs() < 1e-12 && f[2].abs() < 1e-12);
        assert!((m.per_command[1].unwrap()[2] - 0.5).abs() < 1e-12);
        assert_eq!(m.half_step, (0.5, 0.25));
        // a turn then forward ends 1 m along the turned heading
        let truth = [0.5f64.cos(), 0.5f64.sin(), 0.5];
        assert!(m.grade(&[1, 0], truth).agrees);
        assert!(!m.grade(&[0, 1], [0.0, 0.0, 0.5]).agrees);
        // at an interval of 2 only runs of one command count
        let m2 = Motions::of(&track, 2, 2);
        assert_eq!(m2.tuples, vec![1, 1]);
    }
}
