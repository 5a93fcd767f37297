//! BreezySLAM logs: a timestamp in µs, wheel ticks and ranges in mm per line.

use super::{MAX_BEAMS, Odometry, ReadError, Reader, Scan};
use std::io::BufRead;

impl<R: BufRead> Reader<R> {
    pub(super) fn parse_breezy(&mut self, text: &str) -> Result<Option<Scan>, ReadError> {
        // count before collecting: no allocation for a damaged line
        let n = text.split_whitespace().count();
        if n == 0 {
            return Ok(None);
        }
        const FIRST_RANGE: usize = 24;
        let beams = match self.beams {
            Some(b) => b,
            None => n.saturating_sub(FIRST_RANGE),
        };
        if beams == 0 || beams > MAX_BEAMS || n != FIRST_RANGE + beams {
            return Err(self.err(format!(
                "{n} fields where a scan of {beams} beams has {} (timestamp, 23 fields, ranges; at most {MAX_BEAMS} beams)",
                FIRST_RANGE + beams
            )));
        }
        let toks: Vec<&str> = text.split_whitespace().collect();
        self.check_beams(beams)?;
        let t_us = self.num(Some(toks[0]), "timestamp_us")?;
        self.num(Some(toks[1]), "field 1")?;
        let left = self.num(Some(toks[2]), "left_ticks")?;
        let right = self.num(Some(toks[3]), "right_ticks")?;
        if !(t_us.is_finite() && left.is_finite() && right.is_finite()) {
            return Err(self.err("timestamp or wheel ticks are not finite".into()));
        }
        for (i, tok) in toks[4..FIRST_RANGE].iter().enumerate() {
            self.num(Some(tok), &format!("field {}", i + 4))?;
        }
        let mut ranges = Vec::with_capacity(beams);
        for (i, tok) in toks[FIRST_RANGE..].iter().enumerate() {
            let v = self.num(Some(tok), &format!("range {i}"))?;
            ranges.push(self.range(v, 0.001));
        }
        Ok(Some(Scan {
            line: self.line,
            t: t_us * 1e-6,
            ranges,
            odometry: Odometry::Ticks([left, right]),
            velocity: None,
        }))
    }
}
