//! Checks of the learner: population code, tuple interval, search
//! window, command alphabet, images, and its size in memory.

use super::checked::{Prediction, RealLog, Scenario, canonical_commands};
use super::defaults as default;
use super::error::{ConfigError, invalid, num};
use super::file::{LearnerSection, PopCodeSection};
use super::keys::experiment as key;
use super::rules::*;
use crate::domain::Domain;
use crate::encoding::Encoding;
use crate::estimator::{SearchWindow, check_window};
use crate::popcode::{Centres, PopCode};
use crate::sensor::RangeFinder;
use dds::learn::Aggregation;
use std::path::Path;

/// The population code's centres: `"uniform"` (None) or `"quantiles"`,
/// calibrated on `calibration_s` seconds (default 120) of training frames
/// at `rate_hz` (Some(frames)). `calibration_s` applies to quantiles only.
pub fn popcode_centres(
    file: &Path,
    centres_key: &str,
    centres: &str,
    calibration_key: &str,
    calibration_s: Option<f64>,
    rate_hz: f64,
) -> Result<Option<u64>, ConfigError> {
    match centres {
        "uniform" => match calibration_s {
            Some(_) => Err(invalid(
                file,
                calibration_key,
                "(given)",
                format!("applies with {centres_key} = \"quantiles\" only"),
            )),
            None => Ok(None),
        },
        "quantiles" => {
            let s = pos_max(
                file,
                calibration_key,
                calibration_s.unwrap_or(default::CALIBRATION_S),
                MAX_DURATION_S,
                "s",
            )?;
            Ok(Some(
                frames_of(file, calibration_key, s, rate_hz, MAX_FRAMES)?.max(1),
            ))
        }
        other => Err(invalid(
            file,
            centres_key,
            format!("\"{other}\""),
            "must be \"uniform\" (cells uniform in metres, the paper) or \"quantiles\" (uniform over the readings' distribution)",
        )),
    }
}

/// Bytes the learner of an experiment takes: the learner and its inverse
/// (the same learner on the reversed tuples), plus `buffered_images`
/// f32 images of the domain.
pub fn learner_memory_bytes(
    domain: &crate::domain::Domain,
    window: &SearchWindow,
    n_commands: usize,
    images_u8: bool,
    buffered_images: u64,
) -> u64 {
    let one = if images_u8 {
        crate::estimator_u8::memory_bytes(domain, window, n_commands)
    } else {
        crate::estimator::memory_bytes(domain, window, n_commands)
    };
    one.saturating_mul(2)
        .saturating_add(buffered_images.saturating_mul(4 * domain.len() as u64))
}

/// Refuse a learner larger than `limit` bytes, naming the window key.
#[allow(clippy::too_many_arguments)]
pub(crate) fn check_learner_memory(
    file: &Path,
    key: &str,
    domain: &crate::domain::Domain,
    window: &SearchWindow,
    n_commands: usize,
    images_u8: bool,
    buffered_images: u64,
    frame_bytes: u64,
    limit: crate::memory::Limit,
) -> Result<(), ConfigError> {
    let needed = learner_memory_bytes(domain, window, n_commands, images_u8, buffered_images)
        .saturating_add(frame_bytes);
    if needed > limit.bytes {
        return Err(invalid(
            file,
            key,
            format!("[{}, {}]", window.rows, window.cols),
            format!(
                "the {} learner of {n_commands} commands (and its inverse) on the {}×{} domain with a {}×{} window, and the frames it keeps, would need {}; the limit is {limit}; use a smaller window, fewer popcode rows or cells, or a smaller sensor",
                if images_u8 { "u8" } else { "f32" },
                domain.rows.len,
                domain.cols.len,
                2 * window.rows + 1,
                2 * window.cols + 1,
                crate::memory::format_gb(needed),
            ),
        ));
    }
    Ok(())
}

/// `[popcode]` of a range-finder: the population code and, for quantile
/// centres, the frames they are calibrated on.
pub(crate) fn popcode(
    p: &Path,
    pc: &PopCodeSection,
    rf: &RangeFinder,
    rate_hz: f64,
    simulated: bool,
) -> Result<(Encoding, Option<u64>), ConfigError> {
    let rays = rf.rays;
    let rows = popcode_rows(p, pc, rf, simulated)?;
    if simulated && rays % rows != 0 {
        return Err(invalid(
            p,
            "popcode.rows",
            rows,
            format!(
                "must divide the number of rays ({rays}) so each row groups the same number of rays"
            ),
        ));
    }
    let cells = key::POPCODE_CELLS.int(p, pc.cells.unwrap_or(default::POPCODE_CELLS))?;
    let sigma_fraction = key::POPCODE_SIGMA_FRACTION
        .real(p, pc.sigma_fraction.unwrap_or(default::SIGMA_FRACTION))?;
    let calibration_frames = popcode_centres(
        p,
        "popcode.centres",
        pc.centres.as_deref().unwrap_or(default::CENTRES),
        "popcode.calibration_s",
        pc.calibration_s,
        rate_hz,
    )?;
    let [lo, hi] = [rf.min_range, rf.max_range];
    let code = PopCode {
        readings: rays,
        rows,
        cells,
        lo: 0.0f32.min(lo),
        hi,
        sigma: (sigma_fraction as f32) * (hi - 0.0f32.min(lo)),
        wraps: rf.is_full_circle(),
        centres: Centres::Uniform,
    };
    Ok((Encoding::PopCode(code), calibration_frames))
}

/// `popcode.rows`, or the rows of angular width nearest `popcode.row_deg`:
/// among the divisors of the rays in a simulation (each row groups the same
/// rays), any count in [1, rays] for a real log; ties go to more rows.
fn popcode_rows(
    p: &Path,
    pc: &PopCodeSection,
    rf: &RangeFinder,
    simulated: bool,
) -> Result<usize, ConfigError> {
    let rays = rf.rays;
    let Some(deg) = pc.row_deg else {
        let rows = pc.rows.unwrap_or(default::POPCODE_ROWS.min(rays as i64));
        return count(p, "popcode.rows", rows, 1, rays as i64);
    };
    if let Some(r) = pc.rows {
        return Err(invalid(
            p,
            "popcode.row_deg",
            num(deg),
            format!("give popcode.rows (here {r}) or popcode.row_deg, not both"),
        ));
    }
    let deg = key::POPCODE_ROW_DEG.real(p, deg)?;
    let fov = (rf.fov as f64).to_degrees();
    let width = |rows: usize| (fov / rows as f64 - deg).abs();
    let rows = (1..=rays)
        .rev()
        .filter(|r| !simulated || rays % r == 0)
        .min_by(|&a, &b| width(a).total_cmp(&width(b)))
        .unwrap_or(1);
    Ok(rows)
}

/// `learner.tuple_interval_s`: seconds and frames (a whole number of
/// frames in a simulation; a real log's default is one scan period).
pub(crate) fn tuple_interval(
    p: &Path,
    l: &LearnerSection,
    scenario: &Scenario,
    upto: Upto,
) -> Result<(f64, usize), ConfigError> {
    let (max, unit) = upto.bound(l.tuple_interval_s.is_some());
    let default_s = if upto.simulated {
        default::TUPLE_INTERVAL_S
    } else {
        1.0 / scenario.rate_hz
    };
    let interval_s = pos_max(
        p,
        "learner.tuple_interval_s",
        l.tuple_interval_s.unwrap_or(default_s),
        max,
        unit,
    )?;
    let interval_frames = (interval_s * scenario.rate_hz).round() as usize;
    if interval_frames < 1
        || (upto.simulated
            && ((interval_frames as f64 / scenario.rate_hz) - interval_s).abs() > 1e-6)
    {
        return Err(invalid(
            p,
            "learner.tuple_interval_s",
            interval_s,
            format!(
                "must be a whole number of sensor frames (1/{} s each)",
                scenario.rate_hz
            ),
        ));
    }
    Ok((interval_s, interval_frames))
}

/// The key that sets the search window.
fn window_key(l: &LearnerSection) -> &'static str {
    if l.search_radius_fraction.is_some() {
        "learner.search_radius_fraction"
    } else {
        "learner.search_radius_cells"
    }
}

/// `learner.search_radius_cells` or `learner.search_radius_fraction`,
/// fitting the domain.
pub(crate) fn window(
    p: &Path,
    l: &LearnerSection,
    domain: &Domain,
) -> Result<SearchWindow, ConfigError> {
    let window = match (l.search_radius_cells, l.search_radius_fraction) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                p,
                "learner.search_radius_fraction",
                "(given)",
                "give either search_radius_cells or search_radius_fraction, not both",
            ));
        }
        (Some([r, c]), None) => SearchWindow {
            rows: key::LEARNER_SEARCH_RADIUS_CELLS.int_at(p, 0, r)?,
            cols: key::LEARNER_SEARCH_RADIUS_CELLS.int_at(p, 1, c)?,
        },
        (None, Some(m)) => {
            if !(m.is_finite() && m > 0.0 && m < 1.0) {
                return Err(invalid(
                    p,
                    "learner.search_radius_fraction",
                    m,
                    "must be in (0, 1)",
                ));
            }
            SearchWindow {
                rows: (m * domain.rows.len as f64).round() as usize,
                cols: (m * domain.cols.len as f64).round() as usize,
            }
        }
        (None, None) => {
            let [rows, cols] = default::SEARCH_RADIUS_CELLS;
            SearchWindow { rows, cols }
        }
    };
    if let Err(e) = check_window(domain, &window) {
        return Err(invalid(
            p,
            window_key(l),
            format!("[{}, {}]", window.rows, window.cols),
            format!("{e} (domain {}×{})", domain.rows.len, domain.cols.len),
        ));
    }
    Ok(window)
}

/// The command alphabet: `learner.commands`, the canonical commands, or
/// (a real log) the commands its odometry gives often enough.
pub(crate) fn alphabet(
    p: &Path,
    l: &LearnerSection,
    real: Option<&RealLog>,
) -> Result<Vec<[f64; 2]>, ConfigError> {
    use super::file::CommandsKey;
    let given = match &l.commands {
        Some(CommandsKey::Alphabet(c)) => Some(c),
        _ => None,
    };
    let c = match (real, given) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                p,
                "learner.commands",
                "(given)",
                "a real log's commands come from its odometry ([odometry] deadband, min_pairs)",
            ));
        }
        (Some(r), None) => return Ok(r.alphabet.clone()),
        (None, None) => return Ok(canonical_commands()),
        (None, Some(c)) => c,
    };
    for (k, u) in c.iter().enumerate() {
        if !u.iter().all(|v| v.is_finite() && (-1.0..=1.0).contains(v)) {
            return Err(invalid(
                p,
                &format!("learner.commands[{k}]"),
                fmt_cmd(u),
                "commands are normalised to [-1, 1]²",
            ));
        }
        if c[..k].contains(u) {
            return Err(invalid(
                p,
                &format!("learner.commands[{k}]"),
                fmt_cmd(u),
                "appears twice",
            ));
        }
    }
    if c.len() < 2 {
        return Err(invalid(
            p,
            "learner.commands",
            c.len(),
            "needs at least 2 commands",
        ));
    }
    Ok(c.clone())
}

/// `learner.images`: whether the 8-bit learner is used.
pub(crate) fn images(p: &Path, l: &LearnerSection) -> Result<bool, ConfigError> {
    match l.images.as_deref().unwrap_or(default::IMAGES) {
        "f32" => Ok(false),
        "u8" => Ok(true),
        other => Err(invalid(
            p,
            "learner.images",
            format!("\"{other}\""),
            "must be \"f32\" (the images as they are) or \"u8\" (quantised to 8 bits, learned by the exact 8-bit learner)",
        )),
    }
}

/// `learner.still_preference`, in [0, 1).
pub(crate) fn still_preference(p: &Path, l: &LearnerSection) -> Result<f32, ConfigError> {
    let v = l.still_preference.unwrap_or(default::STILL_PREFERENCE);
    if !(0.0..1.0).contains(&v) {
        return Err(invalid(
            p,
            "learner.still_preference",
            v,
            "must be in [0, 1)",
        ));
    }
    Ok(v as f32)
}

/// `learner.still_gate`, in [0, 1).
pub(crate) fn still_gate(p: &Path, l: &LearnerSection) -> Result<f32, ConfigError> {
    let v = l.still_gate.unwrap_or(default::STILL_GATE);
    if !(0.0..1.0).contains(&v) {
        return Err(invalid(
            p,
            "learner.still_gate",
            v,
            "must be in [0, 1) (0 turns it off)",
        ));
    }
    Ok(v as f32)
}

/// `learner.aggregation` and `learner.aggregation_radius_cells`.
pub(crate) fn aggregation(p: &Path, l: &LearnerSection) -> Result<Aggregation, ConfigError> {
    let r = l
        .aggregation_radius_cells
        .unwrap_or(default::AGGREGATION_RADIUS_CELLS);
    let max = Aggregation::MAX_RADIUS as i64;
    if r.iter().any(|&x| !(0..=max).contains(&x)) {
        return Err(invalid(
            p,
            "learner.aggregation_radius_cells",
            format!("{r:?}"),
            format!("each radius must be in [0, {max}]"),
        ));
    }
    let radius = [r[0] as usize, r[1] as usize];
    match l.aggregation.as_deref().unwrap_or(default::AGGREGATION) {
        "none" => Ok(Aggregation::None),
        "box" => Ok(Aggregation::Box { radius }),
        "gaussian" => Ok(Aggregation::Gaussian { radius }),
        other => Err(invalid(
            p,
            "learner.aggregation",
            format!("\"{other}\""),
            "must be \"none\" (the paper's argmin), \"box\" or \"gaussian\" (costs pooled over neighbouring cells)",
        )),
    }
}

/// What sizes a learner.
pub(crate) struct LearnerSize<'a> {
    /// The search window.
    pub window: &'a SearchWindow,
    /// Commands.
    pub n_commands: usize,
    /// The 8-bit learner.
    pub images_u8: bool,
    /// Frames between a tuple's observations.
    pub interval_frames: usize,
    /// Training frames (each keeps its position in the trajectory).
    pub frames: u64,
    /// Frames buffered whole to calibrate quantile centres.
    pub calibration_frames: u64,
    /// Readings per frame.
    pub readings: usize,
}

/// Bytes of the frames a run keeps besides the learner: the trajectory
/// (two f32 a frame, twice that while its vector grows) and the frames
/// buffered whole for calibration (readings and the frame's own fields).
fn frame_bytes(s: &LearnerSize) -> u64 {
    let frame = (4 * s.readings + std::mem::size_of::<crate::sim::Frame>()) as u64;
    s.frames
        .saturating_mul(16)
        .saturating_add(s.calibration_frames.saturating_mul(frame))
}

/// The learner, its inverse and the buffered images fit the memory limit.
pub(crate) fn check_size(
    p: &Path,
    l: &LearnerSection,
    domain: &Domain,
    s: &LearnerSize,
    prediction: Option<&Prediction>,
) -> Result<(), ConfigError> {
    // The images buffered: the tuple window, and prediction's horizon and
    // powers of the maps (one per command and horizon, two words a cell).
    let buffered_images = s.interval_frames as u64
        + 1
        + prediction.map_or(0, |pr| {
            (pr.horizons[pr.horizons.len() - 1] * s.interval_frames) as u64
                + 1
                + 2 * (s.n_commands * pr.horizons.len()) as u64
        });
    let limit = crate::memory::limit().map_err(|m| invalid(p, "learner", "(the learner)", m))?;
    check_learner_memory(
        p,
        window_key(l),
        domain,
        s.window,
        s.n_commands,
        s.images_u8,
        buffered_images,
        frame_bytes(s),
        limit,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows_of(rf: &RangeFinder, rows: Option<i64>, row_deg: Option<f64>, sim: bool) -> String {
        let pc = PopCodeSection {
            rows,
            row_deg,
            ..Default::default()
        };
        match popcode_rows(Path::new("e.toml"), &pc, rf, sim) {
            Ok(r) => r.to_string(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn row_deg_picks_the_dividing_rows_nearest_the_width() {
        let deg = Some(4.0);
        // 360 rays over 360°: 90 rows of 4°; over the SICK's 180°, 45.
        assert_eq!(
            rows_of(&RangeFinder::full_circle(360), None, deg, true),
            "90"
        );
        assert_eq!(rows_of(&RangeFinder::sick_lms200(), None, deg, true), "45");
        let urg = RangeFinder::hokuyo_urg04lx();
        let sim = rows_of(&urg, None, deg, true).parse::<usize>().unwrap();
        assert_eq!(urg.rays % sim, 0, "a simulated row groups whole rays");
        // 7° over 360 rays: 51.4 rows; 51 does not divide 360, 45 (8°) and
        // 60 (6°) do and are equally near: ties go to more rows. A real
        // log takes the nearest count.
        let ring = RangeFinder::full_circle(360);
        assert_eq!(rows_of(&ring, None, Some(7.0), true), "60");
        assert_eq!(rows_of(&ring, None, Some(7.0), false), "51");
        assert_eq!(rows_of(&ring, Some(30), None, true), "30");
    }

    #[test]
    fn row_deg_errors_name_the_key() {
        let ring = RangeFinder::full_circle(360);
        let both = rows_of(&ring, Some(90), Some(4.0), true);
        assert!(
            both.contains("popcode.row_deg") && both.contains("not both"),
            "{both}"
        );
        for bad in [0.0, -1.0, 400.0, f64::NAN] {
            let e = rows_of(&ring, None, Some(bad), true);
            assert!(
                e.contains("popcode.row_deg") && e.contains("(0, 360]"),
                "{e}"
            );
        }
    }
}
