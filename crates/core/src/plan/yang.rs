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
mod tests {
    use super::*;
    use crate::math::to_f64;
    use crate::plan::path::{SegmentGeom, wrap_angle};
    use core::f64::consts::{FRAC_PI_2, PI};

    // ---------------------------------------------------------------- helpers

    fn v2<T: Real>(x: f64, y: f64) -> Vec2<T> {
        Vec2::new(lit(x), lit(y))
    }

    fn v3<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
        Vec3::new(lit(x), lit(y), lit(z))
    }

    fn f<T: Real>(x: T) -> f64 {
        to_f64(x)
    }

    fn opt<T: Real>(x: Option<T>) -> f64 {
        x.map_or(f64::NAN, to_f64)
    }

    fn pt<T: Real>(p: Option<Vec2<T>>) -> (f64, f64) {
        p.map_or((f64::NAN, f64::NAN), |p| (to_f64(p.x), to_f64(p.y)))
    }

    #[track_caller]
    fn close(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            (got - want).abs() <= tol,
            "{what}: got {got}, want {want} (tol {tol})"
        );
    }

    #[track_caller]
    fn close_pt(got: (f64, f64), want: (f64, f64), tol: f64, what: &str) {
        close(got.0, want.0, tol, what);
        close(got.1, want.1, tol, what);
    }

    fn seg_len<T: Real>(plan: &YangPlan<T>, name: &str) -> f64 {
        plan.segments
            .segment(name)
            .map_or(f64::NAN, |s| to_f64(s.length_m))
    }

    fn plan<T: Real>(
        x: f64,
        y: f64,
        t: f64,
        v: (f64, f64, f64),
        params: &YangParams<T>,
    ) -> YangPlan<T> {
        match yang_plan(v2(x, y), lit(t), v3(v.0, v.1, v.2), params) {
            Ok(p) => p,
            Err(e) => panic!("plan failed: {e}"),
        }
    }

    /// Example 1 of the paper (§4, fig 5).
    fn example1<T: Real>(k: f64) -> YangPlan<T> {
        plan(
            0.073,
            0.653,
            0.411,
            (0.087, -2.660, 1.692),
            &YangParams::paper().with_k(lit(k)),
        )
    }

    /// Example 2 of the paper (§4, fig 6).
    fn example2<T: Real>(k: f64) -> YangPlan<T> {
        plan(
            0.045,
            0.535,
            0.427,
            (0.096, -2.726, 1.621),
            &YangParams::paper().with_k(lit(k)),
        )
    }

    // ------------------------------------------------------ worked examples

    fn check_example1<T: Real>(tol: f64) {
        let e = example1::<T>(0.85);
        assert_eq!(e.mode, YangMode::Curved);
        assert_eq!(e.turn, Some(Turn::Ccw));
        close_pt(pt(e.p3_pre), (0.073, 0.603), tol, "P3'");
        close(opt(e.r1_m), 0.073, tol, "r1");
        close_pt(pt(e.p1), (0.0, 0.0), tol, "P1");
        close_pt(pt(e.o1), (0.0, 0.073), tol, "O1");
        close_pt(pt(e.p2), (0.073, 0.073), tol, "P2");
        close_pt(pt(e.p4), (0.073, 0.803), tol, "P4");
        close(opt(e.r2_m), 0.05, tol, "r2");
        close_pt(pt(e.o2), (0.023, 0.803), tol, "O2");
        close(opt(e.theta2_rad), 1.542162, tol, "theta2");
        close_pt(pt(e.p5), (0.024432, 0.852980), tol, "P5");
        close(opt(e.r3_m), 0.426665, tol, "r3");
        close_pt(pt(e.o3), (0.012216, 0.426490), tol, "O3 = P5/2");
        // r1 = |x3|: P1 = O and the approach line is absent.
        assert!(e.segments.segment("O-P1").is_none());
        let names: [&str; 5] = ["P1-P2", "P2-P3", "P3-P4", "P4-P5", "P5-O"];
        assert_eq!(e.segments.len(), names.len());
        for (seg, name) in e.segments.segments().iter().zip(names) {
            assert_eq!(seg.name, name);
        }
        close(seg_len(&e, "P1-P2"), 0.114668, tol, "arc P1P2");
        close(seg_len(&e, "P2-P3"), 0.580, tol, "P2P3");
        close(seg_len(&e, "P3-P4"), 0.150, tol, "P3P4");
        close(seg_len(&e, "P4-P5"), 0.077108, tol, "arc P4P5");
        close(seg_len(&e, "P5-O"), 1.340407, tol, "half circle P5O");
        close(f(e.ball_speed_mps), 3.153733, tol, "|v3|");
        close(f(e.v_in_mps), 0.472495, tol, "v_in");
        close(f(e.v_hit_mps), 1.998379, tol, "v_hit k=0.85");
        close(f(example1::<T>(1.0).v_hit_mps), 1.927505, tol, "v_hit k=1");
        close(f(e.theta_s_rad), 0.016348, tol, "theta_s");
        close(opt(e.v_rtn1_mps), (1.998379 + 1.8) / 2.0, tol, "v_rtn1");
        close(f(e.z_m), 0.3, tol, "Z");
        // Timing: infeasible at a_cc = 4.5 (needs about 15.7 m/s²).
        close(opt(e.s_approach_m), 0.114668, tol, "S");
        close(opt(e.t_ap_s), 0.411 - 0.580 / 1.998379, tol, "t_ap");
        assert!(!e.feasible);
        assert_eq!(e.infeasibility, Some(Infeasibility::AccelerationTooLow));
        assert_eq!(e.t1_s, None);
        assert_eq!(e.v_ap_mps, None);
        assert!(e.profile.is_none() && e.sample_at_time(lit(0.1)).is_none());
        close(opt(e.acc_needed_mps2), 15.7, 0.05, "a_cc needed");
        assert!(e.path().sample_at_length(lit(0.3)).is_some());
        // k = 1 is infeasible too.
        assert_eq!(
            example1::<T>(1.0).infeasibility,
            Some(Infeasibility::AccelerationTooLow)
        );
    }

    #[test]
    fn example1_f64() {
        check_example1::<f64>(1e-6);
    }

    #[test]
    fn example1_f32() {
        check_example1::<f32>(1e-5);
    }

    fn check_example2<T: Real>(tol: f64) {
        let e = example2::<T>(0.85);
        assert_eq!(e.mode, YangMode::Straight);
        assert_eq!(e.turn, None);
        close(opt(e.theta1_rad), 0.535f64.atan2(0.045), tol, "theta1");
        close_pt(pt(e.p2), (0.040809, 0.485176), tol, "P2");
        close_pt(pt(e.p4), (0.057572, 0.684472), tol, "P4");
        close(seg_len(&e, "O-P2"), 0.486889, tol, "|OP2|");
        close(seg_len(&e, "P2-P3"), 0.05, tol, "|P2P3|");
        close(seg_len(&e, "P3-P4"), 0.15, tol, "|P3P4|");
        close(seg_len(&e, "P4-O"), 0.536889 + 0.15, tol, "|P4O|");
        let names: [&str; 4] = ["O-P2", "P2-P3", "P3-P4", "P4-O"];
        assert_eq!(e.segments.len(), names.len());
        for (seg, name) in e.segments.segments().iter().zip(names) {
            assert_eq!(seg.name, name);
        }
        for absent in [e.p1, e.p3_pre, e.p5, e.o1, e.o2, e.o3] {
            assert!(absent.is_none());
        }
        assert!(e.r1_m.is_none() && e.r2_m.is_none() && e.r3_m.is_none() && e.theta2_rad.is_none());
        assert!(e.v_rtn1_mps.is_none());
        close(f(e.v_rtn2_mps), 1.8, tol, "v_rtn2");
        close(f(e.v_in_mps), 0.478000, tol, "v_in");
        close(f(e.v_hit_mps), 1.993700, tol, "v_hit k=0.85");
        close(f(example2::<T>(1.0).v_hit_mps), 1.922000, tol, "v_hit k=1");
        close(f(e.theta_s_rad), 0.017601, tol, "theta_s");
        close(opt(e.s_approach_m), 0.486889, tol, "S");
        assert!(!e.feasible);
        assert_eq!(e.infeasibility, Some(Infeasibility::AccelerationTooLow));
        assert_eq!(e.t1_s, None);
        close(opt(e.acc_needed_mps2), 6.0, 0.05, "a_cc needed");
        assert_eq!(
            example2::<T>(1.0).infeasibility,
            Some(Infeasibility::AccelerationTooLow)
        );
    }

    #[test]
    fn example2_f64() {
        check_example2::<f64>(1e-6);
    }

    #[test]
    fn example2_f32() {
        check_example2::<f32>(1e-5);
    }

    // -------------------------------------------------------- mode boundaries

    #[test]
    fn mode_boundaries() {
        let p = YangParams::<f64>::paper();
        let v = (0.0, -3.0, 1.0);
        let mode = |x: f64, y: f64| plan(x, y, 0.5, v, &p).mode;
        assert_eq!(mode(0.2, 0.05), YangMode::Abandon); // y3 = R1
        assert_eq!(mode(0.2, -0.3), YangMode::Abandon); // y3 < −R1 (paper silent)
        assert_eq!(mode(0.0, 0.0), YangMode::Abandon);
        assert_eq!(mode(0.0, -0.02), YangMode::Abandon); // |y3| < R1
        assert_eq!(mode(0.2, 0.05f64.next_up()), YangMode::Curved);
        assert_eq!(mode(0.0, 0.05f64.next_up()), YangMode::Straight);
        assert_eq!(mode(0.05, 0.6), YangMode::Curved); // |x3| = R1
        assert_eq!(mode(-0.05, 0.6), YangMode::Curved);
        assert_eq!(mode(0.05f64.next_down(), 0.6), YangMode::Straight);
        assert_eq!(mode(-0.05f64.next_down(), 0.6), YangMode::Straight);
        assert_eq!(mode(0.0, 0.6), YangMode::Straight);

        let a = plan(0.2, 0.05, 0.5, v, &p);
        assert!(a.segments.is_empty() && !a.feasible);
        assert_eq!(a.infeasibility, Some(Infeasibility::Abandoned));
        assert!(a.p2.is_none() && a.p4.is_none() && a.t_ap_s.is_none() && a.s_approach_m.is_none());
        assert!(a.path().sample_at_length(0.0).is_none() && a.sample_at_time(0.0).is_none());
        assert!(a.v_hit_mps.is_finite() && a.theta_s_rad.is_finite());

        // Cw for x3 < 0.
        assert_eq!(plan(-0.2, 0.6, 0.5, v, &p).turn, Some(Turn::Cw));
        // y3 − L1 <= R1 (eq 3 second branch): P3' = (x3, R1), r1 = R1, line O-P1 present.
        let c = plan(0.3, 0.09, 0.5, v, &p);
        close_pt(pt(c.p3_pre), (0.3, 0.05), 1e-15, "P3' second branch");
        close(opt(c.r1_m), 0.05, 1e-15, "r1 = y3'");
        close_pt(pt(c.p1), (0.25, 0.0), 1e-15, "P1");
        close(seg_len(&c, "O-P1"), 0.25, 1e-15, "O-P1");
        close_pt(pt(c.p2), (0.3, 0.05), 1e-15, "P2");
        close(opt(c.s_approach_m), 0.25 + 0.05 * FRAC_PI_2, 1e-15, "S");
        // r2 = |x4| (eq 8 second branch) needs R2 > |x3| >= R1.
        let wide = YangParams { r2_m: 0.2, ..p };
        let w = plan(0.1, 0.6, 0.5, v, &wide);
        close(opt(w.r2_m), 0.1, 1e-15, "r2 = |x4|");
        close_pt(pt(w.o2), (0.0, 0.75), 1e-15, "O2 on the Y axis");
        close(
            opt(w.theta2_rad),
            FRAC_PI_2,
            1e-15,
            "theta2 = pi/2 (eq 10 third branch)",
        );
        close_pt(pt(w.p5), (0.0, 0.85), 1e-12, "P5");
    }

    // ----------------------------------------------------- speed boundaries

    #[test]
    fn incoming_speed_branches_are_continuous() {
        let p = YangParams::<f64> {
            v_l1_mps: 0.3,
            ..YangParams::paper()
        };
        close(incoming_speed(1.0, &p), 0.3, 0.0, "below V_l2");
        close(incoming_speed(1.5, &p), 0.3, 1e-15, "at V_l2");
        close(incoming_speed(3.25, &p), 0.3 + 0.7 * 0.5, 1e-15, "middle");
        close(incoming_speed(5.0, &p), 1.0, 1e-15, "at V_h2");
        close(incoming_speed(9.0, &p), 1.0, 0.0, "above V_h2");
        let eps = 1e-9;
        close(
            incoming_speed(1.5 - eps, &p),
            incoming_speed(1.5 + eps, &p),
            1e-9,
            "continuous at V_l2",
        );
        close(
            incoming_speed(5.0 - eps, &p),
            incoming_speed(5.0 + eps, &p),
            1e-9,
            "continuous at V_h2",
        );
    }

    #[test]
    fn approach_time_non_positive() {
        // |P2P3| = 0.8 m at ~2 m/s takes ~0.4 s > t_hit.
        let e = plan(0.1, 0.9, 0.2, (0.0, -3.0, 1.0), &YangParams::<f64>::paper());
        assert_eq!(
            e.infeasibility,
            Some(Infeasibility::ApproachTimeNonPositive)
        );
        assert!(e.t_ap_s.is_some_and(|t| t <= 0.0));
        assert!(e.acc_needed_mps2.is_none() && e.t1_s.is_none() && e.profile.is_none());
    }

    // ------------------------------------------------------- feasible timing

    fn check_feasible_unclamped<T: Real>(tol: f64) {
        // Chosen so that a_cc·t1 falls inside [v_hit − V_T, v_hit + V_T].
        let e = plan::<T>(0.3, 0.8, 0.717, (0.1, -3.0, 1.5), &YangParams::paper());
        assert_eq!(e.mode, YangMode::Curved);
        assert!(e.feasible && e.infeasibility.is_none());
        let (t1, v_raw, v_ap) = (opt(e.t1_s), opt(e.v_ap_unclamped_mps), opt(e.v_ap_mps));
        let v_hit = f(e.v_hit_mps);
        assert!(
            (v_hit - 0.2..=v_hit + 0.2).contains(&v_raw),
            "clamp must be inactive: {v_raw}"
        );
        close(v_ap, v_raw, 0.0, "v_ap");
        close(v_raw, 4.5 * t1, tol, "v_ap = a_cc t1");
        // Eq 17 holds with the eq 18 root.
        let (s, t_ap) = (opt(e.s_approach_m), opt(e.t_ap_s));
        close(
            4.5 * t1 * t1 / 2.0 + 4.5 * t1 * (t_ap - t1),
            s,
            tol,
            "eq 17",
        );
        // The profile reaches P2 at t_ap and P3 at t_hit with v_hit along +Y.
        close(opt(e.t_p3_s), 0.717, tol, "t_p3 = t_hit");
        let at_p2 = e
            .sample_at_time(lit(t_ap))
            .map(|q| (f(q.position.x), f(q.position.y)));
        close_pt(
            at_p2.unwrap_or((f64::NAN, f64::NAN)),
            pt(e.p2),
            10.0 * tol,
            "P2 at t_ap",
        );
        let hit = e.sample_at_time(lit(0.717));
        let (pos, vel) = hit.map_or(((f64::NAN, f64::NAN), (f64::NAN, f64::NAN)), |q| {
            (
                (f(q.position.x), f(q.position.y)),
                (f(q.velocity.x), f(q.velocity.y)),
            )
        });
        close_pt(pos, (0.3, 0.8), 10.0 * tol, "P3 at t_hit");
        close_pt(vel, (0.0, v_hit), 10.0 * tol, "velocity at t_hit");
        // Accelerating from rest at a_cc.
        let early = e
            .sample_at_time(lit(0.5 * t1))
            .map_or(f64::NAN, |q| f(q.velocity.norm()));
        close(early, 4.5 * 0.5 * t1, 10.0 * tol, "speed during the ramp");
        // Return speeds.
        let prof = e.profile.unwrap_or_default();
        let speeds: [f64; 3] = [v_hit, (v_hit + 1.8) / 2.0, 1.8];
        for (ph, want) in prof.phases().iter().skip(1).zip(speeds) {
            close(f(ph.v_max_mps), want, tol, "phase speed");
        }
        close(
            f(prof.length()),
            f(e.segments.length()),
            10.0 * tol,
            "profile covers the path",
        );
        // Past the end: O at rest.
        let dur = opt(e.duration_s);
        let end = e.sample_at_time(lit(dur + 1.0));
        let (pos, speed) = end.map_or(((f64::NAN, f64::NAN), f64::NAN), |q| {
            ((f(q.position.x), f(q.position.y)), f(q.velocity.norm()))
        });
        close_pt(pos, (0.0, 0.0), 10.0 * tol, "end at O");
        close(speed, 0.0, 0.0, "at rest after the end");
        let start = e
            .sample_at_time(lit(-1.0))
            .map_or((f64::NAN, f64::NAN), |q| {
                (f(q.position.norm()), f(q.velocity.norm()))
            });
        close(start.0, 0.0, 10.0 * tol, "at O before the start");
        close(start.1, 0.0, 0.0, "at rest before the start");
    }

    #[test]
    fn feasible_unclamped_f64() {
        check_feasible_unclamped::<f64>(1e-9);
    }

    #[test]
    fn feasible_unclamped_f32() {
        check_feasible_unclamped::<f32>(2e-5);
    }

    #[test]
    fn feasible_clamped_reports_its_own_arrival() {
        // Plenty of time: a_cc·t1 is far below v_hit − V_T, eq 19 lifts v_ap, P3 comes early.
        let e = plan(0.0, 0.6, 2.0, (0.0, -3.0, 1.0), &YangParams::<f64>::paper());
        assert_eq!(e.mode, YangMode::Straight);
        assert!(e.feasible);
        let v_hit = e.v_hit_mps;
        assert!(opt(e.v_ap_unclamped_mps) < v_hit - 0.2);
        close(opt(e.v_ap_mps), v_hit - 0.2, 1e-15, "lower clamp");
        let t_p3 = opt(e.t_p3_s);
        assert!(t_p3 < 2.0);
        let at = e.sample_at_time(t_p3).map(|q| (q.position.x, q.position.y));
        close_pt(
            at.unwrap_or((f64::NAN, f64::NAN)),
            (0.0, 0.6),
            1e-9,
            "P3 at t_p3",
        );
        // Straight return: P4→O at v_rtn2, towards O.
        let t_back = t_p3 + 0.15 / v_hit + 0.1;
        let q = e
            .sample_at_time(t_back)
            .map(|q| (q.velocity.x, q.velocity.y));
        close_pt(
            q.unwrap_or((f64::NAN, f64::NAN)),
            (0.0, -1.8),
            1e-9,
            "return velocity",
        );

        // Upper clamp: a long approach just feasible (a_cc·t1 ≈ 2S/t_ap > v_hit + V_T).
        let u = plan(
            0.0,
            1.0,
            0.625,
            (0.0, -3.0, 1.0),
            &YangParams::<f64>::paper().with_acc_mps2(6.0),
        );
        assert!(u.feasible);
        assert!(opt(u.v_ap_unclamped_mps) >= u.v_hit_mps + 0.2);
        close(opt(u.v_ap_mps), u.v_hit_mps + 0.2, 1e-15, "upper clamp");
    }

    // ----------------------------------------------------------- invalid input

    #[test]
    fn invalid_input() {
        let p = YangParams::<f64>::paper();
        let ok = (Vec2::new(0.1, 0.6), 0.4, Vec3::new(0.0, -3.0, 1.0));
        assert!(yang_plan(ok.0, ok.1, ok.2, &p).is_ok());
        for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY, 2e3] {
            let e = yang_plan(Vec2::new(bad, 0.6), ok.1, ok.2, &p);
            assert_eq!(e, Err(PlanError::InvalidInput("strike_xy")));
            let e = yang_plan(Vec2::new(0.1, bad), ok.1, ok.2, &p);
            assert_eq!(e, Err(PlanError::InvalidInput("strike_xy")));
            let e = yang_plan(ok.0, ok.1, Vec3::new(0.0, bad, 1.0), &p);
            assert_eq!(e, Err(PlanError::InvalidInput("ball_velocity")));
        }
        for bad in [f64::NAN, f64::INFINITY, 0.0, -0.1, 2e3] {
            assert_eq!(
                yang_plan(ok.0, bad, ok.2, &p),
                Err(PlanError::InvalidInput("t_hit_s"))
            );
        }
        // Tiny but positive times are valid; with a tiny L1 t_ap² underflows: still finite.
        let tiny_l1 = YangParams { l1_m: 1e-300, ..p };
        for (t, params) in [(f64::MIN_POSITIVE, p), (1e-12, p), (1e-300, tiny_l1)] {
            let e = yang_plan(Vec2::new(0.0, 0.1), t, ok.2, &params);
            assert!(e.is_ok_and(|e| all_finite(&e) && !e.feasible), "{e:?}");
        }
        let e = yang_plan(Vec2::new(0.0, 0.1), 1e-300, ok.2, &tiny_l1);
        assert!(e.is_ok_and(|e| e.t_ap_s.is_some_and(|t| t > 0.0) && e.acc_needed_mps2.is_none()));
        let p32 = YangParams::<f32> {
            l1_m: 1e-38,
            ..YangParams::paper()
        };
        let e = yang_plan(
            Vec2::new(0.0f32, 0.1),
            1e-38f32,
            Vec3::new(0.0, -3.0, 1.0),
            &p32,
        );
        assert!(
            e.is_ok_and(|e| all_finite(&e) && !e.feasible && e.t_ap_s.is_some_and(|t| t > 0.0)),
            "{e:?}"
        );
        let bad_params = YangParams { acc_mps2: 0.0, ..p };
        assert_eq!(
            yang_plan(ok.0, ok.1, ok.2, &bad_params),
            Err(PlanError::NonPositive("acc_mps2"))
        );
    }

    #[test]
    fn params_validate() {
        let p = YangParams::<f64>::paper();
        assert_eq!(p, YangParams::default());
        assert_eq!(p.validate(), Ok(()));
        close(p.theta_d_rad, FRAC_PI_2, 0.0, "theta_d");
        assert_eq!(YangParams::<f32>::paper().validate(), Ok(()));
        let cases: [(YangParams<f64>, PlanError); 14] = [
            (
                YangParams {
                    r1_m: f64::NAN,
                    ..p
                },
                PlanError::NonFinite("r1_m"),
            ),
            (
                YangParams { r2_m: 0.0, ..p },
                PlanError::NonPositive("r2_m"),
            ),
            (
                YangParams { l1_m: -0.1, ..p },
                PlanError::NonPositive("l1_m"),
            ),
            (
                YangParams {
                    l2_m: f64::INFINITY,
                    ..p
                },
                PlanError::NonFinite("l2_m"),
            ),
            (YangParams { k: -0.1, ..p }, PlanError::OutOfRange("k")),
            (
                YangParams { v_d_mps: 0.0, ..p },
                PlanError::NonPositive("v_d_mps"),
            ),
            (
                YangParams { v_d_mps: 1.0, ..p },
                PlanError::OutOfRange("v_d_mps"),
            ),
            (
                YangParams {
                    v_l1_mps: -0.1,
                    ..p
                },
                PlanError::OutOfRange("v_l1_mps"),
            ),
            (
                YangParams {
                    v_h1_mps: -0.1,
                    v_l1_mps: 0.0,
                    ..p
                },
                PlanError::OutOfRange("v_h1_mps"),
            ),
            (
                YangParams { v_h2_mps: 1.5, ..p },
                PlanError::OutOfRange("v_h2_mps"),
            ),
            (
                YangParams { v_t_mps: -0.2, ..p },
                PlanError::OutOfRange("v_t_mps"),
            ),
            (
                YangParams {
                    v_rtn2_mps: 0.0,
                    ..p
                },
                PlanError::NonPositive("v_rtn2_mps"),
            ),
            (
                YangParams {
                    theta_d_rad: f64::NAN,
                    ..p
                },
                PlanError::NonFinite("theta_d_rad"),
            ),
            (
                YangParams {
                    z_m: f64::INFINITY,
                    ..p
                },
                PlanError::NonFinite("z_m"),
            ),
        ];
        for (params, want) in cases {
            assert_eq!(params.validate(), Err(want));
        }
    }

    // ------------------------------------------------- random invariants

    /// xorshift64* — a tiny deterministic PRNG for the property tests.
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

        /// Uniform in `[lo, hi)`.
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        }
    }

    /// An input: strike point, time, ball velocity. Some land exactly on the mode borders.
    fn random_input(rng: &mut Rng, r1: f64) -> ((f64, f64), f64, (f64, f64, f64)) {
        let mut x = rng.uniform(-0.8, 0.8);
        let mut y = rng.uniform(-0.3, 1.8);
        match rng.next_u64() % 16 {
            0 => x = r1,
            1 => x = -r1,
            2 => y = r1,
            3 => y = r1.next_up(),
            4 => x = rng.uniform(-r1, r1),
            5 => y = rng.uniform(r1, 2.0 * r1 + 0.1),
            _ => {}
        }
        let t = rng.uniform(1e-3, 2.0);
        let v = (
            rng.uniform(-2.0, 2.0),
            rng.uniform(-8.0, 1.0),
            rng.uniform(-3.0, 3.0),
        );
        ((x, y), t, v)
    }

    fn random_params(rng: &mut Rng) -> YangParams<f64> {
        let p = YangParams::paper();
        YangParams {
            r1_m: rng.uniform(0.01, 0.2),
            r2_m: rng.uniform(0.01, 0.3),
            l1_m: rng.uniform(0.01, 0.2),
            l2_m: rng.uniform(0.01, 0.3),
            k: rng.uniform(0.0, 1.0),
            acc_mps2: rng.uniform(1.0, 60.0),
            v_l1_mps: rng.uniform(0.0, 0.5),
            ..p
        }
    }

    fn all_finite<T: Real>(e: &YangPlan<T>) -> bool {
        let pts = [
            e.p1,
            e.p2,
            Some(e.p3),
            e.p3_pre,
            e.p4,
            e.p5,
            e.o1,
            e.o2,
            e.o3,
        ];
        let scalars = [
            e.r1_m,
            e.r2_m,
            e.r3_m,
            e.theta1_rad,
            e.theta2_rad,
            Some(e.t_hit_s),
            Some(e.ball_speed_mps),
            Some(e.v_in_mps),
            Some(e.v_hit_mps),
            e.s_approach_m,
            e.t_ap_s,
            e.acc_needed_mps2,
            e.t1_s,
            e.v_ap_unclamped_mps,
            e.v_ap_mps,
            e.v_rtn1_mps,
            Some(e.v_rtn2_mps),
            e.t_p3_s,
            e.duration_s,
            Some(e.theta_xy_rad),
            Some(e.theta_s_rad),
        ];
        let profile_ok = e.profile.is_none_or(|p| {
            p.phases().iter().all(|ph| ph.is_valid()) && p.duration_s().is_finite()
        });
        pts.iter()
            .flatten()
            .all(|p| p.x.is_finite() && p.y.is_finite())
            && scalars.iter().flatten().all(|x| x.is_finite())
            && e.segments.is_finite()
            && profile_ok
    }

    /// Angle between two headings, in [0, π].
    fn heading_gap(a: f64, b: f64) -> f64 {
        wrap_angle(a - b).abs()
    }

    /// Checks the geometric and timing invariants of one plan; returns the worst heading gap.
    #[track_caller]
    fn check_invariants<T: Real>(
        e: &YangPlan<T>,
        p: &YangParams<T>,
        tol_pos: f64,
        tol_ang: f64,
    ) -> f64 {
        assert!(all_finite(e), "NaN/inf in {e:?}");
        assert_eq!(e.feasible, e.infeasibility.is_none());
        assert_eq!(e.feasible, e.profile.is_some());
        let segs = e.segments.segments();
        let mut worst = 0.0f64;
        match e.mode {
            YangMode::Abandon => {
                assert!(segs.is_empty() && e.p2.is_none());
                return 0.0;
            }
            YangMode::Straight => {
                assert!(segs.len() == 3 || segs.len() == 4);
                assert!(e.p5.is_none() && e.turn.is_none());
            }
            YangMode::Curved => {
                assert!(segs.len() == 5 || segs.len() == 6);
                assert!(e.turn.is_some());
            }
        }
        // Starts and ends at O.
        let start = e
            .segments
            .start()
            .map_or(f64::NAN, |q| f(q.position.norm()));
        let end = e.segments.end().map_or(f64::NAN, |q| f(q.position.norm()));
        close(start, 0.0, tol_pos, "path starts at O");
        close(end, 0.0, tol_pos, "path ends at O");
        // Joints: position continuity everywhere; heading continuity except the straight
        // path's reversal at P4 and its approach when P2 lies behind O (|OP3| < L1).
        let op3 = f(e.p3.norm());
        for pair in segs.windows(2) {
            let (a, b) = match pair {
                [a, b] => (a.end(), b.start()),
                _ => continue,
            };
            let gap = f((a.position - b.position).norm());
            close(gap, 0.0, tol_pos, "position continuity");
            let names = (pair.first().map(|s| s.name), pair.get(1).map(|s| s.name));
            let cusp = names == (Some("P3-P4"), Some("P4-O"))
                || (names == (Some("O-P2"), Some("P2-P3")) && op3 < f(p.l1_m));
            let h = heading_gap(f(a.heading_rad), f(b.heading_rad));
            if cusp {
                close(h, PI, tol_ang, "straight reversal");
            } else {
                worst = worst.max(h);
                assert!(h <= tol_ang, "heading jump {h} at {names:?} in {e:?}");
            }
        }
        // P3 is a joint of the path; the hit line is P2→P4.
        let at_p3 = e
            .segments
            .segment("P3-P4")
            .map_or(f64::NAN, |s| f((s.start().position - e.p3).norm()));
        close(at_p3, 0.0, tol_pos, "P3 on the path");
        let (p2, p4) = (e.p2.unwrap_or_default(), e.p4.unwrap_or_default());
        close(
            f((e.p3 - p2).norm()) + f((p4 - e.p3).norm()),
            f((p4 - p2).norm()),
            tol_pos,
            "P2, P3, P4 collinear",
        );
        close(f((p4 - e.p3).norm()), f(p.l2_m), tol_pos, "|P3P4| = L2");
        if e.mode == YangMode::Straight {
            close(f((e.p3 - p2).norm()), f(p.l1_m), tol_pos, "|P2P3| = L1");
            // O, P2, P3, P4 on one ray through O.
            let cross = |q: Vec2<T>| f(q.x * e.p3.y - q.y * e.p3.x);
            close(cross(p2), 0.0, tol_pos, "P2 on O-P3");
            close(cross(p4), 0.0, tol_pos, "P4 on O-P3");
        }
        if e.mode == YangMode::Curved {
            let (o1, o2, o3, p5) = (
                e.o1.unwrap_or_default(),
                e.o2.unwrap_or_default(),
                e.o3.unwrap_or_default(),
                e.p5.unwrap_or_default(),
            );
            let (r1, r2, r3) = (opt(e.r1_m), opt(e.r2_m), opt(e.r3_m));
            assert!(r1 > 0.0 && r2 > 0.0 && r3 > 0.0);
            close(f((p2 - o1).norm()), r1, tol_pos, "P2 on O1");
            close(
                f((e.p1.unwrap_or_default() - o1).norm()),
                r1,
                tol_pos,
                "P1 on O1",
            );
            close(f(o1.y), r1, tol_pos, "O1 tangent to the X axis");
            close(f((p4 - o2).norm()), r2, tol_pos, "P4 on O2");
            close(f((p5 - o2).norm()), r2, tol_pos, "P5 on O2");
            close(f((p5 - o3).norm()), r3, tol_pos, "P5 on O3");
            close(f(o3.norm()), r3, tol_pos, "O on O3");
            // Internally tangent at P5 (O2 inside O3 unless |OO2| < r2, possible off the preset).
            close(
                f((o3 - o2).norm()),
                (r3 - r2).abs(),
                tol_pos,
                "O2, O3 internally tangent at P5",
            );
            close(f(p2.x), f(e.p3.x), tol_pos, "hit line vertical");
            assert!(f(p2.y) < f(e.p3.y), "P2 below P3");
            // Hit along +Y.
            let hd = e
                .segments
                .segment("P2-P3")
                .map_or(f64::NAN, |s| f(s.start().heading_rad));
            close(hd, FRAC_PI_2, tol_ang, "hit heading +Y");
            // Sweeps: quarter, (0, π/2], half.
            for seg in segs {
                if let SegmentGeom::Arc {
                    start_rad,
                    end_rad,
                    turn,
                    ..
                } = seg.geom
                {
                    let sweep = f(end_rad) - f(start_rad);
                    assert_eq!(sweep >= 0.0, turn == Turn::Ccw);
                    assert_eq!(Some(turn), e.turn);
                    let want = match seg.name {
                        "P1-P2" => Some(FRAC_PI_2),
                        "P5-O" => Some(PI),
                        _ => None,
                    };
                    match want {
                        Some(w) => close(sweep.abs(), w, tol_ang, "arc sweep"),
                        None => assert!(sweep.abs() > 0.0 && sweep.abs() <= FRAC_PI_2 + tol_ang),
                    }
                }
            }
        }
        // Approach length and the path length.
        let mut approach = 0.0;
        for seg in segs {
            if seg.name == "P2-P3" {
                break;
            }
            approach += f(seg.length_m);
        }
        close(
            approach,
            opt(e.s_approach_m),
            tol_pos,
            "S = approach length",
        );
        // Eq 18 feasibility and eq 19 band.
        if let Some(prof) = e.profile {
            let (t_ap, s) = (opt(e.t_ap_s), opt(e.s_approach_m));
            let acc = f(p.acc_mps2);
            assert!(t_ap > 0.0 && t_ap * t_ap >= 2.0 * s / acc * (1.0 - 1e-6));
            let t1 = opt(e.t1_s);
            assert!(t1 >= 0.0 && t1 <= t_ap * (1.0 + 1e-6));
            let (v_hit, v_t, v_ap) = (f(e.v_hit_mps), f(p.v_t_mps), opt(e.v_ap_mps));
            assert!(v_ap >= v_hit - v_t - tol_pos && v_ap <= v_hit + v_t + tol_pos);
            close(
                f(prof.length()),
                f(e.segments.length()),
                tol_pos * 10.0,
                "profile length",
            );
            // Unclamped: P3 at t_hit.
            if (opt(e.v_ap_unclamped_mps) - v_ap).abs() == 0.0 {
                close(opt(e.t_p3_s), f(e.t_hit_s), tol_pos * 100.0, "t_p3 = t_hit");
            }
            // Sampled by time: continuous, never faster than the fastest phase, ends at O.
            let dur = opt(e.duration_s);
            let v_max = prof
                .phases()
                .iter()
                .fold(0.0f64, |m, ph| m.max(f(ph.v_max_mps)));
            let n = 64;
            let mut prev = Vec2::<T>::zeros();
            for i in 0..=n {
                let t = dur * i as f64 / n as f64;
                let q = e
                    .sample_at_time(lit(t))
                    .map_or(Vec2::new(T::zero() / T::zero(), T::zero()), |q| q.position);
                let step = f((q - prev).norm());
                assert!(
                    step <= v_max * dur / n as f64 + tol_pos * 10.0,
                    "jump {step} at t = {t}"
                );
                prev = q;
            }
            close(f(prev.norm()), 0.0, tol_pos * 10.0, "back at O");
        }
        worst
    }

    fn mirror_input(x: f64, v: (f64, f64, f64)) -> (f64, (f64, f64, f64)) {
        (-x, (-v.0, v.1, v.2))
    }

    /// The plan for (−x3, −v_x) is the mirror image of the plan for (x3, v_x).
    #[track_caller]
    fn check_mirror<T: Real>(a: &YangPlan<T>, b: &YangPlan<T>, tol_pos: f64, tol_ang: f64) {
        assert_eq!(a.mode, b.mode);
        assert_eq!(a.turn.map(Turn::reversed), b.turn);
        assert_eq!(a.feasible, b.feasible);
        assert_eq!(a.infeasibility, b.infeasibility);
        assert_eq!(a.segments.len(), b.segments.len());
        let (la, lb) = (f(a.segments.length()), f(b.segments.length()));
        close(la, lb, tol_pos, "mirror length");
        for (sa, sb) in a.segments.segments().iter().zip(b.segments.segments()) {
            assert_eq!(sa.name, sb.name);
            close(
                f(sa.length_m),
                f(sb.length_m),
                tol_pos,
                "mirror segment length",
            );
        }
        for i in 0..=32 {
            let s = la * i as f64 / 32.0;
            if let (Some(qa), Some(qb)) = (
                a.segments.sample_at_length(lit(s)),
                b.segments.sample_at_length(lit(s)),
            ) {
                close(-f(qa.position.x), f(qb.position.x), tol_pos, "mirror x");
                close(f(qa.position.y), f(qb.position.y), tol_pos, "mirror y");
                let h = heading_gap(PI - f(qa.heading_rad), f(qb.heading_rad));
                // At a joint the two samples may fall either side of a reversal (straight P4).
                assert!(h <= tol_ang || (PI - h) <= tol_ang, "mirror heading {h}");
            }
        }
        close(f(a.v_hit_mps), f(b.v_hit_mps), tol_pos, "mirror v_hit");
        assert_eq!(a.t1_s.is_some(), b.t1_s.is_some());
        if a.t1_s.is_some() {
            close(opt(a.t1_s), opt(b.t1_s), tol_pos, "mirror t1");
        }
        // θ_s: the paddle normal is mirrored, yaw from +Y: θ_s → −θ_s (mod π: the normal's
        // sign is free where atan2 wraps).
        let g = wrap_angle(f(a.theta_s_rad) + f(b.theta_s_rad)).abs();
        assert!(g <= tol_ang || (PI - g).abs() <= tol_ang, "mirror theta_s");
    }

    fn random_invariants<T: Real>(
        seed: u64,
        n: usize,
        vary_params: bool,
        tol_pos: f64,
        tol_ang: f64,
    ) -> [usize; 4] {
        let mut rng = Rng(seed);
        let mut counts = [0usize; 4];
        let mut worst = 0.0f64;
        for _ in 0..n {
            let pd = if vary_params {
                random_params(&mut rng)
            } else {
                YangParams::paper()
            };
            let p = YangParams::<T> {
                r1_m: lit(pd.r1_m),
                r2_m: lit(pd.r2_m),
                l1_m: lit(pd.l1_m),
                l2_m: lit(pd.l2_m),
                k: lit(pd.k),
                acc_mps2: lit(pd.acc_mps2),
                v_l1_mps: lit(pd.v_l1_mps),
                ..YangParams::paper()
            };
            let ((x, y), t, v) = random_input(&mut rng, pd.r1_m);
            let a = plan::<T>(x, y, t, v, &p);
            worst = worst.max(check_invariants(&a, &p, tol_pos, tol_ang));
            let (mx, mv) = mirror_input(x, v);
            let b = plan::<T>(mx, y, t, mv, &p);
            check_invariants(&b, &p, tol_pos, tol_ang);
            check_mirror(&a, &b, tol_pos, tol_ang);
            let slot = match (a.mode, a.feasible) {
                (YangMode::Abandon, _) => 0,
                (YangMode::Straight, _) => 1,
                (YangMode::Curved, false) => 2,
                (YangMode::Curved, true) => 3,
            };
            if let Some(c) = counts.get_mut(slot) {
                *c += 1;
            }
        }
        assert!(worst <= tol_ang);
        counts
    }

    #[test]
    fn random_invariants_paper_params_f64() {
        let c = random_invariants::<f64>(0x9E37_79B9_7F4A_7C15, 12_000, false, 1e-12, 1e-9);
        // Every mode and both timing outcomes are exercised.
        assert!(c.iter().all(|&n| n > 200), "{c:?}");
    }

    #[test]
    fn random_invariants_random_params_f64() {
        let c = random_invariants::<f64>(0xD1B5_4A32_D192_ED03, 10_000, true, 1e-12, 1e-9);
        assert!(c.iter().all(|&n| n > 200), "{c:?}");
    }

    #[test]
    fn random_invariants_paper_params_f32() {
        let c = random_invariants::<f32>(0x2545_F491_4F6C_DD1D, 10_000, false, 2e-5, 2e-5);
        assert!(c.iter().all(|&n| n > 200), "{c:?}");
    }
}
