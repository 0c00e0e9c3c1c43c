//! A summary over a set of trials ([`Summary`], [`summarise`]).

use std::collections::BTreeMap;

use serde::Serialize;

use super::TrialRecord;

/// A summary of a set of trials.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The strategy.
    pub strategy: String,
    /// The controller that ran: `"f64"` (the core's, called directly; what [`summarise`]
    /// fills in), `"f32"` (the firmware's twin over the wire) or `"qemu"` (the firmware
    /// image under QEMU): `crate::remote::ControllerChoice::name`.
    pub controller: String,
    /// The run's seed.
    pub seed: u64,
    /// Trials run.
    pub trials: usize,
    /// Trials that failed with an error (not in the other counts).
    pub errors: usize,
    /// Trials counted against the robot (verdict other than `not_in_play`).
    pub in_play: usize,
    /// Trials whose ball the oracle found reachable.
    pub reachable: usize,
    /// Legal returns.
    pub returned: usize,
    /// Legal returns of reachable balls.
    pub returned_reachable: usize,
    /// Legal returns that the oracle found unreachable.
    pub returned_unreachable: usize,
    /// `returned / trials`.
    pub return_rate: f64,
    /// `returned / in_play`.
    pub return_rate_in_play: f64,
    /// `returned_reachable / reachable`.
    pub return_rate_reachable: f64,
    /// Median distance of the legal returns' landing to the target, m.
    pub median_landing_error_m: Option<f64>,
    /// 90th percentile of the same, m.
    pub p90_landing_error_m: Option<f64>,
    /// Median |actual − predicted| ball centre at the hit, m (trials with a hit).
    pub median_strike_error_m: Option<f64>,
    /// Median |actual − predicted| hit time, ms.
    pub median_strike_time_error_ms: Option<f64>,
    /// Calibration of the predicted strike point: the fraction of hits whose actual ball
    /// centre is inside the estimator's predicted 2σ ellipsoid (squared Mahalanobis
    /// distance ≤ 4; a calibrated Gaussian puts 73.8 % there in 3-D).
    pub strike_within_2sigma: Option<f64>,
    /// The median of the hits' squared Mahalanobis distances (2.37 for a calibrated 3-D
    /// Gaussian: larger, the predicted σ are too small; smaller, too large).
    pub strike_mahalanobis2_median: Option<f64>,
    /// Verdicts other than `legal`, all trials.
    pub misses: BTreeMap<String, usize>,
    /// Verdicts other than `legal`, reachable balls.
    pub misses_reachable: BTreeMap<String, usize>,
    /// The oracle's reasons for the unreachable balls.
    pub unreachable_reasons: BTreeMap<String, usize>,
    /// Travel + speed violation steps, all trials (must be 0).
    pub limit_violations: u64,
    /// Trials with at least one violation step.
    pub trials_with_violations: usize,
    /// Steps with a stepper lagging beyond its stall threshold (reported, not a violation).
    pub stall_steps: u64,
    /// Smallest travel margin seen per axis `[X, Y, Z, S, P]`, m or rad.
    pub min_travel_margin: [f64; 5],
    /// Largest |v| / v_max seen per axis.
    pub max_speed_ratio: [f64; 5],
    /// World time simulated, s.
    pub sim_time_s: f64,
    /// Sum of the trials' wall times, s (one core's work).
    pub trial_wall_time_s: f64,
    /// Simulated time per second of one core's work: `sim_time_s / trial_wall_time_s`.
    pub realtime_factor_per_core: f64,
    /// Wall time of the whole run, s (filled by the caller; 0 when not measured).
    pub wall_time_s: f64,
    /// `sim_time_s / wall_time_s`: simulated seconds per wall second with every thread.
    pub realtime_factor: f64,
    /// Threads used.
    pub threads: usize,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    quantile(&mut v, 0.5)
}

fn quantile(v: &mut [f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let f = pos - lo as f64;
    Some(v[lo] * (1.0 - f) + v[hi] * f)
}

fn rate(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// Summarises trials (`errors` counts the failed ones); `wall_time_s` of the whole run and
/// the threads used come from the caller.
pub fn summarise(
    strategy: &str,
    seed: u64,
    records: &[TrialRecord],
    errors: usize,
    wall_time_s: f64,
    threads: usize,
) -> Summary {
    let n = records.len();
    let in_play = records.iter().filter(|r| r.in_play).count();
    let reachable = records.iter().filter(|r| r.reachable).count();
    let returned = records.iter().filter(|r| r.legal).count();
    let returned_reachable = records.iter().filter(|r| r.legal && r.reachable).count();
    let mut misses = BTreeMap::new();
    let mut misses_reachable = BTreeMap::new();
    let mut unreachable_reasons = BTreeMap::new();
    for r in records {
        if !r.legal {
            *misses.entry(r.verdict.to_string()).or_insert(0) += 1;
            if r.reachable {
                *misses_reachable.entry(r.verdict.to_string()).or_insert(0) += 1;
            }
        }
        if !r.reachable {
            *unreachable_reasons
                .entry(r.oracle.reason.to_string())
                .or_insert(0) += 1;
        }
    }
    let mut landing: Vec<f64> = records.iter().filter_map(|r| r.landing_error_m).collect();
    let strike_err: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.error_m))
        .collect();
    let strike_d2: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.mahalanobis2))
        .collect();
    let strike_t: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.time_error_s))
        .map(|t| t.abs() * 1e3)
        .collect();
    let mut min_margin = [f64::INFINITY; 5];
    let mut max_ratio = [0.0f64; 5];
    for r in records {
        for i in 0..5 {
            min_margin[i] = min_margin[i].min(r.limits.min_travel_margin[i]);
            max_ratio[i] = max_ratio[i].max(r.limits.max_speed_ratio[i]);
        }
    }
    let sim_time_s: f64 = records.iter().map(|r| r.sim_time_s).sum();
    let trial_wall: f64 = records.iter().map(|r| r.wall_time_s).sum();
    Summary {
        strategy: strategy.to_string(),
        controller: "f64".to_string(),
        seed,
        trials: n,
        errors,
        in_play,
        reachable,
        returned,
        returned_reachable,
        returned_unreachable: returned - returned_reachable,
        return_rate: rate(returned, n),
        return_rate_in_play: rate(returned, in_play),
        return_rate_reachable: rate(returned_reachable, reachable),
        p90_landing_error_m: quantile(&mut landing, 0.9),
        median_landing_error_m: median(landing),
        median_strike_error_m: median(strike_err),
        median_strike_time_error_ms: median(strike_t),
        strike_within_2sigma: (!strike_d2.is_empty()).then(|| {
            strike_d2.iter().filter(|d| **d <= 4.0).count() as f64 / strike_d2.len() as f64
        }),
        strike_mahalanobis2_median: median(strike_d2),
        misses,
        misses_reachable,
        unreachable_reasons,
        limit_violations: records.iter().map(|r| r.limit_violations).sum(),
        trials_with_violations: records.iter().filter(|r| r.limit_violations > 0).count(),
        stall_steps: records
            .iter()
            .map(|r| r.limits.stall_steps.iter().sum::<u64>())
            .sum(),
        min_travel_margin: min_margin,
        max_speed_ratio: max_ratio,
        sim_time_s,
        trial_wall_time_s: trial_wall,
        realtime_factor_per_core: if trial_wall > 0.0 {
            sim_time_s / trial_wall
        } else {
            0.0
        },
        wall_time_s,
        realtime_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            0.0
        },
        threads,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_quantiles_and_rates() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(Vec::new()), None);
        let mut v = vec![0.0, 10.0];
        assert_eq!(quantile(&mut v, 0.9), Some(9.0));
        assert_eq!(rate(1, 0), 0.0);
    }
}
