//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Tests of the strike planner: hand cases, ≥ 10⁵ random feasible requests (f64) plus a
//! f32 run, infeasible requests and their earliest time, and an independent check that
//! requests reachable by construction are never refused. The helpers marked `pub(super)` are
//! shared with `strike_plan_jerk_tests.rs`.

use super::*;
use crate::math::to_f64;

pub(super) use crate::testing::Rng;

fn limits64() -> GantryLimits<f64> {
    GantryLimits::default()
}

fn stop64(p: f64, v: f64, a: f64) -> f64 {
    p + v * v.abs() / (2.0 * a)
}

/// A random request: current state inside the limits (moving, able to stop inside the
/// travel), strike pose inside the travel, strike velocity within the limits with a
/// follow-through that stops inside, `t_hit` in 0.2..0.8 s.
fn random_request(rng: &mut Rng, limits: &GantryLimits<f64>) -> StrikeInput<f64> {
    let mut current = [AxisState::<f64>::default(); AXES];
    let mut pose = [0.0; AXES];
    let mut vel = [0.0; AXES];
    let tf = rng.range(0.0, 0.05);
    for (i, lim) in limits.axes.iter().enumerate() {
        let p0 = rng.range(lim.min, lim.max);
        let mut v0 = 0.0;
        for _ in 0..20 {
            let v = rng.range(-0.8, 0.8) * lim.vel_max;
            if lim.contains(stop64(p0, v, lim.acc_max), 0.0) {
                v0 = v;
                break;
            }
        }
        current[i] = AxisState {
            pos: p0,
            vel: v0,
            acc: rng.range(-1.0, 1.0) * lim.acc_max,
        };
        let p1 = rng.range(lim.min, lim.max);
        let rotary = i >= 3;
        let mut v1 = 0.0;
        if !rotary || rng.unit() < 0.3 {
            for _ in 0..20 {
                let scale = if rotary { 0.5 } else { 1.0 };
                let v = rng.range(-scale, scale) * lim.vel_max;
                if lim.contains(stop64(p1 + v * tf, v, lim.acc_max), 0.0) {
                    v1 = v;
                    break;
                }
            }
        }
        pose[i] = p1;
        vel[i] = v1;
    }
    StrikeInput::new(current, pose, vel, rng.range(0.2, 0.8)).with_follow_through_s(tf)
}

pub(super) fn cast_input<T: Real>(i: &StrikeInput<f64>) -> StrikeInput<T> {
    StrikeInput {
        current: i.current.map(|s| AxisState {
            pos: lit(s.pos),
            vel: lit(s.vel),
            acc: lit(s.acc),
        }),
        strike_pose: i.strike_pose.map(lit),
        strike_velocity: i.strike_velocity.map(lit),
        t_hit_s: lit(i.t_hit_s),
        follow_through_s: lit(i.follow_through_s),
        home: i.home.map(lit),
    }
}

pub(super) fn cast_limits<T: Real>(l: &GantryLimits<f64>) -> GantryLimits<T> {
    GantryLimits {
        axes: l.axes.map(|a| AxisLimits {
            min: lit(a.min),
            max: lit(a.max),
            vel_max: lit(a.vel_max),
            acc_max: lit(a.acc_max),
            jerk_max: a.jerk_max.map(lit),
        }),
    }
}

/// Tolerances of the checks: (position / time rounding, relative).
pub(super) fn tols<T: Real>() -> (f64, f64) {
    if to_f64(T::default_epsilon()) < 1e-10 {
        (1e-9, 1e-9)
    } else {
        (2e-5, 2e-5)
    }
}

/// The largest position error (m or rad) and relative velocity error at t_hit seen.
#[derive(Default, Debug)]
pub(super) struct Stats {
    pub(super) pos_err: f64,
    pub(super) vel_err: f64,
    pub(super) samples: u64,
}

/// Every check on one successful plan: hit, limits by piece extrema and (if `sample`) by
/// 1 ms sampling, continuity, no NaN, start and end states.
pub(super) fn check_plan<T: Real>(
    traj: &StrikeTrajectory<T>,
    input: &StrikeInput<f64>,
    limits: &GantryLimits<f64>,
    sample: bool,
    stats: &mut Stats,
) {
    let (tol, rel) = tols::<T>();
    let t_hit = input.t_hit_s;
    assert!((to_f64(traj.t_hit_s()) - t_hit).abs() < tol);
    // Hit: 0.1 mm / 1 mrad and 1 % of the velocity (and far tighter in practice).
    let hit = traj.at_time(lit(t_hit));
    for (i, lim) in limits.axes.iter().enumerate() {
        let s = hit[i];
        let dp = (to_f64(s.pos) - input.strike_pose[i]).abs();
        let v1 = input.strike_velocity[i];
        let dv = (to_f64(s.vel) - v1).abs() / v1.abs().max(1e-3 * lim.vel_max);
        assert!(
            dp < if i < 3 { 1e-4 } else { 1e-3 },
            "axis {i}: position error {dp} {input:?}"
        );
        assert!(dv < 0.01, "axis {i}: velocity error {dv} {input:?}");
        stats.pos_err = stats.pos_err.max(dp);
        stats.vel_err = stats.vel_err.max(dv);
    }
    // Start state, end state.
    let start = traj.at_time(T::zero());
    let end = traj.at_time(traj.duration_s());
    for (i, lim) in limits.axes.iter().enumerate() {
        let c = input.current[i];
        assert!((to_f64(start[i].pos) - c.pos).abs() < tol * 10.0);
        assert!((to_f64(start[i].vel) - c.vel).abs() < rel * lim.vel_max * 10.0);
        assert!(
            (to_f64(end[i].pos) - input.home[i]).abs() < tol * 100.0,
            "home {i}"
        );
        assert!(
            to_f64(end[i].vel).abs() < rel * lim.vel_max * 100.0,
            "rest {i}"
        );
    }
    assert!(traj.t_stopped_s() >= traj.t_hit_s() && traj.duration_s() >= traj.t_stopped_s());
    // Piece by piece: extrema and continuity.
    for (i, (axis, lim)) in traj.axes().iter().zip(limits.axes.iter()).enumerate() {
        let (pmin, pmax) = (lim.min - tol, lim.max + tol);
        let vmax = lim.vel_max * (1.0 + rel) + tol;
        let amax = lim.acc_max * (1.0 + rel) + tol;
        let mut prev: Option<Piece<T>> = None;
        assert!(axis.len() <= STRIKE_PIECES);
        for p in axis.pieces() {
            let [c0, c1, c2, c3] = p.c.map(to_f64);
            let d = to_f64(p.duration_s);
            assert!([c0, c1, c2, c3, d].iter().all(|x| x.is_finite()), "NaN");
            if let Some(q) = prev {
                let e = q.end();
                assert!(
                    (to_f64(e.pos) - c0).abs() < tol * 10.0,
                    "axis {i}: position jump"
                );
                assert!(
                    (to_f64(e.vel) - c1).abs() < rel * lim.vel_max * 10.0,
                    "velocity jump"
                );
                assert!((to_f64(q.t1_s()) - to_f64(p.t0_s)).abs() < tol, "time gap");
            }
            prev = Some(*p);
            // Acceleration is linear: its ends.
            let acc = |tau: f64| 2.0 * c2 + 6.0 * c3 * tau;
            let vel = |tau: f64| c1 + 2.0 * c2 * tau + 3.0 * c3 * tau * tau;
            let pos = |tau: f64| c0 + tau * (c1 + tau * (c2 + tau * c3));
            assert!(
                acc(0.0).abs() <= amax && acc(d).abs() <= amax,
                "axis {i}: acceleration"
            );
            // Velocity: ends and the vertex.
            let vertex = if c3 != 0.0 { -c2 / (3.0 * c3) } else { 0.0 };
            for tau in [0.0, d, vertex]
                .into_iter()
                .filter(|t| (0.0..=d).contains(t))
            {
                assert!(
                    vel(tau).abs() <= vmax,
                    "axis {i}: velocity {} > {vmax}",
                    vel(tau)
                );
            }
            // Position: ends and the zeros of the velocity.
            let mut taus_p = [0.0, d, 0.0, 0.0];
            let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
            if qa != 0.0 {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    taus_p[2] = (-qb + disc.sqrt()) / (2.0 * qa);
                    taus_p[3] = (-qb - disc.sqrt()) / (2.0 * qa);
                }
            } else if qb != 0.0 {
                taus_p[2] = -qc / qb;
            }
            for tau in taus_p.into_iter().filter(|t| (0.0..=d).contains(t)) {
                let x = pos(tau);
                assert!(
                    x >= pmin && x <= pmax,
                    "axis {i}: position {x} outside [{pmin}, {pmax}]"
                );
            }
        }
    }
    // Sampling at 1 ms (plus t_hit), through the public sampler.
    if sample {
        let n = (to_f64(traj.duration_s()) / 1e-3).ceil() as usize + 1;
        for k in 0..=n {
            let t = (k as f64 * 1e-3).min(to_f64(traj.duration_s()));
            for (i, (s, lim)) in traj
                .at_time(lit(t))
                .iter()
                .zip(limits.axes.iter())
                .enumerate()
            {
                let (p, v, a) = (to_f64(s.pos), to_f64(s.vel), to_f64(s.acc));
                assert!(
                    p.is_finite() && v.is_finite() && a.is_finite(),
                    "NaN at {t}"
                );
                assert!(
                    p >= lim.min - tol && p <= lim.max + tol,
                    "axis {i}: position at {t}"
                );
                assert!(
                    v.abs() <= lim.vel_max * (1.0 + rel) + tol,
                    "axis {i}: velocity at {t}"
                );
                assert!(
                    a.abs() <= lim.acc_max * (1.0 + rel) + tol,
                    "axis {i}: acc at {t}"
                );
            }
            stats.samples += 1;
        }
    }
}

/// Runs random requests until `want` of them succeed; checks each success (sampling every
/// `sample_every`-th at 1 ms) and every `check_every`-th infeasibility. Returns (successes, time-infeasible, infeasible, stats).
fn random_run<T: Real>(
    seed: u64,
    want: usize,
    sample_every: usize,
    check_every: usize,
) -> (usize, usize, usize, Stats) {
    let limits = limits64();
    let lt = cast_limits::<T>(&limits);
    let mut rng = Rng::new(seed);
    let (mut ok, mut late, mut never) = (0usize, 0usize, 0usize);
    let mut stats = Stats::default();
    for _ in 0..want * 4 {
        if ok >= want {
            break;
        }
        let input = random_request(&mut rng, &limits);
        let it = cast_input::<T>(&input);
        match plan_strike(&it, &lt) {
            Ok(traj) => {
                check_plan(&traj, &input, &limits, ok % sample_every == 0, &mut stats);
                ok += 1;
            }
            Err(PlanError::TimeInfeasible {
                earliest_t_hit_s, ..
            }) => {
                late += 1;
                if late % check_every != 0 {
                    continue;
                }
                assert!(earliest_t_hit_s > input.t_hit_s && earliest_t_hit_s.is_finite());
                // Infeasible from t_hit up to the earliest time (spot checks)...
                for k in 1..4 {
                    let t = input.t_hit_s + (earliest_t_hit_s - input.t_hit_s) * k as f64 / 4.0;
                    let t = lit::<T>(t);
                    if to_f64(t) < earliest_t_hit_s {
                        assert!(plan_strike(&it.with_t_hit_s(t), &lt).is_err(), "{input:?}");
                    }
                }
                // ... and feasible at it.
                let again = it.with_t_hit_s(lit(earliest_t_hit_s));
                let traj = plan_strike(&again, &lt).expect("a re-request at the earliest time");
                let mut moved = input;
                moved.t_hit_s = earliest_t_hit_s;
                check_plan(&traj, &moved, &limits, false, &mut stats);
            }
            Err(PlanError::Infeasible(_)) => {
                never += 1;
                if never % check_every != 0 {
                    continue;
                }
                for dt in [0.05, 0.3, 1.0, 3.0] {
                    let again = it.with_t_hit_s(lit(input.t_hit_s + dt));
                    assert!(
                        plan_strike(&again, &lt).is_err(),
                        "feasible later: {input:?}"
                    );
                }
            }
            Err(e) => panic!("unexpected {e:?} for {input:?}"),
        }
    }
    (ok, late, never, stats)
}

#[test]
fn random_feasible_requests_f64() {
    // ≥ 10⁵ successes, each checked by its piece extrema; in debug builds every 64th is also
    // sampled at 1 ms and every 8th refusal re-checked, in release builds
    // (`cargo test --release`) all of them.
    let (every, check) = if cfg!(debug_assertions) {
        (64, 8)
    } else {
        (1, 1)
    };
    let (ok, late, never, stats) = random_run::<f64>(0x5eed_1234_abcd_0001, 100_000, every, check);
    std::println!("f64: ok {ok}, time-infeasible {late}, infeasible {never}, {stats:?}");
    assert!(ok >= 100_000);
    assert!(stats.pos_err < 1e-9 && stats.vel_err < 1e-9);
}

#[test]
fn random_feasible_requests_f32() {
    let (every, check) = if cfg!(debug_assertions) {
        (64, 8)
    } else {
        (1, 1)
    };
    let (ok, late, never, stats) = random_run::<f32>(0x5eed_1234_abcd_0002, 20_000, every, check);
    std::println!("f32: ok {ok}, time-infeasible {late}, infeasible {never}, {stats:?}");
    assert!(ok >= 20_000);
    assert!(stats.pos_err < 2e-5 && stats.vel_err < 5e-3);
}

/// Requests reachable by construction — the end state of a random admissible motion
/// (piecewise-constant acceleration within the limits, never unable to stop inside the
/// travel) at a random time — are never refused.
#[test]
fn reachable_requests_are_never_refused() {
    let limits = limits64();
    let mut rng = Rng::new(0xdead_beef_0042);
    let cases = if cfg!(debug_assertions) {
        5_000
    } else {
        50_000
    };
    let mut tested = 0;
    'case: for _ in 0..cases {
        let t_hit = rng.range(0.2, 0.8);
        let mut current = [AxisState::<f64>::default(); AXES];
        let mut pose = [0.0; AXES];
        let mut vel = [0.0; AXES];
        for (i, lim) in limits.axes.iter().enumerate() {
            let a_max = lim.acc_max;
            let can_stop =
                |p: f64, v: f64| lim.contains(p, 0.0) && lim.contains(stop64(p, v, a_max), 0.0);
            let mut p = rng.range(lim.min, lim.max);
            let mut v = rng.range(-0.5, 0.5) * lim.vel_max;
            if !can_stop(p, v) {
                v = 0.0;
            }
            current[i] = AxisState {
                pos: p,
                vel: v,
                acc: 0.0,
            };
            // Random admissible motion: 1..6 phases of random acceleration, ~1 ms steps
            // integrated exactly; braking whenever the next state could not stop inside.
            let phases = 1 + (rng.next_u64() % 6) as usize;
            let steps = (t_hit / 1e-3).round() as usize;
            let h = t_hit / steps as f64;
            let mut acc = 0.0;
            for k in 0..steps {
                if k % (steps / phases + 1) == 0 {
                    acc = rng.range(-1.0, 1.0) * a_max;
                }
                // One exactly integrated step at `a`, if it stays inside the travel (also
                // at its turning point) and can still stop inside.
                let step = |a: f64| {
                    let a = if (v >= lim.vel_max && a > 0.0) || (v <= -lim.vel_max && a < 0.0) {
                        0.0
                    } else {
                        a
                    };
                    let (p1, v1) = (
                        p + v * h + 0.5 * a * h * h,
                        (v + a * h).clamp(-lim.vel_max, lim.vel_max),
                    );
                    let turn_ok = v * v1 >= 0.0 || lim.contains(p - v * v / (2.0 * a), 0.0);
                    (turn_ok && can_stop(p1, v1)).then_some((p1, v1))
                };
                let brake = if v > 0.0 {
                    -a_max
                } else if v < 0.0 {
                    a_max
                } else {
                    0.0
                };
                let Some(next) = [acc, brake, 0.0].into_iter().find_map(step) else {
                    continue 'case;
                };
                (p, v) = next;
            }
            pose[i] = p.clamp(lim.min, lim.max);
            vel[i] = v;
        }
        let input = StrikeInput::new(current, pose, vel, t_hit).with_follow_through_s(0.0);
        let traj = plan_strike(&input, &limits)
            .unwrap_or_else(|e| panic!("refused a reachable request: {e:?} {input:?}"));
        check_plan(&traj, &input, &limits, false, &mut Stats::default());
        tested += 1;
    }
    assert!(tested * 10 > cases * 9, "{tested} of {cases}");
}

/// Re-planning every 10 ms frame from the state the previous plan reached, with the same
/// target, always succeeds (the rest of the previous plan is a witness).
#[test]
fn replanning_from_sampled_states_succeeds() {
    let limits = limits64();
    let mut rng = Rng::new(0x0bad_cafe_0007);
    let mut plans = 0;
    for _ in 0..2_000 {
        let input = random_request(&mut rng, &limits);
        let Ok(first) = plan_strike(&input, &limits) else {
            continue;
        };
        let mut traj = first;
        let mut now = 0.0;
        while input.t_hit_s - now > 0.01 {
            now += 0.01;
            let mut next = input;
            next.current = traj.at_time(0.01);
            next.t_hit_s = input.t_hit_s - now;
            traj = plan_strike(&next, &limits)
                .unwrap_or_else(|e| panic!("re-plan at {now} refused: {e:?} {next:?}"));
            check_plan(&traj, &next, &limits, false, &mut Stats::default());
            plans += 1;
        }
    }
    assert!(plans > 10_000, "{plans}");
}

fn at_rest(pose: [f64; AXES]) -> [AxisState<f64>; AXES] {
    pose.map(|p| AxisState {
        pos: p,
        vel: 0.0,
        acc: 0.0,
    })
}

#[test]
fn endpoints_of_a_hand_case() {
    let limits = limits64();
    let home = [0.0, 0.3, 0.3, 0.0, 0.0];
    let input = StrikeInput::new(
        at_rest(home),
        [0.2, 0.8, 0.25, 0.3, -0.2],
        [0.5, 2.5, 0.4, 0.0, 0.0],
        0.4,
    );
    let traj = plan_strike(&input, &limits).expect("feasible");
    let s0 = traj.at_time(0.0);
    let s1 = traj.at_time(0.4);
    for i in 0..AXES {
        assert!((s0[i].pos - home[i]).abs() < 1e-12 && s0[i].vel == 0.0);
        assert!((s1[i].pos - input.strike_pose[i]).abs() < 1e-12);
        assert!((s1[i].vel - input.strike_velocity[i]).abs() < 1e-12);
    }
    // After the end: at rest at home, forever.
    let late = traj.at_time(traj.duration_s() + 5.0);
    for i in 0..AXES {
        assert!((late[i].pos - home[i]).abs() < 1e-12 && late[i].vel.abs() < 1e-12);
    }
    // Before 0: the start.
    assert_eq!(traj.at_time(-1.0).map(|s| s.pos), traj.pose_at(0.0));
    check_plan(&traj, &input, &limits, true, &mut Stats::default());
}

#[test]
fn too_soon_gives_the_rest_to_rest_minimum() {
    let limits = limits64();
    let home = [0.0, 0.3, 0.3, 0.0, 0.0];
    // Y: 0.6 m rest to rest at 20 m/s² needs 2 sqrt(0.6 / 20) = 0.3464 s.
    let input = StrikeInput::new(at_rest(home), [0.0, 0.9, 0.3, 0.0, 0.0], [0.0; AXES], 0.1);
    match plan_strike(&input, &limits) {
        Err(PlanError::TimeInfeasible {
            reason,
            earliest_t_hit_s,
        }) => {
            assert!(reason.starts_with("Y:"), "{reason}");
            assert!((earliest_t_hit_s - 2.0 * (0.6f64 / 20.0).sqrt()).abs() < 1e-9);
            assert!(plan_strike(&input.with_t_hit_s(earliest_t_hit_s), &limits).is_ok());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn blocked_interval_is_skipped() {
    // X at 0.4 m moving at −2 m/s, strike 0.1 m further along at −2 m/s. Feasible times:
    // [0.0449, 0.0586] s (coast, give or take) and from (2 + √2)/10 s on (reverse, then a
    // new run-up); in between even full braking overshoots the strike point.
    let limits = limits64();
    let mut current = at_rest([0.4, 0.3, 0.3, 0.0, 0.0]);
    current[0].vel = -2.0;
    let pose = [0.3, 0.3, 0.3, 0.0, 0.0];
    let vel = [-2.0, 0.0, 0.0, 0.0, 0.0];
    let input = StrikeInput::new(current, pose, vel, 0.05).with_follow_through_s(0.0);
    let traj = plan_strike(&input, &limits).expect("coasting");
    check_plan(&traj, &input, &limits, true, &mut Stats::default());
    let blocked = input.with_t_hit_s(0.2);
    match plan_strike(&blocked, &limits) {
        Err(PlanError::TimeInfeasible {
            reason,
            earliest_t_hit_s,
        }) => {
            assert!(reason.starts_with("X:"), "{reason}");
            let expected = (2.0 + 2f64.sqrt()) / 10.0;
            assert!(
                (earliest_t_hit_s - expected).abs() < 1e-9,
                "{earliest_t_hit_s}"
            );
            let again = blocked.with_t_hit_s(earliest_t_hit_s);
            let traj = plan_strike(&again, &limits).expect("feasible at the earliest time");
            check_plan(&traj, &again, &limits, true, &mut Stats::default());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn travel_reasons_are_infeasible_at_any_time() {
    let limits = limits64();
    let home = [0.0, 0.3, 0.3, 0.0, 0.0];
    // Follow-through: 1.4 m at +3 m/s needs 0.225 m to stop; 0.1 m left.
    let i = StrikeInput::new(
        at_rest(home),
        [0.0, 1.4, 0.3, 0.0, 0.0],
        [0.0, 3.0, 0.0, 0.0, 0.0],
        0.5,
    );
    assert_eq!(
        plan_strike(&i, &limits).err(),
        Some(PlanError::Infeasible(MSG_FOLLOW[1]))
    );
    // Run-up: 3 m/s at Y = 0.1 m needs 0.225 m behind it.
    let i = StrikeInput::new(
        at_rest(home),
        [0.0, 0.1, 0.3, 0.0, 0.0],
        [0.0, 3.0, 0.0, 0.0, 0.0],
        0.5,
    );
    assert_eq!(
        plan_strike(&i, &limits).err(),
        Some(PlanError::Infeasible(MSG_RUN_UP[1]))
    );
    // The current state: at 0.7 m moving +3 m/s toward 0.8 m.
    let mut c = at_rest(home);
    c[0] = AxisState {
        pos: 0.7,
        vel: 3.0,
        acc: 0.0,
    };
    let i = StrikeInput::new(c, home, [0.0; AXES], 0.5);
    assert_eq!(
        plan_strike(&i, &limits).err(),
        Some(PlanError::Infeasible(MSG_CANNOT_STOP[0]))
    );
    // Outside the travel, beyond vel_max.
    let i = StrikeInput::new(at_rest(home), [0.0, 0.3, 0.5, 0.0, 0.0], [0.0; AXES], 0.5);
    assert_eq!(
        plan_strike(&i, &limits).err(),
        Some(PlanError::Infeasible(MSG_POSE[2]))
    );
    let i = StrikeInput::new(at_rest(home), home, [0.0, 0.0, 0.0, 13.0, 0.0], 0.5);
    assert_eq!(
        plan_strike(&i, &limits).err(),
        Some(PlanError::Infeasible(MSG_SPEED[3]))
    );
}

#[test]
fn invalid_inputs_are_typed_errors() {
    let limits = limits64();
    let home = [0.0, 0.3, 0.3, 0.0, 0.0];
    let ok = StrikeInput::new(at_rest(home), home, [0.0; AXES], 0.5);
    assert!(plan_strike(&ok, &limits).is_ok());
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY, 100.0] {
        let e = plan_strike(&ok.with_t_hit_s(t), &limits).err();
        assert!(matches!(e, Some(PlanError::InvalidInput(_))), "{t}: {e:?}");
    }
    let mut bad = ok;
    bad.current[1].vel = f64::NAN;
    assert!(matches!(
        plan_strike(&bad, &limits),
        Err(PlanError::InvalidInput(_))
    ));
    let mut bad = ok;
    bad.current[2].pos = 0.5;
    assert!(matches!(
        plan_strike(&bad, &limits),
        Err(PlanError::InvalidInput(_))
    ));
    let bad = ok.with_home([0.0, -0.1, 0.3, 0.0, 0.0]);
    assert!(matches!(
        plan_strike(&bad, &limits),
        Err(PlanError::InvalidInput(_))
    ));
    let bad = ok.with_follow_through_s(-0.1);
    assert!(matches!(
        plan_strike(&bad, &limits),
        Err(PlanError::InvalidInput(_))
    ));
    // Jerk limits are planned (strike_plan_jerk_tests.rs) with the `jerk` feature, refused
    // as out of range without it.
    let jerk = limits.with_jerk_max([Some(1000.0); AXES]);
    assert_eq!(
        matches!(plan_strike(&ok, &jerk), Err(PlanError::OutOfRange(_))),
        cfg!(not(feature = "jerk"))
    );
    let broken = limits.with_axis(Axis::X, AxisLimits::new(0.0, 1.0, 0.0, 1.0));
    assert!(matches!(
        plan_strike(&ok, &broken),
        Err(PlanError::NonPositive(_))
    ));
}

#[test]
fn trajectory_is_small_and_copy() {
    fn is_copy<C: Copy>() {}
    is_copy::<StrikeTrajectory<f32>>();
    is_copy::<StrikeTrajectory<f64>>();
    // 5 axes × 24 pieces × 6 scalars (+ lengths, times).
    assert!(core::mem::size_of::<StrikeTrajectory<f32>>() < 3000);
}

#[test]
fn stop_brakes_within_travel_and_returns_home() {
    let limits = GantryLimits::<f64>::default();
    let mut current = [AxisState::default(); AXES];
    // X moving toward +x at 2 m/s from 0.5 m: stops at 0.5 + 4 / 40 = 0.6 m.
    current[0] = AxisState {
        pos: 0.5,
        vel: 2.0,
        acc: 0.0,
    };
    current[1] = AxisState {
        pos: 0.8,
        vel: -1.0,
        acc: 0.0,
    };
    current[2] = AxisState {
        pos: 0.3,
        vel: 0.0,
        acc: 0.0,
    };
    let home = DEFAULT_HOME.map(|h| h);
    let t = plan_stop(&current, Some(home), &limits).expect("can stop");
    // X brakes for 0.1 s to 0.6 m (then heads home).
    let x_stop = t.at_time(0.1)[0];
    assert!((x_stop.pos - 0.6).abs() < 1e-9 && x_stop.vel.abs() < 1e-9);
    let end = t.at_time(t.duration_s() + 1.0);
    for (e, h) in end.iter().zip(home.iter()) {
        assert!((e.pos - h).abs() < 1e-9 && e.vel.abs() < 1e-12);
    }
    // Never past a limit on the way (1 ms sampling).
    let mut k = 0.0;
    while k <= t.duration_s() {
        for (s, lim) in t.at_time(k).iter().zip(limits.axes.iter()) {
            assert!(s.pos >= lim.min - 1e-9 && s.pos <= lim.max + 1e-9);
            assert!(s.vel.abs() <= lim.vel_max + 1e-9 && s.acc.abs() <= lim.acc_max + 1e-9);
        }
        k += 1e-3;
    }
    // Without home: at rest where it stopped.
    let t2 = plan_stop(&current, None, &limits).expect("can stop");
    let stopped = t2.at_time(t2.t_stopped_s());
    assert!((stopped[0].pos - 0.6).abs() < 1e-9);
    assert!(stopped.iter().all(|s| s.vel.abs() < 1e-9));
    assert!((t2.at_time(10.0)[0].pos - 0.6).abs() < 1e-9);
    // A state that cannot stop within the travel is refused.
    current[0] = AxisState {
        pos: 0.75,
        vel: 3.0,
        acc: 0.0,
    };
    assert!(matches!(
        plan_stop(&current, None, &limits),
        Err(PlanError::Infeasible(_))
    ));
    current[0].vel = f64::NAN;
    assert!(matches!(
        plan_stop(&current, None, &limits),
        Err(PlanError::InvalidInput(_))
    ));
}

#[test]
fn check_strike_agrees_with_plan_strike() {
    // The reach check must give exactly plan_strike's answer, with and without jerk limits.
    let limits = limits64();
    let jerk = limits.with_jerk_max([Some(2000.0), Some(2000.0), Some(1000.0), None, None]);
    let mut rng = Rng::new(0x5eed_c4ec_2026_0012);
    let (mut ok, mut refused) = (0, 0);
    for k in 0..4000 {
        let lim = if k % 8 == 0 { &jerk } else { &limits };
        let input = random_request(&mut rng, lim);
        let planned = plan_strike(&input, lim).map(|_| ());
        assert_eq!(check_strike(&input, lim), planned, "{input:?}");
        if planned.is_ok() {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    assert!(ok > 500 && refused > 500, "{ok} {refused}");
}
