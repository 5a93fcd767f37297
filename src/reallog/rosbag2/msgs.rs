//! The ROS 2 messages read from a bag, decoded from CDR:
//! `sensor_msgs/msg/LaserScan`, `nav_msgs/msg/Odometry`,
//! `geometry_msgs/msg/Twist` and `geometry_msgs/msg/TwistStamped`.

use super::cdr::Cdr;

/// The scans' message type.
pub const LASER_SCAN: &str = "sensor_msgs/msg/LaserScan";
/// The odometry's message type.
pub const ODOMETRY: &str = "nav_msgs/msg/Odometry";
/// A command's message type.
pub const TWIST: &str = "geometry_msgs/msg/Twist";
/// A stamped command's message type.
pub const TWIST_STAMPED: &str = "geometry_msgs/msg/TwistStamped";

/// `std_msgs/msg/Header`'s stamp as seconds (`None`: never set, 0).
fn header(c: &mut Cdr) -> Result<Option<f64>, String> {
    let sec = c.i32("header.stamp.sec")?;
    let nsec = c.u32("header.stamp.nanosec")?;
    if nsec >= 1_000_000_000 {
        return Err(format!(
            "header.stamp.nanosec = {nsec}: must be below 1000000000"
        ));
    }
    c.string("header.frame_id")?;
    Ok((sec != 0 || nsec != 0).then_some(sec as f64 + nsec as f64 * 1e-9))
}

/// A `sensor_msgs/msg/LaserScan`.
#[derive(Clone, Debug, PartialEq)]
pub struct LaserScan {
    /// Header stamp, seconds (`None`: not set).
    pub stamp: Option<f64>,
    /// Angle of the first beam, rad.
    pub angle_min: f32,
    /// Angle of the last beam, rad.
    pub angle_max: f32,
    /// Smallest valid range, m.
    pub range_min: f32,
    /// Largest valid range, m.
    pub range_max: f32,
    /// Ranges, m, as in the message.
    pub ranges: Vec<f32>,
}

impl LaserScan {
    /// Decode one.
    pub fn decode(data: &[u8]) -> Result<Self, String> {
        let mut c = Cdr::new(data)?;
        let stamp = header(&mut c)?;
        let angle_min = c.f32("angle_min")?;
        let angle_max = c.f32("angle_max")?;
        for w in ["angle_increment", "time_increment", "scan_time"] {
            c.f32(w)?;
        }
        let range_min = c.f32("range_min")?;
        let range_max = c.f32("range_max")?;
        let ranges = c.f32_seq("ranges")?;
        c.skip_f32_seq("intensities")?;
        Ok(LaserScan {
            stamp,
            angle_min,
            angle_max,
            range_min,
            range_max,
            ranges,
        })
    }
}

/// A `nav_msgs/msg/Odometry`: the planar pose and twist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odom {
    /// Header stamp, seconds (`None`: not set).
    pub stamp: Option<f64>,
    /// x, y (m) and the heading (yaw of the orientation, rad).
    pub pose: [f64; 3],
    /// Forward velocity `twist.linear.x` (m/s) and `twist.angular.z` (rad/s).
    pub twist: [f64; 2],
}

fn xyz(c: &mut Cdr, what: &str) -> Result<[f64; 3], String> {
    Ok([c.f64(what)?, c.f64(what)?, c.f64(what)?])
}

impl Odom {
    /// Decode one.
    pub fn decode(data: &[u8]) -> Result<Self, String> {
        let mut c = Cdr::new(data)?;
        let stamp = header(&mut c)?;
        c.string("child_frame_id")?;
        let p = xyz(&mut c, "pose.pose.position")?;
        let [qx, qy, qz] = xyz(&mut c, "pose.pose.orientation")?;
        let qw = c.f64("pose.pose.orientation.w")?;
        c.skip_f64(36, "pose.covariance")?;
        let lin = xyz(&mut c, "twist.twist.linear")?;
        let ang = xyz(&mut c, "twist.twist.angular")?;
        c.skip_f64(36, "twist.covariance")?;
        let norm = qx * qx + qy * qy + qz * qz + qw * qw;
        if !(norm.is_finite() && norm > 1e-12) {
            return Err(format!(
                "pose.pose.orientation ({qx}, {qy}, {qz}, {qw}) is not a rotation"
            ));
        }
        let yaw = (2.0 * (qw * qz + qx * qy)).atan2(1.0 - 2.0 * (qy * qy + qz * qz));
        let v = [p[0], p[1], yaw, lin[0], ang[2]];
        if !v.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "pose or twist is not finite (x {}, y {}, yaw {}, v {}, ω {})",
                v[0], v[1], v[2], v[3], v[4]
            ));
        }
        Ok(Odom {
            stamp,
            pose: [p[0], p[1], yaw],
            twist: [lin[0], ang[2]],
        })
    }
}

/// A command: `geometry_msgs/msg/Twist` (or `TwistStamped` when
/// `stamped`) as `(linear.x m/s, angular.z rad/s)`.
pub fn command(data: &[u8], stamped: bool) -> Result<[f64; 2], String> {
    let mut c = Cdr::new(data)?;
    if stamped {
        header(&mut c)?;
    }
    let lin = xyz(&mut c, "linear")?;
    let ang = xyz(&mut c, "angular")?;
    let v = [lin[0], ang[2]];
    if !v.iter().all(|x| x.is_finite()) {
        return Err(format!(
            "linear.x {} or angular.z {} is not finite",
            v[0], v[1]
        ));
    }
    Ok(v)
}
