//! Tests of the estimator (`estimator.rs`).

use super::*;
use crate::ball::{Event, Rollout, RolloutOptions, Table};
use crate::math::to_f64;
use crate::testing::Rng;
use std::vec::Vec;

const T0_US: u64 = 5_000_000;

/// The true path on a 1 ms grid by the model (`truth` may differ from the
/// estimator's), with the table bounce: (t_s, state) per ms.
fn truth_path(
    s0: BallState<f64>,
    model: &BallModel<f64>,
    dur_s: f64,
) -> Vec<(f64, BallState<f64>)> {
    let n = (dur_s / 1e-3).round() as u32;
    let opts = RolloutOptions::default().with_dt_s(1e-3).with_max_steps(n);
    Rollout::new(s0, 0.0, model, opts)
        .expect("valid")
        .take_while(|s| !matches!(s.event, Some(Event::StepLimit)))
        .map(|s| (s.t_s, s.state))
        .collect()
}

/// 100 Hz frames of a path with σ = 2 mm noise; `keep(k)` drops frame k when false.
fn frames_of<T: Real>(
    path: &[(f64, BallState<f64>)],
    rng: &mut Rng,
    keep: impl Fn(usize) -> bool,
) -> Vec<Observation<T>> {
    path.iter()
        .step_by(10)
        .enumerate()
        .filter(|(k, _)| keep(*k))
        .map(|(_, (t, s))| {
            let p = s.pos;
            let pos = Vec3::new(
                lit(p.x + 0.002 * rng.normal()),
                lit(p.y + 0.002 * rng.normal()),
                lit(p.z + 0.002 * rng.normal()),
            );
            Observation {
                t_us: T0_US + (t * 1e6).round() as u64,
                pos,
                cov: None,
            }
        })
        .collect()
}

fn incoming() -> BallState<f64> {
    // Toward the robot (−y), past the net, with topspin; bounces at y ≈ −0.8.
    BallState::new(
        Vec3::new(0.2, 0.6, 0.35),
        Vec3::new(-0.6, -4.5, 0.3),
        Vec3::new(50.0, -10.0, 5.0),
    )
}

fn state_at(path: &[(f64, BallState<f64>)], t_us: u64) -> BallState<f64> {
    let k = ((t_us - T0_US) as f64 / 1e3).round() as usize;
    path[k].1
}

fn close<T: Real>(e: &Estimate<T>, truth: &BallState<f64>, pos_m: f64, vel_m_s: f64) {
    let p = Vec3::new(
        to_f64(e.state.pos.x),
        to_f64(e.state.pos.y),
        to_f64(e.state.pos.z),
    );
    let v = Vec3::new(
        to_f64(e.state.vel.x),
        to_f64(e.state.vel.y),
        to_f64(e.state.vel.z),
    );
    assert!(
        (p - truth.pos).norm() < pos_m,
        "pos error {} m",
        (p - truth.pos).norm()
    );
    assert!(
        (v - truth.vel).norm() < vel_m_s,
        "vel error {} m/s",
        (v - truth.vel).norm()
    );
}

fn estimator<T: Real>() -> Estimator<T> {
    Estimator::new(EstimatorParams::default(), BallModel::default()).expect("valid")
}

fn tracks_and_sees_the_bounce<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.45);
    let mut rng = Rng::new(7);
    let frames = frames_of::<T>(&path, &mut rng, |_| true);
    let mut est = estimator::<T>();
    let mut outcomes = Vec::new();
    for o in &frames {
        outcomes.push(est.update(*o).expect("update"));
    }
    assert_eq!(outcomes[0], UpdateOutcome::Buffering);
    assert!(outcomes.contains(&UpdateOutcome::Initialized));
    let accepted = outcomes
        .iter()
        .filter(|o| matches!(o, UpdateOutcome::Accepted { .. }))
        .count();
    assert!(
        accepted + 5 >= frames.len() - 1,
        "accepted {accepted} of {}",
        frames.len()
    );
    let e = est.estimate().expect("estimate");
    close(&e, &state_at(&path, e.t_us), 0.005, 0.05);
    // The bounce: exactly one, on the robot's half, at the model's touch time.
    let touch = path
        .windows(2)
        .find(|w| w[0].1.vel.z < 0.0 && w[1].1.vel.z > 0.0)
        .map(|w| w[0].0)
        .expect("the path bounces");
    assert_eq!(est.bounces_seen(), 1);
    assert!(est.own_half_bounce_seen());
    let b = est.last_bounce().expect("bounce");
    let dt_ms = (b.t_us as f64 - T0_US as f64) / 1e3 - touch * 1e3;
    assert!(dt_ms.abs() < 2.0, "bounce time off by {dt_ms} ms");
    let q = est.quality();
    assert!(q.initialized && q.usable(), "{q:?}");
    assert!(to_f64(q.pos_sigma_m) < 0.002, "{q:?}");
    assert!(to_f64(q.nis_mean) < 9.0);
}

#[test]
fn tracks_and_sees_the_bounce_f64() {
    tracks_and_sees_the_bounce::<f64>();
}

#[test]
fn tracks_and_sees_the_bounce_f32() {
    tracks_and_sees_the_bounce::<f32>();
}

fn gates_an_outlier<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.2);
    let mut rng = Rng::new(11);
    let mut frames = frames_of::<T>(&path, &mut rng, |_| true);
    frames[12].pos.y += lit(0.3);
    let mut est = estimator::<T>();
    for (k, o) in frames.iter().enumerate() {
        let before = est.estimate();
        let out = est.update(*o).expect("update");
        if k == 12 {
            assert!(
                matches!(out, UpdateOutcome::Rejected { nis } if to_f64(nis) > 100.0),
                "{out:?}"
            );
            // Rejected: the state is only propagated, not pulled toward the outlier.
            let e = est.estimate().expect("estimate");
            close(&e, &state_at(&path, e.t_us), 0.004, 0.1);
            assert!(before.is_some());
            assert_eq!(est.quality().consecutive_rejections, 1);
            assert!(
                est.quality().usable(),
                "a lone outlier leaves the estimate usable"
            );
        } else if k > 12 {
            assert!(
                matches!(out, UpdateOutcome::Accepted { .. }),
                "frame {k}: {out:?}"
            );
        }
    }
    assert_eq!(est.quality().frames_rejected, 1);
    assert!(est.quality().usable());
}

#[test]
fn gates_an_outlier_f64() {
    gates_an_outlier::<f64>();
}

#[test]
fn gates_an_outlier_f32() {
    gates_an_outlier::<f32>();
}

/// A frame 5–8σ off (a heavy-tailed camera's) is used through the soft gate with its
/// covariance inflated onto the gate, and rejected by the hard gate; a gross outlier is
/// rejected by both.
fn soft_gate<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.2);
    for soft in [true, false] {
        let mut rng = Rng::new(11);
        let mut frames = frames_of::<T>(&path, &mut rng, |_| true);
        frames[12].pos.z += lit(0.012);
        frames[16].pos.y += lit(0.3);
        let params = EstimatorParams {
            soft_gate: soft,
            ..EstimatorParams::default()
        };
        let mut est = Estimator::<T>::new(params, BallModel::default()).expect("valid");
        for (k, o) in frames.iter().enumerate() {
            let out = est.update(*o).expect("update");
            match k {
                12 => {
                    let nis = match out {
                        UpdateOutcome::Accepted { nis } | UpdateOutcome::Rejected { nis } => {
                            to_f64(nis)
                        }
                        other => panic!("{other:?}"),
                    };
                    let gate = to_f64(est.params().gate_chi2);
                    assert!(nis > gate && nis < 4.0 * gate, "NIS {nis}");
                    assert_eq!(
                        matches!(out, UpdateOutcome::Accepted { .. }),
                        soft,
                        "{out:?}"
                    );
                    // Pulled by at most the inflated gain: still near the truth.
                    let e = est.estimate().expect("estimate");
                    close(&e, &state_at(&path, e.t_us), 0.006, 0.3);
                }
                16 => assert!(matches!(out, UpdateOutcome::Rejected { .. }), "{out:?}"),
                _ => {}
            }
        }
        assert!(est.quality().usable());
    }
}

#[test]
fn soft_gate_f64() {
    soft_gate::<f64>();
}

#[test]
fn soft_gate_f32() {
    soft_gate::<f32>();
}

fn outlier_in_the_first_frames<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.2);
    let mut rng = Rng::new(5);
    let mut frames = frames_of::<T>(&path, &mut rng, |_| true);
    frames[2].pos.z -= lit(0.3);
    let mut est = estimator::<T>();
    let outs: Vec<_> = frames
        .iter()
        .map(|o| est.update(*o).expect("update"))
        .collect();
    // Five frames, one bad: the leave-one-out fit starts the track at the fifth.
    assert_eq!(outs[4], UpdateOutcome::Initialized);
    let e = est.estimate().expect("estimate");
    close(&e, &state_at(&path, e.t_us), 0.003, 0.06);
}

#[test]
fn outlier_in_the_first_frames_f64() {
    outlier_in_the_first_frames::<f64>();
}

#[test]
fn outlier_in_the_first_frames_f32() {
    outlier_in_the_first_frames::<f32>();
}

fn reinit_after_a_rehit<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.15);
    let (t_hit, s_hit) = *path.last().expect("path");
    // The robot hits it back: a new flight toward +y.
    let back = BallState::new(
        s_hit.pos,
        Vec3::new(0.3, 5.0, 1.5),
        Vec3::new(-40.0, 0.0, 0.0),
    );
    let path2 = truth_path(back, &model, 0.2);
    let mut rng = Rng::new(3);
    let mut frames = frames_of::<T>(&path, &mut rng, |k| k < 15);
    let t_hit_us = T0_US + (t_hit * 1e6).round() as u64;
    for mut o in frames_of::<T>(&path2, &mut rng, |k| k > 0) {
        o.t_us += t_hit_us - T0_US;
        frames.push(o);
    }
    let mut est = estimator::<T>();
    let mut reinit = None;
    let mut rejected = 0;
    for o in &frames {
        match est.update(*o).expect("update") {
            UpdateOutcome::Rejected { .. } => rejected += 1,
            UpdateOutcome::Reinitialized { kind } => reinit = Some((o.t_us, kind)),
            _ => {}
        }
    }
    let (t_re, kind) = reinit.expect("re-initialised");
    assert_eq!(kind, ReinitKind::NewFlight);
    assert_eq!(rejected, 3, "reinit_after − 1 rejections, then the re-init");
    assert!(t_re > t_hit_us && t_re < t_hit_us + 60_000);
    assert_eq!(est.bounces_seen(), 0);
    let e = est.estimate().expect("estimate");
    let truth = {
        let k = ((e.t_us - t_hit_us) as f64 / 1e3).round() as usize;
        path2[k].1
    };
    close(&e, &truth, 0.004, 0.1);
    assert!(est.quality().usable());
}

#[test]
fn reinit_after_a_rehit_f64() {
    reinit_after_a_rehit::<f64>();
}

#[test]
fn reinit_after_a_rehit_f32() {
    reinit_after_a_rehit::<f32>();
}

fn dropped_frames_and_jitter<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.4);
    let mut rng = Rng::new(13);
    // Drop 1 frame in 3 and a run of 4 (a 50 ms hole across the bounce); ±0.5 ms jitter.
    let mut frames = frames_of::<T>(&path, &mut rng, |k| k % 3 != 1 && !(18..22).contains(&k));
    for o in frames.iter_mut() {
        let j = ((rng.unit() - 0.5) * 1000.0).round() as i64;
        o.t_us = o.t_us.saturating_add_signed(j);
    }
    let mut est = estimator::<T>();
    for o in &frames {
        let out = est.update(*o).expect("update");
        assert!(
            !matches!(out, UpdateOutcome::Reinitialized { .. }),
            "{out:?}"
        );
    }
    let e = est.estimate().expect("estimate");
    close(&e, &state_at(&path, e.t_us), 0.004, 0.08);
    assert_eq!(est.bounces_seen(), 1);
    assert!(est.quality().frames_rejected <= 1);
}

#[test]
fn dropped_frames_and_jitter_f64() {
    dropped_frames_and_jitter::<f64>();
}

#[test]
fn dropped_frames_and_jitter_f32() {
    dropped_frames_and_jitter::<f32>();
}

fn refuses_bad_frames<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.2);
    let mut rng = Rng::new(17);
    let frames = frames_of::<T>(&path, &mut rng, |_| true);
    let mut est = estimator::<T>();
    for o in &frames[..8] {
        est.update(*o).expect("update");
    }
    let before = est.estimate();
    let q = est.quality();
    let mut nan = frames[8];
    nan.pos.x = lit(f64::NAN);
    assert!(matches!(est.update(nan), Err(EstimateError::NonFinite(_))));
    let mut inf = frames[8];
    inf.pos.z = lit(f64::INFINITY);
    assert!(matches!(est.update(inf), Err(EstimateError::NonFinite(_))));
    assert_eq!(est.update(frames[3]), Err(EstimateError::OutOfOrder));
    assert_eq!(est.update(frames[7]), Err(EstimateError::OutOfOrder));
    assert_eq!(est.estimate(), before, "refused frames change nothing");
    assert_eq!(est.quality(), q);
    assert_eq!(est.window().len(), 8);
    assert!(matches!(
        est.update(frames[8]),
        Ok(UpdateOutcome::Accepted { .. })
    ));
    // Queries.
    let e = est.estimate().expect("estimate");
    assert_eq!(est.predict(e.t_us - 1), Err(EstimateError::OutOfOrder));
    assert!(matches!(
        est.predict(e.t_us + 2_000_000),
        Err(EstimateError::InvalidInput(_))
    ));
    let ahead = est.predict(e.t_us + 50_000).expect("predict");
    assert!(ahead.pos_sigma_m > e.pos_sigma_m);
    // Consistent with its own σ (largest axis, ×√3 for 3-D, 4σ).
    let tol = 4.0 * 3f64.sqrt() * to_f64(ahead.pos_sigma_m);
    close(&ahead, &state_at(&path, e.t_us + 50_000), tol, 0.3);
    let fresh = estimator::<T>();
    assert_eq!(fresh.predict(0), Err(EstimateError::NotInitialized));
    assert!(fresh.estimate().is_none() && !fresh.quality().initialized);
}

#[test]
fn refuses_bad_frames_f64() {
    refuses_bad_frames::<f64>();
}

#[test]
fn refuses_bad_frames_f32() {
    refuses_bad_frames::<f32>();
}

fn long_gap_drops_the_track<T: Real>() {
    let model = BallModel::<f64>::default();
    let path = truth_path(incoming(), &model, 0.1);
    let mut rng = Rng::new(19);
    let frames = frames_of::<T>(&path, &mut rng, |_| true);
    let mut est = estimator::<T>();
    for o in &frames {
        est.update(*o).expect("update");
    }
    assert!(est.estimate().is_some());
    let mut late = frames[frames.len() - 1];
    late.t_us += 500_000;
    assert_eq!(est.update(late), Ok(UpdateOutcome::Buffering));
    assert!(est.estimate().is_none());
    est.reset();
    assert!(est.window().is_empty());
}

#[test]
fn long_gap_drops_the_track_f64() {
    long_gap_drops_the_track::<f64>();
}

#[test]
fn long_gap_drops_the_track_f32() {
    long_gap_drops_the_track::<f32>();
}

/// A bounce the estimator's model does not predict (its table is too narrow to reach
/// the touch point) is found by the re-initialisation and counted.
fn unpredicted_bounce<T: Real>() {
    let truth_model = BallModel::<f64>::default();
    let s0 = BallState::new(
        Vec3::new(0.55, 0.3, 0.35),
        Vec3::new(0.0, -4.0, 0.0),
        Vec3::zeros(),
    );
    let path = truth_path(s0, &truth_model, 0.4);
    let mut rng = Rng::new(23);
    let frames = frames_of::<T>(&path, &mut rng, |_| true);
    let narrow = BallModel {
        table: Table {
            half_width_m: lit(0.3),
            ..Table::default()
        },
        ..BallModel::default()
    };
    let mut est = Estimator::<T>::new(EstimatorParams::default(), narrow).expect("valid");
    let mut kinds = Vec::new();
    for o in &frames {
        if let UpdateOutcome::Reinitialized { kind } = est.update(*o).expect("update") {
            kinds.push(kind);
        }
    }
    assert_eq!(kinds, [ReinitKind::Bounce]);
    assert_eq!(est.bounces_seen(), 1);
    let touch = path
        .windows(2)
        .find(|w| w[0].1.vel.z < 0.0 && w[1].1.vel.z > 0.0)
        .map(|w| w[0].0)
        .expect("bounces");
    let b = est.last_bounce().expect("bounce");
    let dt_ms = (b.t_us as f64 - T0_US as f64) / 1e3 - touch * 1e3;
    assert!(dt_ms.abs() < 6.0, "touch time off by {dt_ms} ms");
    assert!(est.own_half_bounce_seen());
}

#[test]
fn unpredicted_bounce_f64() {
    unpredicted_bounce::<f64>();
}

#[test]
fn unpredicted_bounce_f32() {
    unpredicted_bounce::<f32>();
}

#[test]
fn capacity_checked() {
    let p = EstimatorParams::<f64>::default();
    assert!(Estimator::<f64, 4>::new(p, BallModel::default()).is_err());
    assert!(Estimator::<f64, 5>::new(p, BallModel::default()).is_ok());
    let bad = BallModel::<f64> {
        ball: crate::ball::BallParams {
            mass_kg: f64::NAN,
            ..Default::default()
        },
        ..Default::default()
    };
    assert!(matches!(
        Estimator::<f64>::new(p, bad),
        Err(EstimateError::Model(_))
    ));
}
