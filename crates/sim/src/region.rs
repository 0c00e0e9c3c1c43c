//! Stage 1's optimal region derived for the configured gantry and ball distribution
//! (issue 14; `docs/strike.md`, "The derived region"): over the training rally states,
//! where the strikes with the largest robustness margin are.
//!
//! The procedure, [`derive_region`]: for every training state (the ball just after the
//! opponent's hit, frame T), the robot at rest at home, the controller's limits, racket,
//! landing target and selection parameters, the `margin` strategy's strike (the feasible
//! candidate with the largest time slack, travel clearance and landing robustness, the
//! planner's check on the executed pose included); the region's six ranges are the
//! quartiles (25 % … 75 %) of those strikes' position (frame M) and incoming velocity, rounded
//! outward to 1 mm and 0.01 m/s. No hand tuning: the quartiles are the only choice.
//!
//! `pingpong-sim derive-region --states data/deepmind/rallies-1000.json --first 500` prints
//! the result; [`OptimalRegion::derived`] is the committed copy, and a test re-runs the
//! derivation and compares.

use pingpong_core::control::{ControllerConfig, ExecutedReach};
use pingpong_core::math::Vec3;
use pingpong_core::strike::{
    MarginParams, OptimalRegion, Robot, Strategy, evaluate_strike, select_strike,
};

use crate::states::RealState;

/// The training split of the rally states: the first half of `rallies-1000.json` (the rest
/// is for the evaluation).
pub const TRAINING_STATES: usize = 500;

/// δ_s of the margin: the median distance along the paddle's normal between the predicted and
/// the actual contact point of the closed loop's strikes on the training split, m
/// (`docs/strike.md`, "The margin's scales": the fuzzy strategy, seed 0, 432 strikes).
pub const MEASURED_STRIKE_ERROR_M: f64 = 0.0006;

/// δ_v of the margin: the median |actual − predicted| incoming velocity of the same
/// strikes, m/s.
pub const MEASURED_VELOCITY_ERROR_MPS: f64 = 0.057;

/// The quartiles the region spans.
pub const QUANTILES: (f64, f64) = (0.25, 0.75);

/// The result of [`derive_region`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedRegion {
    /// The region, rounded outward (positions to 1 mm, velocities to 0.01 m/s).
    pub region: OptimalRegion<f64>,
    /// Training states used.
    pub states: usize,
    /// Of them, the states with a feasible strike (the region's sample).
    pub strikes: usize,
}

/// Why no region could be derived.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeriveError {
    /// Fewer than 4 training states had a feasible strike.
    TooFewStrikes(usize),
    /// The quartiles of a component coincide (an empty range).
    EmptyRange(usize),
}

impl std::fmt::Display for DeriveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DeriveError::TooFewStrikes(n) => write!(f, "only {n} training states have a strike"),
            DeriveError::EmptyRange(i) => write!(f, "component {i}: the quartiles coincide"),
        }
    }
}

impl std::error::Error for DeriveError {}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len().saturating_sub(1)) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let f = pos - lo as f64;
    let at = |i: usize| sorted.get(i).copied().unwrap_or(f64::NAN);
    at(lo) * (1.0 - f) + at(hi) * f
}

/// Derives the region from `states` (the training split) with the controller configuration
/// `cfg` (see the module docs).
///
/// # Errors
/// Fewer than 4 strikes, or a component whose quartiles coincide.
pub fn derive_region(
    states: &[RealState],
    cfg: &ControllerConfig<f64>,
) -> Result<DerivedRegion, DeriveError> {
    let robot = Robot {
        limits: cfg.limits,
        current: cfg.home.map(|pos| pingpong_core::motion::AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        }),
        home: cfg.home,
    };
    let strategy = Strategy::Margin(MarginParams::default());
    let reach = ExecutedReach::new(cfg);
    let mut comps: [Vec<f64>; 6] = Default::default();
    for s in states {
        let Ok(c) = select_strike(
            &strategy,
            &s.state,
            0.0,
            &cfg.model,
            &robot,
            &cfg.target,
            &cfg.select,
            &reach,
        ) else {
            continue;
        };
        let p = c.strike.pos_robot_m();
        let v = c.strike.ball.vel;
        for (comp, x) in comps.iter_mut().zip([p.x, p.y, p.z, v.x, v.y, v.z]) {
            comp.push(x);
        }
    }
    let strikes = comps[0].len();
    if strikes < 4 {
        return Err(DeriveError::TooFewStrikes(strikes));
    }
    let mut lo = [0.0; 6];
    let mut hi = [0.0; 6];
    for (i, comp) in comps.iter_mut().enumerate() {
        comp.sort_by(f64::total_cmp);
        // Outward to 1 mm (positions) or 0.01 m/s (velocities).
        let unit = if i < 3 { 1e-3 } else { 1e-2 };
        lo[i] = (quantile(comp, QUANTILES.0) / unit).floor() * unit;
        hi[i] = (quantile(comp, QUANTILES.1) / unit).ceil() * unit;
        if lo[i].partial_cmp(&hi[i]) != Some(std::cmp::Ordering::Less) {
            return Err(DeriveError::EmptyRange(i));
        }
    }
    let v = |a: &[f64; 6], k: usize| Vec3::new(a[k], a[k + 1], a[k + 2]);
    Ok(DerivedRegion {
        region: OptimalRegion {
            pos_min_m: v(&lo, 0),
            pos_max_m: v(&hi, 0),
            vel_min_mps: v(&lo, 3),
            vel_max_mps: v(&hi, 3),
        },
        states: states.len(),
        strikes,
    })
}

/// The margin strategy's scales derived from `states` (the training split) with `cfg`:
/// δ_s, δ_v the measured errors ([`MEASURED_STRIKE_ERROR_M`], [`MEASURED_VELOCITY_ERROR_MPS`]);
/// τ_t, τ_q, ε_L the medians of the time slack s_t, the travel clearance q and the landing
/// shift ΔL over every stage-1 candidate that passes the selection's own checks (the robot
/// at rest at home), so that each term of M is 1 at its median; rounded to 1 ms, 0.001 and
/// 0.1 mm. The other parameters are `MarginParams::default()`'s.
///
/// # Errors
/// Fewer than 4 scored candidates.
pub fn derive_margin_scales(
    states: &[RealState],
    cfg: &ControllerConfig<f64>,
) -> Result<(MarginParams<f64>, usize), DeriveError> {
    let robot = Robot {
        limits: cfg.limits,
        current: cfg.home.map(|pos| pingpong_core::motion::AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        }),
        home: cfg.home,
    };
    let base = MarginParams {
        strike_error_m: MEASURED_STRIKE_ERROR_M,
        velocity_error_mps: MEASURED_VELOCITY_ERROR_MPS,
        ..MarginParams::default()
    };
    let strategy = Strategy::Margin(base);
    let reach = ExecutedReach::new(cfg);
    let mut terms: [Vec<f64>; 3] = Default::default();
    for s in states {
        let Ok(e) = evaluate_strike(
            &strategy,
            &s.state,
            0.0,
            &cfg.model,
            &robot,
            &cfg.target,
            &cfg.select,
            &reach,
        ) else {
            continue;
        };
        for m in e.tables.stage1.as_slice().iter().filter_map(|r| r.margin) {
            for (t, x) in
                terms
                    .iter_mut()
                    .zip([m.time_slack_s, m.travel_clearance, m.landing_shift_m])
            {
                t.push(x);
            }
        }
    }
    let n = terms[0].len();
    if n < 4 {
        return Err(DeriveError::TooFewStrikes(n));
    }
    let mut med = [0.0; 3];
    for ((t, m), unit) in terms.iter_mut().zip(med.iter_mut()).zip([1e-3, 1e-3, 1e-4]) {
        t.sort_by(f64::total_cmp);
        *m = (quantile(t, 0.5) / unit).round() * unit;
    }
    Ok((
        MarginParams {
            time_scale_s: med[0],
            travel_scale: med[1],
            landing_tol_m: med[2],
            ..base
        },
        n,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed region ([`OptimalRegion::derived`]) is what the procedure gives on the
    /// training split (within one unit of its rounding: 1 mm, 0.01 m/s).
    #[test]
    fn the_committed_region_is_reproduced() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/deepmind/rallies-1000.json"
        );
        let states = crate::states::load_states(path).expect("the rally states");
        let train = &states[..TRAINING_STATES];
        let cfg = crate::RunConfig::default().controller_config();
        let d = derive_region(train, &cfg).expect("derived");
        assert_eq!(d.states, TRAINING_STATES);
        assert!(d.strikes > TRAINING_STATES / 2, "{} strikes", d.strikes);
        let c = OptimalRegion::<f64>::derived();
        let pairs = [
            (d.region.pos_min_m, c.pos_min_m, 1e-3),
            (d.region.pos_max_m, c.pos_max_m, 1e-3),
            (d.region.vel_min_mps, c.vel_min_mps, 1e-2),
            (d.region.vel_max_mps, c.vel_max_mps, 1e-2),
        ];
        for (got, committed, unit) in pairs {
            assert!(
                (got - committed).amax() <= unit * 1.001,
                "derived {got:?}, committed {committed:?}: re-run `pingpong-sim derive-region`"
            );
        }
        // Not Su's region: this gantry's balls are struck nearer the robot.
        assert!(c.pos_max_m.y < OptimalRegion::<f64>::su_paper().pos_min_m.y);
    }

    /// The margin's default scales are what [`derive_margin_scales`] gives on the training
    /// split (within one unit of its rounding).
    #[test]
    fn the_committed_margin_scales_are_reproduced() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/deepmind/rallies-1000.json"
        );
        let states = crate::states::load_states(path).expect("the rally states");
        let cfg = crate::RunConfig::default().controller_config();
        let (d, n) = derive_margin_scales(&states[..TRAINING_STATES], &cfg).expect("derived");
        assert!(n > TRAINING_STATES, "{n} candidates");
        let c = MarginParams::<f64>::default();
        for (got, committed, unit) in [
            (d.time_scale_s, c.time_scale_s, 1e-3),
            (d.travel_scale, c.travel_scale, 1e-3),
            (d.landing_tol_m, c.landing_tol_m, 1e-4),
            (d.strike_error_m, c.strike_error_m, 1e-12),
            (d.velocity_error_mps, c.velocity_error_mps, 1e-12),
        ] {
            assert!(
                (got - committed).abs() <= unit * 1.001,
                "derived {d:?}, committed {c:?}: re-run `pingpong-sim derive-region`"
            );
        }
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.25), 1.0);
        assert_eq!(quantile(&v, 0.5), 2.0);
        assert!((quantile(&[0.0, 10.0], 0.75) - 7.5).abs() < 1e-12);
    }
}
