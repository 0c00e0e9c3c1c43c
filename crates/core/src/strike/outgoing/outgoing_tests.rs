//! Tests of the outgoing-velocity solvers (`paper.rs`, `exact.rs`).
use super::exact::Flow;
use super::paper::paper_reduced;
use super::*;
use std::println;
use std::vec::Vec;

/// xorshift64* in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A return from the robot's half (table frame T, robot at −y) to the opponent's half.
fn random_request(rng: &mut Rng) -> ShotRequest<f64> {
    ShotRequest::new(
        Vec3::new(
            rng.range(-0.6, 0.6),
            rng.range(-1.7, -0.9),
            rng.range(0.15, 0.45),
        ),
        Vec2::new(rng.range(-0.6, 0.6), rng.range(0.35, 1.2)),
        rng.range(2.5, 7.0),
    )
}

fn req(h: (f64, f64, f64), l: (f64, f64), v: f64) -> ShotRequest<f64> {
    ShotRequest::new(Vec3::new(h.0, h.1, h.2), Vec2::new(l.0, l.1), v)
}

fn drag_free_closed_form(r: &ShotRequest<f64>, g: f64, radius: f64) -> (Vec3<f64>, f64) {
    let d = r.land_point(radius) - r.hit_point_m;
    let t = d.xy().norm() / r.land_speed_xy_mps;
    (Vec3::new(d.x / t, d.y / t, (d.z + 0.5 * g * t * t) / t), t)
}

#[test]
fn drag_free_closed_form_is_reproduced_by_both_methods() {
    let phys = ShotPhysics::paper(0.0, 9.81, 0.02);
    let mut rng = Rng(7);
    for _ in 0..50 {
        let r = random_request(&mut rng);
        let (v, t) = drag_free_closed_form(&r, 9.81, 0.02);
        let paper = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
        assert_eq!(paper.status, SolveStatus::Converged);
        assert!(
            (paper.velocity - v).norm() < 1e-12,
            "{:?} vs {v:?}",
            paper.velocity
        );
        assert!((paper.flight_time_s - t).abs() < 1e-12);
        let opts = ExactOptions::default()
            .with_net(None)
            .with_tolerances(1e-9, 1e-10);
        let exact = outgoing_velocity_exact(&r, &phys, opts).unwrap();
        // RK4 integrates the drag-free parabola exactly: only rounding remains.
        assert!(
            (exact.velocity - v).norm() < 1e-9,
            "{:?} vs {v:?}",
            exact.velocity
        );
        assert!((exact.landing.flight_time_s - t).abs() < 1e-9);
    }
    // One hand case: from (0, −1, 0.3) to (0, 1, r) at 3 m/s: t = 2/3 s,
    // b = (0, 3, (−0.28 + 9.81·(2/3)²/2)/(2/3)) = (0, 3, 2.85).
    let r = req((0.0, -1.0, 0.3), (0.0, 1.0), 3.0);
    let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
    assert!((p.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-12);
    assert!((p.flight_time_s - 2.0 / 3.0).abs() < 1e-14);
    let r32 = ShotRequest::new(Vec3::new(0.0f32, -1.0, 0.3), Vec2::new(0.0, 1.0), 3.0);
    let phys32 = ShotPhysics::<f32>::paper(0.0, 9.81, 0.02);
    let p32 = outgoing_velocity_paper(&r32, &phys32, PaperOptions::default()).unwrap();
    assert!((p32.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-5);
    let e32 = outgoing_velocity_exact(&r32, &phys32, ExactOptions::default()).unwrap();
    assert!((e32.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-4);
}

#[test]
fn paper_method_hand_worked_cases() {
    // References from an independent script (the reduced scalar equation by bisection,
    // all seven equations checked to 1e-14).
    let phys = ShotPhysics::paper(0.13398, 9.81, 0.02);
    let cases = [
        (
            req((0.1, -1.2, 0.3), (-0.3, 0.9), 4.0),
            0.465771266831061,
            [-0.969132829823766, 5.08794735657477, 1.3126759257643],
        ),
        (
            req((-0.4, -1.5, 0.25), (0.5, 1.1), 6.0),
            0.392709403494096,
            [2.62087850285057, 7.57142678601276, 0.979843775647459],
        ),
    ];
    for (r, t_ref, b_ref) in cases {
        let b_ref = Vec3::new(b_ref[0], b_ref[1], b_ref[2]);
        let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
        assert_eq!(p.status, SolveStatus::Converged);
        assert!(p.iterations > 1, "LM did real work");
        assert!((p.velocity - b_ref).norm() < 1e-12, "{:?}", p.velocity);
        assert!((p.flight_time_s - t_ref).abs() < 1e-12);
        // Eq 15 and 16 hold at the answer.
        let v_l = p.landing_velocity;
        let s = (r.land_speed_xy_mps.powi(2) + v_l.z * v_l.z).sqrt();
        let a = -v_l * (0.13398 * s) - Vec3::z() * 9.81;
        assert!((p.acceleration_m_s2 - a).norm() < 1e-12);
        assert!((v_l.xy().norm() - r.land_speed_xy_mps).abs() < 1e-12);
        // The reduced form agrees.
        let d = r.land_point(0.02) - r.hit_point_m;
        let (t, b) = paper_reduced(&d, r.land_speed_xy_mps, 0.13398, 9.81).unwrap();
        assert!((b - b_ref).norm() < 1e-12 && (t - t_ref).abs() < 1e-13);
        // f32.
        let r32 = ShotRequest::new(
            r.hit_point_m.cast::<f32>(),
            r.land_xy_m.cast::<f32>(),
            r.land_speed_xy_mps as f32,
        );
        let p32 = outgoing_velocity_paper(
            &r32,
            &ShotPhysics::<f32>::default(),
            PaperOptions::default(),
        )
        .unwrap();
        assert!(
            (p32.velocity.cast::<f64>() - b_ref).norm() < 1e-4,
            "{:?}",
            p32.velocity
        );
    }
}

#[test]
fn paper_method_converges_on_random_targets() {
    let phys = ShotPhysics::<f64>::default();
    let mut rng = Rng(11);
    let mut max_iter = 0;
    for _ in 0..500 {
        let r = random_request(&mut rng);
        let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
        let d = r.land_point(0.02) - r.hit_point_m;
        let (t, b) = paper_reduced(&d, r.land_speed_xy_mps, 0.13398, 9.81).unwrap();
        assert!((p.velocity - b).norm() < 1e-10 && (p.flight_time_s - t).abs() < 1e-11);
        max_iter = max_iter.max(p.iterations);
    }
    assert!(max_iter < 20, "{max_iter}");
    // An iteration cap of one is reported, or accepted with its status.
    let r = req((0.1, -1.2, 0.3), (-0.3, 0.9), 4.0);
    let one = PaperOptions::default().with_max_iterations(1);
    assert!(matches!(
        outgoing_velocity_paper(&r, &phys, one),
        Err(StrikeError::NotConverged(_))
    ));
    let p = outgoing_velocity_paper(&r, &phys, one.with_accept_unconverged(true)).unwrap();
    assert_eq!((p.status, p.iterations), (SolveStatus::OutOfIterations, 1));
}

#[test]
fn default_step_is_accurate() {
    // Full model with spin, the default 10 ms step against 0.05 ms.
    let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
    let p0 = Vec3::new(0.2, -1.4, 0.3);
    for (v0, w) in [
        (Vec3::new(-0.5, 6.5, 1.5), Vec3::new(-150.0, 20.0, 30.0)),
        (Vec3::new(0.3, 3.0, 3.5), Vec3::zeros()),
        (Vec3::new(0.0, 11.0, 1.0), Vec3::new(-300.0, 0.0, 100.0)),
        (Vec3::new(0.5, 4.0, 4.5), Vec3::new(200.0, 0.0, 0.0)),
    ] {
        let coarse = FlightOptions::default().with_spin(w);
        let fine = coarse.with_dt(5e-5).with_max_steps(100_000);
        let a = fly_to_landing(&p0, &v0, &phys, &fine).unwrap();
        let b = fly_to_landing(&p0, &v0, &phys, &coarse).unwrap();
        assert!(
            (a.point - b.point).norm() < 1e-7,
            "{:?} {:?}",
            a.point,
            b.point
        );
        assert!((a.velocity - b.velocity).norm() < 2e-7);
        assert!((a.flight_time_s - b.flight_time_s).abs() < 1e-8);
        match (a.net_clearance_m, b.net_clearance_m) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-7),
            other => panic!("net crossing differs: {other:?}"),
        }
        assert!((b.point.z - 0.02).abs() < 1e-15 && b.velocity.z < 0.0);
    }
}

#[test]
fn exact_solver_lands_on_random_targets() {
    let phys = ShotPhysics::<f64>::default();
    let fine = FlightOptions::default()
        .with_dt(2.5e-4)
        .with_max_steps(40_000);
    let mut rng = Rng(0x1234_5678);
    let (mut ok, mut net, mut worst_iter) = (0, 0, 0);
    for case in 0..400 {
        let r = random_request(&mut rng);
        match outgoing_velocity_exact(&r, &phys, ExactOptions::default()) {
            Ok(shot) => {
                // Re-fly with a step 8 times finer: the answer lands within 1 mm and 1 %.
                let l = fly_to_landing(&r.hit_point_m, &shot.velocity, &phys, &fine).unwrap();
                let miss = (l.point.xy() - r.land_xy_m).norm();
                let speed_err = (l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs();
                assert!(
                    miss < 1e-3 && speed_err < 1e-2,
                    "case {case}: miss {miss} speed {speed_err}"
                );
                assert!(
                    miss < 2e-4 && speed_err < 2e-4,
                    "case {case}: tolerance {miss} {speed_err}"
                );
                assert!(l.net_clearance_m.unwrap() >= 0.0);
                assert!((l.flight_time_s - shot.landing.flight_time_s).abs() < 1e-6);
                worst_iter = worst_iter.max(shot.iterations);
                ok += 1;
            }
            Err(StrikeError::Infeasible("net in the way")) => {
                // The same return without a net lands, but below the net's top.
                let free =
                    outgoing_velocity_exact(&r, &phys, ExactOptions::default().with_net(None))
                        .unwrap();
                assert!(free.landing.net_clearance_m.is_none());
                let with = fly_to_landing(
                    &r.hit_point_m,
                    &free.velocity,
                    &phys,
                    &FlightOptions::default(),
                )
                .unwrap();
                assert!(with.net_clearance_m.unwrap() < 0.0);
                net += 1;
            }
            Err(e) => panic!("case {case}: {e} for {r:?}"),
        }
    }
    println!("exact solver: {ok} landed, {net} blocked by the net, worst {worst_iter} iterations");
    assert!(ok >= 300, "{ok}");
    assert!(worst_iter <= 8, "{worst_iter}");
}

#[test]
fn exact_solver_with_spin_and_stokes() {
    // The full model of docs/physics.md, topspin and sidespin: still within 1 mm and 1 %.
    let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
    let mut rng = Rng(99);
    let mut ok = 0;
    for _ in 0..100 {
        let r = random_request(&mut rng);
        let spin = Vec3::new(
            rng.range(-150.0, 150.0),
            rng.range(-50.0, 50.0),
            rng.range(-80.0, 80.0),
        );
        let opts = ExactOptions::default().with_spin(spin);
        if let Ok(shot) = outgoing_velocity_exact(&r, &phys, opts) {
            let l = fly_to_landing(&r.hit_point_m, &shot.velocity, &phys, &opts.flight).unwrap();
            assert!((l.point.xy() - r.land_xy_m).norm() < 1e-3);
            assert!((l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs() < 1e-2);
            ok += 1;
        }
    }
    assert!(ok >= 70, "{ok}");
}

#[test]
fn exact_solver_f32() {
    let phys = ShotPhysics::<f32>::default();
    let mut rng = Rng(5);
    let mut ok = 0;
    for _ in 0..50 {
        let r = random_request(&mut rng);
        let r32 = ShotRequest::new(
            r.hit_point_m.cast::<f32>(),
            r.land_xy_m.cast::<f32>(),
            r.land_speed_xy_mps as f32,
        );
        if let Ok(shot) = outgoing_velocity_exact(&r32, &phys, ExactOptions::default()) {
            // Check in f64.
            let l = fly_to_landing(
                &r.hit_point_m,
                &shot.velocity.cast::<f64>(),
                &ShotPhysics::default(),
                &FlightOptions::default(),
            )
            .unwrap();
            assert!((l.point.xy() - r.land_xy_m).norm() < 1e-3);
            assert!((l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs() < 1e-2);
            ok += 1;
        }
    }
    assert!(ok >= 35, "{ok}");
}

#[test]
fn infeasible_and_invalid_requests_are_typed() {
    let phys = ShotPhysics::<f64>::default();
    let o = ExactOptions::default();
    // A flat, fast drive from low down: into the net.
    let low = req((0.0, -1.2, 0.1), (0.0, 0.4), 9.0);
    assert_eq!(
        outgoing_velocity_exact(&low, &phys, o),
        Err(StrikeError::Infeasible("net in the way"))
    );
    // A landing speed the paddle cannot give.
    let fast = req((0.0, -1.2, 0.3), (0.0, 1.2), 19.0);
    assert_eq!(
        outgoing_velocity_exact(&fast, &phys, o),
        Err(StrikeError::Infeasible(
            "required outgoing speed exceeds max_speed_mps"
        ))
    );
    // A lob so slow that it needs a huge vertical speed.
    let slow = req((0.0, -1.2, 0.3), (0.0, 1.2), 0.3);
    assert_eq!(
        outgoing_velocity_exact(&slow, &phys, o),
        Err(StrikeError::Infeasible(
            "required outgoing speed exceeds max_speed_mps"
        ))
    );
    // Same side of the net.
    let same = req((0.0, -1.2, 0.3), (0.0, -0.5), 3.0);
    assert!(matches!(
        outgoing_velocity_exact(&same, &phys, o),
        Err(StrikeError::InvalidInput(_))
    ));
    // Robot frame M: the net at y = 1.37 — the same shot shifted is fine there.
    let m = req((0.0, 0.2, 0.3), (0.0, 2.2), 4.0);
    assert!(outgoing_velocity_exact(&m, &phys, o.with_net(Some(NetSpec::robot_frame()))).is_ok());
    assert!(outgoing_velocity_exact(&m, &phys, o).is_err());
    // Bad inputs, both methods.
    let bad = [
        req((f64::NAN, -1.2, 0.3), (0.0, 1.0), 3.0),
        req((0.0, -1.2, 0.3), (0.0, f64::INFINITY), 3.0),
        req((0.0, -1.2, 0.3), (0.0, 1.0), 0.0),
        req((0.0, -1.2, 0.3), (0.0, 1.0), -2.0),
        req((0.0, -1.2, 0.01), (0.0, 1.0), 3.0),
        req((0.3, -1.2, 0.3), (0.3, -1.2), 3.0),
    ];
    for r in bad {
        assert!(matches!(
            outgoing_velocity_paper(&r, &phys, PaperOptions::default()),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            outgoing_velocity_exact(&r, &phys, o),
            Err(StrikeError::InvalidInput(_))
        ));
    }
    let ok = req((0.0, -1.2, 0.3), (0.0, 1.0), 3.0);
    for p in [
        ShotPhysics::paper(-0.1, 9.81, 0.02),
        ShotPhysics::paper(0.1, 0.0, 0.02),
        ShotPhysics::paper(0.1, 9.81, f64::NAN),
    ] {
        assert!(matches!(
            outgoing_velocity_paper(&ok, &p, PaperOptions::default()),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            outgoing_velocity_exact(&ok, &p, o),
            Err(StrikeError::InvalidInput(_))
        ));
    }
    for bad_o in [
        o.with_flight(FlightOptions::default().with_dt(0.0)),
        o.with_flight(FlightOptions::default().with_max_steps(0)),
        o.with_max_speed(-1.0),
        o.with_tolerances(0.0, 1e-3),
    ] {
        assert!(matches!(
            outgoing_velocity_exact(&ok, &phys, bad_o),
            Err(StrikeError::InvalidInput(_))
        ));
    }
    // A step cap too short for the flight.
    let short = o.with_flight(FlightOptions::default().with_max_steps(10));
    assert_eq!(
        outgoing_velocity_exact(&ok, &phys, short),
        Err(StrikeError::Infeasible(
            "the ball does not land within max_steps * dt_s"
        ))
    );
    // An iteration cap of zero with a start that misses.
    let capped = o.with_max_iterations(0);
    assert!(matches!(
        outgoing_velocity_exact(&ok, &phys, capped),
        Err(StrikeError::NotConverged(_))
    ));
    let s = outgoing_velocity_exact(&ok, &phys, capped.with_accept_unconverged(true)).unwrap();
    assert_eq!(s.status, SolveStatus::OutOfIterations);
}

/// The real flight from `p0` at `v0` for `t_s` seconds (through z = r if it gets there).
fn position_after(p0: &Vec3<f64>, v0: &Vec3<f64>, phys: &ShotPhysics<f64>, t_s: f64) -> Vec3<f64> {
    let dt = 1e-3;
    let mut s = Flow::start(*p0, *v0, Vec3::zeros());
    let n = (t_s / dt).floor() as usize;
    for _ in 0..n {
        s = s.rk4::<false>(dt, phys);
    }
    s.rk4::<false>(t_s - n as f64 * dt, phys).p
}

/// How far the paper's answer lands from the target when flown through the real flight.
/// `cargo test -p pingpong-core paper_method_miss -- --nocapture` prints the numbers.
#[test]
fn paper_method_miss_distance_through_the_real_flight() {
    let phys = ShotPhysics::<f64>::default();
    let flight = FlightOptions::default().with_net(None);
    let mut rng = Rng(0xdead_beef);
    let (mut miss, mut along, mut speed_err, mut early, mut at_tf) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut bins: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..1000 {
        let r = random_request(&mut rng);
        let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
        let l = fly_to_landing(&r.hit_point_m, &p.velocity, &phys, &flight).unwrap();
        let err = l.point.xy() - r.land_xy_m;
        let dir = (r.land_xy_m - r.hit_point_m.xy()).normalize();
        miss.push(err.norm());
        along.push(err.dot(&dir));
        speed_err.push(l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0);
        early.push(p.flight_time_s - l.flight_time_s);
        // Where the real ball is, horizontally, at the model's own flight time.
        let q = position_after(&r.hit_point_m, &p.velocity, &phys, p.flight_time_s);
        at_tf.push((q.xy() - r.land_xy_m).norm());
        let bin = if r.land_speed_xy_mps < 4.0 {
            0
        } else if r.land_speed_xy_mps < 5.5 {
            1
        } else {
            2
        };
        bins[bin].push(err.norm());
    }
    let sorted = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v
    };
    let pct = |v: &Vec<f64>, q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    let (miss, along, speed_err, early, at_tf) = (
        sorted(miss),
        sorted(along),
        sorted(speed_err),
        sorted(early),
        sorted(at_tf),
    );
    let bins = bins.map(sorted);
    println!(
        "paper method flown through the real flight, 1000 random returns (hit x ±0.6, y -1.7..-0.9, \
         z 0.15..0.45 m; land x ±0.6, y 0.35..1.2 m; V_xyd 2.5..7 m/s):\n  \
         miss median {:.1} mm, p95 {:.1} mm, max {:.1} mm, min {:.1} mm; along-track median {:.1} mm \
         (negative: short); landing speed error median {:+.2} %\n  \
         lands early by median {:.1} ms (max {:.1} ms); horizontal error at the model's t_f: \
         median {:.1} mm, max {:.1} mm\n  \
         miss median by V_xyd: 2.5-4 m/s {:.1} mm, 4-5.5 m/s {:.1} mm, 5.5-7 m/s {:.1} mm",
        1e3 * pct(&miss, 0.5),
        1e3 * pct(&miss, 0.95),
        1e3 * pct(&miss, 1.0),
        1e3 * pct(&miss, 0.0),
        1e3 * pct(&along, 0.5),
        100.0 * pct(&speed_err, 0.5),
        1e3 * pct(&early, 0.5),
        1e3 * pct(&early, 1.0),
        1e3 * pct(&at_tf, 0.5),
        1e3 * pct(&at_tf, 1.0),
        1e3 * pct(&bins[0], 0.5),
        1e3 * pct(&bins[1], 0.5),
        1e3 * pct(&bins[2], 0.5),
    );
    // The paper's model under-estimates drag: every ball falls short, by centimetres to
    // decimetres, and lands early (the model's vertical drag pushes up all flight long).
    assert!(pct(&along, 1.0) < 0.0);
    assert!(pct(&early, 0.0) > 0.0);
    assert!(pct(&miss, 0.0) > 0.01 && pct(&miss, 0.5) > 0.05 && pct(&miss, 1.0) < 1.0);
    // Slower returns fly longer and miss more.
    assert!(pct(&bins[0], 0.5) > pct(&bins[2], 0.5));
}

#[test]
fn a_warm_start_saves_iterations() {
    // Started from its own answer the solver only checks it; a neighbour's answer (hit
    // point 3 cm away) takes at most as many iterations as the paper's start; a NaN start
    // is refused.
    let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
    let req = ShotRequest::new(Vec3::new(0.1, -1.1, 0.25), Vec2::new(0.0, 0.9), 5.0);
    let cold = outgoing_velocity_exact(&req, &phys, ExactOptions::default()).expect("cold");
    let same = ExactOptions::default().with_initial_velocity(Some(cold.velocity));
    let again = outgoing_velocity_exact(&req, &phys, same).expect("warm");
    assert_eq!(again.iterations, 0);
    assert_eq!(again.velocity, cold.velocity);
    let near = ShotRequest::new(Vec3::new(0.1, -1.13, 0.26), Vec2::new(0.0, 0.9), 5.0);
    let c2 = outgoing_velocity_exact(&near, &phys, ExactOptions::default()).expect("cold");
    let w2 = outgoing_velocity_exact(&near, &phys, same).expect("warm");
    assert!(w2.iterations <= c2.iterations);
    assert!((w2.velocity - c2.velocity).norm() < 1e-3);
    let nan = ExactOptions::default().with_initial_velocity(Some(Vec3::new(f64::NAN, 0.0, 0.0)));
    assert!(matches!(
        outgoing_velocity_exact(&req, &phys, nan),
        Err(StrikeError::InvalidInput(_))
    ));
}

#[test]
fn without_the_landing_jacobian_the_answer_is_the_same_bit_for_bit() {
    // Trial steps flown without the sensitivities (ExactOptions::landing_jacobian false)
    // land where the same steps with them land: every answer, iteration count and error is
    // the same, with spin and from warm starts too; only the Jacobian is left out.
    let phys = ShotPhysics::<f64>::default();
    let mut rng = Rng(0x5eed_0016);
    let mut solved = 0;
    for case in 0..300 {
        let r = random_request(&mut rng);
        let spin = Vec3::new(rng.range(-80.0, 80.0), rng.range(-20.0, 20.0), 0.0);
        let start = (case % 2 == 1).then(|| Vec3::new(rng.range(-1.0, 1.0), 5.0, 2.5));
        let opts = ExactOptions::default()
            .with_spin(spin)
            .with_initial_velocity(start);
        let with = outgoing_velocity_exact(&r, &phys, opts);
        let without = outgoing_velocity_exact(&r, &phys, opts.with_landing_jacobian(false));
        match (with, without) {
            (Ok(a), Ok(b)) => {
                assert!(a.landing_jacobian.is_some() && b.landing_jacobian.is_none());
                assert_eq!(
                    (a.velocity, a.landing, a.iterations, a.status),
                    (b.velocity, b.landing, b.iterations, b.status),
                    "case {case}"
                );
                solved += 1;
            }
            (a, b) => assert_eq!(a.map(|_| ()), b.map(|_| ()), "case {case}"),
        }
    }
    assert!(solved >= 200, "{solved}");
}
