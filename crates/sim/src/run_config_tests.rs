//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Tests of the run configuration: parsing, defaults, errors that name the key.

use super::*;
use crate::config::BallConfig;
use pingpong_core::ball::BallModel;
use pingpong_core::robot::GantryLimits;

const EXAMPLE: &str = include_str!("../../../config/default.toml");

fn err(text: &str) -> RunConfigError {
    match RunConfig::from_toml(text) {
        Ok(c) => panic!("{text:?} was accepted as {c:?}"),
        Err(e) => e,
    }
}

#[test]
fn the_example_file_is_the_defaults() {
    assert_eq!(RunConfig::from_toml(EXAMPLE), Ok(RunConfig::default()));
    assert_eq!(RunConfig::from_toml(""), Ok(RunConfig::default()));
    let d = RunConfig::default();
    assert_eq!(d.vision.noise_mm, 2.0);
    assert_eq!(
        (d.vision.drop, d.vision.outliers, d.sim.seed),
        (0.01, 0.005, 0)
    );
    assert_eq!(
        (d.vision.rate_hz, d.vision.latency_ms, d.vision.jitter_ms),
        (100.0, 20.0, 0.05)
    );
    assert_eq!(d.vision.model, VisionModel::Isotropic);
    assert_eq!(d.estimator.params(), EstimatorParams::default());
    assert_eq!(d.randomise.randomisation(), Randomisation::default());
    assert_eq!(d.strategy.name, StrategyName::Fuzzy);
    assert_eq!((d.strategy.height_m, d.strategy.plane_y_m), (0.22, 0.2));
    assert_eq!(d.demo.limit, 300);
    // The defaults are the world's and the controller's: the default file gives the
    // default world and controller.
    assert_eq!(d.sim_config(), SimConfig::default());
    assert_eq!(d.controller_config(), ControllerConfig::default());
}

#[test]
fn values_are_read_and_round_trip() {
    let c = RunConfig::from_toml(
        "[sim]\nseed = 18446744073709551615\n\
         [vision]\nnoise_mm = 3\ndrop = 0.1\noutliers = 0.0\nmodel = \"stereo\"\n\
         latency_ms = 40\njitter_ms = 2\nrate_hz = 200\nprovides_covariance = true\n\
         [[vision.cameras]]\nfocal_px = 1200\npixel_noise_px = 0.8\n\
         [[vision.cameras]]\nposition_m = [1.0, -2.5, 2.0]\nclock_offset_us = -300\n\
         [[vision.cameras]]\nposition_m = [0.0, 2.6, 2.5]\n\
         [estimator]\nmeas_sigma_m = 0.004\ninit_frames = 6\n\
         [randomise]\nscale = 2\n\
         [strategy]\nname = \"virtual-plane\"\nplane_y_m = -0.5\n[demo]\nlimit = 10\n",
    )
    .expect("valid");
    assert_eq!(c.vision.noise_mm, 3.0); // an integer is accepted for a number
    assert_eq!((c.vision.drop, c.vision.outliers), (0.1, 0.0));
    assert_eq!(c.vision.cameras.len(), 3);
    assert_eq!(c.vision.cameras[0].focal_px, 1200.0);
    // A camera's missing keys are the first default camera's.
    assert_eq!(
        c.vision.cameras[1].look_at_m,
        CameraConfig::default().look_at_m
    );
    assert_eq!(c.estimator.params().meas_sigma_m, 0.004);
    assert_eq!(c.controller_config().estimator.init_frames, 6);
    assert_eq!(
        c.controller_config().strategy,
        Strategy::VirtualPlane { y_m: -0.5 }
    );
    assert_eq!(c.sim.seed, u64::MAX);
    assert_eq!(c.strategy.name, StrategyName::VirtualPlane);
    assert_eq!(c.strategy.height_m, DEFAULT_STRIKE_HEIGHT_M);
    assert_eq!(c.strategy(), Strategy::VirtualPlane { y_m: -0.5 });
    assert_eq!(c.demo.limit, 10);
    assert_eq!(RunConfig::from_toml(&c.to_toml()), Ok(c.clone()));
    let w = c.sim_config();
    assert_eq!(w.vision.noise_sigma_m, [0.003; 3]);
    assert_eq!(w.vision.drop_probability, 0.1);
    assert_eq!(w.vision.model, VisionModel::Stereo);
    assert_eq!((w.vision.period_us, w.vision.latency_us), (5000, 40_000));
    assert_eq!(w.vision.jitter_sigma_us, 2000.0);
    assert!(w.vision.provides_covariance);
    assert_eq!(w.vision.stereo.cameras[1].clock_offset_us, -300.0);
    let r = Randomisation::default();
    assert_eq!(w.randomise.drag, 2.0 * r.drag);
    assert_eq!(w.randomise.paddle_friction, 2.0 * r.paddle_friction);
    assert!(w.validate().is_ok());
    for n in StrategyName::ALL {
        let text = format!("[strategy]\nname = \"{}\"\n", n.as_str());
        assert_eq!(RunConfig::from_toml(&text).map(|c| c.strategy.name), Ok(n));
    }
}

#[test]
fn unknown_keys_are_named() {
    let e = err("[vision]\nnosie_mm = 1\n");
    assert_eq!(e.key(), Some("vision.nosie_mm"));
    assert!(matches!(
        e,
        RunConfigError::UnknownKey {
            at: Some((2, 1)),
            ..
        }
    ));
    assert_eq!(
        e.to_string(),
        "unknown key vision.nosie_mm (line 2, column 1); keys of [vision] are model, rate_hz, \
         latency_ms, jitter_ms, noise_mm, drop, outliers, outlier_min_m, outlier_max_m, \
         provides_covariance, occlusion, cameras"
    );
    // The keys moved to [vision] are unknown in [sim].
    assert_eq!(err("[sim]\nnoise_mm = 1\n").key(), Some("sim.noise_mm"));
    assert_eq!(
        err("[estimator]\nmeas_sigma = 1\n").key(),
        Some("estimator.meas_sigma")
    );
    assert_eq!(
        err("[randomise]\nscales = 1\n").key(),
        Some("randomise.scales")
    );
    assert_eq!(
        err("[[vision.cameras]]\nfocal = 1\n").key(),
        Some("vision.cameras[0].focal")
    );
    let e = err("[sims]\n");
    assert_eq!(e.key(), Some("sims"));
    assert!(e.to_string().starts_with("unknown section sims"), "{e}");
    assert_eq!(err("[demo]\nlimits = 4\n").key(), Some("demo.limits"));
    assert_eq!(err("strategy.nam = 'x'\n").key(), Some("strategy.nam"));
}

#[test]
fn wrong_types_are_named() {
    for (text, key) in [
        ("[vision]\nnoise_mm = 'a'\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = true\n", "vision.noise_mm"),
        ("[vision]\ndrop = [0.1]\n", "vision.drop"),
        ("[vision]\noutliers = 1979-05-27\n", "vision.outliers"),
        ("[vision]\nmodel = 'mono'\n", "vision.model"),
        ("[vision]\nocclusion = 1\n", "vision.occlusion"),
        ("[vision]\ncameras = 2\n", "vision.cameras"),
        (
            "[[vision.cameras]]\nresolution_px = [1.5, 2]\n",
            "vision.cameras[0].resolution_px[0]",
        ),
        (
            "[[vision.cameras]]\nposition_m = [1, 2]\n",
            "vision.cameras[0].position_m",
        ),
        ("[estimator]\ninit_frames = 5.0\n", "estimator.init_frames"),
        ("[estimator]\ngate_chi2 = '9'\n", "estimator.gate_chi2"),
        ("[randomise]\nenabled = 'yes'\n", "randomise.enabled"),
        ("[sim]\nseed = 1.0\n", "sim.seed"),
        ("[sim]\nseed = -1\n", "sim.seed"),
        ("[strategy]\nname = 'lob'\n", "strategy.name"),
        ("[strategy]\nname = 3\n", "strategy.name"),
        ("[strategy]\nplane_y_m = {a = 1}\n", "strategy.plane_y_m"),
        ("[demo]\nlimit = '4'\n", "demo.limit"),
        ("[demo]\nlimit = 4.0\n", "demo.limit"),
        ("sim = 3\n", "sim"),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::InvalidValue { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}: {e}");
        assert!(e.to_string().starts_with(&format!("{key} must be ")), "{e}");
    }
    let e = err("[sim]\nseed = 1.5\n");
    assert!(
        e.to_string()
            .starts_with("sim.seed must be an integer in [0, 2^64) (line 2, column 8)"),
        "{e}"
    );
}

#[test]
fn out_of_range_values_are_named() {
    for (text, key) in [
        ("[vision]\nnoise_mm = 501\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = -0.001\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = nan\n", "vision.noise_mm"),
        ("[vision]\ndrop = 1.5\n", "vision.drop"),
        ("[vision]\ndrop = inf\n", "vision.drop"),
        ("[vision]\noutliers = -0.1\n", "vision.outliers"),
        ("[vision]\nrate_hz = 0.5\n", "vision.rate_hz"),
        ("[vision]\nlatency_ms = -1\n", "vision.latency_ms"),
        ("[vision]\njitter_ms = 11\n", "vision.jitter_ms"),
        ("[vision]\noutlier_max_m = 11\n", "vision.outlier_max_m"),
        ("[randomise]\nscale = -1\n", "randomise.scale"),
        ("[randomise]\ndrag = 0.95\n", "randomise.drag"),
        ("[strategy]\nheight_m = 2\n", "strategy.height_m"),
        ("[strategy]\nheight_m = 0.04\n", "strategy.height_m"),
        ("[strategy]\nplane_y_m = -inf\n", "strategy.plane_y_m"),
        ("[demo]\nlimit = 0\n", "demo.limit"),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::OutOfRange { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}");
    }
    assert_eq!(
        err("[vision]\ndrop = 1.5\n").to_string(),
        "vision.drop must be in [0, 1], got 1.5"
    );
    // The bounds themselves are accepted.
    let c = RunConfig::from_toml(
        "[vision]\nnoise_mm = 500\ndrop = 1\noutliers = 0\n[strategy]\nheight_m = 0.05\nplane_y_m = 3\n[demo]\nlimit = 1\n",
    );
    assert!(c.is_ok(), "{c:?}");
}

#[test]
fn refusals_of_the_world_and_the_estimator_are_named() {
    for (text, key) in [
        ("[vision]\noutlier_min_m = 0.6\n", "vision.outlier_max_m"),
        ("[vision]\ncameras = []\n", "vision.cameras"),
        ("[[vision.cameras]]\n", "vision.cameras"),
        (
            "[[vision.cameras]]\n[[vision.cameras]]\nfocal_px = 5\n",
            "vision.cameras[1].focal_px",
        ),
        (
            "[[vision.cameras]]\npixel_noise_px = -1\n[[vision.cameras]]\n",
            "vision.cameras[0].pixel_noise_px",
        ),
        (
            "[[vision.cameras]]\nlook_at_m = [-0.9, -2.4, 0.0]\n[[vision.cameras]]\n",
            "vision.cameras[0].look_at_m",
        ),
        (
            "[[vision.cameras]]\nexposure_us = nan\n[[vision.cameras]]\n",
            "vision.cameras[0].exposure_us",
        ),
        ("[estimator]\ninit_frames = 3\n", "estimator.init_frames"),
        ("[estimator]\nmeas_sigma_m = 0\n", "estimator.meas_sigma_m"),
        ("[estimator]\ngate_chi2 = inf\n", "estimator.gate_chi2"),
        ("[randomise]\nscale = 5\n", "randomise.scale"),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::Refused { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}: {e}");
        assert!(
            e.to_string().starts_with(&format!("{key} is refused: ")),
            "{e}"
        );
    }
    // Doubled widths are fine; the scale may switch the draws off.
    assert!(RunConfig::from_toml("[randomise]\nscale = 2\n").is_ok());
    let c = RunConfig::from_toml("[randomise]\nscale = 0\n").expect("valid");
    assert_eq!(c.sim_config().randomise.drag, 0.0);
}

#[test]
fn syntax_errors_have_a_place() {
    let e = err("[vision]\nnoise_mm = \n");
    assert!(
        matches!(
            e,
            RunConfigError::Syntax {
                at: Some((2, _)),
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.key(), None);
    assert!(e.to_string().starts_with("invalid TOML (line 2,"), "{e}");
    assert!(matches!(err("[sim\n"), RunConfigError::Syntax { .. }));
    // A key given twice is a TOML error too.
    assert!(matches!(
        err("[sim]\nseed = 1\nseed = 2\n"),
        RunConfigError::Syntax { .. }
    ));
}

const EVERY_KEY: &str = include_str!("../../../tests/data/config_every_key.toml");

/// The leaves of a TOML document by dotted key (`vision.cameras[1].focal_px`).
fn leaves(v: &toml::Value, key: &str, out: &mut std::collections::BTreeMap<String, toml::Value>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let sub = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                leaves(x, &sub, out);
            }
        }
        toml::Value::Array(a) if a.iter().all(toml::Value::is_table) && !a.is_empty() => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, &format!("{key}[{i}]"), out);
            }
        }
        x => {
            out.insert(key.to_string(), x.clone());
        }
    }
}

fn leaves_of(c: &RunConfig) -> std::collections::BTreeMap<String, toml::Value> {
    let mut out = std::collections::BTreeMap::new();
    let doc: toml::Value = toml::from_str(&c.to_toml()).expect("our own TOML");
    leaves(&doc, "", &mut out);
    out
}

#[test]
fn a_file_with_every_key_changed_round_trips_and_reaches_the_world_and_the_controller() {
    let c = RunConfig::from_toml(EVERY_KEY).expect("valid");
    assert_eq!(RunConfig::from_toml(&c.to_toml()), Ok(c.clone()));
    let (ours, defaults) = (leaves_of(&c), leaves_of(&RunConfig::default()));
    assert!(defaults.len() > 150, "{}", defaults.len());
    // Every key differs from its default; only a drive whose kind changed has other keys.
    for (k, d) in &defaults {
        match ours.get(k) {
            Some(v) => assert_ne!(v, d, "{k} is at its default"),
            None => assert!(k.contains(".drive."), "{k} is missing"),
        }
    }
    for k in ours.keys() {
        assert!(
            defaults.contains_key(k) || k.contains(".drive.") || k.starts_with("vision.cameras[2]"),
            "{k}"
        );
    }
    // The world and the controller follow the file.
    let (w, k) = (c.sim_config(), c.controller_config());
    assert_eq!(w.gantry.axes[0].max, 0.75);
    assert!(
        matches!(w.gantry.axes[0].drive, crate::config::Drive::Stepper(s) if s.direction == -1)
    );
    assert!(matches!(w.gantry.axes[2].drive, crate::config::Drive::Servo(s) if s.delay_steps == 2));
    let x = k.limits.axes[0];
    assert_eq!(
        (x.min, x.max, x.vel_max, x.acc_max),
        (-0.7, 0.75, 3.0, 18.0)
    );
    assert_eq!(k.home, [0.01, 0.31, 0.31, 0.01, -0.01]);
    assert_eq!(w.gantry.home, k.home);
    assert_eq!(k.model, w.ball.model()); // controller.ball_model = "truth"
    assert_eq!(w.ball.drag_per_m, 0.13398 * 1.1);
    assert_eq!(w.paddle.rubber.friction, 0.55);
    assert_eq!(
        (k.paddle_offset_m, k.paddle_radius_m),
        (0.022 + 0.006, 0.08)
    );
    assert_eq!(k.select.racket.limits.yaw_max_rad, 0.95);
    assert_eq!(k.select.racket.limits.pitch_max_rad, 0.95);
    assert_eq!((k.target.point_xy_m.x, k.target.point_xy_m.y), (0.1, 0.7));
    assert_eq!(
        (w.referee.target_t, w.referee.max_stroke_s),
        ([0.1, 0.7], 5.0)
    );
    // The setup of a trial accepts the pair: the controller's limits fit the world's travel.
    let s = crate::trial::TrialSetup::new(w, k).expect("the world and the controller agree");
    assert_eq!(s.max_time_s, 6.0);
}

#[test]
fn a_narrowed_gantry_narrows_the_controller() {
    let c = RunConfig::from_toml(
        "[gantry.x]\nmin = -0.5\nmax = 0.6\nmax_speed = 2\n[gantry.s]\nmax = 0.5\n",
    )
    .expect("valid");
    let k = c.controller_config();
    let x = k.limits.axes[0];
    assert_eq!((x.min, x.max, x.vel_max), (-0.5, 0.6, 2.0));
    assert_eq!(x.acc_max, GantryLimits::<f64>::default().axes[0].acc_max);
    assert_eq!(k.select.racket.limits.yaw_max_rad, 0.5);
    assert_eq!(k.select.racket.limits.axis_speed_max_mps.x, 2.0);
    assert!(crate::trial::TrialSetup::new(c.sim_config(), k).is_ok());
    // The real-flights preset for the controller's predictor; the truth ball stays.
    let c =
        RunConfig::from_toml("[controller]\nball_model = \"real-flights-125hz\"\n").expect("valid");
    assert_eq!(c.controller_config().model, BallModel::real_flights_125hz());
    assert_eq!(c.sim_config().ball, BallConfig::default());
}

#[test]
fn the_world_keys_are_named_with_their_ranges() {
    for (text, key, message) in [
        (
            "[gantry.x]\nmax = 5\n",
            "gantry.x.max",
            "gantry.x.max must be in [-3, 3], got 5",
        ),
        (
            "[gantry.z]\nmax_accel = 0\n",
            "gantry.z.max_accel",
            "gantry.z.max_accel must be in [0.001, 10000], got 0",
        ),
        (
            "[gantry.s]\nmax_speed = nan\n",
            "gantry.s.max_speed",
            "gantry.s.max_speed must be in [0.001, 50], got NaN",
        ),
        (
            "[gantry.x.drive]\nkind = \"servo\"\ntime_constant_s = 0.004\nmax_force = -250.0\nmax_speed_command = 5.0\ndelay_steps = 1\n",
            "gantry.x.drive.max_force",
            "gantry.x.drive.max_force must be in [0.001, 100000], got -250",
        ),
        (
            "[gantry.x]\nmax = 0.5\n[gantry]\nhome = [0.6, 0.3, 0.3, 0, 0]\n",
            "gantry.home",
            "gantry.home must be in [-0.8, 0.5] for X (its travel), got 0.6",
        ),
        (
            "[ball]\ndrag_per_m = 11\n",
            "ball.drag_per_m",
            "ball.drag_per_m must be in [0, 10], got 11",
        ),
        (
            "[ball]\nsubsteps = 0\n",
            "ball.substeps",
            "ball.substeps must be in [1, 64], got 0",
        ),
        (
            "[paddle.rubber]\nfriction = 4\n",
            "paddle.rubber.friction",
            "paddle.rubber.friction must be in [0, 3], got 4",
        ),
        (
            "[paddle]\nradius_m = -inf\n",
            "paddle.radius_m",
            "paddle.radius_m must be in [0.02, 0.3], got -inf",
        ),
        (
            "[referee]\ntarget_t = [0, 5]\n",
            "referee.target_t",
            "referee.target_t must be in [-3, 3], got 5",
        ),
        (
            "[referee]\nmax_stroke_s = 0\n",
            "referee.max_stroke_s",
            "referee.max_stroke_s must be in [0.1, 60], got 0",
        ),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::OutOfRange { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}");
        assert_eq!(e.to_string(), message);
    }
    for (text, key) in [
        ("[gantry.x]\nmin = 0.9\n", "gantry.x.min"),
        (
            "[gantry.z.drive]\nkind = \"stepper\"\nunits_per_step = 1e-3\nfull_step = 1e-4\nholding_force = 1\ncorner_speed = 1\ndamping_ratio = 1\nstall_full_steps = 1\ndirection = 1\n",
            "gantry.z.drive.full_step",
        ),
        (
            "[gantry.z.drive]\nkind = \"stepper\"\nunits_per_step = 1e-5\nfull_step = 1e-4\nholding_force = 1\ncorner_speed = 1\ndamping_ratio = 1\nstall_full_steps = 1\ndirection = 2\n",
            "gantry.z.drive.direction",
        ),
        ("[referee]\ntarget_t = [0, -0.5]\n", "referee.target_t"),
        ("[ball]\nradius_m = 0.4\n", "ball.radius_m"),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::Refused { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}: {e}");
    }
    for (text, key) in [
        ("[gantry.x]\nmaxx = 1\n", "gantry.x.maxx"),
        ("[gantry.q]\n", "gantry.q"),
        ("[paddle.rubber]\nfrixion = 4\n", "paddle.rubber.frixion"),
        (
            "[gantry.x.drive]\nkind = \"servo\"\ntime_constant_s = 0.004\nmax_force = 250.0\nmax_speed_command = 5.0\ndelay_steps = 1\nfoo = 2\n",
            "gantry.x.drive.foo",
        ),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::UnknownKey { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}: {e}");
    }
    assert!(err("[gantry.x]\nmaxx = 1\n").to_string().ends_with(
        "keys of [gantry.x] are min, max, max_speed, max_accel, travel_tolerance, end_stop_margin, drive"
    ));
    for (text, key) in [
        (
            "[gantry.x.drive]\nkind = \"servo\"\nmax_force = 3\n",
            "gantry.x.drive",
        ),
        (
            "[gantry.x.drive]\nkind = \"linear\"\n",
            "gantry.x.drive.kind",
        ),
        (
            "[controller]\nball_model = \"mujoco\"\n",
            "controller.ball_model",
        ),
        ("[ball]\nsubsteps = 2.0\n", "ball.substeps"),
        ("[gantry]\nhome = [0, 0.3, 0.3]\n", "gantry.home"),
    ] {
        let e = err(text);
        assert!(
            matches!(e, RunConfigError::InvalidValue { .. }),
            "{text:?}: {e:?}"
        );
        assert_eq!(e.key(), Some(key), "{text:?}: {e}");
    }
}
