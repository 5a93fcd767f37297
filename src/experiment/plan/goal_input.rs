//! The start and goal a user gives `plan`, checked at the edge: an
//! observation file of the model's domain shape, or a pose in free space
//! of the experiment's world. Every refusal names the file or the flag,
//! the value, what is wrong and what would be valid.

use crate::domain::Domain;
use crate::dynamics::Pose;
use crate::sim::Simulator;
use std::path::Path;

/// Read an observation `.npy` for a model of `domain`: shape (rows, cols)
/// (or (cols,) when there is one row), float32 or float64, or uint8 when
/// the model was learned from 8-bit images (`u8_model`); every value
/// finite. `flag` names the option in errors.
pub fn read_observation(
    flag: &str,
    path: &Path,
    domain: Domain,
    u8_model: bool,
) -> Result<Vec<f32>, String> {
    let err = |e: String| format!("{flag} {}: {e}", path.display());
    let f = sim::bounded::open_regular(path).map_err(|e| err(e.to_string()))?;
    let len = f.metadata().map_err(|e| err(e.to_string()))?.len();
    let mut r = std::io::BufReader::new(f);
    let header = crate::npy::header(&mut r, len).map_err(err)?;
    let shape = header.header.shape().to_vec();
    let (h, w) = (domain.rows.len as u64, domain.cols.len as u64);
    let fits = shape == [h, w] || (h == 1 && shape == [w]);
    if !fits {
        return Err(err(format!(
            "shape {shape:?}, the model's domain is ({h}, {w}); give one observation of shape ({h}, {w})"
        )));
    }
    let descr = header.header.dtype().descr();
    let values: Vec<f32> = match descr.as_str() {
        "'<f4'" | "'>f4'" => crate::npy::data::<f32>(header, r).map_err(err)?,
        "'<f8'" | "'>f8'" => {
            let v = crate::npy::data::<f64>(header, r).map_err(err)?;
            if let Some(i) = v.iter().position(|x| x.abs() > f32::MAX as f64) {
                return Err(err(format!(
                    "cell {i}: {} does not fit a float32 (|x| ≤ 3.4e38)",
                    v[i]
                )));
            }
            v.into_iter().map(|x| x as f32).collect()
        }
        "'|u1'" if u8_model => crate::npy::data::<u8>(header, r)
            .map_err(err)?
            .into_iter()
            .map(f32::from)
            .collect(),
        "'|u1'" => {
            return Err(err(
                "dtype uint8, but the model was not learned from 8-bit images; give float32 or float64 values on the model's scale".into(),
            ));
        }
        other => {
            return Err(err(format!(
                "dtype {other}: an observation must be float32 or float64{}",
                if u8_model { " or uint8" } else { "" }
            )));
        }
    };
    if let Some(i) = values.iter().position(|x| !x.is_finite()) {
        return Err(err(format!(
            "cell {i} (row {}, col {}): {} is not a finite value",
            i as u64 / w,
            i as u64 % w,
            values[i]
        )));
    }
    Ok(values)
}

/// Parse `x,y,θ` (m, m, rad) given to `flag`.
pub fn parse_pose(flag: &str, s: &str) -> Result<Pose, String> {
    let v: Option<Vec<f64>> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect();
    match v.as_deref() {
        Some(&[x, y, theta]) => Ok(Pose { x, y, theta }),
        _ => Err(format!(
            "{flag} \"{s}\": not a pose; give three finite numbers x,y,θ (metres, metres, radians), e.g. 2.5,4,0.3"
        )),
    }
}

/// Check that the robot fits at `pose` in the simulator's world: inside
/// the arena and at least its radius from every obstacle and wall.
pub fn check_pose(flag: &str, pose: &Pose, sim: &Simulator) -> Result<(), String> {
    let [w, h] = sim.world().params().arena;
    let r = sim.radius();
    let (x, y) = (pose.x, pose.y);
    let at = format!("{flag} {x},{y},{}", pose.theta);
    if !(x > 0.0 && x < w as f64 && y > 0.0 && y < h as f64) {
        return Err(format!(
            "{at}: outside the world; the arena is {w} × {h} m (0 < x < {w}, 0 < y < {h})"
        ));
    }
    let (c, _) = sim.world().clearance([x as f32, y as f32]);
    if c < 0.0 {
        return Err(format!(
            "{at}: inside an obstacle; give a pose in free space (the robot needs {r} m of clearance)"
        ));
    }
    if c < r {
        return Err(format!(
            "{at}: {c:.3} m from an obstacle or wall, the robot's radius is {r} m; give a pose with at least {r} m of clearance"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pose_needs_three_finite_numbers() {
        assert!(parse_pose("--goal-pose", "1,2,0.5").is_ok());
        for bad in ["1,2", "1,2,3,4", "a,b,c", "1,nan,0", ""] {
            let e = parse_pose("--goal-pose", bad).unwrap_err();
            assert!(
                e.contains("--goal-pose") && e.contains("x,y,θ"),
                "{bad}: {e}"
            );
        }
    }
}
