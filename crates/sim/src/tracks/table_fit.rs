//! The table plane from the recorded bounces (`--fit-table`).
//!
//! At a bounce the ball centre is one radius above the table top, so the measured bounce
//! points ([`MeasuredBounce`](super::MeasuredBounce)) lie on the plane of the table top
//! shifted up by r. A least-squares plane `z = a + b x + c y` through them (the tilt only
//! when the bounces spread over at least 0.1 m in x and in y, else a height alone) is
//! refitted without the bounces more than `max(3.5 · 1.4826 · MAD, 5 mm)` off the previous
//! fit, until the kept set stops changing (floor or paddle minima, a bad frame). The table
//! top is then `z = a + b x + c y − r √(1+b²+c²)`.
//! The fit's transform rotates the plane's normal onto +z (the smallest rotation, about the
//! point (0, 0, a)) and shifts the bounce plane to z = r, so the table top is z = 0.

use nalgebra::{Matrix3, Rotation3, Vector3};
use pingpong_core::math::Vec3;

use super::fit::median;
use super::split::Flight;
use super::{RigidTransform, TrackError};

/// Least spread of the bounces in x and in y (standard deviation) for a tilt fit, m.
pub const MIN_SPREAD_FOR_TILT_M: f64 = 0.1;

/// The fitted table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableFit {
    /// Table-top height at x = y = 0 in the input frame, m.
    pub height_m: f64,
    /// dz/dx of the table top.
    pub slope_x: f64,
    /// dz/dy of the table top.
    pub slope_y: f64,
    /// Angle between the table's normal and +z, degrees.
    pub tilt_deg: f64,
    /// `false` when the bounces did not spread enough for a tilt: a height alone.
    pub tilt_fitted: bool,
    /// Bounces used in the final fit.
    pub bounces_used: usize,
    /// Bounces left out as outliers.
    pub bounces_dropped: usize,
    /// RMS distance (in z) of the used bounces from the plane, m.
    pub rms_residual_m: f64,
    /// The input frame → the table frame T (table top at z = 0).
    pub transform: RigidTransform,
}

fn plane(points: &[Vec3<f64>], tilt: bool) -> Option<(f64, f64, f64)> {
    if points.is_empty() {
        return None;
    }
    if !tilt {
        let a = points.iter().map(|p| p.z).sum::<f64>() / points.len() as f64;
        return Some((a, 0.0, 0.0));
    }
    let mut m = Matrix3::zeros();
    let mut v = Vector3::zeros();
    for p in points {
        let x = Vector3::new(1.0, p.x, p.y);
        m += x * x.transpose();
        v += x * p.z;
    }
    let c = m.try_inverse()? * v;
    c.iter()
        .all(|c| c.is_finite())
        .then_some((c[0], c[1], c[2]))
}

fn spread(points: &[Vec3<f64>], k: usize) -> f64 {
    let n = points.len() as f64;
    let mean = points.iter().map(|p| p[k]).sum::<f64>() / n;
    (points.iter().map(|p| (p[k] - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// Fits the table to the bounces of `flights` (see the module docs); `radius_m` is the
/// ball's radius.
///
/// # Errors
/// [`TrackError::TableFit`] when no flight has a bounce or the radius is not in (0, 0.1] m.
pub fn fit_table(flights: &[Flight], radius_m: f64) -> Result<TableFit, TrackError> {
    if !(radius_m > 0.0 && radius_m <= 0.1) {
        return Err(TrackError::TableFit(format!(
            "the ball radius must be in (0, 0.1] m, got {radius_m}"
        )));
    }
    let all: Vec<Vec3<f64>> = flights
        .iter()
        .flat_map(|f| f.bounces.iter())
        .filter(|b| b.refined)
        .map(|b| b.pos_m)
        .collect();
    let all = if all.is_empty() {
        // No refined bounce: the raw minimum frames.
        flights
            .iter()
            .flat_map(|f| f.bounces.iter().map(|b| b.pos_m))
            .collect()
    } else {
        all
    };
    if all.is_empty() {
        return Err(TrackError::TableFit("no bounce in the flights".into()));
    }
    let fit = |pts: &[Vec3<f64>]| {
        let tilt = pts.len() >= 3
            && spread(pts, 0) >= MIN_SPREAD_FOR_TILT_M
            && spread(pts, 1) >= MIN_SPREAD_FOR_TILT_M;
        plane(pts, tilt)
            .map(|p| (p, tilt))
            .or_else(|| plane(pts, false).map(|p| (p, false)))
    };
    let res = |p: &Vec3<f64>, (a, b, c): (f64, f64, f64)| p.z - (a + b * p.x + c * p.y);
    // Fit, drop the outliers against that fit, refit; until the kept set stops changing.
    let mut keep = vec![true; all.len()];
    let mut current = fit(&all).ok_or_else(|| TrackError::TableFit("singular fit".into()))?;
    for _ in 0..10 {
        let mut abs: Vec<f64> = all.iter().map(|p| res(p, current.0).abs()).collect();
        let mad = median(&mut abs).unwrap_or(0.0);
        let limit = (3.5 * 1.4826 * mad).max(0.005);
        let next: Vec<bool> = all
            .iter()
            .map(|p| res(p, current.0).abs() <= limit)
            .collect();
        if !next.iter().any(|k| *k) {
            break;
        }
        let stable = next == keep;
        keep = next;
        let kept: Vec<Vec3<f64>> = all
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| *p)
            .collect();
        current = fit(&kept).ok_or_else(|| TrackError::TableFit("singular fit".into()))?;
        if stable {
            break;
        }
    }
    let kept: Vec<Vec3<f64>> = all
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect();
    let ((a, b, c), tilt) = current;
    let rms =
        (kept.iter().map(|p| res(p, (a, b, c)).powi(2)).sum::<f64>() / kept.len() as f64).sqrt();
    let normal = Vec3::new(-b, -c, 1.0).normalize();
    let rot = Rotation3::rotation_between(&normal, &Vec3::z()).unwrap_or_else(Rotation3::identity);
    let p0 = Vec3::new(0.0, 0.0, a);
    let offset = -(rot * p0) + Vec3::new(0.0, 0.0, radius_m);
    let transform = RigidTransform::new(*rot.matrix(), offset)?;
    Ok(TableFit {
        height_m: a - radius_m * (1.0 + b * b + c * c).sqrt(),
        slope_x: b,
        slope_y: c,
        tilt_deg: (b * b + c * c).sqrt().atan().to_degrees(),
        tilt_fitted: tilt,
        bounces_used: kept.len(),
        bounces_dropped: all.len() - kept.len(),
        rms_residual_m: rms,
        transform,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracks::test_util::bouncing_track;
    use crate::tracks::{SplitOptions, Turn, apply_to_flights, split_flights};

    #[test]
    fn recovers_a_tilted_table() {
        // Flights over a flat table (bounce centres at z = r), then the whole recording
        // tilted (0.8° about x, 0.5° about y) and lifted by 37 mm: the fit must undo it.
        let mut tracks = Vec::new();
        for i in 0..12 {
            let x0 = -0.6 + 0.11 * i as f64;
            let vx = if i % 2 == 0 { 0.3 } else { -0.4 };
            let vy = -4.0 - 0.25 * (i % 5) as f64;
            let n = 60 + (i % 4) * 10;
            tracks.push(bouncing_track(
                &format!("f{i}"),
                Vec3::new(x0, 1.5 - 0.08 * i as f64, 0.3),
                Vec3::new(vx, vy, 0.2 + 0.1 * (i % 3) as f64),
                n,
                0.008,
            ));
        }
        let tilt = RigidTransform::from_axis_angle(Vec3::x(), 0.8f64.to_radians(), Vec3::zeros())
            .unwrap()
            .then(
                &RigidTransform::from_axis_angle(
                    Vec3::y(),
                    0.5f64.to_radians(),
                    Vec3::new(0.0, 0.0, 0.037),
                )
                .unwrap(),
            );
        let recorded: Vec<_> = tracks.iter().map(|t| t.transformed(&tilt)).collect();
        let split = split_flights(&recorded, &SplitOptions::default());
        assert_eq!(split.flights.len(), 12);
        let fit = fit_table(&split.flights, 0.02).unwrap();
        assert!(fit.tilt_fitted);
        assert_eq!((fit.bounces_used, fit.bounces_dropped), (12, 0));
        let want_tilt = {
            let n = tilt.rotate(&Vec3::z());
            n.z.acos().to_degrees()
        };
        assert!(
            (fit.tilt_deg - want_tilt).abs() < 0.05,
            "{} vs {want_tilt}",
            fit.tilt_deg
        );
        assert!((fit.height_m - 0.037).abs() < 1e-3, "{}", fit.height_m);
        assert!(fit.rms_residual_m < 1e-3);
        // Applied: every bounce centre at z = r, every frame back within 1 mm of the truth.
        let fixed = apply_to_flights(&split.flights, &fit.transform, Turn::Never);
        for (f, truth) in fixed.iter().zip(&tracks) {
            assert!(
                (f.bounces[0].pos_m.z - 0.02).abs() < 1e-3,
                "{:?}",
                f.bounces[0]
            );
            for (a, b) in f.track.pos_m().iter().zip(truth.pos_m()) {
                assert!((a.z - b.z).abs() < 1e-3, "{a} vs {b}");
            }
        }
        // A floor bounce among them is dropped, not fitted.
        let floor = bouncing_track(
            "floor",
            Vec3::new(0.0, 1.3, 0.3),
            Vec3::new(0.0, -4.0, 0.3),
            60,
            0.008,
        )
        .transformed(&RigidTransform::from_offset(Vec3::new(0.0, 0.0, -0.3)))
        .transformed(&tilt);
        let mut with_floor = split.flights.clone();
        with_floor.extend(split_flights(&[floor], &SplitOptions::default()).flights);
        let f2 = fit_table(&with_floor, 0.02).unwrap();
        assert_eq!(f2.bounces_dropped, 1);
        assert!((f2.height_m - fit.height_m).abs() < 1e-6);
        // Too few or no bounces.
        let one = fit_table(&split.flights[..1], 0.02).unwrap();
        assert!(!one.tilt_fitted && one.bounces_used == 1);
        assert!(matches!(fit_table(&[], 0.02), Err(TrackError::TableFit(_))));
        assert!(fit_table(&split.flights, 0.0).is_err());
    }
}
