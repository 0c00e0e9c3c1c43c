//! Yang, Zhang, Wang, Xu, "Design and Motion Control of a Ping Pong Robot", WCICA 2010:
//! paddle path (eqs 1-13), speed (eqs 14-20) and posture (eqs 21-22) planning, "paper mode".
//!
//! Everything is in the robot frame M (origin at the robot's end-line centre, X_M across the
//! table, Y_M toward the opponent); the path lies in the plane Z = [`YangParams::z_m`].
//! The paddle waits at O = (0, 0), meets the strike point P3 at `t_hit_s` and returns to O.
//!
//! The readings of the paper (errata, open cases) are those of `docs/planning-yang.md`.

use super::error::{PlanError, check_positive, check_range};
use super::path::{Path, Segment, SpeedPhase, SpeedProfile, TimeSample, Turn};
use crate::math::{Real, Vec2, Vec3, lit};

/// Sanity bound on every dimensional parameter and input (m, m/s, m/s², s): far beyond
/// any table, and small enough that no square overflows in `f32`.
const MAGNITUDE_LIMIT: f64 = 1.0e3;

/// The planner's constants. `Default` and [`YangParams::paper`] are the values of the
/// paper's section 4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YangParams<T: Real> {
    /// R1, m: strikes with `y3 <= R1` are abandoned, `|x3| < R1` are straight (§3.1, eq 3).
    pub r1_m: T,
    /// R2, m: radius of the first return arc, circle O2 (eq 8).
    pub r2_m: T,
    /// L1, m: length of the hit line before P3 (eqs 1, 3).
    pub l1_m: T,
    /// L2, m: length of the hit line after P3 (eqs 2, 7).
    pub l2_m: T,
    /// k: energy-loss coefficient of eq 14 (dimensionless).
    pub k: T,
    /// V_d, m/s: desired outgoing ball speed (eq 14).
    pub v_d_mps: T,
    /// V_l1, m/s: v_in for slow balls (eq 15).
    pub v_l1_mps: T,
    /// V_h1, m/s: v_in for fast balls (eq 15).
    pub v_h1_mps: T,
    /// V_l2, m/s: ball speed below which v_in = V_l1 (eq 15).
    pub v_l2_mps: T,
    /// V_h2, m/s: ball speed above which v_in = V_h1 (eq 15).
    pub v_h2_mps: T,
    /// V_T, m/s: half-width of the approach-speed band around v_hit (eq 19).
    pub v_t_mps: T,
    /// a_cc, m/s²: approach acceleration (eqs 17-18).
    pub acc_mps2: T,
    /// v_rtn2, m/s: speed on the last return arc P5→O (eq 20).
    pub v_rtn2_mps: T,
    /// θ_d, rad: desired outgoing direction in the X-Y plane, from +X_M (eq 21).
    pub theta_d_rad: T,
    /// Z, m: height of the path plane (§4; echoed in the plan).
    pub z_m: T,
    /// P, rad: paddle pitch, held fixed (§3.3; echoed in the plan).
    pub pitch_rad: T,
}

impl<T: Real> Default for YangParams<T> {
    fn default() -> Self {
        Self::paper()
    }
}

impl<T: Real> YangParams<T> {
    /// The paper's section 4 preset: R1 = R2 = L1 = 0.05 m, L2 = 0.15 m, k = 0.85,
    /// V_d = 2.4 m/s, V_l1 = 0, V_h1 = 1 m/s, V_l2 = 1.5 m/s, V_h2 = 5 m/s, V_T = 0.2 m/s,
    /// a_cc = 4.5 m/s², v_rtn2 = 1.8 m/s, θ_d = 90°, Z = 0.3 m, P = 0.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            r1_m: lit(0.05),
            r2_m: lit(0.05),
            l1_m: lit(0.05),
            l2_m: lit(0.15),
            k: lit(0.85),
            v_d_mps: lit(2.4),
            v_l1_mps: lit(0.0),
            v_h1_mps: lit(1.0),
            v_l2_mps: lit(1.5),
            v_h2_mps: lit(5.0),
            v_t_mps: lit(0.2),
            acc_mps2: lit(4.5),
            v_rtn2_mps: lit(1.8),
            theta_d_rad: T::frac_pi_2(),
            z_m: lit(0.3),
            pitch_rad: T::zero(),
        }
    }

    /// Sets the energy-loss coefficient k of eq 14.
    #[must_use]
    pub fn with_k(mut self, k: T) -> Self {
        self.k = k;
        self
    }

    /// Sets the approach acceleration a_cc, m/s².
    #[must_use]
    pub fn with_acc_mps2(mut self, acc_mps2: T) -> Self {
        self.acc_mps2 = acc_mps2;
        self
    }

    /// Refuses NaN/infinite values, non-positive lengths, speeds and acceleration, and
    /// orderings the equations need: `0 <= V_l1 <= V_h1`, `0 <= V_l2 < V_h2`, `V_T >= 0`,
    /// `k >= 0`, and `V_d − k·V_h1 − V_T > 0` (so that v_hit and v_ap are always > 0).
    pub fn validate(&self) -> Result<(), PlanError> {
        let lim = lit::<T>(MAGNITUDE_LIMIT);
        let z = T::zero();
        for (x, name) in [
            (self.r1_m, "r1_m"),
            (self.r2_m, "r2_m"),
            (self.l1_m, "l1_m"),
            (self.l2_m, "l2_m"),
        ] {
            check_positive(x, name)?;
            check_range(x, z, lim, name)?;
        }
        for (x, name) in [
            (self.v_d_mps, "v_d_mps"),
            (self.acc_mps2, "acc_mps2"),
            (self.v_rtn2_mps, "v_rtn2_mps"),
        ] {
            check_positive(x, name)?;
            check_range(x, z, lim, name)?;
        }
        check_range(self.k, z, lim, "k")?;
        check_range(self.v_l1_mps, z, lim, "v_l1_mps")?;
        check_range(self.v_h1_mps, self.v_l1_mps, lim, "v_h1_mps")?;
        check_range(self.v_l2_mps, z, lim, "v_l2_mps")?;
        check_range(self.v_h2_mps, self.v_l2_mps, lim, "v_h2_mps")?;
        if self.v_h2_mps <= self.v_l2_mps {
            return Err(PlanError::OutOfRange("v_h2_mps"));
        }
        check_range(self.v_t_mps, z, lim, "v_t_mps")?;
        for (x, name) in [
            (self.theta_d_rad, "theta_d_rad"),
            (self.z_m, "z_m"),
            (self.pitch_rad, "pitch_rad"),
        ] {
            check_range(x, -lim, lim, name)?;
        }
        // Lowest v_ap of eq 19 is V_d − k·V_h1 − V_T (eqs 14, 15): it must be positive.
        // (All finite here.)
        if self.v_d_mps - self.k * self.v_h1_mps - self.v_t_mps <= z {
            return Err(PlanError::OutOfRange("v_d_mps"));
        }
        Ok(())
    }
}

/// The strike mode of §3.1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YangMode {
    /// `y3 <= R1`: too close to (or behind) the X axis; no path.
    Abandon,
    /// `|x3| < R1`: the straight path O→P2→P3→P4→O along the ray O→P3 (fig 3a).
    Straight,
    /// `|x3| >= R1`: line O→P1, arc P1→P2, hit line P2→P4 along +Y, arcs P4→P5→O (fig 3b).
    Curved,
}

/// Why a plan's timing cannot be executed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Infeasibility {
    /// The mode is [`YangMode::Abandon`]: there is nothing to execute.
    Abandoned,
    /// Eq 16 gives `t_ap <= 0`: the hit line alone takes longer than `t_hit_s`.
    ApproachTimeNonPositive,
    /// Eq 18 has no real root, `t_ap² < 2S/a_cc`: the approach path cannot be covered in
    /// `t_ap` at acceleration a_cc (see [`YangPlan::acc_needed_mps2`]).
    AccelerationTooLow,
}

/// The full output of [`yang_plan`]: geometry, speeds, timing and posture, with every
/// intermediate value of the paper. Points are `(X_M, Y_M)` in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YangPlan<T: Real> {
    /// Strike mode (§3.1).
    pub mode: YangMode,
    /// Turning direction of the curved path: counter-clockwise for `x3 > 0`, clockwise
    /// (the mirror image) for `x3 < 0`; `None` unless curved.
    pub turn: Option<Turn>,

    /// P1, end of the approach line on the X axis (eq 5); curved only.
    pub p1: Option<Vec2<T>>,
    /// P2, start of the hit line (eq 1 straight; `(x3, r1)` curved).
    pub p2: Option<Vec2<T>>,
    /// P3, the strike point (input).
    pub p3: Vec2<T>,
    /// P3', the pre-strike point of eq 3; curved only.
    pub p3_pre: Option<Vec2<T>>,
    /// P4, end of the hit line (eq 2 straight, eq 7 curved).
    pub p4: Option<Vec2<T>>,
    /// P5, end of the first return arc (eq 11); curved only.
    pub p5: Option<Vec2<T>>,
    /// Centre of circle O1, the approach arc (eq 6); curved only.
    pub o1: Option<Vec2<T>>,
    /// Centre of circle O2, the first return arc (eq 9); curved only.
    pub o2: Option<Vec2<T>>,
    /// Centre of circle O3, the return half circle (eq 13); curved only.
    pub o3: Option<Vec2<T>>,
    /// r1, m (eq 4); curved only.
    pub r1_m: Option<T>,
    /// r2, m (eq 8); curved only.
    pub r2_m: Option<T>,
    /// r3, m (eq 12); curved only.
    pub r3_m: Option<T>,
    /// θ1, rad: inclination of O→P3 (eqs 1-2); straight only.
    pub theta1_rad: Option<T>,
    /// θ2, rad: inclination of O→O2 (eq 10); curved only.
    pub theta2_rad: Option<T>,
    /// The path as named segments (empty when abandoned). See [`YangPlan::path`].
    pub segments: Path<T>,

    /// Remaining time to the strike, s (input).
    pub t_hit_s: T,
    /// |v3|, the predicted ball speed at P3, m/s.
    pub ball_speed_mps: T,
    /// v_in, m/s (eq 15, continuous form).
    pub v_in_mps: T,
    /// v_hit, m/s: paddle speed on P2→P4 (eq 14).
    pub v_hit_mps: T,
    /// S, m: approach path length O→P2 (eq 17).
    pub s_approach_m: Option<T>,
    /// t_ap, s: approach time (eq 16).
    pub t_ap_s: Option<T>,
    /// 2S/t_ap², m/s²: the least a_cc for which eq 18 has a real root (`None` if t_ap ≤ 0).
    pub acc_needed_mps2: Option<T>,
    /// t1, s: acceleration time (eq 18); `None` when the timing is infeasible.
    pub t1_s: Option<T>,
    /// a_cc·t1, m/s: the approach speed before the clamp of eq 19.
    pub v_ap_unclamped_mps: Option<T>,
    /// v_ap, m/s: the approach speed (eq 19).
    pub v_ap_mps: Option<T>,
    /// v_rtn1, m/s: speed on P4→P5 (eq 20); curved only.
    pub v_rtn1_mps: Option<T>,
    /// v_rtn2, m/s: speed on P5→O (curved) or on P4→O (straight).
    pub v_rtn2_mps: T,
    /// `true` when the plan can be executed (then `infeasibility` is `None`).
    pub feasible: bool,
    /// Why not, when `feasible` is `false`.
    pub infeasibility: Option<Infeasibility>,
    /// The speed profile along [`YangPlan::segments`]; `Some` exactly when feasible.
    pub profile: Option<SpeedProfile<T>>,
    /// Time the profile reaches P3, s. Equal to `t_hit_s` unless eq 19 clamped v_ap.
    pub t_p3_s: Option<T>,
    /// Time the profile is back at O, s.
    pub duration_s: Option<T>,

    /// θ_xy, rad: direction of the ball's velocity in the X-Y plane (eq 22 with atan2).
    pub theta_xy_rad: T,
    /// θ_s, rad: paddle yaw (S axis), the paddle normal measured from +Y_M (eq 21).
    pub theta_s_rad: T,
    /// P, rad: paddle pitch, held at [`YangParams::pitch_rad`].
    pub pitch_rad: T,
    /// Z, m: height of the path plane, [`YangParams::z_m`].
    pub z_m: T,
}

impl<T: Real> YangPlan<T> {
    /// The path to sample by arc length (empty when abandoned).
    pub fn path(&self) -> &Path<T> {
        &self.segments
    }

    /// Position and velocity at `t_s` after planning time; `None` unless feasible.
    ///
    /// The paddle accelerates from rest at a_cc up to v_ap on the approach, then moves at
    /// v_hit on P2→P4, v_rtn1 on P4→P5 and v_rtn2 on P5→O (P4→O straight); the speed (and,
    /// at P4 of the straight path, the direction) jumps at the joints, the paper's
    /// idealisation. Before 0: O at rest; past `duration_s`: O at rest.
    pub fn sample_at_time(&self, t_s: T) -> Option<TimeSample<T>> {
        let profile = self.profile.as_ref()?;
        self.segments.sample_at_time(profile, t_s)
    }
}

/// Lengths the speed plan needs, from the geometry.
struct Lengths<T> {
    /// S, O→P2 along the path.
    approach: T,
    /// |P2P3|.
    p2p3: T,
    /// |P2P4|.
    hit: T,
    /// P4→P5 (curved only).
    rtn1: Option<T>,
    /// P5→O (curved) or P4→O (straight).
    rtn2: T,
}

/// Plans a strike at `strike_xy` = P3 (robot frame M, m), `t_hit_s` from now, with the
/// predicted ball velocity `ball_velocity` at P3 (m/s, frame M), by Yang 2010.
///
/// Errors: the parameters fail [`YangParams::validate`], or an input is NaN/infinite,
/// `t_hit_s <= 0`, or a magnitude exceeds 1000 (m, m/s, s) → [`PlanError::InvalidInput`].
/// An abandoned strike or an infeasible timing is a valid plan (`feasible = false`).
pub fn yang_plan<T: Real>(
    strike_xy: Vec2<T>,
    t_hit_s: T,
    ball_velocity: Vec3<T>,
    params: &YangParams<T>,
) -> Result<YangPlan<T>, PlanError> {
    params.validate()?;
    check_input(strike_xy, t_hit_s, ball_velocity)?;
    let p = params;
    let half = lit::<T>(0.5);

    // Speed of the ball and posture depend on the ball only.
    let ball_speed = ball_velocity.norm();
    let v_in = incoming_speed(ball_speed, p);
    let v_hit = p.v_d_mps - p.k * v_in; // Yang 2010, eq. 14
    let theta_xy = ball_velocity.y.atan2(ball_velocity.x); // Yang 2010, eq. 22 (atan2, v_x3)
    let theta_s = (theta_xy + p.theta_d_rad) * half; // Yang 2010, eq. 21

    let mut plan = YangPlan {
        mode: YangMode::Abandon,
        turn: None,
        p1: None,
        p2: None,
        p3: strike_xy,
        p3_pre: None,
        p4: None,
        p5: None,
        o1: None,
        o2: None,
        o3: None,
        r1_m: None,
        r2_m: None,
        r3_m: None,
        theta1_rad: None,
        theta2_rad: None,
        segments: Path::new(),
        t_hit_s,
        ball_speed_mps: ball_speed,
        v_in_mps: v_in,
        v_hit_mps: v_hit,
        s_approach_m: None,
        t_ap_s: None,
        acc_needed_mps2: None,
        t1_s: None,
        v_ap_unclamped_mps: None,
        v_ap_mps: None,
        v_rtn1_mps: None,
        v_rtn2_mps: p.v_rtn2_mps,
        feasible: false,
        infeasibility: Some(Infeasibility::Abandoned),
        profile: None,
        t_p3_s: None,
        duration_s: None,
        theta_xy_rad: theta_xy,
        theta_s_rad: theta_s,
        pitch_rad: p.pitch_rad,
        z_m: p.z_m,
    };

    let mode = select_mode(strike_xy, p);
    plan.mode = mode;
    let lengths = match mode {
        YangMode::Abandon => return Ok(plan),
        YangMode::Straight => straight_geometry(&mut plan, p)?,
        YangMode::Curved => curved_geometry(&mut plan, p)?,
    };
    plan_speeds(&mut plan, &lengths, p)?;
    Ok(plan)
}

/// NaN/infinite or absurd inputs are refused.
fn check_input<T: Real>(strike_xy: Vec2<T>, t_hit_s: T, v: Vec3<T>) -> Result<(), PlanError> {
    let lim = lit::<T>(MAGNITUDE_LIMIT);
    let ok = |x: T| x.is_finite() && x.abs() <= lim;
    if !(ok(strike_xy.x) && ok(strike_xy.y)) {
        return Err(PlanError::InvalidInput("strike_xy"));
    }
    if !(ok(t_hit_s) && t_hit_s > T::zero()) {
        return Err(PlanError::InvalidInput("t_hit_s"));
    }
    if !(ok(v.x) && ok(v.y) && ok(v.z)) {
        return Err(PlanError::InvalidInput("ball_velocity"));
    }
    Ok(())
}

/// §3.1: abandon if `y3 <= R1` (the paper's `|y3| < R1`, with `y3 = R1` and `y3 < −R1`
/// read as abandon too), straight if `|x3| < R1`, curved otherwise.
fn select_mode<T: Real>(p3: Vec2<T>, p: &YangParams<T>) -> YangMode {
    // Inputs are finite here (check_input), so `<=` is the complement of `>`.
    if p3.y <= p.r1_m {
        YangMode::Abandon
    } else if p3.x.abs() < p.r1_m {
        YangMode::Straight
    } else {
        YangMode::Curved
    }
}

/// v_in from the ball speed (Yang 2010, eq. 15, with the middle branch's missing `+V_l1`).
fn incoming_speed<T: Real>(ball_speed: T, p: &YangParams<T>) -> T {
    if ball_speed < p.v_l2_mps {
        p.v_l1_mps
    } else if ball_speed <= p.v_h2_mps {
        // Yang 2010, eq. 15 (middle branch + V_l1; V_h2 > V_l2 by validate()).
        p.v_l1_mps
            + (p.v_h1_mps - p.v_l1_mps) * (ball_speed - p.v_l2_mps) / (p.v_h2_mps - p.v_l2_mps)
    } else {
        p.v_h1_mps
    }
}

fn push<T: Real>(path: &mut Path<T>, seg: Segment<T>) -> Result<(), PlanError> {
    path.push(seg)
        .map_err(|_| PlanError::Infeasible("path capacity"))
}

/// Straight mode (fig 3a): O→P2, P2→P3, P3→P4 along the ray O→P3, then P4→O.
fn straight_geometry<T: Real>(
    plan: &mut YangPlan<T>,
    p: &YangParams<T>,
) -> Result<Lengths<T>, PlanError> {
    let p3 = plan.p3;
    let theta1 = p3.y.atan2(p3.x); // Yang 2010, eqs. 1-2: θ1 = inclination of O→P3
    let (s1, c1) = theta1.sin_cos();
    let u = Vec2::new(c1, s1);
    let p2 = p3 - u * p.l1_m; // Yang 2010, eq. 1
    let p4 = p3 + u * p.l2_m; // Yang 2010, eq. 2
    let o = Vec2::zeros();

    let mut path = Path::new();
    let approach = Segment::line("O-P2", o, p2);
    // |OP3| = L1 exactly leaves no approach line: it is left out.
    if approach.length_m > T::zero() {
        push(&mut path, approach)?;
    }
    let hit_a = Segment::line("P2-P3", p2, p3);
    let hit_b = Segment::line("P3-P4", p3, p4);
    let back = Segment::line("P4-O", p4, o); // fig 3a: straight return
    push(&mut path, hit_a)?;
    push(&mut path, hit_b)?;
    push(&mut path, back)?;

    plan.theta1_rad = Some(theta1);
    plan.p2 = Some(p2);
    plan.p4 = Some(p4);
    plan.segments = path;
    Ok(Lengths {
        approach: approach.length_m,
        p2p3: hit_a.length_m,
        hit: hit_a.length_m + hit_b.length_m,
        rtn1: None,
        rtn2: back.length_m,
    })
}

/// Curved mode (fig 3b): line O→P1, quarter arc P1→P2 on O1, hit line P2→P4 along +Y,
/// arc P4→P5 on O2, half circle P5→O on O3. Counter-clockwise for `x3 > 0`, the mirror
/// image (clockwise) for `x3 < 0`.
fn curved_geometry<T: Real>(
    plan: &mut YangPlan<T>,
    p: &YangParams<T>,
) -> Result<Lengths<T>, PlanError> {
    let (x3, y3) = (plan.p3.x, plan.p3.y);
    let z = T::zero();
    let pi = T::pi();
    let half_pi = T::frac_pi_2();
    // |x3| >= R1 > 0 here, so the sign is never 0 (eqs 5, 9: |x3|/x3).
    let (sgn, turn) = if x3 > z {
        (T::one(), Turn::Ccw)
    } else {
        (-T::one(), Turn::Cw)
    };

    // Yang 2010, eq. 3
    let y3_pre = if y3 - p.l1_m > p.r1_m {
        y3 - p.l1_m
    } else {
        p.r1_m
    };
    let p3_pre = Vec2::new(x3, y3_pre);
    let r1 = x3.abs().min(y3_pre); // Yang 2010, eq. 4
    let p1 = Vec2::new(x3 - r1 * sgn, z); // Yang 2010, eq. 5
    let o1 = Vec2::new(p1.x, r1); // Yang 2010, eq. 6
    // §3.1: the arc is tangent to the X axis at P1 and to the line x = x3 at P2.
    let p2 = Vec2::new(x3, r1);
    let p4 = Vec2::new(x3, y3 + p.l2_m); // Yang 2010, eq. 7
    let r2 = if p4.x.abs() >= p.r2_m {
        p.r2_m
    } else {
        p4.x.abs()
    }; // Yang 2010, eq. 8
    let o2 = Vec2::new(p4.x - r2 * sgn, p4.y); // Yang 2010, eq. 9
    let theta2 = o2.y.atan2(o2.x); // Yang 2010, eq. 10 (= its three branches, y_o2 > 0)
    let (s2, c2) = theta2.sin_cos();
    let d5 = r2 + o2.norm();
    let p5 = Vec2::new(d5 * c2, d5 * s2); // Yang 2010, eq. 11: far intersection of O→O2 with O2
    let r3 = p5.norm() * lit::<T>(0.5); // Yang 2010, eq. 12 ("x_s" read as x5)
    let o3 = p5 * lit::<T>(0.5); // Yang 2010, eq. 13
    let o = Vec2::zeros();

    let mut path = Path::new();
    let line = Segment::line("O-P1", o, p1);
    // r1 = |x3| puts P1 at O (§3.1): the approach is the arc alone.
    if line.length_m > z {
        push(&mut path, line)?;
    }
    // P1 lies straight below O1 (radius angle −π/2); a quarter turn reaches P2.
    let arc1 = Segment::arc("P1-P2", o1, r1, -half_pi, sgn * half_pi);
    let hit_a = Segment::line("P2-P3", p2, plan.p3);
    let hit_b = Segment::line("P3-P4", plan.p3, p4);
    // P4 is at radius angle 0 (ccw) or π (cw) from O2; P5 at θ2.
    let start2 = if turn == Turn::Ccw { z } else { pi };
    let arc2 = Segment::arc("P4-P5", o2, r2, start2, theta2 - start2);
    // P5 is at radius angle θ2 from O3 (O3 = P5/2); half a turn reaches O.
    let arc3 = Segment::arc("P5-O", o3, r3, theta2, sgn * pi);
    for seg in [arc1, hit_a, hit_b, arc2, arc3] {
        push(&mut path, seg)?;
    }

    plan.turn = Some(turn);
    plan.p1 = Some(p1);
    plan.p2 = Some(p2);
    plan.p3_pre = Some(p3_pre);
    plan.p4 = Some(p4);
    plan.p5 = Some(p5);
    plan.o1 = Some(o1);
    plan.o2 = Some(o2);
    plan.o3 = Some(o3);
    plan.r1_m = Some(r1);
    plan.r2_m = Some(r2);
    plan.r3_m = Some(r3);
    plan.theta2_rad = Some(theta2);
    plan.segments = path;
    Ok(Lengths {
        approach: line.length_m + arc1.length_m,
        p2p3: hit_a.length_m,
        hit: hit_a.length_m + hit_b.length_m,
        rtn1: Some(arc2.length_m),
        rtn2: arc3.length_m,
    })
}

/// Speed planning (eqs 16-20) and the speed profile.
fn plan_speeds<T: Real>(
    plan: &mut YangPlan<T>,
    len: &Lengths<T>,
    p: &YangParams<T>,
) -> Result<(), PlanError> {
    let z = T::zero();
    let v_hit = plan.v_hit_mps; // > 0 by validate()
    let s = len.approach;
    plan.s_approach_m = Some(s);
    let t_ap = plan.t_hit_s - len.p2p3 / v_hit; // Yang 2010, eq. 16
    plan.t_ap_s = Some(t_ap);
    // Yang 2010, eq. 20 (the curved path's arc P4→P5 only).
    plan.v_rtn1_mps = len.rtn1.map(|_| (v_hit + p.v_rtn2_mps) * lit::<T>(0.5));

    // Inputs and parameters are finite and bounded here: no NaN reaches the comparisons.
    if t_ap <= z {
        plan.infeasibility = Some(Infeasibility::ApproachTimeNonPositive);
        return Ok(());
    }
    let two_s_over_a = (s + s) / p.acc_mps2;
    let t_ap2 = t_ap * t_ap;
    // Eq. 18 discriminant = 0; left out if t_ap² underflows (a sub-nanosecond t_ap).
    plan.acc_needed_mps2 = Some((s + s) / t_ap2).filter(|a| t_ap2 > z && a.is_finite());
    let disc = t_ap2 - two_s_over_a; // Yang 2010, eq. 18 (discriminant)
    if disc < z {
        plan.infeasibility = Some(Infeasibility::AccelerationTooLow);
        return Ok(());
    }
    // Yang 2010, eq. 18, rationalised: t_ap − √disc = (2S/a_cc)/(t_ap + √disc), no cancellation.
    let t1 = two_s_over_a / (t_ap + disc.sqrt());
    let v_raw = p.acc_mps2 * t1;
    // Yang 2010, eq. 19
    let v_ap = if v_raw < v_hit - p.v_t_mps {
        v_hit - p.v_t_mps
    } else if v_raw < v_hit + p.v_t_mps {
        v_raw
    } else {
        v_hit + p.v_t_mps
    };

    let mut profile = SpeedProfile::new();
    let mut add = |phase: SpeedPhase<T>| {
        profile
            .push(phase)
            .map_err(|_| PlanError::Infeasible("speed profile"))
    };
    add(SpeedPhase::accelerate(s, z, p.acc_mps2, v_ap))?; // §2.3: from rest up to v_ap
    add(SpeedPhase::constant(len.hit, v_hit))?; // §2.3: constant v_hit through P3
    if let (Some(l), Some(v)) = (len.rtn1, plan.v_rtn1_mps) {
        add(SpeedPhase::constant(l, v))?; // Yang 2010, eq. 20
    }
    add(SpeedPhase::constant(len.rtn2, p.v_rtn2_mps))?; // §3.2 (3)

    plan.t1_s = Some(t1);
    plan.v_ap_unclamped_mps = Some(v_raw);
    plan.v_ap_mps = Some(v_ap);
    plan.t_p3_s = Some(profile.time_at_length(s + len.p2p3));
    plan.duration_s = Some(profile.duration_s());
    plan.profile = Some(profile);
    plan.feasible = true;
    plan.infeasibility = None;
    Ok(())
}

#[cfg(test)]
#[path = "yang_tests.rs"]
mod tests;
