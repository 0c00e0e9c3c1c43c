//! Small least-squares fits shared by the track tools.

use nalgebra::{Matrix3, Vector3};

/// A quadratic `y = c0 + c1 τ + c2 τ²` in `τ = t − t0`, fitted by least squares.
#[derive(Clone, Copy, Debug)]
pub(super) struct Quadratic {
    pub t0: f64,
    pub c: [f64; 3],
    /// `[(XᵀX)⁻¹]₀₀`: the leverage of a point at τ = 0 (for the residual's variance there).
    pub leverage0: f64,
}

impl Quadratic {
    /// The fit through `(t, y)` (at least 3 points with distinct times), or None when the
    /// normal equations are singular.
    pub fn fit(t: &[f64], y: &[f64], t0: f64) -> Option<Self> {
        if t.len() < 3 || t.len() != y.len() {
            return None;
        }
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for (ti, yi) in t.iter().zip(y) {
            let tau = ti - t0;
            let x = Vector3::new(1.0, tau, tau * tau);
            a += x * x.transpose();
            b += x * *yi;
        }
        let inv = a.try_inverse()?;
        let c = inv * b;
        if !c.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(Self {
            t0,
            c: [c[0], c[1], c[2]],
            leverage0: inv[(0, 0)],
        })
    }

    /// The value at `t`.
    pub fn at(&self, t: f64) -> f64 {
        let tau = t - self.t0;
        self.c[0] + tau * (self.c[1] + tau * self.c[2])
    }
}

/// Median of finite values (None when empty).
pub(super) fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_parabola_exactly() {
        let t: Vec<f64> = (0..7).map(|i| 0.008 * i as f64 + 3.0).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 0.3 + 2.0 * (t - 3.024) - 4.9 * (t - 3.024).powi(2))
            .collect();
        let q = Quadratic::fit(&t, &y, 3.024).unwrap();
        assert!((q.c[0] - 0.3).abs() < 1e-12 && (q.c[1] - 2.0).abs() < 1e-9);
        assert!((q.at(3.1) - (0.3 + 2.0 * 0.076 - 4.9 * 0.076f64.powi(2))).abs() < 1e-9);
        // Centred 7-point window: leverage of the centre = 7/21 (Savitzky–Golay).
        assert!((q.leverage0 - 1.0 / 3.0).abs() < 1e-9, "{}", q.leverage0);
        assert!(Quadratic::fit(&t[..2], &y[..2], 3.0).is_none());
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }
}
