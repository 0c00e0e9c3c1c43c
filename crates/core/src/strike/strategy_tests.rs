//! Tests of the strike strategies (`strategy.rs` and its siblings).
use super::super::candidates::post_bounce_candidates;
use super::super::feasibility::min_time_from_state;
use super::super::outgoing::FlightOptions;
use super::super::racket::RacketParams;
use super::super::region::{
    EnergyReading, OptimalRegion, RegionPenalty, energy_criteria, region_penalty,
};
use super::super::request::{LandingTarget, OutgoingMethod, ReachCheck, Robot, SelectParams};
use super::super::su_select::{FuzzyParams, stage2_weights};
use super::super::tables::{Strike, StrikeSource};
use super::*;
use crate::ball::{BallModel, BallState};
use crate::math::to_f64;
use crate::math::{Real, Vec2, Vec3, lit};
use crate::robot::AxisLimits;
use crate::robot::{Axis, GantryLimits};

fn v3<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
    Vec3::new(lit(x), lit(y), lit(z))
}

/// A rally-like ball just after the opponent's hit (frame T).
fn rally<T: Real>() -> BallState<T> {
    BallState::new(v3(0.1, 1.3, 0.3), v3(-0.2, -4.0, 2.0), v3(-30.0, 4.0, 8.0))
}

fn target<T: Real>() -> LandingTarget<T> {
    LandingTarget::new(Vec2::new(T::zero(), lit(0.9)), lit(5.0))
}

fn vacuum<T: Real>() -> BallModel<T> {
    let mut m = BallModel::<T>::default();
    m.ball = m.ball.with_drag_per_m(T::zero()).with_magnus(T::zero());
    m.ball.stokes_per_s = T::zero();
    m.ball.spin_decay_per_s = T::zero();
    m
}

/// Limits that never bind on position, speed or time.
fn wide<T: Real>() -> GantryLimits<T> {
    let big = |lo: f64, hi: f64| AxisLimits::new(lit(lo), lit(hi), lit(100.0), lit(1e4));
    GantryLimits {
        axes: [
            big(-5.0, 5.0),
            big(-5.0, 5.0),
            big(0.0, 5.0),
            big(-3.0, 3.0),
            big(-3.0, 3.0),
        ],
    }
}

fn evaluate<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    model: &BallModel<T>,
    robot: &Robot<T>,
    params: &SelectParams<T>,
) -> StrikeEvaluation<T> {
    evaluate_strike(
        strategy,
        state,
        T::zero(),
        model,
        robot,
        &target(),
        params,
        &crate::control::PoseReach,
    )
    .expect("evaluable")
}

#[test]
fn su_region_maps_into_frame_m() {
    let r = OptimalRegion::<f64>::su_paper();
    let close = |a: Vec3<f64>, b: [f64; 3]| (a - Vec3::from(b)).norm() < 1e-12;
    assert!(close(r.pos_min_m, [-0.1875, 0.64, 0.22]));
    assert!(close(r.pos_max_m, [0.1875, 0.89, 0.265]));
    assert!(close(r.vel_min_mps, [-0.14, -2.30, 0.30]));
    assert!(close(r.vel_max_mps, [0.30, -1.90, 1.70]));
    assert!(r.validate().is_ok());
    // Su, eq. 10: a_i = k_i / range_i.
    let a = r.weights(&[1.0, 2.0, 1.0, 1.0, 1.0, 1.0]);
    let want = [
        1.0 / 0.375,
        2.0 / 0.25,
        1.0 / 0.045,
        1.0 / 0.44,
        1.0 / 0.40,
        1.0 / 1.40,
    ];
    for (x, y) in a.iter().zip(want) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
    let mut bad = r;
    bad.pos_min_m.z = 0.3;
    assert!(bad.validate().is_err());
}

#[test]
fn region_penalty_forms() {
    // Su, eq. 9: 0 inside, exp(|Δ|) − 1 (continuous) or exp(|Δ|) (printed) outside.
    for p in [RegionPenalty::ExpMinusOne, RegionPenalty::Printed] {
        assert_eq!(region_penalty(0.5f64, 0.0, 1.0, p), 0.0);
        assert_eq!(region_penalty(1.0f64, 0.0, 1.0, p), 0.0);
    }
    let d = region_penalty(1.3f64, 0.0, 1.0, RegionPenalty::ExpMinusOne);
    assert!((d - (0.3f64.exp() - 1.0)).abs() < 1e-15);
    let d = region_penalty(-0.2f64, 0.0, 1.0, RegionPenalty::Printed);
    assert!((d - 0.2f64.exp()).abs() < 1e-15);
    // Continuous at the border vs the printed jump.
    assert!(region_penalty(1.0 + 1e-9, 0.0, 1.0, RegionPenalty::ExpMinusOne) < 1e-8);
    assert!(region_penalty(1.0 + 1e-9, 0.0, 1.0, RegionPenalty::Printed) >= 1.0);
    // Capped: finite in f32 far outside.
    assert!(region_penalty(1e6f32, 0.0, 1.0, RegionPenalty::Printed).is_finite());
    let r = OptimalRegion::<f64>::su_paper();
    let inside = r.criteria(
        &v3(0.0, 0.7, 0.24),
        &v3(0.0, -2.0, 1.0),
        RegionPenalty::default(),
    );
    assert_eq!(inside, [0.0; 6]);
    let s = r.score(
        &v3(0.0, 0.5, 0.24),
        &v3(0.0, -3.0, 1.0),
        RegionPenalty::default(),
    );
    assert!((s.position_distance_m - 0.14).abs() < 1e-12);
    assert!((s.velocity_distance_mps - 0.7).abs() < 1e-12);
    assert!((s.criteria[1] - (0.14f64.exp() - 1.0)).abs() < 1e-12);
}

fn energy_hand_case<T: Real>(tol: f64) {
    // V_c = (0, −3, 1), V_b = (0, 5, 1), k_η = 0.81 (√ = 0.9), m = 2.7 g.
    let (vc, vb) = (v3::<T>(0.0, -3.0, 1.0), v3::<T>(0.0, 5.0, 1.0));
    let (m, k) = (lit::<T>(0.0027), lit::<T>(0.81));
    let f1 = (0.5 * 0.0027 * 26.0 - 0.5 * 0.81 * 0.0027 * 10.0f64).exp();
    // Mirror: (−0.9·(−3), 1) = (2.7, 1) against (5, 1); literal: (−2.7, 1).
    let n = (2.7f64 * 2.7 + 1.0).sqrt() * 26f64.sqrt();
    let m2 = (-(2.7 * 5.0 + 1.0) / n).exp();
    let l2 = (-(-2.7 * 5.0 + 1.0) / n).exp();
    // F3 in the Y–X plane: (±2.7, 0) against (5, 0): cos = ±1.
    let m3 = (-1.0f64).exp();
    let l3 = 1.0f64.exp();
    let mirror = energy_criteria(&vc, &vb, m, k, EnergyReading::Mirror);
    let literal = energy_criteria(&vc, &vb, m, k, EnergyReading::PaperLiteral);
    for (got, want) in mirror
        .iter()
        .zip([f1, m2, m3])
        .chain(literal.iter().zip([f1, l2, l3]))
    {
        assert!(
            (to_f64(*got) - want).abs() < tol,
            "{} vs {want}",
            to_f64(*got)
        );
    }
    // The mirror reading prefers (smaller F) the return closest to the passive
    // reflection; the literal one prefers the opposite.
    let steep = v3::<T>(0.0, 5.0, 3.0);
    let m_steep = energy_criteria(&vc, &steep, m, k, EnergyReading::Mirror);
    let l_steep = energy_criteria(&vc, &steep, m, k, EnergyReading::PaperLiteral);
    assert!(mirror[1] < m_steep[1]);
    assert!(literal[1] > l_steep[1]);
    // Degenerate vectors give cos = 0.
    let zero = energy_criteria(&Vec3::zeros(), &vb, m, k, EnergyReading::Mirror);
    assert!((to_f64(zero[1]) - 1.0).abs() < tol);
}

#[test]
fn energy_functions_hand_worked_f64_f32() {
    energy_hand_case::<f64>(1e-12);
    energy_hand_case::<f32>(1e-5);
}

#[test]
fn stage2_weights_from_joint_ranges() {
    // Su, eq. 21 with the default limits: V_y ±4 m/s, P and S ±60°.
    let a = stage2_weights(&GantryLimits::<f64>::default(), &[1.0, 1.0, 2.0]);
    let deg120 = 120f64.to_radians();
    assert!((a[0] - 1.0 / 8.0).abs() < 1e-12);
    assert!((a[1] - 1.0 / deg120).abs() < 1e-12);
    assert!((a[2] - 2.0 / deg120).abs() < 1e-12);
}

#[test]
fn min_time_bound_closed_forms() {
    let from_rest = |d: f64| min_time_from_state(d, 0.0, 4.0, 20.0);
    // From rest: acceleration-limited sqrt(2d/a); cruising d/v + v/(2a).
    assert!((from_rest(0.1) - (0.2f64 / 20.0).sqrt()).abs() < 1e-15);
    assert!((from_rest(-1.0) - (0.25 + 0.1)).abs() < 1e-15);
    assert_eq!(from_rest(0.0), 0.0);
    // Continuous at the switch d = v²/(2a) = 0.4.
    assert!((from_rest(0.4 - 1e-12) - from_rest(0.4 + 1e-12)).abs() < 1e-9);
    // Moving toward the target at 2 m/s: 2t + 10t² = 0.1 → t = (−2 + sqrt(4 + 4))/20.
    let t = min_time_from_state(0.1f64, 2.0, 4.0, 20.0);
    assert!((t - (8f64.sqrt() - 2.0) / 20.0).abs() < 1e-15, "{t}");
    assert!(t < from_rest(0.1));
    // Moving away at 2 m/s: slower than from rest; the same move mirrored gives the same.
    let away = min_time_from_state(0.1f64, -2.0, 4.0, 20.0);
    assert!((away - (2.0 + 8f64.sqrt()) / 20.0).abs() < 1e-15, "{away}");
    assert_eq!(min_time_from_state(-0.1f64, 2.0, 4.0, 20.0), away);
    // At the target already: no time, whatever the velocity.
    assert_eq!(min_time_from_state(0.0f64, -3.0, 4.0, 20.0), 0.0);
    // Already at v_max toward a far target: cruising only.
    assert!((min_time_from_state(1.0f64, 4.0, 4.0, 20.0) - 0.25).abs() < 1e-15);
    // Continuous at the switch x_acc = (v² − u²)/(2a) = 0.3 for u = 2.
    let a = min_time_from_state(0.3 - 1e-12, 2.0f64, 4.0, 20.0);
    let b = min_time_from_state(0.3 + 1e-12, 2.0f64, 4.0, 20.0);
    assert!((a - b).abs() < 1e-9);
    // A lower bound: no bang-bang move from the state gets there earlier (sampled).
    let mut rng = crate::testing::Rng::new(7);
    for _ in 0..200 {
        let d = rng.range(-1.5, 1.5);
        let v0 = rng.range(-4.0, 4.0);
        let t = min_time_from_state(d, v0, 4.0, 20.0);
        // Full acceleration toward the target, capped at v_max, in 10 µs steps.
        let (mut x, mut v, mut tt) = (0.0f64, v0 * d.signum(), 0.0);
        while x < d.abs() && tt < 2.0 {
            v = (v + 20.0 * 1e-5).min(4.0);
            x += v * 1e-5;
            tt += 1e-5;
        }
        assert!((tt - t).abs() < 1e-4, "d {d} v0 {v0}: {t} against {tt}");
    }
}

fn fixed_height_is_the_first_rising_crossing<T: Real>(tol_m: f64, tol_s: f64) {
    // Vacuum: after the touch the ball slides for the dwell, then flies a parabola;
    // the first rising crossing of z = h is at τ = (v − sqrt(v² − 2g(h − r)))/g.
    let model = vacuum::<T>();
    let robot = Robot::at_home(wide::<T>());
    let racket = RacketParams::mpi().with_limits(super::super::racket::PaddleLimits::unlimited());
    let params = SelectParams::<T>::default()
        .with_reach(ReachCheck::Bound)
        .with_racket(racket);
    let s = BallState::new(v3(0.1, 0.9, 0.40), v3(0.2, -5.0, 0.5), Vec3::zeros());
    let h = 0.22;
    let e = evaluate(
        &Strategy::FixedHeight { z_m: lit(h) },
        &s,
        &model,
        &robot,
        &params,
    );
    let strike = e.strike.expect("a strike");
    assert_eq!(strike.source, StrikeSource::Crossing);
    let b = e.tables.bounce;
    let (vz, g, r) = (to_f64(b.after.vel.z), 9.81, 0.02);
    let tau = (vz - (vz * vz - 2.0 * g * (h - r)).sqrt()) / g;
    let t = to_f64(b.t_s) + to_f64(model.bounce.dwell_s) + tau;
    assert!(
        (to_f64(strike.t_s) - t).abs() < tol_s,
        "{} vs {t}",
        to_f64(strike.t_s)
    );
    assert!((to_f64(strike.ball.pos.z) - h).abs() < tol_m);
    assert!(strike.ball.vel.z > T::zero(), "rising");
    // The time left is counted from t_now = 0.
    assert!((to_f64(strike.time_left_s) - t).abs() < tol_s);
    // It is the first crossing: no candidate before it is above h.
    for row in e.tables.stage1.as_slice() {
        if row.candidate.t_s < strike.t_s {
            assert!(to_f64(row.candidate.state.pos.z) < h);
        }
    }
}

#[test]
fn fixed_height_exact_f64() {
    fixed_height_is_the_first_rising_crossing::<f64>(1e-10, 1e-10);
}

#[test]
fn fixed_height_exact_f32() {
    fixed_height_is_the_first_rising_crossing::<f32>(1e-5, 1e-5);
}

fn virtual_plane_crossing<T: Real>(tol: f64) {
    let model = BallModel::<T>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<T>::default();
    let plane = Strategy::VirtualPlane { y_m: lit(0.45) };
    let e = evaluate(&plane, &rally(), &model, &robot, &params);
    let s = e.strike.expect("a strike");
    assert!((to_f64(s.pos_robot_m().y) - 0.45).abs() < tol);
    assert!(s.time_left_s > T::zero());
    // A plane before the bounce is refused with its reason.
    let before = Strategy::VirtualPlane { y_m: lit(1.3) };
    let e = evaluate(&before, &rally(), &model, &robot, &params);
    assert_eq!(
        e.strike.err(),
        Some(StrikeError::Infeasible(
            "the virtual plane lies before the bounce"
        ))
    );
}

#[test]
fn virtual_plane_f64_f32() {
    virtual_plane_crossing::<f64>(1e-9);
    virtual_plane_crossing::<f32>(1e-4);
}

fn each_strategy_returns_a_checked_strike<T: Real>() {
    let model = BallModel::<T>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<T>::default();
    let fixed = Strategy::fixed_height();
    let plane = Strategy::VirtualPlane { y_m: lit(0.45) };
    for strategy in [fixed, plane, Strategy::default()] {
        let c = select_strike(
            &strategy,
            &rally(),
            T::zero(),
            &model,
            &robot,
            &target(),
            &params,
            &crate::control::PoseReach,
        )
        .unwrap_or_else(|e| panic!("{:?}: {e}", strategy.kind()));
        assert_eq!(c.kind, strategy.kind());
        let s = c.strike;
        let p = s.pos_robot_m();
        let lim = &robot.limits;
        assert!(lim.x().contains(p.x, T::zero()));
        assert!(lim.y().contains(p.y, T::zero()));
        assert!(lim.z().contains(p.z, T::zero()));
        assert!(s.min_time_s <= s.time_left_s);
        // The paddle turns the incoming ball into the outgoing one (mirror law).
        let n = nalgebra::Unit::new_normalize(s.paddle.normal);
        let out =
            super::super::racket::racket_hit(&s.ball.vel, &n, &s.paddle.velocity, &params.racket);
        assert!((out - s.outgoing_velocity).norm() < lit(1e-3));
        // The outgoing ball lands on the target (exact solver, full model).
        let land = super::super::outgoing::fly_to_landing(
            &s.ball.pos,
            &s.outgoing_velocity,
            &ShotPhysics::from_ball(&model.ball),
            &FlightOptions::default(),
        )
        .expect("lands");
        assert!((land.point.xy() - target::<T>().point_xy_m).norm() < lit(2e-3));
        assert_eq!(s.outgoing_method, OutgoingMethod::Exact);
        assert!(!c.tables.stage1.is_empty());
    }
}

#[test]
fn each_strategy_f64() {
    each_strategy_returns_a_checked_strike::<f64>();
}

#[test]
fn each_strategy_f32() {
    each_strategy_returns_a_checked_strike::<f32>();
}

#[test]
fn fuzzy_prefers_candidates_inside_the_optimal_region() {
    let model = BallModel::<f64>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let base = SelectParams::<f64>::default();
    let c = post_bounce_candidates(&rally(), 0.0, &model, &base.candidates).expect("path");
    let fuzzy = Strategy::default();
    // Put the optimal region around each reachable candidate in turn: stage 1 picks it
    // (its six criteria are 0, every other candidate's are not), and the strike lies
    // within its stage-2 interval [p_{k−1}, p_{k+1}].
    let mut tried = 0;
    for (k, cand) in c.list.as_slice().iter().enumerate() {
        let (p, v) = (cand.pos_robot_m(), cand.state.vel);
        let d = Vec3::new(0.01, 0.01, 0.01);
        let region = OptimalRegion {
            pos_min_m: p - d,
            pos_max_m: p + d,
            vel_min_mps: v - d,
            vel_max_mps: v + d,
        };
        let params = SelectParams { region, ..base };
        let e = evaluate(&fuzzy, &rally(), &model, &robot, &params);
        if e.tables.stage1.get(k).is_none_or(|r| r.status.is_err()) {
            continue;
        }
        tried += 1;
        assert_eq!(e.tables.stage1_best, Some(k));
        let row = e.tables.stage1.get(k).expect("row");
        assert_eq!(row.region.criteria, [0.0; 6]);
        assert_eq!(row.distance, Some(0.0));
        let s = e.strike.expect("strike");
        let lo = c.list.get(k.saturating_sub(1)).map_or(0.0, |x| x.along_m);
        let hi = c.list.get(k + 1).map_or(cand.along_m, |x| x.along_m);
        assert!(s.along_m >= lo - 1e-9 && s.along_m <= hi + 1e-9);
        assert!(matches!(s.source, StrikeSource::Stage2(_)));
    }
    assert!(tried >= 3, "only {tried} reachable candidates");
}

#[test]
fn unreachable_points_are_refused_with_a_reason() {
    let model = BallModel::<f64>::default();
    let params = SelectParams::<f64>::default();
    let strategy = Strategy::<f64>::fixed_height();
    let home = Robot::at_home(GantryLimits::default());
    let ok = evaluate(&strategy, &rally(), &model, &home, &params)
        .strike
        .expect("ok");
    let c = post_bounce_candidates(&rally(), 0.0, &model, &params.candidates).expect("path");
    // No time: the ball seen ~30 ms before the crossing, the paddle far away.
    let soon = c.list.get(1).expect("c1");
    assert!(soon.t_s < ok.t_s && soon.t_s > ok.t_s - 0.05);
    let far = Robot::at_rest([-0.8, 1.5, 0.4, 0.0, 0.0], GantryLimits::default());
    let late = evaluate_strike(
        &strategy,
        &soon.state,
        soon.t_s,
        &model,
        &far,
        &target(),
        &params,
        &crate::control::PoseReach,
    )
    .expect("evaluable");
    assert_eq!(
        late.strike.err(),
        Some(StrikeError::Infeasible(
            "the paddle cannot reach the strike point in time"
        ))
    );
    // Past: the ball seen after its crossing (the bounce is found behind it).
    let after = c.list.get(5).expect("c5");
    assert!(after.t_s > ok.t_s);
    let past = evaluate_strike(
        &strategy,
        &after.state,
        after.t_s,
        &model,
        &home,
        &target(),
        &params,
        &crate::control::PoseReach,
    )
    .expect("evaluable");
    assert_eq!(
        past.strike.err(),
        Some(StrikeError::Infeasible("the strike time has passed"))
    );
    // Outside the travel box: a plane above the robot's Z travel.
    let high = Strategy::FixedHeight { z_m: 0.45 };
    let lob = BallState::new(v3(0.1, 1.3, 0.35), v3(-0.2, -3.5, 2.5), v3(-20.0, 4.0, 8.0));
    let e = evaluate(&high, &lob, &model, &home, &params);
    assert_eq!(
        e.strike.err(),
        Some(StrikeError::Infeasible(
            "strike point outside the travel box"
        ))
    );
    // A plane the ball never rises to.
    let e = evaluate(
        &Strategy::FixedHeight { z_m: 0.6 },
        &lob,
        &model,
        &home,
        &params,
    );
    assert_eq!(
        e.strike.err(),
        Some(StrikeError::Infeasible(
            "the ball does not rise to the strike height"
        ))
    );
    // Joint limits: a yaw range too small for a lateral return.
    let mut limits = GantryLimits::<f64>::default();
    *limits.axis_mut(Axis::S) = AxisLimits::new(-0.001, 0.001, 12.0, 200.0);
    let stiff = Robot::at_home(limits);
    let lateral = LandingTarget::new(Vec2::new(0.5, 0.9), 5.0);
    let e = evaluate_strike(
        &strategy,
        &rally(),
        0.0,
        &model,
        &stiff,
        &lateral,
        &params,
        &crate::control::PoseReach,
    )
    .expect("evaluable");
    assert_eq!(
        e.strike.err(),
        Some(StrikeError::Infeasible("paddle yaw beyond the S travel"))
    );
    // The fuzzy strategy tries every stage-2 point, then the stage-1 candidates, and
    // reports why none will do.
    let fuzzy = evaluate_strike(
        &Strategy::default(),
        &rally(),
        0.0,
        &model,
        &stiff,
        &lateral,
        &params,
        &crate::control::PoseReach,
    )
    .expect("evaluable");
    assert_eq!(
        fuzzy.strike.err(),
        Some(StrikeError::Infeasible("paddle yaw beyond the S travel"))
    );
    assert!(!fuzzy.tables.stage2.is_empty());
    assert!(
        fuzzy
            .tables
            .stage2
            .as_slice()
            .iter()
            .all(|r| r.status.is_err())
    );
    assert!(
        fuzzy
            .tables
            .stage1
            .as_slice()
            .iter()
            .all(|r| r.status.is_err())
    );
}

#[test]
fn the_stage2_reading_switch_changes_the_choice() {
    // A crafted case: the stage-2 decision on the direction terms only (k7 = 0), a
    // lateral return. The mirror reading takes the point whose return is closest to the
    // passive reflection, the literal reading the opposite end of the interval.
    let model = BallModel::<f64>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<f64>::default();
    let lateral = LandingTarget::new(Vec2::new(-0.6, 1.1), 4.0);
    let mk = |reading| {
        Strategy::Fuzzy(FuzzyParams {
            k_stage2: [0.0, 1.0, 1.0],
            ..FuzzyParams::default().with_reading(reading)
        })
    };
    let run = |reading| {
        select_strike(
            &mk(reading),
            &rally(),
            0.0,
            &model,
            &robot,
            &lateral,
            &params,
            &crate::control::PoseReach,
        )
        .expect("strike")
    };
    let (m, l) = (run(EnergyReading::Mirror), run(EnergyReading::PaperLiteral));
    assert_eq!(m.tables.stage1_best, l.tables.stage1_best);
    assert_ne!(m.strike.source, l.strike.source, "{:?}", m.strike.source);
    // Each choice is the argmin of its own F2/F3.
    for c in [&m, &l] {
        let StrikeSource::Stage2(i) = c.strike.source else {
            panic!("not a stage-2 point");
        };
        let d = c.tables.stage2.get(i).and_then(|r| r.distance).expect("d");
        for r in c.tables.stage2.as_slice() {
            if let Some(x) = r.distance {
                assert!(d <= x);
            }
        }
    }
}

#[test]
fn post_bounce_state_gives_the_same_strike() {
    let model = BallModel::<f64>::default();
    // Axes fast enough that the time left never binds: the same candidates are
    // feasible from both states (but those already past).
    let robot = Robot::at_rest([0.0, 0.3, 0.3, 0.0, 0.0], wide());
    let params = SelectParams::<f64>::default().with_reach(ReachCheck::Bound);
    let strategy = Strategy::<f64>::default();
    let a = select_strike(
        &strategy,
        &rally(),
        0.0,
        &model,
        &robot,
        &target(),
        &params,
        &crate::control::PoseReach,
    )
    .expect("pre-bounce");
    // The same ball 20 ms after its touch on the robot's half.
    let c = post_bounce_candidates(&rally(), 0.0, &model, &params.candidates).expect("path");
    let after = c.list.get(0).expect("c0").point().advance(0.012, &model);
    let b = select_strike(
        &strategy,
        &after.state,
        after.t_s,
        &model,
        &robot,
        &target(),
        &params,
        &crate::control::PoseReach,
    )
    .expect("post-bounce");
    assert!((a.strike.t_s - b.strike.t_s).abs() < 1e-6);
    assert!((a.strike.ball.pos - b.strike.ball.pos).norm() < 1e-5);
    assert!((a.strike.time_left_s - b.strike.time_left_s - after.t_s).abs() < 1e-6);
    // Candidates before "now" are refused as past.
    assert_eq!(
        b.tables.stage1.get(0).map(|r| r.status),
        Some(Err(StrikeError::Infeasible("the strike time has passed")))
    );
}

#[test]
fn invalid_inputs_are_typed() {
    let model = BallModel::<f64>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<f64>::default();
    let s = Strategy::<f64>::default();
    let run = |st: &Strategy<f64>,
               state: &BallState<f64>,
               t: &LandingTarget<f64>,
               p: &SelectParams<f64>,
               r: &Robot<f64>| {
        select_strike(st, state, 0.0, &model, r, t, p, &crate::control::PoseReach)
    };
    let bad_targets = [
        LandingTarget::new(Vec2::new(0.0, -0.5), 5.0),
        LandingTarget::new(Vec2::new(0.0, 2.0), 5.0),
        LandingTarget::new(Vec2::new(0.0, 0.9), 0.0),
        LandingTarget::new(Vec2::new(f64::NAN, 0.9), 5.0),
    ];
    for t in &bad_targets {
        assert!(matches!(
            run(&s, &rally(), t, &params, &robot),
            Err(StrikeError::InvalidInput(_))
        ));
    }
    let bad_strategies = [
        Strategy::FixedHeight { z_m: 0.01 },
        Strategy::FixedHeight { z_m: f64::NAN },
        Strategy::VirtualPlane { y_m: f64::INFINITY },
        Strategy::Fuzzy(FuzzyParams::default().with_stage2_points(0)),
        Strategy::Fuzzy(FuzzyParams {
            k_stage1: [0.0; 6],
            ..FuzzyParams::default()
        }),
        Strategy::Fuzzy(FuzzyParams {
            k_stage2: [1.0, -1.0, 1.0],
            ..FuzzyParams::default()
        }),
    ];
    for st in &bad_strategies {
        assert!(
            matches!(
                run(st, &rally(), &target(), &params, &robot),
                Err(StrikeError::InvalidInput(_))
            ),
            "{st:?}"
        );
    }
    let mut nan = rally::<f64>();
    nan.spin.z = f64::NAN;
    assert!(matches!(
        run(&s, &nan, &target(), &params, &robot),
        Err(StrikeError::InvalidInput(_))
    ));
    let mut off = Robot::at_home(GantryLimits::default());
    off.current[0].pos = 2.0;
    assert!(matches!(
        run(&s, &rally(), &target(), &params, &off),
        Err(StrikeError::InvalidInput(_))
    ));
    let bad_racket = params.with_racket(RacketParams::new(1.5));
    assert!(matches!(
        run(&s, &rally(), &target(), &bad_racket, &robot),
        Err(StrikeError::InvalidInput(_))
    ));
}

/// xorshift64*.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn finite_strike<T: Real>(s: &Strike<T>) -> bool {
    let f3 = crate::math::finite3::<T>;
    f3(&s.ball.pos)
        && f3(&s.ball.vel)
        && f3(&s.outgoing_velocity)
        && f3(&s.paddle.normal)
        && f3(&s.paddle.velocity)
        && [
            s.t_s,
            s.time_left_s,
            s.along_m,
            s.flight_time_s,
            s.min_time_s,
        ]
        .iter()
        .chain(s.region.criteria.iter())
        .all(|x| x.is_finite())
        && s.paddle.yaw_rad.is_finite()
        && s.paddle.pitch_rad.is_finite()
}

fn no_nan_on_random_inputs<T: Real>(n: usize) {
    let model = BallModel::<T>::default();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let params = SelectParams::<T>::default();
    let (mut ok, mut refused) = (0, 0);
    for i in 0..n {
        // Three in four are returns from the opponent's half, the rest anything.
        let state = if i % 4 != 0 {
            BallState::new(
                v3(
                    rng.range(-0.5, 0.5),
                    rng.range(0.9, 1.4),
                    rng.range(0.2, 0.4),
                ),
                v3(
                    rng.range(-0.6, 0.6),
                    rng.range(-6.0, -3.5),
                    rng.range(0.5, 2.5),
                ),
                v3(
                    rng.range(-60.0, 60.0),
                    rng.range(-60.0, 60.0),
                    rng.range(-60.0, 60.0),
                ),
            )
        } else {
            BallState::new(
                v3(
                    rng.range(-0.8, 0.8),
                    rng.range(-1.5, 1.6),
                    rng.range(0.0, 0.8),
                ),
                v3(
                    rng.range(-2.0, 2.0),
                    rng.range(-12.0, 3.0),
                    rng.range(-4.0, 4.0),
                ),
                v3(
                    rng.range(-300.0, 300.0),
                    rng.range(-300.0, 300.0),
                    rng.range(-300.0, 300.0),
                ),
            )
        };
        let pose = [
            rng.range(-0.8, 0.8),
            rng.range(0.0, 1.5),
            rng.range(0.2, 0.4),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ];
        let robot = Robot::at_rest(pose.map(lit), GantryLimits::default());
        let target = LandingTarget::new(
            Vec2::new(lit(rng.range(-0.7, 0.7)), lit(rng.range(0.05, 1.35))),
            lit(rng.range(0.5, 12.0)),
        );
        let strategy = match i % 3 {
            0 => Strategy::FixedHeight {
                z_m: lit(rng.range(0.05, 0.6)),
            },
            1 => Strategy::VirtualPlane {
                y_m: lit(rng.range(-0.5, 1.6)),
            },
            _ => Strategy::Fuzzy(FuzzyParams::default().with_reading(if rng.next() < 0.5 {
                EnergyReading::Mirror
            } else {
                EnergyReading::PaperLiteral
            })),
        };
        let t_now = lit(rng.range(-1.0, 1.0));
        match evaluate_strike(
            &strategy,
            &state,
            t_now,
            &model,
            &robot,
            &target,
            &params,
            &crate::control::PoseReach,
        ) {
            Ok(e) => {
                for r in e.tables.stage1.as_slice() {
                    assert!(r.region.criteria.iter().all(|x| x.is_finite()));
                    assert!(r.distance.is_none_or(|d| d.is_finite()));
                    assert!(crate::math::finite3(&r.candidate.state.pos));
                }
                for r in e.tables.stage2.as_slice() {
                    assert!(r.energy.is_none_or(|f| f.iter().all(|x| x.is_finite())));
                    assert!(r.distance.is_none_or(|d| d.is_finite()));
                }
                match e.strike {
                    Ok(s) => {
                        assert!(finite_strike(&s), "{s:?}");
                        ok += 1;
                    }
                    Err(StrikeError::InvalidInput(why)) => panic!("invalid: {why}"),
                    Err(_) => refused += 1,
                }
            }
            Err(StrikeError::InvalidInput(why)) => panic!("invalid: {why}"),
            Err(_) => refused += 1,
        }
    }
    // Random robots, targets and balls: most are refused; enough are struck to check.
    assert!(ok >= n / 40, "only {ok} strikes, {refused} refused");
}

#[test]
fn no_nan_on_random_inputs_f64() {
    no_nan_on_random_inputs::<f64>(600);
}

#[test]
fn no_nan_on_random_inputs_f32() {
    no_nan_on_random_inputs::<f32>(300);
}

/// The margin score of the chosen strike, from the table of its stage.
fn chosen_margin(
    e: &StrikeEvaluation<f64>,
    s: &Strike<f64>,
) -> super::super::margin::MarginScore<f64> {
    match s.source {
        StrikeSource::Stage1(j) => e.tables.stage1.as_slice()[j].margin,
        StrikeSource::Stage2(i) => e.tables.stage2.as_slice()[i].margin,
        StrikeSource::Crossing => None,
    }
    .expect("scored")
}

/// The margin strategy on the default gantry: it returns the fully checked point with the
/// largest margin M = min(s_t/τ_t, q/τ_q, ε_L/ΔL) of both stages, and each term is what it
/// says; stage 2's points lie inside the path neighbours of the best stage-1 candidate, and
/// without stage 2 the strike is a stage-1 candidate with a margin no larger.
#[test]
fn margin_picks_the_largest_margin() {
    let model = BallModel::<f64>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<f64>::default();
    let p = super::super::margin::MarginParams::<f64>::default();
    let e = evaluate(&Strategy::Margin(p), &rally(), &model, &robot, &params);
    assert_eq!(e.kind, StrategyKind::Margin);
    let s = e.strike.expect("a strike");
    let chosen = chosen_margin(&e, &s);
    let rows = e.tables.stage1.as_slice();
    let scored = rows.iter().filter(|r| r.margin.is_some()).count();
    assert!(scored >= 3, "{scored} scored");
    // The largest of the points that passed (the planner accepted the first asked).
    for (k, r) in rows.iter().enumerate() {
        if let (Some(m), Ok(())) = (r.margin, r.status) {
            assert!(m.margin <= chosen.margin, "row {k}: {m:?} > {chosen:?}");
        }
    }
    let stage2 = e.tables.stage2.as_slice();
    assert_eq!(stage2.len(), p.stage2_points);
    for (i, r) in stage2.iter().enumerate() {
        if let (Some(m), Ok(())) = (r.margin, r.status) {
            assert!(m.margin <= chosen.margin, "stage 2 {i}: {m:?} > {chosen:?}");
        }
    }
    // Stage 2 inside the neighbours of the best stage-1 candidate.
    let best1 = rows
        .iter()
        .enumerate()
        .filter_map(|(j, r)| r.margin.map(|m| (j, m.margin)))
        .fold(None, |b: Option<(usize, f64)>, (j, m)| match b {
            Some((_, bm)) if bm >= m => b,
            _ => Some((j, m)),
        })
        .expect("a scored candidate")
        .0;
    let lo = rows[best1.saturating_sub(1)].candidate.along_m;
    let hi = rows[(best1 + 1).min(rows.len() - 1)].candidate.along_m;
    for r in stage2 {
        let a = r.candidate.along_m;
        assert!(lo < a && a < hi, "{lo} < {a} < {hi}");
    }
    let off = super::super::margin::MarginParams {
        stage2_points: 0,
        ..p
    };
    let e1 = evaluate(&Strategy::Margin(off), &rally(), &model, &robot, &params);
    let s1 = e1.strike.expect("a strike");
    assert!(
        matches!(s1.source, StrikeSource::Stage1(_)),
        "{:?}",
        s1.source
    );
    assert!(e1.tables.stage2.as_slice().is_empty());
    assert!(chosen_margin(&e1, &s1).margin <= chosen.margin);
    // The terms.
    assert!((chosen.time_slack_s - (s.time_left_s - s.min_time_s)).abs() < 1e-12);
    let expect = (chosen.time_slack_s / p.time_scale_s)
        .min(chosen.travel_clearance / p.travel_scale)
        .min(p.landing_tol_m / chosen.landing_shift_m);
    assert_eq!(chosen.margin, expect);
    assert!(chosen.travel_clearance > 0.0 && chosen.travel_clearance < 0.5);
    assert!(chosen.landing_shift_m > 0.0 && chosen.landing_shift_m.is_finite());
    // Fuzzy and plane strategies leave the margin column empty.
    let f = evaluate(&Strategy::default(), &rally(), &model, &robot, &params);
    assert!(
        f.tables
            .stage1
            .as_slice()
            .iter()
            .all(|r| r.margin.is_none())
    );
}

/// ΔL's timing part against a finite difference: a contact δt later meets the ball further
/// along its path (p + I δt, I + a δt) with the same paddle; the return is re-flown from
/// there. With δ_v → 0 and δ_s = 1 m, ΔL = |s_T| / Nᵀ(V − I).
#[test]
fn margin_landing_shift_matches_a_finite_difference() {
    use super::super::outgoing::{ShotPhysics, fly_to_landing};
    use super::super::racket::racket_hit;
    let model = BallModel::<f64>::default();
    let robot = Robot::at_home(GantryLimits::default());
    let params = SelectParams::<f64>::default();
    let p = super::super::margin::MarginParams {
        strike_error_m: 1.0,
        velocity_error_mps: 1e-12,
        ..Default::default()
    };
    let e = evaluate(&Strategy::Margin(p), &rally(), &model, &robot, &params);
    let s = e.strike.expect("a strike");
    let m = chosen_margin(&e, &s);
    let phys = ShotPhysics::from_ball(&model.ball);
    let flight = params.exact.flight;
    let normal = nalgebra::Unit::new_normalize(s.paddle.normal);
    let land = |dt: f64| {
        let i = s.ball.vel;
        let a = phys.accel(&i, &s.ball.spin);
        let pos = s.ball.pos + i * dt + a * (0.5 * dt * dt);
        let vin = i + a * dt;
        let out = racket_hit(&vin, &normal, &s.paddle.velocity, &params.racket);
        fly_to_landing(&pos, &out, &phys, &flight.with_dt(0.001)).expect("lands")
    };
    let h = 1e-4;
    let (a, b) = (land(-h), land(h));
    let s_t = ((b.point - a.point) / (2.0 * h)).xy().norm();
    let closing = s.paddle.normal.dot(&(s.paddle.velocity - s.ball.vel));
    let fd = s_t / closing;
    assert!(
        (m.landing_shift_m - fd).abs() < 0.02 * fd,
        "ΔL {} against the finite difference {fd}",
        m.landing_shift_m
    );
}
