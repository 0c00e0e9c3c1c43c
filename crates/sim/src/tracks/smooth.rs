//! The smooth path that a recorded flight measures (`docs/real-flights.md`, "The truth of a
//! replay").
//!
//! A recorded point is the ball's centre plus the camera's error (2–5 mm here). A curve that
//! passes through every point carries that error into its derivative, σ/h ≈ 0.3–0.6 m/s at
//! 125 Hz: the interpolating spline of a real flight can show a rising ball at rest for one
//! frame interval. The ball itself flies smoothly between table bounces, so its path is
//! estimated per segment (the frames between two recorded bounces) and per axis by a cubic
//! smoothing spline (Reinsch 1967; Green & Silverman 1994, ch. 2):
//!
//! - **Model.** `y_i = f(t_i) + ε_i`, `ε_i ~ N(0, σ²)`, σ the axis's noise from
//!   [`track_stats`](super::track_stats) (local quadratic fits). `f` minimises
//!   `Σ (y_i − f(t_i))² + α ∫ f''(t)² dt` over C² functions: a natural cubic spline with knots
//!   at the frame times.
//! - **Gravity's curvature is not penalised.** The segment's least-squares quadratic `q(t)` is
//!   taken out first and `f = q + s`, `s` the smoothing spline of `y − q`: the limit of large
//!   α is the constant-acceleration flight (not a straight line), and the natural ends
//!   (`s'' = 0`) leave the ends' acceleration at the segment's mean, not at zero.
//! - **α by the unbiased risk** (Mallows' C_p / UBRE, Craven & Wahba 1979): α minimises
//!   `RSS(α) + 2 σ² tr S(α)`, `S` the smoother matrix, on a logarithmic grid. With the
//!   Demmler–Reinsch basis (the eigenvectors `U` of the penalty `K = Q R⁻¹ Qᵀ`, eigenvalues
//!   κ) `S = U diag(1 / (1 + α κ)) Uᵀ`, so each α costs O(n).
//! - **Fallback.** A segment of fewer than [`MIN_SMOOTH_FRAMES`] frames, or an axis whose σ is
//!   not a positive finite number, gets the natural interpolating spline through its points.
//!
//! Across a bounce the path jumps from one segment's spline to the next (the velocity's
//! kink is the bounce); the two segments' positions at the touch differ by their smoothing
//! residuals (≈ σ).

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, SymmetricEigen};
use pingpong_core::math::Vec3;

/// The fewest frames in a segment that is smoothed (fewer: interpolated).
pub const MIN_SMOOTH_FRAMES: usize = 6;

/// Points of the logarithmic α grid.
const ALPHA_GRID: usize = 241;

/// A cubic spline given by its values and second derivatives at the knots, plus a
/// quadratic `c0 + c1 τ + c2 τ²` in `τ = t − t_ref`.
#[derive(Clone, Debug, PartialEq)]
struct Cubic {
    t: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
    t_ref: f64,
    c: [f64; 3],
}

impl Cubic {
    /// Value and first derivative at `t` (the end pieces extended as cubics).
    fn eval(&self, t: f64) -> (f64, f64) {
        let tau = t - self.t_ref;
        let (q, dq) = (
            self.c[0] + tau * (self.c[1] + tau * self.c[2]),
            self.c[1] + 2.0 * tau * self.c[2],
        );
        let n = self.t.len();
        if n < 2 {
            return (q + self.y.first().copied().unwrap_or(0.0), dq);
        }
        let i = match self.t.partition_point(|&x| x <= t) {
            0 => 0,
            j => (j - 1).min(n - 2),
        };
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = ((self.t[i + 1] - t) / h, (t - self.t[i]) / h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let y = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let dy = (y1 - y0) / h + (-(3.0 * a * a - 1.0) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        (y + q, dy + dq)
    }
}

/// The second-difference matrix `Q` (n × (n−2)) and the tridiagonal `R` ((n−2) × (n−2)) of
/// the natural cubic spline on knots `t` (Green & Silverman 1994, §2.1.2): for values `g`,
/// `R γ = Qᵀ g` gives the interior second derivatives and `∫ f''² = gᵀ Q R⁻¹ Qᵀ g`.
fn q_and_r(t: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = t.len();
    let k = n.saturating_sub(2);
    let mut q = DMatrix::zeros(n, k);
    let mut r = DMatrix::zeros(k, k);
    for j in 0..k {
        let (h0, h1) = (t[j + 1] - t[j], t[j + 2] - t[j + 1]);
        q[(j, j)] = 1.0 / h0;
        q[(j + 1, j)] = -1.0 / h0 - 1.0 / h1;
        q[(j + 2, j)] = 1.0 / h1;
        r[(j, j)] = (h0 + h1) / 3.0;
        if j + 1 < k {
            r[(j, j + 1)] = h1 / 6.0;
            r[(j + 1, j)] = h1 / 6.0;
        }
    }
    (q, r)
}

/// The natural interpolating spline's second derivatives at the knots (zero at the ends).
/// `r_chol`: the Cholesky factor of `R` (`None` below 3 knots).
fn interpolating_m(
    q: &DMatrix<f64>,
    r_chol: Option<&Cholesky<f64, Dyn>>,
    y: &DVector<f64>,
) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if let Some(ch) = r_chol {
        let g = ch.solve(&(q.transpose() * y));
        for (j, v) in g.iter().enumerate() {
            m[j + 1] = *v;
        }
    }
    m
}

/// The least-squares quadratic of `y` in `τ = t − t_ref` (all zeros when singular).
fn quadratic(tau: &[f64], y: &[f64]) -> [f64; 3] {
    let a = DMatrix::from_fn(tau.len(), 3, |i, j| tau[i].powi(j as i32));
    let b = DVector::from_column_slice(y);
    let ata = a.transpose() * &a;
    match ata.cholesky() {
        Some(ch) => {
            let c = ch.solve(&(a.transpose() * b));
            [c[0], c[1], c[2]]
        }
        None => [0.0; 3],
    }
}

/// One segment's three axes.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    /// The segment holds times from here on, s (−∞ for the first).
    from_s: f64,
    axes: [Cubic; 3],
    /// The smoothing weight chosen per axis (0 for an interpolated axis).
    alpha: [f64; 3],
}

fn segment(t: &[f64], p: &[Vec3<f64>], from_s: f64, sigma_m: &Vec3<f64>) -> Segment {
    let n = t.len();
    let t_ref = t.iter().sum::<f64>() / n.max(1) as f64;
    let tau: Vec<f64> = t.iter().map(|x| x - t_ref).collect();
    let (q, r) = q_and_r(t);
    // R's factor, shared by the basis and the three axes' splines.
    let r_chol = if n >= 3 { r.cholesky() } else { None };
    // The Demmler–Reinsch basis of K = Q R⁻¹ Qᵀ, shared by the three axes.
    let basis = if n >= MIN_SMOOTH_FRAMES {
        r_chol.as_ref().map(|ch| {
            let k = &q * ch.solve(&q.transpose());
            SymmetricEigen::new((&k + k.transpose()) * 0.5)
        })
    } else {
        None
    };
    let mut alpha = [0.0; 3];
    let axes = core::array::from_fn(|ax| {
        let y: Vec<f64> = p.iter().map(|v| v[ax]).collect();
        let sigma = sigma_m[ax];
        let smooth = basis.as_ref().filter(|_| sigma.is_finite() && sigma > 0.0);
        let Some(eig) = smooth else {
            let yv = DVector::from_column_slice(&y);
            return Cubic {
                t: t.to_vec(),
                y: y.clone(),
                m: interpolating_m(&q, r_chol.as_ref(), &yv),
                t_ref,
                c: [0.0; 3],
            };
        };
        let c = quadratic(&tau, &y);
        let d = DVector::from_iterator(
            n,
            y.iter()
                .zip(&tau)
                .map(|(v, s)| v - (c[0] + s * (c[1] + s * c[2]))),
        );
        let z = eig.eigenvectors.transpose() * &d;
        let kappa: Vec<f64> = eig.eigenvalues.iter().map(|v| v.max(0.0)).collect();
        let k_max = kappa.iter().copied().fold(0.0, f64::max);
        let mut sorted = kappa.clone();
        sorted.sort_by(f64::total_cmp);
        // The two null directions (lines) have κ ≈ 0; the third smallest is the first curve.
        let k_min = sorted.get(2).copied().unwrap_or(k_max).max(k_max * 1e-12);
        let (lo, hi) = ((1e-3 / k_max).ln(), (1e3 / k_min).ln());
        let ubre = |a: f64| {
            let mut rss = 0.0;
            let mut tr = 0.0;
            for (kk, zk) in kappa.iter().zip(z.iter()) {
                let s = 1.0 / (1.0 + a * kk);
                rss += ((1.0 - s) * zk).powi(2);
                tr += s;
            }
            rss + 2.0 * sigma * sigma * tr
        };
        let mut best = (f64::INFINITY, 0.0);
        for g in 0..ALPHA_GRID {
            let a = (lo + (hi - lo) * g as f64 / (ALPHA_GRID - 1) as f64).exp();
            let u = ubre(a);
            if u < best.0 {
                best = (u, a);
            }
        }
        let a = best.1;
        alpha[ax] = a;
        let shrunk = DVector::from_iterator(
            n,
            kappa
                .iter()
                .zip(z.iter())
                .map(|(kk, zk)| zk / (1.0 + a * kk)),
        );
        let g = &eig.eigenvectors * shrunk;
        Cubic {
            t: t.to_vec(),
            y: g.iter().copied().collect(),
            m: interpolating_m(&q, r_chol.as_ref(), &g),
            t_ref,
            c,
        }
    });
    Segment {
        from_s,
        axes,
        alpha,
    }
}

/// The smooth path of one recorded flight: a C² piece per segment between table bounces.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothPath {
    segments: Vec<Segment>,
}

impl SmoothPath {
    /// The path of frames `(t_s, pos_m)` (times strictly increasing) with table touches at
    /// `bounce_t_s` (increasing) and camera noise `sigma_m` per axis (see the module docs).
    /// `None` without frames or when the lengths differ.
    pub fn new(
        t_s: &[f64],
        pos_m: &[Vec3<f64>],
        bounce_t_s: &[f64],
        sigma_m: Vec3<f64>,
    ) -> Option<Self> {
        if t_s.is_empty() || t_s.len() != pos_m.len() {
            return None;
        }
        let mut segments = Vec::new();
        let mut start = 0;
        let mut from_s = f64::NEG_INFINITY;
        let cuts = bounce_t_s
            .iter()
            .copied()
            .chain(core::iter::once(f64::INFINITY));
        for cut in cuts {
            let end = start + t_s[start..].partition_point(|&x| x < cut);
            if end > start {
                segments.push(segment(
                    &t_s[start..end],
                    &pos_m[start..end],
                    from_s,
                    &sigma_m,
                ));
                from_s = cut;
            }
            start = end;
        }
        Some(Self { segments })
    }

    /// The path's position and velocity at `t_s` (before the first frame and after the
    /// last, the end pieces' cubics continue).
    pub fn at(&self, t_s: f64) -> (Vec3<f64>, Vec3<f64>) {
        let i = self
            .segments
            .partition_point(|s| s.from_s <= t_s)
            .saturating_sub(1);
        match self.segments.get(i) {
            Some(s) => {
                let [x, y, z] = [
                    s.axes[0].eval(t_s),
                    s.axes[1].eval(t_s),
                    s.axes[2].eval(t_s),
                ];
                (Vec3::new(x.0, y.0, z.0), Vec3::new(x.1, y.1, z.1))
            }
            None => (Vec3::zeros(), Vec3::zeros()),
        }
    }

    /// Segments (the bounces that cut the flight, plus one).
    pub fn segments(&self) -> usize {
        self.segments.len()
    }

    /// The smoothing weight α of each segment's axes (0: interpolated), s³.
    pub fn alphas(&self) -> Vec<[f64; 3]> {
        self.segments.iter().map(|s| s.alpha).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frame times, noisy positions, true velocities, and the bounce's time.
    type Frames = (Vec<f64>, Vec<Vec3<f64>>, Vec<Vec3<f64>>, f64);

    /// A ballistic flight with drag and a bounce at `t_b`: exact states on a 125 Hz grid.
    fn flight(noise_m: f64, seed: u64) -> Frames {
        let mut rng = crate::rng::Rng::new(seed);
        let (dt, k_d, g) = (1e-4, 0.14, 9.81);
        let mut p = Vec3::new(0.1, 1.2, 0.35);
        let mut v = Vec3::new(-0.2, -4.5, 1.0);
        let (mut t_s, mut pos, mut vel) = (Vec::new(), Vec::new(), Vec::new());
        let mut t_b = f64::NAN;
        let mut next = 0.0;
        let mut t = 0.0;
        while t < 0.65 {
            if t >= next - 1e-12 {
                let e = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * noise_m;
                t_s.push(t);
                pos.push(p + e);
                vel.push(v);
                next += 0.008;
            }
            let a = -v * (k_d * v.norm()) - Vec3::new(0.0, 0.0, g);
            v += a * dt;
            p += v * dt;
            if p.z < 0.02 && v.z < 0.0 {
                v.z *= -0.9;
                v.y *= 0.85;
                t_b = t;
            }
            t += dt;
        }
        (t_s, pos, vel, t_b)
    }

    fn vel_rms(path: &SmoothPath, t: &[f64], vel: &[Vec3<f64>], t_b: f64) -> f64 {
        let mut sum = 0.0;
        let mut n = 0;
        for (ti, vi) in t.iter().zip(vel) {
            // Away from the bounce's kink (the frames within 10 ms of it).
            if (ti - t_b).abs() > 0.01 {
                sum += (path.at(*ti).1 - vi).norm_squared();
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn smoothing_recovers_the_velocity_that_interpolation_loses() {
        for seed in [1, 2, 3] {
            let (t, p, v, t_b) = flight(0.003, seed);
            let smooth = SmoothPath::new(&t, &p, &[t_b], Vec3::repeat(0.003)).unwrap();
            let interp = SmoothPath::new(&t, &p, &[t_b], Vec3::repeat(f64::NAN)).unwrap();
            assert_eq!(smooth.segments(), 2);
            let (es, ei) = (vel_rms(&smooth, &t, &v, t_b), vel_rms(&interp, &t, &v, t_b));
            // Measured 0.047, 0.051, 0.024 m/s smoothed; 0.80, 0.78, 0.74 interpolated.
            assert!(es < 0.1, "seed {seed}: smoothed velocity rms {es} m/s");
            assert!(
                ei > 2.0 * es,
                "seed {seed}: interpolated {ei} m/s, smoothed {es} m/s"
            );
            assert!(smooth.alphas().iter().flatten().all(|a| *a > 0.0));
        }
    }

    #[test]
    fn noise_free_frames_are_kept() {
        let (t, p, _, t_b) = flight(0.0, 1);
        let path = SmoothPath::new(&t, &p, &[t_b], Vec3::repeat(1e-5)).unwrap();
        for (ti, pi) in t.iter().zip(&p) {
            let e = (path.at(*ti).0 - pi).norm();
            assert!(e < 5e-5, "t {ti}: {e} m");
        }
    }

    #[test]
    fn interpolation_passes_through_the_points() {
        let (t, p, _, t_b) = flight(0.002, 4);
        let path = SmoothPath::new(&t, &p, &[t_b], Vec3::repeat(0.0)).unwrap();
        for (ti, pi) in t.iter().zip(&p) {
            assert!((path.at(*ti).0 - pi).norm() < 1e-9);
        }
        assert!(SmoothPath::new(&[], &[], &[], Vec3::zeros()).is_none());
        assert!(SmoothPath::new(&[0.0], &[], &[], Vec3::zeros()).is_none());
    }

    #[test]
    fn the_interpolating_spline_is_c2_and_keeps_a_line() {
        let t = [0.0, 0.008, 0.016, 0.030, 0.038];
        let y = [1.0, 0.96, 0.90, 0.75, 0.70];
        let p: Vec<Vec3<f64>> = y
            .iter()
            .map(|v| Vec3::new(*v, 2.0 - 3.0 * v, 0.0))
            .collect();
        let s = SmoothPath::new(&t, &p, &[], Vec3::repeat(f64::NAN)).unwrap();
        for (ti, yi) in t.iter().zip(&y) {
            assert!((s.at(*ti).0.x - yi).abs() < 1e-12);
        }
        // Natural ends, and the slope continuous at an interior knot.
        let m = &s.segments[0].axes[0].m;
        assert_eq!((m[0], m[4]), (0.0, 0.0));
        let e = 1e-9;
        let (a, b) = (s.at(0.016 - e).1.x, s.at(0.016 + e).1.x);
        assert!((a - b).abs() < 1e-5, "{a} {b}");
        // A straight line in time is reproduced with its slope.
        let line: Vec<Vec3<f64>> = t
            .iter()
            .map(|x| Vec3::new(2.0 - 3.0 * x, 0.0, 0.0))
            .collect();
        let l = SmoothPath::new(&t, &line, &[], Vec3::repeat(f64::NAN)).unwrap();
        let (v, d) = l.at(0.021);
        assert!((v.x - (2.0 - 0.063)).abs() < 1e-12 && (d.x + 3.0).abs() < 1e-9);
    }
}
