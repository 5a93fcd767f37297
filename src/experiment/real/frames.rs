//! The second pass: the log streamed as frames, each carrying its pair's
//! command.

use crate::config::RealLog;
use crate::dynamics::Pose;
use crate::reallog::{LogReader, ReadError, Scan};
use crate::sim::Frame;
use dds::tuples::NO_COMMAND;

/// Stream the log as frames: frame k carries scan k and the command of the
/// pair (k, k + 1); a dropped pair has no command ([`NO_COMMAND`]: no tuple
/// is learned from it, whatever `skip_contacts` says) and marks frame k + 1
/// as arrived "with a contact", so no prediction spans it.
pub fn frames(real: &RealLog) -> Result<impl Iterator<Item = Result<Frame, ReadError>>, ReadError> {
    let reader = LogReader::open(&real.source)?;
    let r = real.clone();
    let mut prev: Option<(Scan, bool)> = None;
    let mut index = 0u64;
    let mut reader = reader.fuse();
    let mut finished = false;
    Ok(std::iter::from_fn(move || {
        if finished {
            return None;
        }
        loop {
            match reader.next() {
                Some(Err(e)) => {
                    finished = true;
                    return Some(Err(e));
                }
                Some(Ok(s)) => {
                    let Some((a, arrived_bad)) = prev.take() else {
                        prev = Some((s, false));
                        continue;
                    };
                    let cmd = r
                        .pair_commands
                        .get(index as usize)
                        .copied()
                        .flatten()
                        .map(|j| j as usize);
                    let value = r.pair_values.get(index as usize).copied().flatten();
                    let frame = to_frame(&a, index, cmd.unwrap_or(NO_COMMAND), value, arrived_bad);
                    index += 1;
                    prev = Some((s, cmd.is_none()));
                    return Some(Ok(frame));
                }
                None => {
                    finished = true;
                    return prev
                        .take()
                        .map(|(a, bad)| Ok(to_frame(&a, index, NO_COMMAND, None, bad)));
                }
            }
        }
    }))
}

fn to_frame(
    s: &Scan,
    index: u64,
    command: usize,
    value: Option<[f64; 2]>,
    arrived_bad: bool,
) -> Frame {
    let pose = match s.odometry {
        crate::reallog::Odometry::Pose([x, y, theta]) => Pose { x, y, theta },
        crate::reallog::Odometry::Ticks(_) | crate::reallog::Odometry::None => Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        },
    };
    Frame {
        index,
        t: s.t,
        pose,
        command,
        value,
        contact: arrived_bad,
        readings: s.ranges.clone(),
    }
}
