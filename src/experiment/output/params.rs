//! The "Parameters" section of `report.md`, per data source: a simulation
//! reports its scenario, sensor noise, contacts and policy; a real log its
//! scans, how odometry became commands and which pairs were dropped, and
//! none of the simulator's words.

use super::label;
use crate::config::{RealLog, Single};
use crate::experiment::pipeline::Outcome;
use crate::popcode::Centres;
use std::fmt::Write as _;

/// `v` to at most `digits` significant digits, trailing zeros dropped
/// (`313.1473824977875` → `313.1` at 4; `1200` → `1200`).
pub fn sig(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (digits - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Every parameter line, for the data source of `exp`.
pub fn parameters(s: &mut String, exp: &Single, o: &Outcome) {
    match &exp.real {
        Some(real) => {
            log_parameters(s, exp, o, real);
            odometry_parameters(s, exp, real);
        }
        None => simulation_parameters(s, exp, o),
    }
    encoding_parameters(s, exp, o);
    learner_parameters(s, exp, o);
}

/// Scenario, duration and tuples, sensor, policy (simulation only).
fn simulation_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    let sc = &exp.scenario;
    let ts = &o.tuple_stats;
    let _ = writeln!(s, "- scenario: `{}`", sc.path.display());
    let contacts = if exp.skip_contacts {
        format!(
            ", {} dropped (a contact inside: the simulator's flag, an oracle)",
            ts.dropped_contact
        )
    } else {
        " (no contact flag read: `skip_contacts = false`)".to_string()
    };
    let contacts = if exp.still_gate > 0.0 {
        format!(
            "{contacts}, {} dropped by the still gate (observation changed less than {} × its command's median)",
            ts.dropped_still, exp.still_gate
        )
    } else {
        contacts
    };
    let _ = writeln!(
        s,
        "- duration: {} s at {} Hz = {} frames; tuples of {} frame{}: {} learned, {} dropped (the command changes inside){contacts}; {} frames with a contact",
        sig(exp.duration_s, 6),
        sig(sc.rate_hz, 6),
        ts.frames,
        exp.interval_frames,
        if exp.interval_frames == 1 { "" } else { "s" },
        ts.tuples,
        ts.dropped_command_change,
        o.contacts
    );
    let _ = writeln!(s, "- sensor: {}", sc.sensor.describe());
    let _ = writeln!(
        s,
        "- policy: each command held for a random {}–{} frames",
        exp.hold_frames.0, exp.hold_frames.1
    );
}

/// The real log, its training part and how its pairs became tuples.
fn log_parameters(s: &mut String, exp: &Single, o: &Outcome, real: &RealLog) {
    let st = &real.stats;
    let ts = &o.tuple_stats;
    let _ = writeln!(
        s,
        "- log: `{}`: {} scans of {} beams over {} s (median period {} s), {} % invalid readings; scans from {} held out",
        real.path.display(),
        st.scans,
        st.beams,
        sig(st.duration_s, 4),
        sig(st.median_period_s, 3),
        sig(100.0 * st.invalid_fraction, 3),
        real.holdout_from
    );
    let _ = writeln!(
        s,
        "- training: the first {} scans ({} s); tuples of {} scan{}: {} learned, {} dropped (the command changes inside), {} dropped (a dropped pair inside: see below)",
        ts.frames,
        sig(exp.duration_s, 4),
        exp.interval_frames,
        if exp.interval_frames == 1 { "" } else { "s" },
        ts.tuples,
        ts.dropped_command_change,
        ts.dropped_contact + ts.dropped_no_command
    );
    if let Some(rf) = exp.scenario.sensor.range_finder() {
        let _ = writeln!(
            s,
            "- laser: {} beams over {}°, readings up to {} m used (readings at or beyond {} m are no-return: invalid)",
            rf.rays,
            sig(rf.fov.to_degrees() as f64, 4),
            sig(rf.max_range as f64, 4),
            sig(real.no_return_at as f64, 4)
        );
    }
    log_glitches(s, real);
}

/// What the reader dropped or reinterpreted: error codes, time going back,
/// times replaced by `log.period_s` (lines only when there is something).
fn log_glitches(s: &mut String, real: &RealLog) {
    let r = &real.read;
    let below = real.source.error_codes_below;
    if below > 0.0 {
        let _ = writeln!(
            s,
            "- error codes: {} readings in (0, {} m) are the sensor's error codes, not ranges: no return (log.error_codes_below_m)",
            r.error_codes,
            sig(below as f64, 3)
        );
    }
    if r.scans_time_back > 0 {
        let first = r.first_time_back.map_or(String::new(), |l| {
            let at = if real.format == crate::reallog::Format::Rosbag2 {
                "message"
            } else {
                "line"
            };
            format!(" (the first at {at} {l})")
        });
        let _ = writeln!(
            s,
            "- {} scans dropped: time went back{first}",
            r.scans_time_back
        );
    }
    if r.odometry_time_back > 0 {
        let _ = writeln!(
            s,
            "- {} odometry messages dropped: time went back",
            r.odometry_time_back
        );
    }
    if let Some(p) = r.period_s {
        let _ = writeln!(
            s,
            "- time: the scans are taken as evenly spaced at log.period_s = {} s (the log's own time stamps are not used)",
            sig(p, 6)
        );
    }
}

/// Odometry → commands, the dropped pairs and the commands seen.
fn odometry_parameters(s: &mut String, exp: &Single, real: &RealLog) {
    let st = &real.stats;
    let _ = writeln!(
        s,
        "- odometry → commands: deadbands |v| < {} m/s, |ω| < {} rad/s ({}); consecutive scan pairs dropped over the whole log (training and held out): {} for a time gap > {} s, {} next to a command change (settle_pairs = {}), {} with a command seen fewer than min_pairs = {} times",
        sig(real.deadband[0], 4),
        sig(real.deadband[1], 4),
        if real.deadband_from_data {
            "from the data: a tenth of the 90th percentile of the training |v| and |ω|"
        } else {
            "from the experiment file"
        },
        st.dropped_gap,
        sig(real.max_gap_s, 3),
        st.dropped_unsettled,
        st.settle_pairs,
        st.dropped_rare_command,
        st.min_pairs
    );
    let seen: Vec<String> = st
        .pairs_per_command
        .iter()
        .filter(|(_, tr, ho)| tr + ho > 0)
        .map(|(u, tr, ho)| {
            let learned = if exp.alphabet.contains(u) {
                ""
            } else {
                " (not learned)"
            };
            format!("{} {tr} + {ho}{learned}", label(u))
        })
        .collect();
    let _ = writeln!(
        s,
        "- commands seen (training + held-out pairs): {}",
        seen.join(", ")
    );
}

/// The population code, or the raw domain.
fn encoding_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    let Some(pc) = o.popcode() else {
        let d = exp.encoding.domain();
        let _ = writeln!(
            s,
            "- learned on the raw readings: {}×{} domain",
            d.rows.len, d.cols.len
        );
        return;
    };
    let centres = match &pc.centres {
        Centres::Uniform => format!("σ = {} m", sig(pc.sigma as f64, 3)),
        Centres::Quantiles(q) => format!(
            "centres at the quantiles of the readings ({} knots from {} to {} m), σ = {} of the distribution",
            q.len(),
            sig(q[0] as f64, 4),
            sig(q[q.len() - 1] as f64, 4),
            sig(pc.sigma as f64, 3)
        ),
    };
    let _ = writeln!(
        s,
        "- population code: {} rows × {} cells, {centres}; rows wrap: {}",
        pc.rows(),
        pc.cells,
        pc.wraps
    );
}

/// The learner.
fn learner_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    let _ = writeln!(
        s,
        "- learner: {} images, tuple interval {} frames, search radius {}×{} cells{}; estimator memory {:.1} MiB; Γ scale τ (`gamma_scale`, the mean one-step change of the signal over the commands) = {}",
        if exp.images_u8 {
            "8-bit (exact 8-bit learner)"
        } else {
            "f32"
        },
        exp.interval_frames,
        exp.window.rows,
        exp.window.cols,
        if exp.real.is_some() {
            String::new()
        } else {
            format!(", skip contacts: {}", exp.skip_contacts)
        },
        o.estimator_bytes as f64 / (1 << 20) as f64,
        sig(o.tau as f64, 4)
    );
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn sig_keeps_at_most_the_digits_asked_for() {
        assert_eq!(sig(313.1473824977875, 4), "313.1");
        assert_eq!(sig(4.761336301479495, 4), "4.761");
        assert_eq!(sig(1200.0, 4), "1200");
        assert_eq!(sig(0.05, 4), "0.05");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(123456.7, 3), "123457");
    }
}
