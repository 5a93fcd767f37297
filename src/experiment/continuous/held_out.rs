//! The held-out part of a continuous run: every held-out tuple predicted
//! one step ahead by the continuous model, beside "nothing changes", the
//! discrete sign model learned from the same tuples and (a real log) the
//! geometric reference, each comparison on the cells both sides know.

use super::{broken, forward_speed, values};
use crate::config::Single;
use crate::encoding::Encoding;
use crate::experiment::pipeline::RunError;
use crate::experiment::real::reference::{self, Beams, Motion};
use crate::flow::Flow;
use crate::odometry::CommandModel;
use crate::sim::Frame;
use dds::continuous::evaluate::{self, Other, TupleScore};
use dds::continuous::tuples::{ValueTupleStats, ValueTuples};
use dds::continuous::{AtCommand, ContinuousModel, RangeError};
use dds::predict::is_known;

/// One held-out tuple, scored.
#[derive(Clone, Debug)]
pub struct Scored {
    /// Its command.
    pub u: Vec<f64>,
    /// Its forward speed ([`forward_speed`]).
    pub speed: f64,
    /// Outside the sign deadband on some axis.
    pub moving: bool,
    /// Against "nothing changes" and, for a real log, the reference.
    pub vs_reference: TupleScore,
    /// Against the sign model (None: the sign model has no map there).
    pub vs_discrete: Option<TupleScore>,
}

/// The held-out part, scored.
#[derive(Clone, Debug)]
pub struct HeldOut {
    /// Tuples of the held-out frames.
    pub tuples: ValueTupleStats,
    /// The scored tuples.
    pub scored: Vec<Scored>,
    /// Tuples whose command the data do not cover (not scored).
    pub outside_range: u64,
    /// Whether a geometric reference was computed (a real log with poses
    /// or a twist), and if not, why.
    pub reference: Result<(), String>,
}

/// A held-out frame: its image and what the reference needs.
#[derive(Default)]
struct Held {
    image: Vec<f32>,
    readings: Vec<f32>,
    pose: [f64; 3],
    t: f64,
}

/// Score the held-out frames.
pub(super) fn score<I, E>(
    exp: &Single,
    encoding: &Encoding,
    model: &ContinuousModel,
    signs: &ContinuousModel,
    still_identity: bool,
    frames: I,
    mut progress: impl FnMut(u64),
) -> Result<HeldOut, RunError>
where
    I: Iterator<Item = Result<Frame, E>>,
    E: std::fmt::Display,
{
    let kps = exp
        .prediction
        .as_ref()
        .map_or(crate::config::defaults::KNOWN_PER_STEP as f32, |p| {
            p.known_per_step
        });
    let geometry = geometry(exp);
    let mut out = HeldOut {
        tuples: ValueTupleStats::default(),
        scored: Vec::new(),
        outside_range: 0,
        reference: geometry.as_ref().map(|_| ()).map_err(Clone::clone),
    };
    let mut tuples: ValueTuples<Held> = ValueTuples::new(exp.interval_frames, values(exp));
    let deadband = super::deadband(exp);
    let mut seen = 0u64;
    let mut last: Option<(Vec<f64>, Result<AtCommand, RangeError>)> = None;
    for f in frames {
        let f = f.map_err(|e| RunError::Source(e.to_string()))?;
        let mut h = tuples.buffer();
        encoding.encode(&f.readings, &mut h.image);
        h.readings.clone_from(&f.readings);
        h.pose = [f.pose.x, f.pose.y, f.pose.theta];
        h.t = f.t;
        let u = f.value.map(|v| v.to_vec());
        tuples.push(h, u.as_deref(), broken(exp, &f), |u, a, b| {
            let reference = geometry.as_ref().ok().map(|g| g.predict(encoding, u, a, b));
            let other = reference.as_ref().map(|(p, k)| Other {
                predicted: p,
                known: k,
            });
            // a simulation holds one value for many tuples: fit it once
            if last.as_ref().is_none_or(|(v, _)| v.as_slice() != u) {
                last = Some((u.to_vec(), at_command(model, u, deadband, still_identity)));
            }
            let Some((_, Ok(at))) = &last else {
                out.outside_range += 1;
                return;
            };
            let vs_reference = evaluate::score_at(at, u, &a.image, &b.image, kps, other);
            let moving = u.iter().zip(deadband).any(|(x, d)| x.abs() > d);
            out.scored.push(Scored {
                u: u.to_vec(),
                speed: forward_speed(exp, u),
                moving,
                vs_discrete: discrete(at, signs, u, &a.image, &b.image, kps),
                vs_reference,
            });
        });
        seen += 1;
        if seen % 256 == 0 {
            progress(seen);
        }
    }
    out.tuples = tuples.stats().clone();
    Ok(out)
}

/// The model at `u`; with `still_identity`, a still command (inside the
/// sign deadband) predicted as the identity, as the discrete runs do
/// (prediction.null_identity).
fn at_command(
    model: &ContinuousModel,
    u: &[f64],
    deadband: [f64; 2],
    still_identity: bool,
) -> Result<AtCommand, RangeError> {
    let mut at = model.at(u)?;
    let still = u.iter().zip(deadband).all(|(x, d)| x.abs() <= d);
    if still && still_identity {
        at.flow = Flow::new(at.flow.domain(), vec![[0.0; 2]; at.flow.domain().len()]);
    }
    Ok(at)
}

/// The tuple scored against the sign model's map of `u`'s sign bin.
fn discrete(
    at: &AtCommand,
    signs: &ContinuousModel,
    u: &[f64],
    y0: &[f32],
    y1: &[f32],
    kps: f32,
) -> Option<TupleScore> {
    let b = signs.space().bin(u).ok()?;
    let k = signs.bins().binary_search(&b).ok()?;
    let d = signs.domain();
    let predicted = Flow::sample(d, y0, &signs.bin_flows()[k].positions(1));
    let gamma = signs.bin_model().maps[k].gamma();
    let known: Vec<bool> = gamma.iter().map(|&g| is_known(g, 1, kps)).collect();
    let other = Other {
        predicted: &predicted,
        known: &known,
    };
    Some(evaluate::score_at(at, u, y0, y1, kps, Some(other)))
}

/// What the geometric reference needs of a real log.
struct Geometry {
    beams: Beams,
    /// Poses in the frames (else the mean twist over the tuple's time).
    poses: bool,
}

fn geometry(exp: &Single) -> Result<Geometry, String> {
    let Some(real) = &exp.real else {
        return Err("a simulation (the reference is for real logs)".into());
    };
    let poses = match real.model {
        CommandModel::Unicycle => true,
        CommandModel::DifferentialDrive {
            twist_axle: Some(_),
            ..
        } => false,
        CommandModel::DifferentialDrive { .. } => {
            return Err(
                "wheel speeds without an axle: give odometry.commands = \"twist\" and odometry.axle for the reference"
                    .into(),
            );
        }
    };
    let n = real.stats.beams;
    let fov = real.fov_deg.to_radians();
    let beams = if (real.fov_deg - 360.0).abs() < 1e-9 {
        let step = std::f64::consts::TAU / n as f64;
        Beams {
            n,
            first: -std::f64::consts::PI,
            last: std::f64::consts::PI - step,
        }
    } else {
        Beams {
            n,
            first: -fov / 2.0,
            last: fov / 2.0,
        }
    };
    Ok(Geometry { beams, poses })
}

impl Geometry {
    /// The reference's encoded prediction of `b` from `a`, and which cells
    /// it knows (a row whose every return was re-projected).
    fn predict(&self, encoding: &Encoding, u: &[f64], a: &Held, b: &Held) -> (Vec<f32>, Vec<bool>) {
        let m = if self.poses {
            Motion::between(a.pose, b.pose)
        } else {
            arc(u[0], u[1], b.t - a.t)
        };
        let ranges = reference::predict(&a.readings, self.beams, m);
        let mut img = Vec::new();
        encoding.encode(&ranges, &mut img);
        let d = encoding.domain();
        let known = match encoding {
            Encoding::PopCode(pc) => {
                let row_known: Vec<bool> = (0..pc.rows())
                    .map(|r| {
                        pc.readings_of(r).all(|k| {
                            let had = a.readings[k].is_finite() && a.readings[k] > 0.0;
                            !had || ranges[k].is_finite()
                        })
                    })
                    .collect();
                (0..d.len()).map(|i| row_known[d.coords(i).0]).collect()
            }
            Encoding::Raw(_) => ranges.iter().map(|r| r.is_finite()).collect(),
        };
        (img, known)
    }
}

/// The motion of a constant twist `(v, ω)` held for `t` seconds.
fn arc(v: f64, w: f64, t: f64) -> Motion {
    let th = w * t;
    if th.abs() < 1e-9 {
        return Motion {
            dx: v * t,
            dy: 0.0,
            dtheta: th,
        };
    }
    let r = v / w;
    Motion {
        dx: r * th.sin(),
        dy: r * (1.0 - th.cos()),
        dtheta: th,
    }
}
