//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Tests of `yang.rs`.

use super::*;
use crate::math::to_f64;
use crate::plan::path::{SegmentGeom, wrap_angle};
use core::f64::consts::{FRAC_PI_2, PI};

// ---------------------------------------------------------------- helpers

fn v2<T: Real>(x: f64, y: f64) -> Vec2<T> {
    Vec2::new(lit(x), lit(y))
}

fn v3<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
    Vec3::new(lit(x), lit(y), lit(z))
}

fn f<T: Real>(x: T) -> f64 {
    to_f64(x)
}

fn opt<T: Real>(x: Option<T>) -> f64 {
    x.map_or(f64::NAN, to_f64)
}

fn pt<T: Real>(p: Option<Vec2<T>>) -> (f64, f64) {
    p.map_or((f64::NAN, f64::NAN), |p| (to_f64(p.x), to_f64(p.y)))
}

#[track_caller]
fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (tol {tol})"
    );
}

#[track_caller]
fn close_pt(got: (f64, f64), want: (f64, f64), tol: f64, what: &str) {
    close(got.0, want.0, tol, what);
    close(got.1, want.1, tol, what);
}

fn seg_len<T: Real>(plan: &YangPlan<T>, name: &str) -> f64 {
    plan.segments
        .segment(name)
        .map_or(f64::NAN, |s| to_f64(s.length_m))
}

fn plan<T: Real>(
    x: f64,
    y: f64,
    t: f64,
    v: (f64, f64, f64),
    params: &YangParams<T>,
) -> YangPlan<T> {
    match yang_plan(v2(x, y), lit(t), v3(v.0, v.1, v.2), params) {
        Ok(p) => p,
        Err(e) => panic!("plan failed: {e}"),
    }
}

/// Example 1 of the paper (§4, fig 5).
fn example1<T: Real>(k: f64) -> YangPlan<T> {
    plan(
        0.073,
        0.653,
        0.411,
        (0.087, -2.660, 1.692),
        &YangParams::paper().with_k(lit(k)),
    )
}

/// Example 2 of the paper (§4, fig 6).
fn example2<T: Real>(k: f64) -> YangPlan<T> {
    plan(
        0.045,
        0.535,
        0.427,
        (0.096, -2.726, 1.621),
        &YangParams::paper().with_k(lit(k)),
    )
}

// ------------------------------------------------------ worked examples

fn check_example1<T: Real>(tol: f64) {
    let e = example1::<T>(0.85);
    assert_eq!(e.mode, YangMode::Curved);
    assert_eq!(e.turn, Some(Turn::Ccw));
    close_pt(pt(e.p3_pre), (0.073, 0.603), tol, "P3'");
    close(opt(e.r1_m), 0.073, tol, "r1");
    close_pt(pt(e.p1), (0.0, 0.0), tol, "P1");
    close_pt(pt(e.o1), (0.0, 0.073), tol, "O1");
    close_pt(pt(e.p2), (0.073, 0.073), tol, "P2");
    close_pt(pt(e.p4), (0.073, 0.803), tol, "P4");
    close(opt(e.r2_m), 0.05, tol, "r2");
    close_pt(pt(e.o2), (0.023, 0.803), tol, "O2");
    close(opt(e.theta2_rad), 1.542162, tol, "theta2");
    close_pt(pt(e.p5), (0.024432, 0.852980), tol, "P5");
    close(opt(e.r3_m), 0.426665, tol, "r3");
    close_pt(pt(e.o3), (0.012216, 0.426490), tol, "O3 = P5/2");
    // r1 = |x3|: P1 = O and the approach line is absent.
    assert!(e.segments.segment("O-P1").is_none());
    let names: [&str; 5] = ["P1-P2", "P2-P3", "P3-P4", "P4-P5", "P5-O"];
    assert_eq!(e.segments.len(), names.len());
    for (seg, name) in e.segments.segments().iter().zip(names) {
        assert_eq!(seg.name, name);
    }
    close(seg_len(&e, "P1-P2"), 0.114668, tol, "arc P1P2");
    close(seg_len(&e, "P2-P3"), 0.580, tol, "P2P3");
    close(seg_len(&e, "P3-P4"), 0.150, tol, "P3P4");
    close(seg_len(&e, "P4-P5"), 0.077108, tol, "arc P4P5");
    close(seg_len(&e, "P5-O"), 1.340407, tol, "half circle P5O");
    close(f(e.ball_speed_mps), 3.153733, tol, "|v3|");
    close(f(e.v_in_mps), 0.472495, tol, "v_in");
    close(f(e.v_hit_mps), 1.998379, tol, "v_hit k=0.85");
    close(f(example1::<T>(1.0).v_hit_mps), 1.927505, tol, "v_hit k=1");
    close(f(e.theta_s_rad), 0.016348, tol, "theta_s");
    close(opt(e.v_rtn1_mps), (1.998379 + 1.8) / 2.0, tol, "v_rtn1");
    close(f(e.z_m), 0.3, tol, "Z");
    // Timing: infeasible at a_cc = 4.5 (needs about 15.7 m/s²).
    close(opt(e.s_approach_m), 0.114668, tol, "S");
    close(opt(e.t_ap_s), 0.411 - 0.580 / 1.998379, tol, "t_ap");
    assert!(!e.feasible);
    assert_eq!(e.infeasibility, Some(Infeasibility::AccelerationTooLow));
    assert_eq!(e.t1_s, None);
    assert_eq!(e.v_ap_mps, None);
    assert!(e.profile.is_none() && e.sample_at_time(lit(0.1)).is_none());
    close(opt(e.acc_needed_mps2), 15.7, 0.05, "a_cc needed");
    assert!(e.path().sample_at_length(lit(0.3)).is_some());
    // k = 1 is infeasible too.
    assert_eq!(
        example1::<T>(1.0).infeasibility,
        Some(Infeasibility::AccelerationTooLow)
    );
}

#[test]
fn example1_f64() {
    check_example1::<f64>(1e-6);
}

#[test]
fn example1_f32() {
    check_example1::<f32>(1e-5);
}

fn check_example2<T: Real>(tol: f64) {
    let e = example2::<T>(0.85);
    assert_eq!(e.mode, YangMode::Straight);
    assert_eq!(e.turn, None);
    close(opt(e.theta1_rad), 0.535f64.atan2(0.045), tol, "theta1");
    close_pt(pt(e.p2), (0.040809, 0.485176), tol, "P2");
    close_pt(pt(e.p4), (0.057572, 0.684472), tol, "P4");
    close(seg_len(&e, "O-P2"), 0.486889, tol, "|OP2|");
    close(seg_len(&e, "P2-P3"), 0.05, tol, "|P2P3|");
    close(seg_len(&e, "P3-P4"), 0.15, tol, "|P3P4|");
    close(seg_len(&e, "P4-O"), 0.536889 + 0.15, tol, "|P4O|");
    let names: [&str; 4] = ["O-P2", "P2-P3", "P3-P4", "P4-O"];
    assert_eq!(e.segments.len(), names.len());
    for (seg, name) in e.segments.segments().iter().zip(names) {
        assert_eq!(seg.name, name);
    }
    for absent in [e.p1, e.p3_pre, e.p5, e.o1, e.o2, e.o3] {
        assert!(absent.is_none());
    }
    assert!(e.r1_m.is_none() && e.r2_m.is_none() && e.r3_m.is_none() && e.theta2_rad.is_none());
    assert!(e.v_rtn1_mps.is_none());
    close(f(e.v_rtn2_mps), 1.8, tol, "v_rtn2");
    close(f(e.v_in_mps), 0.478000, tol, "v_in");
    close(f(e.v_hit_mps), 1.993700, tol, "v_hit k=0.85");
    close(f(example2::<T>(1.0).v_hit_mps), 1.922000, tol, "v_hit k=1");
    close(f(e.theta_s_rad), 0.017601, tol, "theta_s");
    close(opt(e.s_approach_m), 0.486889, tol, "S");
    assert!(!e.feasible);
    assert_eq!(e.infeasibility, Some(Infeasibility::AccelerationTooLow));
    assert_eq!(e.t1_s, None);
    close(opt(e.acc_needed_mps2), 6.0, 0.05, "a_cc needed");
    assert_eq!(
        example2::<T>(1.0).infeasibility,
        Some(Infeasibility::AccelerationTooLow)
    );
}

#[test]
fn example2_f64() {
    check_example2::<f64>(1e-6);
}

#[test]
fn example2_f32() {
    check_example2::<f32>(1e-5);
}

// -------------------------------------------------------- mode boundaries

#[test]
fn mode_boundaries() {
    let p = YangParams::<f64>::paper();
    let v = (0.0, -3.0, 1.0);
    let mode = |x: f64, y: f64| plan(x, y, 0.5, v, &p).mode;
    assert_eq!(mode(0.2, 0.05), YangMode::Abandon); // y3 = R1
    assert_eq!(mode(0.2, -0.3), YangMode::Abandon); // y3 < −R1 (paper silent)
    assert_eq!(mode(0.0, 0.0), YangMode::Abandon);
    assert_eq!(mode(0.0, -0.02), YangMode::Abandon); // |y3| < R1
    assert_eq!(mode(0.2, 0.05f64.next_up()), YangMode::Curved);
    assert_eq!(mode(0.0, 0.05f64.next_up()), YangMode::Straight);
    assert_eq!(mode(0.05, 0.6), YangMode::Curved); // |x3| = R1
    assert_eq!(mode(-0.05, 0.6), YangMode::Curved);
    assert_eq!(mode(0.05f64.next_down(), 0.6), YangMode::Straight);
    assert_eq!(mode(-0.05f64.next_down(), 0.6), YangMode::Straight);
    assert_eq!(mode(0.0, 0.6), YangMode::Straight);

    let a = plan(0.2, 0.05, 0.5, v, &p);
    assert!(a.segments.is_empty() && !a.feasible);
    assert_eq!(a.infeasibility, Some(Infeasibility::Abandoned));
    assert!(a.p2.is_none() && a.p4.is_none() && a.t_ap_s.is_none() && a.s_approach_m.is_none());
    assert!(a.path().sample_at_length(0.0).is_none() && a.sample_at_time(0.0).is_none());
    assert!(a.v_hit_mps.is_finite() && a.theta_s_rad.is_finite());

    // Cw for x3 < 0.
    assert_eq!(plan(-0.2, 0.6, 0.5, v, &p).turn, Some(Turn::Cw));
    // y3 − L1 <= R1 (eq 3 second branch): P3' = (x3, R1), r1 = R1, line O-P1 present.
    let c = plan(0.3, 0.09, 0.5, v, &p);
    close_pt(pt(c.p3_pre), (0.3, 0.05), 1e-15, "P3' second branch");
    close(opt(c.r1_m), 0.05, 1e-15, "r1 = y3'");
    close_pt(pt(c.p1), (0.25, 0.0), 1e-15, "P1");
    close(seg_len(&c, "O-P1"), 0.25, 1e-15, "O-P1");
    close_pt(pt(c.p2), (0.3, 0.05), 1e-15, "P2");
    close(opt(c.s_approach_m), 0.25 + 0.05 * FRAC_PI_2, 1e-15, "S");
    // r2 = |x4| (eq 8 second branch) needs R2 > |x3| >= R1.
    let wide = YangParams { r2_m: 0.2, ..p };
    let w = plan(0.1, 0.6, 0.5, v, &wide);
    close(opt(w.r2_m), 0.1, 1e-15, "r2 = |x4|");
    close_pt(pt(w.o2), (0.0, 0.75), 1e-15, "O2 on the Y axis");
    close(
        opt(w.theta2_rad),
        FRAC_PI_2,
        1e-15,
        "theta2 = pi/2 (eq 10 third branch)",
    );
    close_pt(pt(w.p5), (0.0, 0.85), 1e-12, "P5");
}

// ----------------------------------------------------- speed boundaries

#[test]
fn incoming_speed_branches_are_continuous() {
    let p = YangParams::<f64> {
        v_l1_mps: 0.3,
        ..YangParams::paper()
    };
    close(incoming_speed(1.0, &p), 0.3, 0.0, "below V_l2");
    close(incoming_speed(1.5, &p), 0.3, 1e-15, "at V_l2");
    close(incoming_speed(3.25, &p), 0.3 + 0.7 * 0.5, 1e-15, "middle");
    close(incoming_speed(5.0, &p), 1.0, 1e-15, "at V_h2");
    close(incoming_speed(9.0, &p), 1.0, 0.0, "above V_h2");
    let eps = 1e-9;
    close(
        incoming_speed(1.5 - eps, &p),
        incoming_speed(1.5 + eps, &p),
        1e-9,
        "continuous at V_l2",
    );
    close(
        incoming_speed(5.0 - eps, &p),
        incoming_speed(5.0 + eps, &p),
        1e-9,
        "continuous at V_h2",
    );
}

#[test]
fn approach_time_non_positive() {
    // |P2P3| = 0.8 m at ~2 m/s takes ~0.4 s > t_hit.
    let e = plan(0.1, 0.9, 0.2, (0.0, -3.0, 1.0), &YangParams::<f64>::paper());
    assert_eq!(
        e.infeasibility,
        Some(Infeasibility::ApproachTimeNonPositive)
    );
    assert!(e.t_ap_s.is_some_and(|t| t <= 0.0));
    assert!(e.acc_needed_mps2.is_none() && e.t1_s.is_none() && e.profile.is_none());
}

// ------------------------------------------------------- feasible timing

fn check_feasible_unclamped<T: Real>(tol: f64) {
    // Chosen so that a_cc·t1 falls inside [v_hit − V_T, v_hit + V_T].
    let e = plan::<T>(0.3, 0.8, 0.717, (0.1, -3.0, 1.5), &YangParams::paper());
    assert_eq!(e.mode, YangMode::Curved);
    assert!(e.feasible && e.infeasibility.is_none());
    let (t1, v_raw, v_ap) = (opt(e.t1_s), opt(e.v_ap_unclamped_mps), opt(e.v_ap_mps));
    let v_hit = f(e.v_hit_mps);
    assert!(
        (v_hit - 0.2..=v_hit + 0.2).contains(&v_raw),
        "clamp must be inactive: {v_raw}"
    );
    close(v_ap, v_raw, 0.0, "v_ap");
    close(v_raw, 4.5 * t1, tol, "v_ap = a_cc t1");
    // Eq 17 holds with the eq 18 root.
    let (s, t_ap) = (opt(e.s_approach_m), opt(e.t_ap_s));
    close(
        4.5 * t1 * t1 / 2.0 + 4.5 * t1 * (t_ap - t1),
        s,
        tol,
        "eq 17",
    );
    // The profile reaches P2 at t_ap and P3 at t_hit with v_hit along +Y.
    close(opt(e.t_p3_s), 0.717, tol, "t_p3 = t_hit");
    let at_p2 = e
        .sample_at_time(lit(t_ap))
        .map(|q| (f(q.position.x), f(q.position.y)));
    close_pt(
        at_p2.unwrap_or((f64::NAN, f64::NAN)),
        pt(e.p2),
        10.0 * tol,
        "P2 at t_ap",
    );
    let hit = e.sample_at_time(lit(0.717));
    let (pos, vel) = hit.map_or(((f64::NAN, f64::NAN), (f64::NAN, f64::NAN)), |q| {
        (
            (f(q.position.x), f(q.position.y)),
            (f(q.velocity.x), f(q.velocity.y)),
        )
    });
    close_pt(pos, (0.3, 0.8), 10.0 * tol, "P3 at t_hit");
    close_pt(vel, (0.0, v_hit), 10.0 * tol, "velocity at t_hit");
    // Accelerating from rest at a_cc.
    let early = e
        .sample_at_time(lit(0.5 * t1))
        .map_or(f64::NAN, |q| f(q.velocity.norm()));
    close(early, 4.5 * 0.5 * t1, 10.0 * tol, "speed during the ramp");
    // Return speeds.
    let prof = e.profile.unwrap_or_default();
    let speeds: [f64; 3] = [v_hit, (v_hit + 1.8) / 2.0, 1.8];
    for (ph, want) in prof.phases().iter().skip(1).zip(speeds) {
        close(f(ph.v_max_mps), want, tol, "phase speed");
    }
    close(
        f(prof.length()),
        f(e.segments.length()),
        10.0 * tol,
        "profile covers the path",
    );
    // Past the end: O at rest.
    let dur = opt(e.duration_s);
    let end = e.sample_at_time(lit(dur + 1.0));
    let (pos, speed) = end.map_or(((f64::NAN, f64::NAN), f64::NAN), |q| {
        ((f(q.position.x), f(q.position.y)), f(q.velocity.norm()))
    });
    close_pt(pos, (0.0, 0.0), 10.0 * tol, "end at O");
    close(speed, 0.0, 0.0, "at rest after the end");
    let start = e
        .sample_at_time(lit(-1.0))
        .map_or((f64::NAN, f64::NAN), |q| {
            (f(q.position.norm()), f(q.velocity.norm()))
        });
    close(start.0, 0.0, 10.0 * tol, "at O before the start");
    close(start.1, 0.0, 0.0, "at rest before the start");
}

#[test]
fn feasible_unclamped_f64() {
    check_feasible_unclamped::<f64>(1e-9);
}

#[test]
fn feasible_unclamped_f32() {
    check_feasible_unclamped::<f32>(2e-5);
}

#[test]
fn feasible_clamped_reports_its_own_arrival() {
    // Plenty of time: a_cc·t1 is far below v_hit − V_T, eq 19 lifts v_ap, P3 comes early.
    let e = plan(0.0, 0.6, 2.0, (0.0, -3.0, 1.0), &YangParams::<f64>::paper());
    assert_eq!(e.mode, YangMode::Straight);
    assert!(e.feasible);
    let v_hit = e.v_hit_mps;
    assert!(opt(e.v_ap_unclamped_mps) < v_hit - 0.2);
    close(opt(e.v_ap_mps), v_hit - 0.2, 1e-15, "lower clamp");
    let t_p3 = opt(e.t_p3_s);
    assert!(t_p3 < 2.0);
    let at = e.sample_at_time(t_p3).map(|q| (q.position.x, q.position.y));
    close_pt(
        at.unwrap_or((f64::NAN, f64::NAN)),
        (0.0, 0.6),
        1e-9,
        "P3 at t_p3",
    );
    // Straight return: P4→O at v_rtn2, towards O.
    let t_back = t_p3 + 0.15 / v_hit + 0.1;
    let q = e
        .sample_at_time(t_back)
        .map(|q| (q.velocity.x, q.velocity.y));
    close_pt(
        q.unwrap_or((f64::NAN, f64::NAN)),
        (0.0, -1.8),
        1e-9,
        "return velocity",
    );

    // Upper clamp: a long approach just feasible (a_cc·t1 ≈ 2S/t_ap > v_hit + V_T).
    let u = plan(
        0.0,
        1.0,
        0.625,
        (0.0, -3.0, 1.0),
        &YangParams::<f64>::paper().with_acc_mps2(6.0),
    );
    assert!(u.feasible);
    assert!(opt(u.v_ap_unclamped_mps) >= u.v_hit_mps + 0.2);
    close(opt(u.v_ap_mps), u.v_hit_mps + 0.2, 1e-15, "upper clamp");
}

// ----------------------------------------------------------- invalid input

#[test]
fn invalid_input() {
    let p = YangParams::<f64>::paper();
    let ok = (Vec2::new(0.1, 0.6), 0.4, Vec3::new(0.0, -3.0, 1.0));
    assert!(yang_plan(ok.0, ok.1, ok.2, &p).is_ok());
    for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY, 2e3] {
        let e = yang_plan(Vec2::new(bad, 0.6), ok.1, ok.2, &p);
        assert_eq!(e, Err(PlanError::InvalidInput("strike_xy")));
        let e = yang_plan(Vec2::new(0.1, bad), ok.1, ok.2, &p);
        assert_eq!(e, Err(PlanError::InvalidInput("strike_xy")));
        let e = yang_plan(ok.0, ok.1, Vec3::new(0.0, bad, 1.0), &p);
        assert_eq!(e, Err(PlanError::InvalidInput("ball_velocity")));
    }
    for bad in [f64::NAN, f64::INFINITY, 0.0, -0.1, 2e3] {
        assert_eq!(
            yang_plan(ok.0, bad, ok.2, &p),
            Err(PlanError::InvalidInput("t_hit_s"))
        );
    }
    // Tiny but positive times are valid; with a tiny L1 t_ap² underflows: still finite.
    let tiny_l1 = YangParams { l1_m: 1e-300, ..p };
    for (t, params) in [(f64::MIN_POSITIVE, p), (1e-12, p), (1e-300, tiny_l1)] {
        let e = yang_plan(Vec2::new(0.0, 0.1), t, ok.2, &params);
        assert!(e.is_ok_and(|e| all_finite(&e) && !e.feasible), "{e:?}");
    }
    let e = yang_plan(Vec2::new(0.0, 0.1), 1e-300, ok.2, &tiny_l1);
    assert!(e.is_ok_and(|e| e.t_ap_s.is_some_and(|t| t > 0.0) && e.acc_needed_mps2.is_none()));
    let p32 = YangParams::<f32> {
        l1_m: 1e-38,
        ..YangParams::paper()
    };
    let e = yang_plan(
        Vec2::new(0.0f32, 0.1),
        1e-38f32,
        Vec3::new(0.0, -3.0, 1.0),
        &p32,
    );
    assert!(
        e.is_ok_and(|e| all_finite(&e) && !e.feasible && e.t_ap_s.is_some_and(|t| t > 0.0)),
        "{e:?}"
    );
    let bad_params = YangParams { acc_mps2: 0.0, ..p };
    assert_eq!(
        yang_plan(ok.0, ok.1, ok.2, &bad_params),
        Err(PlanError::NonPositive("acc_mps2"))
    );
}

#[test]
fn params_validate() {
    let p = YangParams::<f64>::paper();
    assert_eq!(p, YangParams::default());
    assert_eq!(p.validate(), Ok(()));
    close(p.theta_d_rad, FRAC_PI_2, 0.0, "theta_d");
    assert_eq!(YangParams::<f32>::paper().validate(), Ok(()));
    let cases: [(YangParams<f64>, PlanError); 14] = [
        (
            YangParams {
                r1_m: f64::NAN,
                ..p
            },
            PlanError::NonFinite("r1_m"),
        ),
        (
            YangParams { r2_m: 0.0, ..p },
            PlanError::NonPositive("r2_m"),
        ),
        (
            YangParams { l1_m: -0.1, ..p },
            PlanError::NonPositive("l1_m"),
        ),
        (
            YangParams {
                l2_m: f64::INFINITY,
                ..p
            },
            PlanError::NonFinite("l2_m"),
        ),
        (YangParams { k: -0.1, ..p }, PlanError::OutOfRange("k")),
        (
            YangParams { v_d_mps: 0.0, ..p },
            PlanError::NonPositive("v_d_mps"),
        ),
        (
            YangParams { v_d_mps: 1.0, ..p },
            PlanError::OutOfRange("v_d_mps"),
        ),
        (
            YangParams {
                v_l1_mps: -0.1,
                ..p
            },
            PlanError::OutOfRange("v_l1_mps"),
        ),
        (
            YangParams {
                v_h1_mps: -0.1,
                v_l1_mps: 0.0,
                ..p
            },
            PlanError::OutOfRange("v_h1_mps"),
        ),
        (
            YangParams { v_h2_mps: 1.5, ..p },
            PlanError::OutOfRange("v_h2_mps"),
        ),
        (
            YangParams { v_t_mps: -0.2, ..p },
            PlanError::OutOfRange("v_t_mps"),
        ),
        (
            YangParams {
                v_rtn2_mps: 0.0,
                ..p
            },
            PlanError::NonPositive("v_rtn2_mps"),
        ),
        (
            YangParams {
                theta_d_rad: f64::NAN,
                ..p
            },
            PlanError::NonFinite("theta_d_rad"),
        ),
        (
            YangParams {
                z_m: f64::INFINITY,
                ..p
            },
            PlanError::NonFinite("z_m"),
        ),
    ];
    for (params, want) in cases {
        assert_eq!(params.validate(), Err(want));
    }
}

// ------------------------------------------------- random invariants

use crate::testing::Rng;

/// An input: strike point, time, ball velocity. Some land exactly on the mode borders.
fn random_input(rng: &mut Rng, r1: f64) -> ((f64, f64), f64, (f64, f64, f64)) {
    let mut x = rng.range(-0.8, 0.8);
    let mut y = rng.range(-0.3, 1.8);
    match rng.next_u64() % 16 {
        0 => x = r1,
        1 => x = -r1,
        2 => y = r1,
        3 => y = r1.next_up(),
        4 => x = rng.range(-r1, r1),
        5 => y = rng.range(r1, 2.0 * r1 + 0.1),
        _ => {}
    }
    let t = rng.range(1e-3, 2.0);
    let v = (
        rng.range(-2.0, 2.0),
        rng.range(-8.0, 1.0),
        rng.range(-3.0, 3.0),
    );
    ((x, y), t, v)
}

fn random_params(rng: &mut Rng) -> YangParams<f64> {
    let p = YangParams::paper();
    YangParams {
        r1_m: rng.range(0.01, 0.2),
        r2_m: rng.range(0.01, 0.3),
        l1_m: rng.range(0.01, 0.2),
        l2_m: rng.range(0.01, 0.3),
        k: rng.range(0.0, 1.0),
        acc_mps2: rng.range(1.0, 60.0),
        v_l1_mps: rng.range(0.0, 0.5),
        ..p
    }
}

fn all_finite<T: Real>(e: &YangPlan<T>) -> bool {
    let pts = [
        e.p1,
        e.p2,
        Some(e.p3),
        e.p3_pre,
        e.p4,
        e.p5,
        e.o1,
        e.o2,
        e.o3,
    ];
    let scalars = [
        e.r1_m,
        e.r2_m,
        e.r3_m,
        e.theta1_rad,
        e.theta2_rad,
        Some(e.t_hit_s),
        Some(e.ball_speed_mps),
        Some(e.v_in_mps),
        Some(e.v_hit_mps),
        e.s_approach_m,
        e.t_ap_s,
        e.acc_needed_mps2,
        e.t1_s,
        e.v_ap_unclamped_mps,
        e.v_ap_mps,
        e.v_rtn1_mps,
        Some(e.v_rtn2_mps),
        e.t_p3_s,
        e.duration_s,
        Some(e.theta_xy_rad),
        Some(e.theta_s_rad),
    ];
    let profile_ok = e
        .profile
        .is_none_or(|p| p.phases().iter().all(|ph| ph.is_valid()) && p.duration_s().is_finite());
    pts.iter()
        .flatten()
        .all(|p| p.x.is_finite() && p.y.is_finite())
        && scalars.iter().flatten().all(|x| x.is_finite())
        && e.segments.is_finite()
        && profile_ok
}

/// Angle between two headings, in [0, π].
fn heading_gap(a: f64, b: f64) -> f64 {
    wrap_angle(a - b).abs()
}

/// Checks the geometric and timing invariants of one plan; returns the worst heading gap.
#[track_caller]
fn check_invariants<T: Real>(
    e: &YangPlan<T>,
    p: &YangParams<T>,
    tol_pos: f64,
    tol_ang: f64,
) -> f64 {
    assert!(all_finite(e), "NaN/inf in {e:?}");
    assert_eq!(e.feasible, e.infeasibility.is_none());
    assert_eq!(e.feasible, e.profile.is_some());
    let segs = e.segments.segments();
    let mut worst = 0.0f64;
    match e.mode {
        YangMode::Abandon => {
            assert!(segs.is_empty() && e.p2.is_none());
            return 0.0;
        }
        YangMode::Straight => {
            assert!(segs.len() == 3 || segs.len() == 4);
            assert!(e.p5.is_none() && e.turn.is_none());
        }
        YangMode::Curved => {
            assert!(segs.len() == 5 || segs.len() == 6);
            assert!(e.turn.is_some());
        }
    }
    // Starts and ends at O.
    let start = e
        .segments
        .start()
        .map_or(f64::NAN, |q| f(q.position.norm()));
    let end = e.segments.end().map_or(f64::NAN, |q| f(q.position.norm()));
    close(start, 0.0, tol_pos, "path starts at O");
    close(end, 0.0, tol_pos, "path ends at O");
    // Joints: position continuity everywhere; heading continuity except the straight
    // path's reversal at P4 and its approach when P2 lies behind O (|OP3| < L1).
    let op3 = f(e.p3.norm());
    for pair in segs.windows(2) {
        let (a, b) = match pair {
            [a, b] => (a.end(), b.start()),
            _ => continue,
        };
        let gap = f((a.position - b.position).norm());
        close(gap, 0.0, tol_pos, "position continuity");
        let names = (pair.first().map(|s| s.name), pair.get(1).map(|s| s.name));
        let cusp = names == (Some("P3-P4"), Some("P4-O"))
            || (names == (Some("O-P2"), Some("P2-P3")) && op3 < f(p.l1_m));
        let h = heading_gap(f(a.heading_rad), f(b.heading_rad));
        if cusp {
            close(h, PI, tol_ang, "straight reversal");
        } else {
            worst = worst.max(h);
            assert!(h <= tol_ang, "heading jump {h} at {names:?} in {e:?}");
        }
    }
    // P3 is a joint of the path; the hit line is P2→P4.
    let at_p3 = e
        .segments
        .segment("P3-P4")
        .map_or(f64::NAN, |s| f((s.start().position - e.p3).norm()));
    close(at_p3, 0.0, tol_pos, "P3 on the path");
    let (p2, p4) = (e.p2.unwrap_or_default(), e.p4.unwrap_or_default());
    close(
        f((e.p3 - p2).norm()) + f((p4 - e.p3).norm()),
        f((p4 - p2).norm()),
        tol_pos,
        "P2, P3, P4 collinear",
    );
    close(f((p4 - e.p3).norm()), f(p.l2_m), tol_pos, "|P3P4| = L2");
    if e.mode == YangMode::Straight {
        close(f((e.p3 - p2).norm()), f(p.l1_m), tol_pos, "|P2P3| = L1");
        // O, P2, P3, P4 on one ray through O.
        let cross = |q: Vec2<T>| f(q.x * e.p3.y - q.y * e.p3.x);
        close(cross(p2), 0.0, tol_pos, "P2 on O-P3");
        close(cross(p4), 0.0, tol_pos, "P4 on O-P3");
    }
    if e.mode == YangMode::Curved {
        let (o1, o2, o3, p5) = (
            e.o1.unwrap_or_default(),
            e.o2.unwrap_or_default(),
            e.o3.unwrap_or_default(),
            e.p5.unwrap_or_default(),
        );
        let (r1, r2, r3) = (opt(e.r1_m), opt(e.r2_m), opt(e.r3_m));
        assert!(r1 > 0.0 && r2 > 0.0 && r3 > 0.0);
        close(f((p2 - o1).norm()), r1, tol_pos, "P2 on O1");
        close(
            f((e.p1.unwrap_or_default() - o1).norm()),
            r1,
            tol_pos,
            "P1 on O1",
        );
        close(f(o1.y), r1, tol_pos, "O1 tangent to the X axis");
        close(f((p4 - o2).norm()), r2, tol_pos, "P4 on O2");
        close(f((p5 - o2).norm()), r2, tol_pos, "P5 on O2");
        close(f((p5 - o3).norm()), r3, tol_pos, "P5 on O3");
        close(f(o3.norm()), r3, tol_pos, "O on O3");
        // Internally tangent at P5 (O2 inside O3 unless |OO2| < r2, possible off the preset).
        close(
            f((o3 - o2).norm()),
            (r3 - r2).abs(),
            tol_pos,
            "O2, O3 internally tangent at P5",
        );
        close(f(p2.x), f(e.p3.x), tol_pos, "hit line vertical");
        assert!(f(p2.y) < f(e.p3.y), "P2 below P3");
        // Hit along +Y.
        let hd = e
            .segments
            .segment("P2-P3")
            .map_or(f64::NAN, |s| f(s.start().heading_rad));
        close(hd, FRAC_PI_2, tol_ang, "hit heading +Y");
        // Sweeps: quarter, (0, π/2], half.
        for seg in segs {
            if let SegmentGeom::Arc {
                start_rad,
                end_rad,
                turn,
                ..
            } = seg.geom
            {
                let sweep = f(end_rad) - f(start_rad);
                assert_eq!(sweep >= 0.0, turn == Turn::Ccw);
                assert_eq!(Some(turn), e.turn);
                let want = match seg.name {
                    "P1-P2" => Some(FRAC_PI_2),
                    "P5-O" => Some(PI),
                    _ => None,
                };
                match want {
                    Some(w) => close(sweep.abs(), w, tol_ang, "arc sweep"),
                    None => assert!(sweep.abs() > 0.0 && sweep.abs() <= FRAC_PI_2 + tol_ang),
                }
            }
        }
    }
    // Approach length and the path length.
    let mut approach = 0.0;
    for seg in segs {
        if seg.name == "P2-P3" {
            break;
        }
        approach += f(seg.length_m);
    }
    close(
        approach,
        opt(e.s_approach_m),
        tol_pos,
        "S = approach length",
    );
    // Eq 18 feasibility and eq 19 band.
    if let Some(prof) = e.profile {
        let (t_ap, s) = (opt(e.t_ap_s), opt(e.s_approach_m));
        let acc = f(p.acc_mps2);
        assert!(t_ap > 0.0 && t_ap * t_ap >= 2.0 * s / acc * (1.0 - 1e-6));
        let t1 = opt(e.t1_s);
        assert!(t1 >= 0.0 && t1 <= t_ap * (1.0 + 1e-6));
        let (v_hit, v_t, v_ap) = (f(e.v_hit_mps), f(p.v_t_mps), opt(e.v_ap_mps));
        assert!(v_ap >= v_hit - v_t - tol_pos && v_ap <= v_hit + v_t + tol_pos);
        close(
            f(prof.length()),
            f(e.segments.length()),
            tol_pos * 10.0,
            "profile length",
        );
        // Unclamped: P3 at t_hit.
        if (opt(e.v_ap_unclamped_mps) - v_ap).abs() == 0.0 {
            close(opt(e.t_p3_s), f(e.t_hit_s), tol_pos * 100.0, "t_p3 = t_hit");
        }
        // Sampled by time: continuous, never faster than the fastest phase, ends at O.
        let dur = opt(e.duration_s);
        let v_max = prof
            .phases()
            .iter()
            .fold(0.0f64, |m, ph| m.max(f(ph.v_max_mps)));
        let n = 64;
        let mut prev = Vec2::<T>::zeros();
        for i in 0..=n {
            let t = dur * i as f64 / n as f64;
            let q = e
                .sample_at_time(lit(t))
                .map_or(Vec2::new(T::zero() / T::zero(), T::zero()), |q| q.position);
            let step = f((q - prev).norm());
            assert!(
                step <= v_max * dur / n as f64 + tol_pos * 10.0,
                "jump {step} at t = {t}"
            );
            prev = q;
        }
        close(f(prev.norm()), 0.0, tol_pos * 10.0, "back at O");
    }
    worst
}

fn mirror_input(x: f64, v: (f64, f64, f64)) -> (f64, (f64, f64, f64)) {
    (-x, (-v.0, v.1, v.2))
}

/// The plan for (−x3, −v_x) is the mirror image of the plan for (x3, v_x).
#[track_caller]
fn check_mirror<T: Real>(a: &YangPlan<T>, b: &YangPlan<T>, tol_pos: f64, tol_ang: f64) {
    assert_eq!(a.mode, b.mode);
    assert_eq!(a.turn.map(Turn::reversed), b.turn);
    assert_eq!(a.feasible, b.feasible);
    assert_eq!(a.infeasibility, b.infeasibility);
    assert_eq!(a.segments.len(), b.segments.len());
    let (la, lb) = (f(a.segments.length()), f(b.segments.length()));
    close(la, lb, tol_pos, "mirror length");
    for (sa, sb) in a.segments.segments().iter().zip(b.segments.segments()) {
        assert_eq!(sa.name, sb.name);
        close(
            f(sa.length_m),
            f(sb.length_m),
            tol_pos,
            "mirror segment length",
        );
    }
    for i in 0..=32 {
        let s = la * i as f64 / 32.0;
        if let (Some(qa), Some(qb)) = (
            a.segments.sample_at_length(lit(s)),
            b.segments.sample_at_length(lit(s)),
        ) {
            close(-f(qa.position.x), f(qb.position.x), tol_pos, "mirror x");
            close(f(qa.position.y), f(qb.position.y), tol_pos, "mirror y");
            let h = heading_gap(PI - f(qa.heading_rad), f(qb.heading_rad));
            // At a joint the two samples may fall either side of a reversal (straight P4).
            assert!(h <= tol_ang || (PI - h) <= tol_ang, "mirror heading {h}");
        }
    }
    close(f(a.v_hit_mps), f(b.v_hit_mps), tol_pos, "mirror v_hit");
    assert_eq!(a.t1_s.is_some(), b.t1_s.is_some());
    if a.t1_s.is_some() {
        close(opt(a.t1_s), opt(b.t1_s), tol_pos, "mirror t1");
    }
    // θ_s: the paddle normal is mirrored, yaw from +Y: θ_s → −θ_s (mod π: the normal's
    // sign is free where atan2 wraps).
    let g = wrap_angle(f(a.theta_s_rad) + f(b.theta_s_rad)).abs();
    assert!(g <= tol_ang || (PI - g).abs() <= tol_ang, "mirror theta_s");
}

fn random_invariants<T: Real>(
    seed: u64,
    n: usize,
    vary_params: bool,
    tol_pos: f64,
    tol_ang: f64,
) -> [usize; 4] {
    let mut rng = Rng::new(seed);
    let mut counts = [0usize; 4];
    let mut worst = 0.0f64;
    for _ in 0..n {
        let pd = if vary_params {
            random_params(&mut rng)
        } else {
            YangParams::paper()
        };
        let p = YangParams::<T> {
            r1_m: lit(pd.r1_m),
            r2_m: lit(pd.r2_m),
            l1_m: lit(pd.l1_m),
            l2_m: lit(pd.l2_m),
            k: lit(pd.k),
            acc_mps2: lit(pd.acc_mps2),
            v_l1_mps: lit(pd.v_l1_mps),
            ..YangParams::paper()
        };
        let ((x, y), t, v) = random_input(&mut rng, pd.r1_m);
        let a = plan::<T>(x, y, t, v, &p);
        worst = worst.max(check_invariants(&a, &p, tol_pos, tol_ang));
        let (mx, mv) = mirror_input(x, v);
        let b = plan::<T>(mx, y, t, mv, &p);
        check_invariants(&b, &p, tol_pos, tol_ang);
        check_mirror(&a, &b, tol_pos, tol_ang);
        let slot = match (a.mode, a.feasible) {
            (YangMode::Abandon, _) => 0,
            (YangMode::Straight, _) => 1,
            (YangMode::Curved, false) => 2,
            (YangMode::Curved, true) => 3,
        };
        if let Some(c) = counts.get_mut(slot) {
            *c += 1;
        }
    }
    assert!(worst <= tol_ang);
    counts
}

#[test]
fn random_invariants_paper_params_f64() {
    let c = random_invariants::<f64>(0x9E37_79B9_7F4A_7C15, 12_000, false, 1e-12, 1e-9);
    // Every mode and both timing outcomes are exercised.
    assert!(c.iter().all(|&n| n > 200), "{c:?}");
}

#[test]
fn random_invariants_random_params_f64() {
    let c = random_invariants::<f64>(0xD1B5_4A32_D192_ED03, 10_000, true, 1e-12, 1e-9);
    assert!(c.iter().all(|&n| n > 200), "{c:?}");
}

#[test]
fn random_invariants_paper_params_f32() {
    let c = random_invariants::<f32>(0x2545_F491_4F6C_DD1D, 10_000, false, 2e-5, 2e-5);
    assert!(c.iter().all(|&n| n > 200), "{c:?}");
}
