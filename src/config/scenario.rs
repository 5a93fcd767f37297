//! Scenario checks: world, robot, sensor.

use super::checked::{RobotKind, Scenario, SensorSpec};
use super::defaults as default;
use super::error::{ConfigError, invalid, num};
use super::file::{RobotSection, ScenarioFile, SensorSection, WorldSection};
use super::keys::scenario as key;
use super::overrides::Override;
use super::rules::*;
use crate::dynamics::{CarLike, DifferentialDrive, Pose, Unicycle};
use crate::sensor::{NoReturn, Occlusion, RangeFinder};
use crate::world::WorldParams;
use std::path::Path;

fn range_finder(p: &Path, s: &SensorSection) -> Result<RangeFinder, ConfigError> {
    let mut sensor = match s.preset.as_deref() {
        None | Some("360") => RangeFinder::full_circle(360),
        Some("hokuyo-270") => RangeFinder::hokuyo(270),
        Some("cheap-360") => RangeFinder::cheap_360(),
        Some("sick-lms200") => RangeFinder::sick_lms200(),
        Some("hokuyo-urg-04lx") => RangeFinder::hokuyo_urg04lx(),
        Some(other) => {
            return Err(invalid(
                p,
                "sensor.preset",
                format!("\"{other}\""),
                "valid presets are \"360\", \"hokuyo-270\", \"cheap-360\", \"sick-lms200\", \"hokuyo-urg-04lx\"",
            ));
        }
    };
    if let Some(fov) = s.fov_deg {
        if !(fov.is_finite() && fov > 0.0 && fov <= 360.0) {
            return Err(invalid(
                p,
                "sensor.fov_deg",
                fov,
                "field of view must be in (0, 360] degrees",
            ));
        }
        sensor.fov = if fov == 360.0 {
            std::f32::consts::TAU
        } else {
            (fov as f32).to_radians()
        };
    }
    if let Some(n) = s.rays {
        sensor.rays = key::SENSOR_RAYS.int(p, n)?;
    }
    if let Some(v) = s.min_range {
        sensor.min_range = key::SENSOR_MIN_RANGE.real(p, v)? as f32;
    }
    if let Some(v) = s.max_range {
        sensor.max_range = key::SENSOR_MAX_RANGE.real(p, v)? as f32;
    }
    if sensor.max_range <= sensor.min_range {
        return Err(invalid(
            p,
            "sensor.max_range",
            sensor.max_range,
            format!("must exceed sensor.min_range ({})", sensor.min_range),
        ));
    }
    if let Some(v) = s.noise_std {
        sensor.noise_std = nonneg_max(
            p,
            "sensor.noise_std",
            v,
            sensor.max_range as f64,
            "m (at most sensor.max_range)",
        )? as f32;
    }
    reading_model(p, s, &mut sensor)?;
    if let Some(m) = s.mount {
        let [x, y, h] = pose3(p, "sensor.mount", m, MAX_LENGTH_M)?;
        sensor.mount = [x as f32, y as f32, (h as f32).to_radians()];
    }
    if let Some(occ) = &s.occlusions {
        sensor.occlusions = Vec::new();
        for (k, o) in occ.iter().enumerate() {
            let half = sensor.fov.to_degrees() as f64 / 2.0;
            if !(o.from_deg.is_finite()
                && o.to_deg.is_finite()
                && o.from_deg < o.to_deg
                && o.from_deg >= -180.0
                && o.to_deg <= 180.0)
            {
                return Err(invalid(
                    p,
                    &format!("sensor.occlusions[{k}]"),
                    format!("[{}, {}]", o.from_deg, o.to_deg),
                    format!(
                        "needs from_deg < to_deg within [-180, 180] (the field of view is ±{half} degrees)"
                    ),
                ));
            }
            sensor.occlusions.push(Occlusion {
                from: (o.from_deg as f32).to_radians(),
                to: (o.to_deg as f32).to_radians(),
                range: key::OCCLUSION_RANGE.real_as(
                    p,
                    &format!("sensor.occlusions[{k}].range"),
                    o.range,
                )? as f32,
            });
        }
    }
    Ok(sensor)
}

/// A range-finder's reading model beyond `noise_std`: proportional noise,
/// dropouts, what no return reads, angular jitter.
fn reading_model(p: &Path, s: &SensorSection, sensor: &mut RangeFinder) -> Result<(), ConfigError> {
    if let Some(v) = s.noise_proportional {
        sensor.noise_proportional = key::SENSOR_NOISE_PROPORTIONAL.real(p, v)? as f32;
    }
    if let Some(v) = s.dropout {
        sensor.dropout = key::SENSOR_DROPOUT.real(p, v)? as f32;
    }
    if let Some(v) = &s.no_return {
        sensor.no_return = match v.as_str() {
            "max-range" => NoReturn::MaxRange,
            "invalid" => NoReturn::Invalid,
            other => {
                return Err(invalid(
                    p,
                    "sensor.no_return",
                    format!("\"{other}\""),
                    "valid values are \"max-range\", \"invalid\"",
                ));
            }
        };
    }
    if let Some(v) = s.angular_jitter_deg {
        sensor.angular_jitter_std = (key::SENSOR_JITTER.real(p, v)? as f32).to_radians();
    }
    Ok(())
}

/// Load and check a scenario file with `overrides` (keys inside it).
pub(crate) fn load_scenario_with(
    path: &Path,
    overrides: &[&Override],
) -> Result<Scenario, ConfigError> {
    let text = super::read::read_config_text(path)?;
    check_scenario_text(&text, path, overrides)
}

/// Check a scenario given as TOML text with `overrides`.
pub(crate) fn check_scenario_text(
    text: &str,
    origin: &Path,
    overrides: &[&Override],
) -> Result<Scenario, ConfigError> {
    let f: ScenarioFile = super::read::parse_toml_with(origin, text, overrides)?;
    check_scenario(origin, f).map_err(|e| super::overrides::attribute(e, origin, overrides))
}

/// Check a parsed scenario file.
pub(crate) fn check_scenario(path: &Path, f: ScenarioFile) -> Result<Scenario, ConfigError> {
    let p = path;
    let (world, arena) = world(p, &f.world)?;
    let robot = robot(p, &f.robot)?;
    let (radius, dt, start) = body(p, &f.robot, arena)?;
    let (sensor, rate_hz) = sensor(p, &f.sensor)?;
    let steps = steps_per_frame(p, rate_hz, dt)?;
    Ok(Scenario {
        path: path.to_path_buf(),
        world,
        robot,
        radius: radius as f32,
        dt,
        start,
        sensor,
        rate_hz,
        steps_per_frame: steps,
    })
}

/// `[world]`: the generator's parameters and the arena.
fn world(p: &Path, w: &WorldSection) -> Result<(WorldParams, [f64; 2]), ConfigError> {
    let dw = WorldParams::default();
    let arena = w.arena.unwrap_or([dw.arena[0] as f64, dw.arena[1] as f64]);
    for (k, v) in arena.iter().enumerate() {
        if !(v.is_finite() && (1.0..=1000.0).contains(v)) {
            return Err(invalid(
                p,
                &format!("world.arena[{k}]"),
                v,
                "arena sides must be in [1, 1000] metres",
            ));
        }
    }
    let size = w
        .obstacle_size
        .unwrap_or([dw.size[0] as f64, dw.size[1] as f64]);
    let side = arena[0].min(arena[1]);
    if !(size[0].is_finite()
        && size[1].is_finite()
        && size[0] > 0.0
        && size[0] <= size[1]
        && size[1] <= side)
    {
        return Err(invalid(
            p,
            "world.obstacle_size",
            format!("[{}, {}]", size[0], size[1]),
            format!(
                "must be [min, max] with 0 < min ≤ max ≤ {side} (the smaller arena side), metres"
            ),
        ));
    }
    let world = WorldParams {
        arena: [arena[0] as f32, arena[1] as f32],
        obstacles: key::WORLD_OBSTACLES.int(p, w.obstacles.unwrap_or(dw.obstacles as i64))?,
        size: [size[0] as f32, size[1] as f32],
        min_free_space: nonneg_max(
            p,
            "world.min_free_space",
            w.min_free_space.unwrap_or(dw.min_free_space as f64),
            side / 2.0,
            "m (half the smaller arena side)",
        )? as f32,
        nonconvex_fraction: key::WORLD_NONCONVEX.real(
            p,
            w.nonconvex_fraction.unwrap_or(dw.nonconvex_fraction as f64),
        )? as f32,
        ..movers(p, w)?
    };

    Ok((world, arena))
}

/// The `[world]` keys of things that move: the generator's defaults with
/// the movers and boxes asked for.
fn movers(p: &Path, w: &WorldSection) -> Result<WorldParams, ConfigError> {
    let d = WorldParams::default();
    let size =
        |k: &key::Key, v: Option<f64>, dv: f32| k.real(p, v.unwrap_or(dv as f64)).map(|v| v as f32);
    Ok(WorldParams {
        movers: key::WORLD_MOVERS.int(p, w.movers.unwrap_or(0))?,
        mover_radius: size(&key::WORLD_MOVER_RADIUS, w.mover_radius, d.mover_radius)?,
        mover_speed: size(&key::WORLD_MOVER_SPEED, w.mover_speed, d.mover_speed)?,
        boxes: key::WORLD_BOXES.int(p, w.boxes.unwrap_or(0))?,
        box_side: size(&key::WORLD_BOX_SIDE, w.box_side, d.box_side)?,
        ..d
    })
}

/// `robot.kind` and its parameters.
fn robot(p: &Path, r: &RobotSection) -> Result<RobotKind, ConfigError> {
    let allowed: &[&str] = match r.kind.as_str() {
        "unicycle" => &["max_linear", "max_angular"],
        "car-like" => &["max_linear", "max_steering_deg", "wheelbase"],
        "differential-drive" => &["max_wheel", "axle"],
        other => {
            return Err(invalid(
                p,
                "robot.kind",
                format!("\"{other}\""),
                "valid kinds are \"unicycle\", \"car-like\", \"differential-drive\"",
            ));
        }
    };
    let given = [
        ("max_linear", r.max_linear.is_some()),
        ("max_angular", r.max_angular.is_some()),
        ("max_steering_deg", r.max_steering_deg.is_some()),
        ("wheelbase", r.wheelbase.is_some()),
        ("max_wheel", r.max_wheel.is_some()),
        ("axle", r.axle.is_some()),
    ];
    only_keys_of(p, "robot", &format!("{} robot", r.kind), &given, allowed)?;
    Ok(match r.kind.as_str() {
        "unicycle" => RobotKind::Unicycle(Unicycle {
            max_linear: key::ROBOT_MAX_LINEAR
                .real(p, r.max_linear.unwrap_or(default::MAX_LINEAR))?,
            max_angular: key::ROBOT_MAX_ANGULAR
                .real(p, r.max_angular.unwrap_or(default::MAX_ANGULAR))?,
        }),
        "car-like" => {
            let deg = pos(
                p,
                "robot.max_steering_deg",
                r.max_steering_deg.unwrap_or(default::MAX_STEERING_DEG),
            )?;
            if deg >= 80.0 {
                return Err(invalid(
                    p,
                    "robot.max_steering_deg",
                    deg,
                    "must be below 80 degrees",
                ));
            }
            RobotKind::CarLike(CarLike {
                max_linear: key::ROBOT_MAX_LINEAR
                    .real(p, r.max_linear.unwrap_or(default::MAX_LINEAR))?,
                max_steering: deg.to_radians(),
                wheelbase: key::ROBOT_WHEELBASE
                    .real(p, r.wheelbase.unwrap_or(default::WHEELBASE))?,
            })
        }
        _ => RobotKind::DifferentialDrive(DifferentialDrive {
            max_wheel: key::ROBOT_MAX_WHEEL.real(p, r.max_wheel.unwrap_or(default::MAX_WHEEL))?,
            axle: key::ROBOT_AXLE.real(p, r.axle.unwrap_or(default::AXLE))?,
        }),
    })
}

/// `robot.radius`, `robot.dt` and `robot.start`: the body in the arena.
fn body(
    p: &Path,
    r: &RobotSection,
    arena: [f64; 2],
) -> Result<(f64, f64, Option<Pose>), ConfigError> {
    let side = arena[0].min(arena[1]);
    // The robot must fit: a random start needs 2 r + 0.2 m of clearance
    // on both sides (see `Simulator::new`).
    let max_radius = side / 4.0 - 0.1;
    let radius = pos(p, "robot.radius", r.radius.unwrap_or(default::ROBOT_RADIUS))?;
    if radius >= max_radius {
        return Err(invalid(
            p,
            "robot.radius",
            radius,
            format!(
                "the robot must fit in the {} m × {} m arena (world.arena): the radius must be below {max_radius} m (a quarter of the smaller side less 0.1 m)",
                arena[0], arena[1]
            ),
        ));
    }
    let dt = key::ROBOT_DT.real(p, r.dt.unwrap_or(default::ROBOT_DT))?;
    let start = match r.start {
        None => None,
        Some(v) => {
            let [x, y, h] = pose3(p, "robot.start", v, MAX_LENGTH_M)?;
            if !(x >= radius && x <= arena[0] - radius && y >= radius && y <= arena[1] - radius) {
                return Err(invalid(
                    p,
                    "robot.start",
                    fmt3(&v),
                    format!(
                        "the robot (radius {radius} m) must start inside the {} m × {} m arena: x in [{radius}, {}], y in [{radius}, {}]",
                        arena[0],
                        arena[1],
                        arena[0] - radius,
                        arena[1] - radius
                    ),
                ));
            }
            Some(Pose {
                x,
                y,
                theta: h.to_radians(),
            })
        }
    };

    Ok((radius, dt, start))
}

/// `[sensor]`: the sensor and its rate.
fn sensor(p: &Path, s: &SensorSection) -> Result<(SensorSpec, f64), ConfigError> {
    let sensor_keys: &[&str] = match s.kind.as_str() {
        "range-finder" => &[
            "preset",
            "fov_deg",
            "rays",
            "min_range",
            "max_range",
            "noise_std",
            "noise_proportional",
            "dropout",
            "no_return",
            "angular_jitter_deg",
            "mount",
            "occlusions",
        ],
        "camera" => &["fov_deg", "pixels", "max_range", "noise_std", "mount"],
        "camera-2d" => &[
            "fov_deg",
            "image",
            "mount_height",
            "max_range",
            "noise_std",
            "mount",
        ],
        "field-sampler" => &["grid", "spacing", "noise_std", "field_bumps"],
        other => {
            return Err(invalid(
                p,
                "sensor.kind",
                format!("\"{other}\""),
                "valid kinds are \"range-finder\", \"camera\", \"camera-2d\", \"field-sampler\"",
            ));
        }
    };
    let given = [
        ("preset", s.preset.is_some()),
        ("fov_deg", s.fov_deg.is_some()),
        ("rays", s.rays.is_some()),
        ("min_range", s.min_range.is_some()),
        ("max_range", s.max_range.is_some()),
        ("noise_std", s.noise_std.is_some()),
        ("noise_proportional", s.noise_proportional.is_some()),
        ("dropout", s.dropout.is_some()),
        ("no_return", s.no_return.is_some()),
        ("angular_jitter_deg", s.angular_jitter_deg.is_some()),
        ("mount", s.mount.is_some()),
        ("occlusions", s.occlusions.is_some()),
        ("pixels", s.pixels.is_some()),
        ("grid", s.grid.is_some()),
        ("spacing", s.spacing.is_some()),
        ("field_bumps", s.field_bumps.is_some()),
        ("image", s.image.is_some()),
        ("mount_height", s.mount_height.is_some()),
    ];
    let mut sensor_all = sensor_keys.to_vec();
    sensor_all.push("rate_hz");
    only_keys_of(p, "sensor", &s.kind, &given, &sensor_all)?;
    let rate_hz = key::SENSOR_RATE_HZ.real(p, s.rate_hz.unwrap_or(default::RATE_HZ))?;
    let sensor = match s.kind.as_str() {
        "camera" => camera(p, s)?,
        "camera-2d" => camera_2d(p, s)?,
        "field-sampler" => field_sampler(p, s)?,
        _ => SensorSpec::RangeFinder(range_finder(p, s)?),
    };
    Ok((sensor, rate_hz))
}

/// The keys both cameras share: `max_range`, `noise_std` (luminance) and
/// `mount` (x, y in metres, heading in degrees → radians).
fn camera_common(p: &Path, s: &SensorSection) -> Result<(f32, f32, [f32; 3]), ConfigError> {
    let mount = pose3(p, "sensor.mount", s.mount.unwrap_or([0.0; 3]), MAX_LENGTH_M)?;
    let max_range =
        key::SENSOR_MAX_RANGE.real(p, s.max_range.unwrap_or(default::CAMERA_MAX_RANGE))?;
    let noise_std = nonneg_max(
        p,
        "sensor.noise_std",
        s.noise_std.unwrap_or(default::CAMERA_NOISE_STD),
        MAX_UNIT_NOISE,
        "(luminance is in [0, 1])",
    )?;
    let mount = [
        mount[0] as f32,
        mount[1] as f32,
        (mount[2] as f32).to_radians(),
    ];
    Ok((max_range as f32, noise_std as f32, mount))
}

/// A 2D camera.
fn camera_2d(p: &Path, s: &SensorSection) -> Result<SensorSpec, ConfigError> {
    let fov = s.fov_deg.unwrap_or(default::CAMERA_FOV_DEG);
    if !(fov.is_finite() && fov > 0.0 && fov < 170.0) {
        return Err(invalid(
            p,
            "sensor.fov_deg",
            fov,
            "a 2D (pinhole) camera's field of view must be in (0, 170) degrees",
        ));
    }
    let [w, h] = s.image.unwrap_or([64, 48]);
    let width = key::SENSOR_IMAGE.int_at(p, 0, w)?;
    let height = key::SENSOR_IMAGE.int_at(p, 1, h)?;
    if width * height > MAX_READINGS {
        return Err(invalid(
            p,
            "sensor.image",
            format!("[{w}, {h}]"),
            format!("width × height must be at most {MAX_READINGS} pixels"),
        ));
    }
    let (max_range, noise_std, mount) = camera_common(p, s)?;
    Ok(SensorSpec::Camera2d(crate::sensor::Camera2dParams {
        fov: (fov as f32).to_radians(),
        width,
        height,
        mount_height: key::SENSOR_MOUNT_HEIGHT.real(p, s.mount_height.unwrap_or(0.5))? as f32,
        max_range,
        noise_std,
        mount,
    }))
}

/// A camera.
fn camera(p: &Path, s: &SensorSection) -> Result<SensorSpec, ConfigError> {
    let fov = s.fov_deg.unwrap_or(default::CAMERA_FOV_DEG);
    if !(fov.is_finite() && fov > 0.0 && fov < 360.0) {
        return Err(invalid(
            p,
            "sensor.fov_deg",
            fov,
            "a camera's field of view must be in (0, 360) degrees",
        ));
    }
    let (max_range, noise_std, mount) = camera_common(p, s)?;
    Ok(SensorSpec::Camera {
        fov: (fov as f32).to_radians(),
        pixels: key::SENSOR_PIXELS.int(p, s.pixels.unwrap_or(default::CAMERA_PIXELS))?,
        max_range,
        noise_std,
        mount,
    })
}

/// A field sampler.
fn field_sampler(p: &Path, s: &SensorSection) -> Result<SensorSpec, ConfigError> {
    let [r, c] = s.grid.unwrap_or(default::FIELD_GRID);
    let rows = key::SENSOR_GRID.int_at(p, 0, r)?;
    let cols = key::SENSOR_GRID.int_at(p, 1, c)?;
    if rows * cols > MAX_READINGS {
        return Err(invalid(
            p,
            "sensor.grid",
            format!("[{rows}, {cols}]"),
            format!("rows × cols must be at most {MAX_READINGS} sensels"),
        ));
    }
    let spacing = pos_max(
        p,
        "sensor.spacing",
        s.spacing.unwrap_or(default::FIELD_SPACING),
        MAX_LENGTH_M / (rows.max(cols) - 1) as f64,
        "m (the grid may span at most 1000 m)",
    )?;
    Ok(SensorSpec::FieldSampler {
        rows,
        cols,
        spacing: spacing as f32,
        noise_std: nonneg_max(
            p,
            "sensor.noise_std",
            s.noise_std.unwrap_or(default::FIELD_NOISE_STD),
            MAX_UNIT_NOISE,
            "(the field is in [0, 1])",
        )? as f32,
        bumps: key::SENSOR_FIELD_BUMPS.int(p, s.field_bumps.unwrap_or(default::FIELD_BUMPS))?,
    })
}

/// Integration steps per sensor frame: a whole number, at most
/// [`MAX_STEPS_PER_FRAME`].
fn steps_per_frame(p: &Path, rate_hz: f64, dt: f64) -> Result<usize, ConfigError> {
    let period = 1.0 / rate_hz;
    let steps = (period / dt).round();
    if steps > MAX_STEPS_PER_FRAME {
        return Err(invalid(
            p,
            "robot.dt",
            dt,
            format!(
                "gives {} integration steps per sensor frame (1/sensor.rate_hz = {} s); at most {MAX_STEPS_PER_FRAME}",
                num(steps),
                num(period)
            ),
        ));
    }
    if steps < 1.0 || ((steps * dt) - period).abs() > 1e-9 * period.max(1.0) {
        return Err(invalid(
            p,
            "robot.dt",
            dt,
            format!(
                "the sensor period 1/rate_hz = {period} s must be a whole number of time steps"
            ),
        ));
    }
    Ok(steps as usize)
}
