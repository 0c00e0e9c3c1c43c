//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Tests of `jerk_profile.rs`.

use super::*;

/// Integrates a change from `(v0, a0)`: end velocity and acceleration, largest |a|,
/// extreme velocities.
fn run(c: &Change<f64>, v0: f64, a0: f64) -> (f64, f64, f64, f64, f64) {
    let (mut v, mut a) = (v0, a0);
    let (mut amax, mut vlo, mut vhi) = (a0.abs(), v0, v0);
    for ph in &c.phases {
        assert!(ph.dur >= 0.0);
        // Velocity extreme inside the phase where a crosses 0.
        if ph.jerk != 0.0 {
            let s = -a / ph.jerk;
            if s > 0.0 && s < ph.dur {
                let vx = v + a * s + 0.5 * ph.jerk * s * s;
                vlo = vlo.min(vx);
                vhi = vhi.max(vx);
            }
        }
        v += a * ph.dur + 0.5 * ph.jerk * ph.dur * ph.dur;
        a += ph.jerk * ph.dur;
        amax = amax.max(a.abs());
        vlo = vlo.min(v);
        vhi = vhi.max(v);
    }
    (v, a, amax, vlo, vhi)
}

#[test]
fn change_reaches_its_target_in_every_case() {
    let (acc, jerk) = (20.0, 500.0);
    // Triangular, trapezoidal, overshoot (a0 carries past the target), reversal.
    for (v0, a0, v1) in [
        (0.0, 0.0, 0.5),
        (0.0, 0.0, 3.0),
        (1.0, 15.0, 1.1),
        (1.0, -20.0, 2.0),
        (-2.0, 10.0, -2.5),
        (0.0, 20.0, 0.4),
        (0.0, 20.0, 0.0),
    ] {
        let c = change(v0, a0, v1, acc, jerk);
        let (v, a, amax, vlo, vhi) = run(&c, v0, a0);
        assert!(
            (v - v1).abs() < 1e-12 && a.abs() < 1e-12,
            "{v0} {a0} {v1}: {v} {a}"
        );
        assert!(amax <= acc + 1e-12);
        let vs = settle_velocity(v0, a0, jerk);
        let (hl, hh) = (v0.min(v1).min(vs), v0.max(v1).max(vs));
        assert!(vlo >= hl - 1e-12 && vhi <= hh + 1e-12);
    }
    // Time-optimal against a known case: 0 → 3 m/s at 20 m/s², 500 m/s³:
    // 3/20 + 20/500 = 0.19 s.
    let c = change(0.0f64, 0.0, 3.0, 20.0, 500.0);
    assert!((c.duration() - 0.19).abs() < 1e-12);
    // Triangular: 0 → 0.5: 2 sqrt(0.5/500) s.
    let c = change(0.0f64, 0.0, 0.5, 20.0, 500.0);
    assert!((c.duration() - 2.0 * (0.001f64).sqrt()).abs() < 1e-12);
}

fn end_of(p0: f64, v0: f64, a0: f64, app: &Profile<f64>) -> (f64, f64, f64, f64) {
    let (mut p, mut v, mut a, mut t) = (p0, v0, a0, 0.0);
    for ph in app.used() {
        let s = ph.dur;
        p += s * (v + s * (0.5 * a + s * ph.jerk / 6.0));
        v += s * (a + 0.5 * ph.jerk * s);
        a += ph.jerk * s;
        t += s;
    }
    (p, v, a, t)
}

#[test]
fn approach_hits_with_a_start_acceleration() {
    let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
    let jerk = 400.0;
    for (p0, v0, a0, p1, v1, t) in [
        (0.0, 0.0, 0.0, 1.0, 2.0, 0.8),
        (0.0, 1.0, 10.0, -0.5, -1.0, 0.9),
        (0.0, -1.0, -20.0, 0.1, 2.0, 0.9),
        (0.0, 0.0, 0.0, 2.0, 0.0, 0.9),
        (0.0, 3.0, 5.0, 0.3, 3.0, 0.8),
    ] {
        let app = approach(p0, v0, a0, p1, v1, t, &lim, jerk).expect("feasible");
        let (p, v, a, tt) = end_of(p0, v0, a0, &app);
        assert!(
            (p - p1).abs() < 1e-9 && (v - v1).abs() < 1e-9 && a.abs() < 1e-9,
            "{p} {v} {a} {app:?}"
        );
        assert!((tt - t).abs() < 1e-9);
    }
    assert_eq!(
        approach(0.0, 0.0, 0.0, 2.0, 0.0, 0.5, &lim, jerk),
        Err(AxisFail::Unreachable)
    );
    assert_eq!(
        approach(0.0, -2.0, 0.0, 0.0, 2.0, 0.1, &lim, jerk),
        Err(AxisFail::TooShort)
    );
}

#[test]
fn blends_and_hesitations_end_where_they_should() {
    let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
    let (v0, a0, v1, t, j) = (1.0, -15.0, -1.5, 0.3, 800.0);
    let (pa, fa) = member(v0, a0, -1.6, v1, t, 20.0, j);
    let (pb, fb) = member(v0, a0, 1.2, v1, t, 20.0, j);
    for lam in [0.0, 0.3, 0.5, 1.0] {
        let b = blend(&pa, &pb, lam, a0);
        let (p, v, a, tt) = end_of(0.0, v0, a0, &b);
        assert!(
            (p - (lam * fa + (1.0 - lam) * fb)).abs() < 1e-12,
            "{lam}: {p}"
        );
        assert!((v - v1).abs() < 1e-12 && a.abs() < 1e-9 && (tt - t).abs() < 1e-12);
        assert!(b.len <= 13);
        // The blend's jerk is within the limit, its phase ends carry the acceleration.
        let mut acc = a0;
        for ph in b.used() {
            assert!(ph.jerk.abs() <= j * (1.0 + 1e-12));
            acc += ph.jerk * ph.dur;
            assert!((acc - ph.a_end).abs() < 1e-9 && acc.abs() <= 20.0 + 1e-9);
        }
    }
    // Hesitation: from the time-optimal change (τ = 0) to the longest, each lasting t and
    // ending at (v1, 0) with the displacement it reports.
    let h = Hesitation::new(v0, a0, v1, t, &lim, j).expect("fits");
    assert!(h.tau_max > h.tau0);
    for k in 0..=4 {
        let tau = h.tau_max * k as f64 / 4.0;
        let (p, v, a, tt) = end_of(0.0, v0, a0, &h.profile(tau));
        assert!((p - h.displacement(tau)).abs() < 1e-12 && (v - v1).abs() < 1e-12);
        assert!(a.abs() < 1e-9 && (tt - t).abs() < 1e-12);
    }
}

#[test]
fn domain_splits_in_two() {
    // a0 drives the velocity up to vs = 1.0 + 400/2000 = 1.2 while the target is -2: the
    // changes towards vs and towards v1 are quick, in between both are long.
    let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
    let jerk = 1000.0;
    let (v0, a0, v1) = (1.0, 20.0, -2.0);
    let g = |x: f64| {
        change(v0, a0, x, 20.0, jerk).duration() + change(x, 0.0, v1, 20.0, jerk).duration()
    };
    let vs = settle_velocity(v0, a0, jerk);
    // Take t between max(g(vs), g(v1)) and the interior maximum.
    let gmax = (0..=1000)
        .map(|k| g(v1 + (vs - v1) * k as f64 / 1000.0))
        .fold(0.0, f64::max);
    let t = 0.5 * (g(vs).max(g(v1)) + gmax);
    assert!(
        t > g(vs).max(g(v1)) && t < gmax,
        "{} {} {gmax}",
        g(vs),
        g(v1)
    );
    let d = domain(v0, a0, v1, t, &lim, jerk);
    let (Some((a1, b1)), Some((a2, b2))) = (d[0], d[1]) else {
        panic!("expected two intervals: {d:?}");
    };
    assert!(a1 < b1 && b1 < a2 && a2 < b2, "{d:?}");
    for x in [a1, b1, a2, b2] {
        assert!(g(x) <= t + 1e-12);
    }
    assert!(g(0.5 * (b1 + a2)) > t);
}

#[test]
fn rest_to_rest_is_time_optimal_in_each_regime() {
    let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
    let jerk = 500.0;
    for d in [1e-4, 0.01, 0.1, 1.0, 5.0] {
        let (up, cruise, down) = rest_to_rest(0.0, d, &lim, jerk);
        let (v, a, ..) = run(&up, 0.0, 0.0);
        let x = up.displacement(0.0, 0.0) + v * cruise + down.displacement(v, a);
        assert!((x - d).abs() < 1e-12, "{d}: {x}");
        let (v2, a2, ..) = run(&down, v, 0.0);
        assert!(v2.abs() < 1e-12 && a2.abs() < 1e-12);
        // Optimal: either at the velocity limit, or no cruise.
        assert!(cruise == 0.0 || (v - 4.0).abs() < 1e-12);
    }
    // 1e-4 m: triangular acceleration, 4 phases of (d/2j)^(1/3).
    let (up, cruise, down) = rest_to_rest(0.0, 1e-4, &lim, jerk);
    let tj = (1e-4 / (2.0 * jerk)).cbrt();
    assert!((up.duration() + cruise + down.duration() - 4.0 * tj).abs() < 1e-12);
}

#[test]
fn phase_extrema_are_found() {
    // v = 1 − 2 s + s²/… : a phase reversing in the middle.
    assert!(phase_inside(0.0, 1.0, -4.0, 0.0, 1.0, -1.0, 1.0));
    // Peak at s = 0.25: x = 0.125 > 0.1.
    assert!(!phase_inside(0.0, 1.0, -4.0, 0.0, 1.0, -1.0, 0.1));
    // With jerk: v = 1 + 0 s − 2 s²: zero at s = 1/√2, x = s − 2s³/3 ≈ 0.4714.
    assert!(!phase_inside(0.0, 1.0, 0.0, -4.0, 1.0, -1.0, 0.47));
    assert!(phase_inside(0.0, 1.0, 0.0, -4.0, 1.0, -1.0, 0.48));
}
