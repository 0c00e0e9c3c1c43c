//! The `margin` strategy (ours, beyond the papers): among the candidates that pass every
//! check, and a stage-2 refinement around the best of them, the one with the largest
//! robustness margin — the weakest of its time slack, its
//! clearance from the axis limits and how little its landing point moves for a given strike
//! error (`docs/strike.md`, "The margin strategy").
//!
//! ```text
//! M = min( s_t / τ_t ,  q / τ_q ,  ε_L / ΔL )
//! s_t = t_left − t_min                                   time slack, s
//! q   = min_i (min(p_i − p_i,min, p_i,max − p_i) − v_i²/(2 a_i,max)) / (p_i,max − p_i,min)
//! ΔL  = sqrt( (|s_T| δ_s / Nᵀ(V − I))² + (‖J_v ∂O/∂I‖₂ δ_v)² )
//! s_T = J_p I + J_v (∂O/∂I) a_in                         landing shift per s of contact delay
//! ```
//!
//! `t_min` the per-axis bound from the current state, `p_i` the strike pose and `v_i` the
//! paddle velocity per axis (0 for the wrist), I and a_in the incoming ball's velocity and
//! acceleration there, V and N the paddle's velocity and normal, ∂O/∂I = I₃ − (1+ε)NNᵀ −
//! κ(I₃ − NNᵀ) the racket map's (`racket.rs`), J_v = ∂(x_L, y_L)/∂v0 the outgoing solver's
//! landing sensitivities ([`ExactShot::landing_jacobian`](super::ExactShot)) and
//! J_p = ∂(x_L, y_L)/∂p_h = [I₂ | −v_L,xy/v_L,z] (the flight is invariant to a horizontal
//! shift, and a higher start is a later landing at the landing velocity). A paddle position
//! error δ_s along its normal moves the contact by δ_s / Nᵀ(V − I) in time; an error δ_v of
//! the predicted incoming velocity moves the outgoing one by (∂O/∂I) δ_v.

#![cfg_attr(not(feature = "margin"), allow(dead_code, unused_imports))]

use super::candidates::{CandidateList, MAX_CANDIDATES, points_along};
use super::error::{StrikeError, check_finite};
use super::feasibility::{Ctx, Deepest, Refusal, Shot};
use super::outgoing::exact::landing_with_jacobian;
use super::su_select::steps_between;
use super::tables::{MAX_STAGE2, Stage2Row, Strike, StrikeSource, StrikeTables};
use crate::math::{Mat3, Real, Vec3, lit};
use crate::predict::RobotBounce;
use crate::robot::AXES;

/// The scales of the margin (see the module docs), all > 0. The defaults are derived on the
/// training half of the rally states (`pingpong_sim::region::derive_margin_scales`,
/// `docs/strike.md`, "The margin strategy"): δ_s, δ_v the measured median strike errors,
/// τ_t, τ_q, ε_L the medians of their terms over the training candidates.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MarginParams<T: Real> {
    /// τ_t: the time slack that counts as one unit of margin, s (default 0.366).
    pub time_scale_s: T,
    /// τ_q: the travel clearance (fraction of an axis's travel) that counts as one unit
    /// (default 0.097).
    pub travel_scale: T,
    /// ε_L: the landing shift that counts as one unit, m (default 0.0252).
    pub landing_tol_m: T,
    /// δ_s: the paddle position error along its normal, m (default 0.6 mm).
    pub strike_error_m: T,
    /// δ_v: the error of the predicted incoming velocity, m/s (default 0.057).
    pub velocity_error_mps: T,
    /// Stage 2: points placed evenly inside (p_{j−1}, p_{j+1}) around the stage-1
    /// candidate j of the largest margin, at p_{j−1} + k (p_{j+1} − p_{j−1}) / (n + 1),
    /// k = 1 … n (default 4, none on a stage-1 point; 0: no refinement; at most
    /// [`MAX_STAGE2`]).
    pub stage2_points: usize,
}

impl<T: Real> Default for MarginParams<T> {
    fn default() -> Self {
        Self {
            time_scale_s: lit(0.366),
            travel_scale: lit(0.097),
            landing_tol_m: lit(0.0252),
            strike_error_m: lit(0.0006),
            velocity_error_mps: lit(0.057),
            stage2_points: 4,
        }
    }
}

impl<T: Real> MarginParams<T> {
    pub(crate) fn validate(&self) -> Result<(), StrikeError> {
        for v in [
            self.time_scale_s,
            self.travel_scale,
            self.landing_tol_m,
            self.strike_error_m,
            self.velocity_error_mps,
        ] {
            check_finite(v, "margin scale is NaN or infinite")?;
            if v <= T::zero() {
                return Err(StrikeError::InvalidInput("margin scales must be > 0"));
            }
        }
        if self.stage2_points > MAX_STAGE2 {
            return Err(StrikeError::InvalidInput(
                "margin stage2_points must be at most MAX_STAGE2 (16)",
            ));
        }
        Ok(())
    }
}

/// A point's margin terms (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MarginScore<T: Real> {
    /// s_t, s.
    pub time_slack_s: T,
    /// q, fraction of the travel (negative: the run-up or the braking does not fit).
    pub travel_clearance: T,
    /// ΔL, m.
    pub landing_shift_m: T,
    /// M = min(s_t/τ_t, q/τ_q, ε_L/ΔL).
    pub margin: T,
}

/// The largest singular value of the 2×3 matrix with rows `a`, `b`.
fn norm2x3<T: Real>(a: &Vec3<T>, b: &Vec3<T>) -> T {
    let (p, q, r) = (a.dot(a), a.dot(b), b.dot(b));
    let half = lit::<T>(0.5);
    let m = (p + r) * half;
    let d = (p - r) * half;
    (m + (d * d + q * q).sqrt()).max(T::zero()).sqrt()
}

/// The margin of a checked strike `s` with its outgoing answer `shot`.
pub(crate) fn score<T: Real>(
    ctx: &Ctx<'_, T>,
    p: &MarginParams<T>,
    s: &Strike<T>,
    shot: &Shot<T>,
) -> Result<MarginScore<T>, StrikeError> {
    let slack = s.time_left_s - s.min_time_s;
    // Travel clearance, with the run-up and the braking distance of the strike velocity.
    let pose = s.pose();
    let v = s.paddle.velocity;
    let vel = [v.x, v.y, v.z, T::zero(), T::zero()];
    let two = lit::<T>(2.0);
    let mut q = lit::<T>(1e30);
    for i in 0..AXES {
        let (Some(x), Some(vi), Some(lim)) =
            (pose.get(i), vel.get(i), ctx.robot.limits.axes.get(i))
        else {
            continue;
        };
        let span = lim.max - lim.min;
        let room = (*x - lim.min).min(lim.max - *x) - *vi * *vi / (two * lim.acc_max);
        q = q.min(room / span);
    }
    // The landing sensitivities: the solver's, or one flight with them for the paper's
    // velocity.
    let (v_land, jac): (Vec3<T>, Mat3<T>) = match shot.landing_jacobian {
        Some(j) => j,
        None => {
            let (landing, jac) = landing_with_jacobian(
                &s.ball.pos,
                &s.outgoing_velocity,
                &ctx.physics,
                &ctx.params.exact.flight,
            )?;
            (landing.velocity, jac)
        }
    };
    if v_land.z >= T::zero() {
        return Err(StrikeError::Infeasible(
            "the return does not descend at landing",
        ));
    }
    let (jx, jy) = (
        Vec3::new(jac.m11, jac.m12, jac.m13),
        Vec3::new(jac.m21, jac.m22, jac.m23),
    );
    let n = s.paddle.normal;
    let racket = &ctx.params.racket;
    let nn = n * n.transpose();
    let eye = Mat3::identity();
    // ∂O/∂I of the racket map O = I + (1+ε)NNᵀ(V − I) + κ(I₃ − NNᵀ)(V − I).
    let d_o = eye - nn * (T::one() + racket.restitution) - (eye - nn) * racket.grip;
    let i_in = s.ball.vel;
    let a_in = ctx.physics.accel(&i_in, &s.ball.spin);
    let do_a = d_o * a_in;
    let jp_i = (
        i_in.x - v_land.x * i_in.z / v_land.z,
        i_in.y - v_land.y * i_in.z / v_land.z,
    );
    let s_t = (jp_i.0 + jx.dot(&do_a), jp_i.1 + jy.dot(&do_a));
    let closing = n.dot(&(v - i_in));
    if closing <= T::zero() {
        return Err(StrikeError::Infeasible(
            "the ball does not approach the face",
        ));
    }
    let shift_s = (s_t.0 * s_t.0 + s_t.1 * s_t.1).sqrt() * p.strike_error_m / closing;
    let d_ot = d_o.transpose();
    let shift_v = norm2x3(&(d_ot * jx), &(d_ot * jy)) * p.velocity_error_mps;
    let shift = (shift_s * shift_s + shift_v * shift_v).sqrt();
    let landing_term = if shift > T::zero() {
        p.landing_tol_m / shift
    } else {
        lit::<T>(1e30)
    };
    let margin = (slack / p.time_scale_s)
        .min(q / p.travel_scale)
        .min(landing_term);
    Ok(MarginScore {
        time_slack_s: slack,
        travel_clearance: q,
        landing_shift_m: shift,
        margin,
    })
}

/// The start of the next exact solve: the linear extrapolation of the two last solutions at
/// evenly spaced points (`[last, before]`), or the last one.
fn extrapolate<T: Real>(last: &[Option<Vec3<T>>; 2]) -> Option<Vec3<T>> {
    match last {
        [Some(a), Some(b)] => Some(*a + (*a - *b)),
        [Some(a), None] => Some(*a),
        _ => None,
    }
}

/// The largest margin of `scored` (ties: the earlier point).
fn best<T: Real>(scored: &[Option<(T, Strike<T>)>]) -> Option<(usize, T)> {
    let mut best: Option<(usize, T)> = None;
    for (j, s) in scored.iter().enumerate() {
        if let Some((m, _)) = s
            && best.is_none_or(|(_, b)| *m > b)
        {
            best = Some((j, *m));
        }
    }
    best
}

/// The margin strategy: every candidate that passed the position checks is fully checked
/// and scored (stage 1); around the stage-1 candidate of the largest margin,
/// `stage2_points` points inside its path neighbours' interval are checked and scored too
/// (stage 2); the planner checks the scored points of both stages by decreasing margin
/// (ties: stage 2, then the earlier point) until one passes.
pub(crate) fn margin_select<T: Real>(
    ctx: &Ctx<'_, T>,
    p: &MarginParams<T>,
    cands: &CandidateList<T>,
    bounce: &RobotBounce<T>,
    tables: &mut StrikeTables<T>,
) -> Result<Strike<T>, StrikeError> {
    let mut scored: [Option<(T, Strike<T>)>; MAX_CANDIDATES] = [None; MAX_CANDIDATES];
    let mut deepest = Deepest::default();
    // The exact solutions at the two previous candidates: the next solve starts from their
    // linear extrapolation (the candidates are evenly spaced along the path).
    let mut last: [Option<Vec3<T>>; 2] = [None, None];
    let rows = tables.stage1.as_mut_slice();
    for ((j, c), slot) in cands.as_slice().iter().enumerate().zip(scored.iter_mut()) {
        let Some(row) = rows.get_mut(j) else {
            continue;
        };
        if let Err(e) = row.status {
            let passed = e == StrikeError::Infeasible("the strike time has passed");
            deepest.note(Refusal::at(if passed { 0 } else { 1 })(e));
            last = [None, None];
            continue;
        }
        let result = ctx
            .check_full_shot(c, StrikeSource::Stage1(j), extrapolate(&last))
            .and_then(|(s, shot)| {
                let m = score(ctx, p, &s, &shot).map_err(Refusal::at(2))?;
                Ok((s, shot, m))
            });
        match result {
            Ok((s, shot, m)) => {
                row.margin = Some(m);
                *slot = Some((m.margin, s));
                let [prev, _] = last;
                last = if shot.landing_jacobian.is_some() {
                    [Some(s.outgoing_velocity), prev]
                } else {
                    [None, None]
                };
            }
            Err(r) => {
                row.status = Err(r.err);
                deepest.note(r);
                last = [None, None];
            }
        }
    }
    // Stage 2 around the best stage-1 candidate j: n points inside (p_{j−1}, p_{j+1}).
    let mut scored2: [Option<(T, Strike<T>)>; MAX_STAGE2] = [None; MAX_STAGE2];
    let list = cands.as_slice();
    if let Some((j, _)) = best(&scored)
        && p.stage2_points > 0
        && let (Some(lo), Some(hi)) = (
            list.get(j.saturating_sub(1)).or(list.get(j)),
            list.get(j + 1).or(list.get(j)),
        )
    {
        let n = p.stage2_points;
        let mut alongs = [T::zero(); MAX_STAGE2];
        let span = hi.along_m - lo.along_m;
        for (k, a) in alongs.iter_mut().take(n).enumerate() {
            *a = lo.along_m + span * lit::<T>((k + 1) as f64) / lit::<T>((n + 1) as f64);
        }
        let rollout = &ctx.params.candidates.rollout;
        let steps = steps_between(lo.t_s, hi.t_s, rollout.dt_s, rollout.max_steps);
        let mut pts = CandidateList::new();
        points_along(
            &lo.point(),
            bounce.touch.y,
            alongs.get(..n).unwrap_or(&[]),
            ctx.model,
            rollout.dt_s,
            steps,
            &mut pts,
        );
        let mut last: [Option<Vec3<T>>; 2] = [None, None];
        for (i, (c, slot)) in pts.as_slice().iter().zip(scored2.iter_mut()).enumerate() {
            let result = ctx
                .check_full_shot(c, StrikeSource::Stage2(i), extrapolate(&last))
                .and_then(|(s, shot)| {
                    let m = score(ctx, p, &s, &shot).map_err(Refusal::at(2))?;
                    Ok((s, shot, m))
                });
            let (margin, status) = match result {
                Ok((s, shot, m)) => {
                    *slot = Some((m.margin, s));
                    let [prev, _] = last;
                    last = if shot.landing_jacobian.is_some() {
                        [Some(s.outgoing_velocity), prev]
                    } else {
                        [None, None]
                    };
                    (Some(m), Ok(()))
                }
                Err(r) => {
                    deepest.note(r);
                    last = [None, None];
                    (None, Err(r.err))
                }
            };
            // Capacities are equal: the push cannot fail.
            let _ = tables.stage2.push(Stage2Row {
                candidate: *c,
                energy: None,
                distance: None,
                margin,
                status,
            });
        }
    }
    // By decreasing margin over both stages, the planner last (bounded by the points).
    for _ in 0..(MAX_CANDIDATES + MAX_STAGE2) {
        let (b1, b2) = (best(&scored), best(&scored2));
        let stage2 = match (b1, b2) {
            (_, None) => false,
            (None, Some(_)) => true,
            (Some((_, m1)), Some((_, m2))) => m2 >= m1,
        };
        let (pool, j) = match (stage2, b1, b2) {
            (true, _, Some((j, _))) => (&mut scored2[..], j),
            (false, Some((j, _)), _) => (&mut scored[..], j),
            _ => break,
        };
        let Some((_, s)) = pool.get_mut(j).and_then(Option::take) else {
            break;
        };
        match ctx.check_planner(&s) {
            Ok(()) => return Ok(s),
            Err(r) => {
                deepest.note(r);
                let status = Err(r.err);
                if stage2 {
                    if let Some(row) = tables.stage2.as_mut_slice().get_mut(j) {
                        row.status = status;
                    }
                } else if let Some(row) = tables.stage1.as_mut_slice().get_mut(j) {
                    row.status = status;
                }
            }
        }
    }
    Err(deepest.err_or(StrikeError::Infeasible(
        "no candidate on the post-bounce path",
    )))
}
