//! Su's two-stage fuzzy decision (sections 4.2 and 5; eqs 8-10, 17-21) over the
//! candidates, with the feasibility checks: its parameters, the stage-2 weights, the
//! selection.

use super::candidates::{CandidateList, MAX_CANDIDATES, points_along};
use super::error::{StrikeError, check_finite};
use super::feasibility::{Ctx, Deepest, Refusal};
use super::fuzzy::fuzzy_decide;
use super::region::{EnergyReading, RegionPenalty, energy_criteria};
use super::request::OutgoingMethod;
use super::tables::{MAX_STAGE2, Stage2Row, Strike, StrikeSource, StrikeTables};

use crate::math::{Real, Vec3, lit};
use crate::predict::RobotBounce;
use crate::robot::GantryLimits;

/// The stage-2 weights from the joint ranges (Su, eq. 21):
/// `(k7/(V_y,max − V_y,min), k8/(θ_p,max − θ_p,min), k9/(θ_s,max − θ_s,min))`, with the Y
/// rail's speed range `2·vel_max` and the P and S travels.
pub fn stage2_weights<T: Real>(limits: &GantryLimits<T>, k: &[T; 3]) -> [T; 3] {
    let [k7, k8, k9] = *k;
    let (y, p, s) = (limits.y(), limits.p(), limits.s());
    // Su, eq. 21.
    [
        k7 / (y.vel_max + y.vel_max),
        k8 / (p.max - p.min),
        k9 / (s.max - s.min),
    ]
}

/// The parameters of Su's two-stage fuzzy decision (the optimal region is
/// [`SelectParams::region`], shared with the scoring of every strategy).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FuzzyParams<T: Real> {
    /// The form of eq 9.
    pub penalty: RegionPenalty,
    /// k_1 … k_6 of eq 10 (default 1).
    pub k_stage1: [T; 6],
    /// n, the number of points of U2, evenly spaced in [p_{j−1}, p_{j+1}] (default 5;
    /// 1 … [`MAX_STAGE2`]).
    pub stage2_points: usize,
    /// k_7 … k_9 of eq 21 (default 1).
    pub k_stage2: [T; 3],
    /// The reading of eqs 18-19.
    pub reading: EnergyReading,
}

impl<T: Real> Default for FuzzyParams<T> {
    fn default() -> Self {
        Self {
            penalty: RegionPenalty::ExpMinusOne,
            k_stage1: [T::one(); 6],
            stage2_points: 5,
            k_stage2: [T::one(); 3],
            reading: EnergyReading::Mirror,
        }
    }
}

impl<T: Real> FuzzyParams<T> {
    /// Sets the reading of eqs 18-19.
    #[must_use]
    pub fn with_reading(mut self, reading: EnergyReading) -> Self {
        self.reading = reading;
        self
    }

    /// Sets the form of eq 9.
    #[must_use]
    pub fn with_penalty(mut self, penalty: RegionPenalty) -> Self {
        self.penalty = penalty;
        self
    }

    /// Sets the number of stage-2 points.
    #[must_use]
    pub fn with_stage2_points(mut self, n: usize) -> Self {
        self.stage2_points = n;
        self
    }

    pub(crate) fn validate(&self) -> Result<(), StrikeError> {
        if self.stage2_points == 0 || self.stage2_points > MAX_STAGE2 {
            return Err(StrikeError::InvalidInput(
                "stage2_points must be in 1 ..= MAX_STAGE2 (16)",
            ));
        }
        let ks = self.k_stage1.iter().chain(self.k_stage2.iter());
        for k in ks {
            check_finite(*k, "fuzzy weight k_i is NaN or infinite")?;
            if *k < T::zero() {
                return Err(StrikeError::InvalidInput("fuzzy weight k_i is negative"));
            }
        }
        if self.k_stage1.iter().all(|k| *k == T::zero())
            || self.k_stage2.iter().all(|k| *k == T::zero())
        {
            return Err(StrikeError::InvalidInput(
                "fuzzy weights k_i of a stage are all zero",
            ));
        }
        Ok(())
    }
}

/// Su's two-stage decision (sections 4.2 and 5; eqs 8-10, 17-21), with the checks.
pub(crate) fn fuzzy_select<T: Real>(
    ctx: &Ctx<'_, T>,
    f: &FuzzyParams<T>,
    cands: &CandidateList<T>,
    bounce: &RobotBounce<T>,
    tables: &mut StrikeTables<T>,
) -> Result<Strike<T>, StrikeError> {
    // ---- Stage 1 (Su, eqs 8-10): the feasible candidates against the optimal region.
    let mut feasible = [0usize; MAX_CANDIDATES];
    let mut m = 0;
    let mut deepest = Deepest::default();
    for (j, row) in tables.stage1.as_slice().iter().enumerate() {
        match row.status {
            Ok(()) => {
                if let Some(slot) = feasible.get_mut(m) {
                    *slot = j;
                    m += 1;
                }
            }
            Err(e) => {
                let passed = e == StrikeError::Infeasible("the strike time has passed");
                deepest.note(Refusal::at(if passed { 0 } else { 1 })(e));
            }
        }
    }
    let feasible = feasible.get(..m).unwrap_or(&[]);
    if feasible.is_empty() {
        return Err(deepest.err_or(StrikeError::Infeasible(
            "no candidate on the post-bounce path",
        )));
    }
    // F (eq 2), row-major: criterion i of feasible candidate k at [i·m + k].
    let mut crit = [T::zero(); 6 * MAX_CANDIDATES];
    for (k, &j) in feasible.iter().enumerate() {
        if let Some(row) = tables.stage1.get(j) {
            for (i, d) in row.region.criteria.iter().enumerate() {
                if let Some(slot) = crit.get_mut(i * m + k) {
                    *slot = *d;
                }
            }
        }
    }
    // Su, eq. 10.
    let weights = ctx.params.region.weights(&f.k_stage1);
    let mut dist = [T::zero(); MAX_CANDIDATES];
    let crit_used = crit.get(..6 * m).unwrap_or(&[]);
    let dist_used = dist.get_mut(..m).unwrap_or(&mut []);
    // Su, eqs 3-7.
    let best_k = fuzzy_decide(crit_used, 6, m, &weights, dist_used)?;
    let rows = tables.stage1.as_mut_slice();
    for (&j, d) in feasible.iter().zip(dist_used.iter()) {
        if let Some(row) = rows.get_mut(j) {
            row.distance = Some(*d);
        }
    }
    let j = feasible.get(best_k).copied().unwrap_or(0);
    tables.stage1_best = Some(j);

    // ---- Stage 2 (Su, section 4.2: the search interval [p_{j−1}, p_{j+1}]; section 5.2:
    // U2, n points evenly spaced in it).
    let list = cands.as_slice();
    let lo = list.get(j.saturating_sub(1)).or(list.get(j));
    let hi = list.get(j + 1).or(list.get(j));
    let mut stage2_err = Deepest::default();
    if let (Some(lo), Some(hi)) = (lo, hi) {
        let n = f.stage2_points;
        let mut alongs = [T::zero(); MAX_STAGE2];
        let span = hi.along_m - lo.along_m;
        for (i, a) in alongs.iter_mut().take(n).enumerate() {
            *a = if n > 1 {
                lo.along_m + span * lit::<T>(i as f64) / lit::<T>((n - 1) as f64)
            } else {
                list.get(j).map_or(lo.along_m, |c| c.along_m)
            };
        }
        let dt = ctx.params.candidates.rollout.dt_s;
        let steps = steps_between(lo.t_s, hi.t_s, dt, ctx.params.candidates.rollout.max_steps);
        let mut pts = CandidateList::new();
        let alongs = alongs.get(..n).unwrap_or(&[]);
        points_along(
            &lo.point(),
            bounce.touch.y,
            alongs,
            ctx.model,
            dt,
            steps,
            &mut pts,
        );
        match stage2(ctx, f, &pts, tables) {
            Ok(s) => return Ok(s),
            Err(r) => stage2_err = r,
        }
    }

    // ---- Fallback: the stage-1 candidates by increasing d_j, fully checked.
    let mut order = [(T::zero(), 0usize); MAX_CANDIDATES];
    for (o, (&j, d)) in order.iter_mut().zip(feasible.iter().zip(dist_used.iter())) {
        *o = (*d, j);
    }
    let order = order.get_mut(..m).unwrap_or(&mut []);
    order.sort_unstable_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(core::cmp::Ordering::Equal));
    for &(_, j) in order.iter() {
        let Some(c) = cands.get(j).copied() else {
            continue;
        };
        let result = ctx
            .check_full(&c, StrikeSource::Stage1(j), None)
            .and_then(|s| {
                ctx.check_planner(&s)?;
                Ok(s)
            });
        if let Some(row) = tables.stage1.as_mut_slice().get_mut(j) {
            row.status = result.map(|_| ()).map_err(|r| r.err);
        }
        match result {
            Ok(s) => return Ok(s),
            Err(r) => stage2_err.note(r),
        }
    }
    Err(stage2_err.err_or(StrikeError::Infeasible(
        "no candidate passes the reachability checks",
    )))
}

/// Steps of `dt` from `t0` to `t1` and a little more, capped.
pub(crate) fn steps_between<T: Real>(t0: T, t1: T, dt: T, cap: u32) -> usize {
    let n = ((t1 - t0) / dt).ceil() + lit::<T>(4.0);
    let cap_t = T::of_u64(u64::from(cap));
    let n = n.max(T::zero()).min(cap_t);
    // n is a small non-negative integer-valued scalar (at most `cap`, a `u32`): the
    // conversions are exact.
    n.as_u64() as usize
}

/// Stage 2 on the points `pts`: the full check, (F1, F2, F3), the decision with the
/// weights of eq 21; the planner on the winner, the next best when it refuses.
pub(crate) fn stage2<T: Real>(
    ctx: &Ctx<'_, T>,
    f: &FuzzyParams<T>,
    pts: &CandidateList<T>,
    tables: &mut StrikeTables<T>,
) -> Result<Strike<T>, Deepest> {
    let mut strikes: [Option<Strike<T>>; MAX_STAGE2] = [None; MAX_STAGE2];
    let mut deepest = Deepest::default();
    // Exact solutions at the last three points (equally spaced along the path): the next
    // point's solver starts from their extrapolation (quadratic, linear, or the last one),
    // which saves about a third of the flights (`docs/strike.md`).
    let mut last: [Option<Vec3<T>>; 3] = [None, None, None];
    let three = lit::<T>(3.0);
    for (i, (c, slot)) in pts.as_slice().iter().zip(strikes.iter_mut()).enumerate() {
        let guess = match last {
            [Some(a), Some(b), Some(c)] => Some((a - b) * three + c),
            [Some(a), Some(b), None] => Some(a + (a - b)),
            [Some(a), None, _] => Some(a),
            _ => None,
        };
        let result = ctx.check_full(c, StrikeSource::Stage2(i), guess);
        let exact = result
            .as_ref()
            .ok()
            .filter(|s| s.outgoing_method == OutgoingMethod::Exact)
            .map(|s| s.outgoing_velocity);
        let [a, b, _] = last;
        last = match exact {
            Some(v) => [Some(v), a, b],
            None => [None, None, None],
        };
        let energy = result.as_ref().ok().map(|s| {
            energy_criteria(
                &s.ball.vel,
                &s.outgoing_velocity,
                ctx.model.ball.mass_kg,
                ctx.params.racket.restitution,
                f.reading,
            )
        });
        if let Err(r) = result {
            deepest.note(r);
        }
        let _ = tables.stage2.push(Stage2Row {
            candidate: *c,
            energy,
            distance: None,
            margin: None,
            status: result.map(|_| ()).map_err(|r| r.err),
        });
        *slot = result.ok();
    }
    // Su, eq. 21.
    let weights = stage2_weights(&ctx.robot.limits, &f.k_stage2);
    // Decide, check the winner with the planner, drop it if refused (bounded by n).
    for _ in 0..MAX_STAGE2 {
        let mut idx = [0usize; MAX_STAGE2];
        let mut m = 0;
        for (i, s) in strikes.iter().enumerate() {
            if s.is_some()
                && let Some(slot) = idx.get_mut(m)
            {
                *slot = i;
                m += 1;
            }
        }
        if m == 0 {
            break;
        }
        // F of eq 20, row-major.
        let mut crit = [T::zero(); 3 * MAX_STAGE2];
        for (k, &i) in idx.iter().take(m).enumerate() {
            let e = tables
                .stage2
                .get(i)
                .and_then(|r| r.energy)
                .unwrap_or([T::zero(); 3]);
            for (r, v) in e.iter().enumerate() {
                if let Some(slot) = crit.get_mut(r * m + k) {
                    *slot = *v;
                }
            }
        }
        let mut dist = [T::zero(); MAX_STAGE2];
        let dist_used = dist.get_mut(..m).unwrap_or(&mut []);
        // Su, eqs 3-7 on V2 (eq 20).
        let best = fuzzy_decide(crit.get(..3 * m).unwrap_or(&[]), 3, m, &weights, dist_used)
            .map_err(|e| Deepest(Some(Refusal::at(2)(e))))?;
        let rows = tables.stage2.as_mut_slice();
        for (&i, d) in idx.iter().zip(dist_used.iter()) {
            if let Some(row) = rows.get_mut(i) {
                row.distance = Some(*d);
            }
        }
        let i = idx.get(best).copied().unwrap_or(0);
        let Some(s) = strikes.get(i).copied().flatten() else {
            break;
        };
        match ctx.check_planner(&s) {
            Ok(()) => return Ok(s),
            Err(r) => {
                deepest.note(r);
                if let Some(row) = tables.stage2.as_mut_slice().get_mut(i) {
                    row.status = Err(r.err);
                }
                if let Some(slot) = strikes.get_mut(i) {
                    *slot = None;
                }
            }
        }
    }
    if deepest.0.is_none() {
        deepest.note(Refusal::at(0)(StrikeError::Infeasible(
            "no stage-2 point on the path",
        )));
    }
    Err(deepest)
}
