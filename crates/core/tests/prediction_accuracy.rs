//! Issue 2 acceptance: estimation and prediction against DeepMind's MuJoCo model.
//!
//! Synthetic stereo frames are made from the fixture's true paths
//! (`tests/data/mujoco_rollouts.json`, made by `scripts/make_mujoco_fixture.py`; samples every
//! 10 ms = the 100 Hz frame times): Gaussian noise σ = 2 mm per axis, 10 % dropped frames,
//! 1 % outliers displaced by 0.3 m in a random direction, and timestamp jitter uniform in
//! ±0.5 ms on the reported timestamp. The estimator takes the frames captured up to 300,
//! 150 and 50 ms before the true rising crossing of z = 0.25 m after the robot-half bounce;
//! from its estimate the crossing is predicted and compared with the fixture's.
//!
//! Bound (issue 2), f64: at 150 ms ahead, median position error ≤ 10 mm and median time
//! error ≤ 3 ms. f32 is held to the same bound. Misses (no estimate or no predicted
//! crossing) count as infinite errors. Run with `--nocapture` for the table:
//! `cargo test -p pingpong-core --release --test prediction_accuracy -- --nocapture`.

use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation, UpdateOutcome};
use pingpong_core::math::{Real, Vec3, lit, to_f64};
use pingpong_core::predict::{Plane, PredictOptions, predict_crossing};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    sample_period_s: f64,
    trajectories: Vec<Trajectory>,
}

#[derive(Deserialize)]
struct Trajectory {
    id: u64,
    state0: [f64; 9],
    robot_bounce: Bounce,
    cross_z_0_25: Option<Crossing>,
    samples: Vec<[f64; 4]>,
}

#[derive(Deserialize)]
struct Bounce {
    t_touch_s: f64,
}

#[derive(Deserialize)]
struct Crossing {
    t: f64,
    pos: [f64; 3],
}

fn load() -> Fixture {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/mujoco_rollouts.json"
    );
    let text = std::fs::read_to_string(path).expect("read the fixture");
    serde_json::from_str(&text).expect("parse the fixture")
}

/// xorshift64* with Box–Muller normals: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
    }
}

const EPOCH_US: u64 = 1_000_000;
const NOISE_M: f64 = 0.002;
const DROP: f64 = 0.10;
const OUTLIER: f64 = 0.01;
const OUTLIER_M: f64 = 0.3;
const JITTER_US: f64 = 500.0;
const HORIZONS_S: [f64; 3] = [0.300, 0.150, 0.050];
const CROSS_Z: f64 = 0.25;

/// A synthetic frame: its true capture time (s) and the observation as reported.
struct Frame {
    t_true_s: f64,
    t_us: u64,
    pos: [f64; 3],
    outlier: bool,
}

fn frames(tr: &Trajectory, rng: &mut Rng) -> Vec<Frame> {
    let mut out = Vec::new();
    for s in &tr.samples {
        // Draw every random number for every sample, so a drop does not shift the rest.
        let drop = rng.uniform() < DROP;
        let jitter = (rng.uniform() - 0.5) * 2.0 * JITTER_US;
        let noise = [rng.normal(), rng.normal(), rng.normal()];
        let outlier = rng.uniform() < OUTLIER;
        let dir = [rng.normal(), rng.normal(), rng.normal()];
        if drop {
            continue;
        }
        let mut pos = [
            s[1] + NOISE_M * noise[0],
            s[2] + NOISE_M * noise[1],
            s[3] + NOISE_M * noise[2],
        ];
        if outlier {
            let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2])
                .sqrt()
                .max(1e-9);
            for k in 0..3 {
                pos[k] += OUTLIER_M * dir[k] / n;
            }
        }
        let t_us = (EPOCH_US as f64 + s[0] * 1e6 + jitter).round() as u64;
        out.push(Frame {
            t_true_s: s[0],
            t_us,
            pos,
            outlier,
        });
    }
    out
}

#[derive(Default)]
struct Errors {
    horiz: Vec<f64>,
    full: Vec<f64>,
    time: Vec<f64>,
    misses: usize,
    usable: usize,
    /// The estimator's own position σ at the predicted crossing time (`Estimator::predict`).
    sigma: Vec<f64>,
    /// Predictions whose horizontal error is within 3√2 σ.
    within_3_sigma: usize,
}

impl Errors {
    fn miss(&mut self) {
        self.misses += 1;
        self.horiz.push(f64::INFINITY);
        self.full.push(f64::INFINITY);
        self.time.push(f64::INFINITY);
    }
}

fn percentile(xs: &[f64], q: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let pos = (q / 100.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    if v[hi].is_infinite() {
        return v[hi];
    }
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

fn v3<T: Real>(a: [f64; 3]) -> Vec3<T> {
    Vec3::new(lit(a[0]), lit(a[1]), lit(a[2]))
}

/// Predicted rising crossing of z = 0.25 after the robot-half bounce from an estimate:
/// (absolute time s, position).
fn predict<T: Real>(est: &Estimator<T>, model: &BallModel<T>) -> Option<(f64, [f64; 3])> {
    let e = est.estimate()?;
    let plane = if est.own_half_bounce_seen() {
        Plane::height_rising(lit(CROSS_Z))
    } else {
        Plane::height_rising_after_own_bounce(lit(CROSS_Z))
    };
    let opts = PredictOptions::default()
        .with_contact_left_s(e.contact_left_s)
        .with_max_steps(2000);
    let c = predict_crossing(&e.state, T::zero(), model, plane, opts).ok()??;
    let t = (e.t_us - EPOCH_US) as f64 * 1e-6 + to_f64(c.dt_s);
    let p = c.state.pos;
    Some((t, [to_f64(p.x), to_f64(p.y), to_f64(p.z)]))
}

fn record(errs: &mut Errors, pred: Option<(f64, [f64; 3])>, truth: &Crossing) {
    let Some((t, p)) = pred else {
        errs.miss();
        return;
    };
    let d = [
        p[0] - truth.pos[0],
        p[1] - truth.pos[1],
        p[2] - truth.pos[2],
    ];
    errs.horiz.push((d[0] * d[0] + d[1] * d[1]).sqrt());
    errs.full
        .push((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
    errs.time.push((t - truth.t).abs());
}

struct Report {
    horizons: Vec<Errors>,
    oracle: Errors,
    n: usize,
    rejected_outliers: usize,
    accepted_outliers: usize,
    outliers: usize,
}

fn run<T: Real>(fix: &Fixture) -> Report {
    assert!(
        (fix.sample_period_s - 0.01).abs() < 1e-9,
        "frames are the 10 ms samples"
    );
    let model = BallModel::<T>::default();
    let params = EstimatorParams::<T>::default();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut horizons: Vec<Errors> = HORIZONS_S.iter().map(|_| Errors::default()).collect();
    let mut oracle = Errors::default();
    let (mut n, mut outliers, mut rejected_outliers, mut accepted_outliers) = (0, 0, 0, 0);
    for tr in &fix.trajectories {
        let Some(truth) = tr.cross_z_0_25.as_ref() else {
            continue;
        };
        n += 1;
        assert!(truth.t > tr.robot_bounce.t_touch_s, "trajectory {}", tr.id);
        // The physics floor: the prediction from the exact initial state.
        let s = &tr.state0;
        let s0 = BallState::new(
            v3::<T>([s[0], s[1], s[2]]),
            v3::<T>([s[3], s[4], s[5]]),
            v3::<T>([s[6], s[7], s[8]]),
        );
        let opts = PredictOptions::default().with_max_steps(2000);
        let c = predict_crossing(
            &s0,
            T::zero(),
            &model,
            Plane::height_rising_after_own_bounce(lit(CROSS_Z)),
            opts,
        )
        .expect("valid state");
        record(
            &mut oracle,
            c.map(|c| {
                (
                    to_f64(c.t_s),
                    [
                        to_f64(c.state.pos.x),
                        to_f64(c.state.pos.y),
                        to_f64(c.state.pos.z),
                    ],
                )
            }),
            truth,
        );

        let fr = frames(tr, &mut rng);
        let mut est = Estimator::<T>::new(params, model).expect("valid params");
        let mut next = fr.iter().peekable();
        for (h, errs) in HORIZONS_S.iter().zip(horizons.iter_mut()) {
            let t_cut = truth.t - h;
            while let Some(f) = next.next_if(|f| f.t_true_s <= t_cut) {
                let obs = Observation::new(f.t_us, v3::<T>(f.pos)).expect("finite");
                let out = est.update(obs).expect("update");
                if f.outlier {
                    outliers += 1;
                    match out {
                        UpdateOutcome::Rejected { .. } => rejected_outliers += 1,
                        UpdateOutcome::Accepted { .. } => accepted_outliers += 1,
                        _ => {} // buffered: the initial fit leaves it out
                    }
                }
            }
            if est.quality().usable() {
                errs.usable += 1;
            }
            let pred = predict(&est, &model);
            if let (Some((t, p)), Some(e)) = (pred, est.estimate()) {
                // The filter's covariance carried to the crossing: its own error estimate.
                let t_us = (EPOCH_US as f64 + t * 1e6).round().max(e.t_us as f64) as u64;
                if let Ok(at) = est.predict(t_us) {
                    let sigma = to_f64(at.pos_sigma_m);
                    let d = ((p[0] - truth.pos[0]).powi(2) + (p[1] - truth.pos[1]).powi(2)).sqrt();
                    errs.sigma.push(sigma);
                    if d <= 3.0 * core::f64::consts::SQRT_2 * sigma {
                        errs.within_3_sigma += 1;
                    }
                }
            }
            record(errs, pred, truth);
        }
    }
    Report {
        horizons,
        oracle,
        n,
        rejected_outliers,
        accepted_outliers,
        outliers,
    }
}

fn print(name: &str, r: &Report) {
    println!(
        "\n{name}: {} trajectories with a rising z = 0.25 m crossing after the robot-half bounce",
        r.n
    );
    println!(
        "  outlier frames: {} fed, {} rejected by the gate, {} accepted (the others came while \
         frames were buffered for a (re)initialisation)",
        r.outliers, r.rejected_outliers, r.accepted_outliers
    );
    println!(
        "  ahead   | horiz. mm median  p95 | 3-D mm median  p95 | time ms median  p95 \
         | misses | usable | σ mm median | ≤ 3√2σ"
    );
    println!("  misses: no estimate or no predicted crossing, counted as infinite errors;");
    println!("  usable: Quality::usable(); σ: the filter's largest position σ carried to the");
    println!("  predicted crossing (Estimator::predict); ≤ 3√2σ: horizontal error within it");
    let row = |label: &str, e: &Errors| {
        let within = if e.sigma.is_empty() {
            String::from("-")
        } else {
            format!(
                "{:.1} %",
                100.0 * e.within_3_sigma as f64 / e.sigma.len() as f64
            )
        };
        let sigma = if e.sigma.is_empty() {
            f64::NAN
        } else {
            1e3 * percentile(&e.sigma, 50.0)
        };
        println!(
            "  {label:7} | {:10.2} {:8.2} | {:10.2} {:7.2} | {:11.2} {:7.2} | {:6} | {:6} | {:11.2} | {within}",
            1e3 * percentile(&e.horiz, 50.0),
            1e3 * percentile(&e.horiz, 95.0),
            1e3 * percentile(&e.full, 50.0),
            1e3 * percentile(&e.full, 95.0),
            1e3 * percentile(&e.time, 50.0),
            1e3 * percentile(&e.time, 95.0),
            e.misses,
            e.usable,
            sigma,
        )
    };
    for (h, e) in HORIZONS_S.iter().zip(&r.horizons) {
        row(&format!("{:.0} ms", h * 1e3), e);
    }
    row("state0", &r.oracle);
}

fn check(r: &Report) {
    assert_eq!(r.accepted_outliers, 0, "an outlier passed the gate");
    let e = &r.horizons[1];
    let pos = percentile(&e.full, 50.0);
    let time = percentile(&e.time, 50.0);
    assert!(
        pos <= 0.010,
        "150 ms ahead: median position error {:.2} mm > 10 mm",
        pos * 1e3
    );
    assert!(
        time <= 0.003,
        "150 ms ahead: median time error {:.2} ms > 3 ms",
        time * 1e3
    );
}

#[test]
fn prediction_accuracy_f64() {
    let fix = load();
    let r = run::<f64>(&fix);
    print("f64", &r);
    check(&r);
}

#[test]
fn prediction_accuracy_f32() {
    let fix = load();
    let r = run::<f32>(&fix);
    print("f32", &r);
    check(&r);
}
