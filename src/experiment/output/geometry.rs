//! The encoding's axes as arrays of `model.npz` (`row_angle_rad`,
//! `col_range_m`, `pixel_direction_rad`; see `dds_io::model_file`): what
//! a cell of the learner's image is in the world, for the sensors whose
//! geometry is known.

use crate::config::SensorSpec;
use crate::encoding::Encoding;
use crate::model_file::{COL_RANGE, PIXEL_DIRECTION, ROW_ANGLE};
use crate::npz::{Array, Values};
use crate::popcode::PopCode;
use crate::sensor::RangeFinder;

/// The geometry arrays of `encoding` of `sensor`'s readings: a
/// range-finder's population code has row angles and column ranges; a
/// camera (1D or 2D, read as it is) has pixel directions; a field sampler
/// or any other pairing has none.
pub fn geometry(sensor: &SensorSpec, encoding: &Encoding) -> Vec<Array> {
    match (sensor, encoding) {
        (SensorSpec::RangeFinder(r), Encoding::PopCode(p)) if p.readings == r.rays => {
            popcode_axes(r, p)
        }
        (SensorSpec::Camera { fov, pixels, .. }, Encoding::Raw(d)) if d.len() == *pixels => {
            let dirs = (0..*pixels)
                .flat_map(|i| {
                    [
                        crate::sensor::camera_pixel_angle(*fov, *pixels, i) as f64,
                        0.0,
                    ]
                })
                .collect();
            let shape = [d.rows.len as u64, d.cols.len as u64, 2];
            vec![Array::new(PIXEL_DIRECTION, &shape, Values::F64(dirs))]
        }
        (SensorSpec::Camera2d(c), Encoding::Raw(d))
            if d.rows.len == c.height && d.cols.len == c.width =>
        {
            let dirs = (0..c.height)
                .flat_map(|r| (0..c.width).map(move |col| (r, col)))
                .flat_map(|(r, col)| [c.column_angle(col) as f64, c.elevation(r, col) as f64])
                .collect();
            let shape = [c.height as u64, c.width as u64, 2];
            vec![Array::new(PIXEL_DIRECTION, &shape, Values::F64(dirs))]
        }
        _ => Vec::new(),
    }
}

/// Row `r`: the mean direction of its readings; column `j`: the range at
/// its centre (through the quantile knots for a calibrated code).
fn popcode_axes(r: &RangeFinder, p: &PopCode) -> Vec<Array> {
    let rows: Vec<f64> = (0..p.rows())
        .map(|row| {
            let beams = p.readings_of(row);
            let n = beams.len().max(1) as f64;
            beams.map(|i| r.ray_angle(i) as f64).sum::<f64>() / n
        })
        .collect();
    let cols: Vec<f64> = (0..p.cells)
        .map(|j| p.reading(p.center(j)) as f64)
        .collect();
    vec![
        Array::new(ROW_ANGLE, &[rows.len() as u64], Values::F64(rows)),
        Array::new(COL_RANGE, &[cols.len() as u64], Values::F64(cols)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;

    #[test]
    fn a_full_circle_code_starts_behind_and_its_columns_are_ranges() {
        let r = RangeFinder::full_circle(360);
        let p = PopCode {
            readings: 360,
            rows: 90,
            cells: 64,
            lo: 0.2,
            hi: 5.0,
            sigma: 0.05,
            wraps: true,
            centres: crate::popcode::Centres::Uniform,
        };
        let g = geometry(&SensorSpec::RangeFinder(r), &Encoding::PopCode(p));
        let Values::F64(rows) = &g[0].values else {
            panic!()
        };
        let Values::F64(cols) = &g[1].values else {
            panic!()
        };
        assert_eq!(
            (g[0].name.as_str(), g[0].shape.as_slice()),
            (ROW_ANGLE, &[90][..])
        );
        // row 0: beams 0..4, centred 2° after −180°: behind the robot
        assert!(
            (rows[0] + std::f64::consts::PI - 2f64.to_radians()).abs() < 1e-6,
            "{}",
            rows[0]
        );
        assert!(rows.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(g[1].shape, [64]);
        assert!((cols[0] - (0.2 + 0.5 * 4.8 / 64.0)).abs() < 1e-6);
        assert!((cols[63] - (5.0 - 0.5 * 4.8 / 64.0)).abs() < 1e-6);
    }

    #[test]
    fn cameras_give_pixel_directions_and_a_field_sampler_none() {
        let cam = SensorSpec::Camera {
            fov: 1.0,
            pixels: 4,
            max_range: 5.0,
            noise_std: 0.0,
            mount: [0.0; 3],
        };
        let g = geometry(&cam, &Encoding::Raw(Domain::new_1d(4, false)));
        assert_eq!(g[0].shape, [1, 4, 2]);
        let Values::F64(v) = &g[0].values else {
            panic!()
        };
        assert_eq!(v[0], -0.375f32 as f64);
        assert_eq!(v[1], 0.0);
        let c2 = crate::sensor::Camera2dParams {
            fov: 1.2,
            width: 6,
            height: 4,
            mount_height: 0.5,
            max_range: 5.0,
            noise_std: 0.0,
            mount: [0.0; 3],
        };
        let g = geometry(
            &SensorSpec::Camera2d(c2),
            &Encoding::Raw(Domain::new_2d(4, false, 6, false)),
        );
        let Values::F64(v) = &g[0].values else {
            panic!()
        };
        assert_eq!(g[0].shape, [4, 6, 2]);
        // top-left pixel: left (azimuth > 0) and up (elevation > 0)
        assert!(v[0] > 0.0 && v[1] > 0.0, "{v:?}");
        // the field of view spans 1.2 rad between the outer column edges
        assert!(v[0] < 0.6);
        let field = SensorSpec::FieldSampler {
            rows: 2,
            cols: 2,
            spacing: 0.1,
            noise_std: 0.0,
            bumps: 1,
        };
        assert!(geometry(&field, &Encoding::Raw(Domain::new_2d(2, false, 2, false))).is_empty());
    }
}
