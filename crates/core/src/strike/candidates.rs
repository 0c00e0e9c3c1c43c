//! The predicted post-bounce path as strike candidates (Su, sections 4.2 and 6.2).
//!
//! From a ball state — before the bounce on the robot's half, or after it — the path is
//! rolled out (bounded, [`Rollout`]) past the robot-half bounce (the first table bounce with
//! y < 0 in frame T), and the candidate strike points U1 = {p_1 … p_m} are placed evenly along
//! it: the paper's `x_land + 0.07, 0.14, …, 0.42 m` (Su, section 6.2) becomes, in our frames,
//! the distance travelled in −y from the touch point of the bounce ("along"),
//! `first_m + k · spacing_m`, `k = 0 … count − 1`. The path, its robot-half bounce (ahead or
//! behind the ball) and the point of each candidate inside its integration step come from
//! `predict` ([`walk_after_bounce`], [`locate`]: safeguarded Newton on exact sub-steps, not
//! interpolated), so a candidate lies on the same path the rollout integrates.
//!
//! Everything is in frame T; [`crate::frames`] converts positions to and from the robot
//! frame M.

use super::error::{StrikeError, check_finite, check_finite3};
use crate::ball::{BallModel, BallState, ModelError, RolloutOptions};
use crate::frames::{robot_y_to_table, table_to_robot};
use crate::math::{Real, Vec3, lit};
use crate::predict::{
    BounceSearch, FlightPoint, Level, NoBounce, PathEnd, Plane, Refine, RobotBounce, Walk, Way,
    walk_after_bounce,
};

/// Capacity of every candidate array (stage-1 candidates, stage-2 points).
pub const MAX_CANDIDATES: usize = 16;

/// The ball has travelled `along_m` in −y from `y_ref` (frame T): `y_ref − y − along`.
fn along<T: Real>(y_ref: T, along_m: T) -> Level<T> {
    Level {
        c: -crate::math::ey(),
        target: along_m - y_ref,
    }
}

/// How the path is searched and where the candidates go.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CandidateOptions<T: Real> {
    /// Along-track distance of the first candidate from the bounce's touch point, m
    /// (Su, section 6.2: 0.07).
    pub first_m: T,
    /// Spacing of the candidates along the track, m (Su: 0.07).
    pub spacing_m: T,
    /// Number of candidates m (Su: 6), 1 … [`MAX_CANDIDATES`].
    pub count: usize,
    /// The rollout's step and step cap (the bound of the whole search).
    pub rollout: RolloutOptions<T>,
    /// Where the robot-half bounce is.
    pub bounce: BounceSearch,
    /// The path is not followed longer than this after the bounce, s.
    pub horizon_s: T,
    /// … nor behind this Y_M (frame M), m: the ball has passed the robot.
    pub end_y_robot_m: T,
}

impl<T: Real> Default for CandidateOptions<T> {
    /// Su's spacing (0.07 m) continued to 12 candidates (0.07 … 0.84 m), so that the
    /// candidates cover the travel box (Z ≥ 0.2 m is reached 0.2-0.4 m after the bounce:
    /// `docs/strike.md`); 20 ms steps (each candidate is located inside its step: on the
    /// real states they are within 1.5e-7 m and 2e-8 s of a 0.25 ms rollout's), at most
    /// 3 s; 1 s after the bounce; the path ends 0.5 m behind the end line.
    fn default() -> Self {
        Self {
            first_m: lit(0.07),
            spacing_m: lit(0.07),
            count: 12,
            rollout: RolloutOptions::default()
                .with_dt_s(lit(0.02))
                .with_max_steps(150),
            bounce: BounceSearch::Auto,
            horizon_s: lit(1.0),
            end_y_robot_m: lit(-0.5),
        }
    }
}

impl<T: Real> CandidateOptions<T> {
    /// Su's universe U1 exactly: 6 candidates at 0.07, 0.14, …, 0.42 m (section 6.2).
    pub fn su_paper() -> Self {
        Self {
            count: 6,
            ..Self::default()
        }
    }

    /// Sets the first offset and the spacing, m.
    #[must_use]
    pub fn with_spacing(mut self, first_m: T, spacing_m: T) -> Self {
        self.first_m = first_m;
        self.spacing_m = spacing_m;
        self
    }

    /// Sets the number of candidates.
    #[must_use]
    pub fn with_count(mut self, count: usize) -> Self {
        self.count = count;
        self
    }

    /// Sets the rollout options.
    #[must_use]
    pub fn with_rollout(mut self, rollout: RolloutOptions<T>) -> Self {
        self.rollout = rollout;
        self
    }

    /// Sets where the bounce is searched.
    #[must_use]
    pub fn with_bounce(mut self, bounce: BounceSearch) -> Self {
        self.bounce = bounce;
        self
    }

    /// Refuses NaN, non-positive spacing, a count outside 1 … [`MAX_CANDIDATES`], bad
    /// rollout options.
    pub fn validate(&self) -> Result<(), StrikeError> {
        check_finite(self.first_m, "candidate first_m is NaN or infinite")?;
        check_finite(self.spacing_m, "candidate spacing_m is NaN or infinite")?;
        check_finite(self.horizon_s, "candidate horizon_s is NaN or infinite")?;
        check_finite(
            self.end_y_robot_m,
            "candidate end_y_robot_m is NaN or infinite",
        )?;
        if self.first_m < T::zero() {
            return Err(StrikeError::InvalidInput("candidate first_m must be >= 0"));
        }
        if self.spacing_m <= T::zero() {
            return Err(StrikeError::InvalidInput("candidate spacing_m must be > 0"));
        }
        if self.count == 0 || self.count > MAX_CANDIDATES {
            return Err(StrikeError::InvalidInput(
                "candidate count must be in 1 ..= MAX_CANDIDATES (16)",
            ));
        }
        if self.horizon_s <= T::zero() {
            return Err(StrikeError::InvalidInput("candidate horizon_s must be > 0"));
        }
        self.rollout.validate().map_err(model_error)
    }

    /// The walk of the path these options ask for (`end_y_robot_m` in frame T).
    pub fn walk(&self) -> Walk<T> {
        Walk {
            rollout: self.rollout,
            bounce: self.bounce,
            horizon_s: self.horizon_s,
            end_y_t_m: robot_y_to_table(self.end_y_robot_m),
        }
    }

    /// Along-track distance of candidate `k`, m.
    pub fn along_m(&self, k: usize) -> T {
        self.first_m + self.spacing_m * lit::<T>(k as f64)
    }
}

/// A candidate strike point on the predicted path.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Candidate<T: Real> {
    /// Time the ball is there, s.
    pub t_s: T,
    /// Distance travelled in −y from the bounce's touch point, m.
    pub along_m: T,
    /// The incoming ball there, frame T.
    pub state: BallState<T>,
    /// Table contact left, s (0 unless the candidate is within the dwell of the bounce).
    pub dwell_left_s: T,
}

impl<T: Real> Candidate<T> {
    fn from_point(p: &FlightPoint<T>, along_m: T) -> Self {
        Self {
            t_s: p.t_s,
            along_m,
            state: p.state,
            dwell_left_s: p.dwell_left_s,
        }
    }

    /// The candidate as a path point (to integrate on from it).
    pub fn point(&self) -> FlightPoint<T> {
        FlightPoint {
            t_s: self.t_s,
            state: self.state,
            dwell_left_s: self.dwell_left_s,
        }
    }

    /// Position in frame M, m.
    pub fn pos_robot_m(&self) -> Vec3<T> {
        table_to_robot(&self.state.pos)
    }
}

/// A fixed-capacity list of candidates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateList<T: Real> {
    items: [Candidate<T>; MAX_CANDIDATES],
    len: usize,
}

impl<T: Real> Default for CandidateList<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> CandidateList<T> {
    /// An empty list.
    pub fn new() -> Self {
        Self {
            items: [Candidate::default(); MAX_CANDIDATES],
            len: 0,
        }
    }

    /// Appends; returns the candidate back when full.
    pub fn push(&mut self, c: Candidate<T>) -> Result<(), Candidate<T>> {
        match self.items.get_mut(self.len) {
            Some(slot) => {
                *slot = c;
                self.len += 1;
                Ok(())
            }
            None => Err(c),
        }
    }

    /// The candidates.
    pub fn as_slice(&self) -> &[Candidate<T>] {
        self.items.get(..self.len).unwrap_or(&[])
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when there is none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Candidate `i`.
    pub fn get(&self, i: usize) -> Option<&Candidate<T>> {
        self.as_slice().get(i)
    }
}

/// The candidates of a predicted path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidates<T: Real> {
    /// The robot-half bounce.
    pub bounce: RobotBounce<T>,
    /// The candidates, in path order (fewer than asked when the path ends first).
    pub list: CandidateList<T>,
    /// Why the path ended.
    pub end: PathEnd,
}

/// The candidate strike points U1 on the path after the robot-half bounce (Su, section 4.2;
/// spacing of section 6.2), from `state` at time `t_s` (frame T).
///
/// Errors: [`StrikeError::InvalidInput`] for a non-finite state or time or bad options or
/// model; [`StrikeError::Infeasible`] when the ball does not bounce on the robot's half
/// (net, edge, floor, step cap first) or no bounce is found behind it.
pub fn post_bounce_candidates<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    opts: &CandidateOptions<T>,
) -> Result<Candidates<T>, StrikeError> {
    scan_path(state, t_s, model, opts, None).map(|(c, _)| c)
}

/// The candidates, and the crossing when one was asked for (or why it is not on the path).
pub(crate) type Scan<T> = (Candidates<T>, Option<Result<Candidate<T>, StrikeError>>);

/// Walks the path after the robot-half bounce once: the candidates, and the point of
/// `crossing` (with the reason when it is not on the path): a [`Plane::Height`] crossed
/// rising (fixed height) or a [`Plane::Y`] crossed toward the robot (virtual plane), after
/// the bounce.
pub(crate) fn scan_path<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    opts: &CandidateOptions<T>,
    crossing: Option<Plane<T>>,
) -> Result<Scan<T>, StrikeError> {
    opts.validate()?;
    model.validate().map_err(model_error)?;
    check_finite3(&state.pos, "ball position is NaN or infinite")?;
    check_finite3(&state.vel, "ball velocity is NaN or infinite")?;
    check_finite3(&state.spin, "ball spin is NaN or infinite")?;
    check_finite(t_s, "time is NaN or infinite")?;

    let mut list = CandidateList::new();
    let mut next_k = 0usize;
    let mut found: Option<Result<Candidate<T>, StrikeError>> = None;
    let mut first_piece = true;
    let want_crossing = crossing.is_some();

    let mut visit = |bounce: &RobotBounce<T>, p0: &FlightPoint<T>, p1: &FlightPoint<T>| -> bool {
        let y_ref = bounce.touch.y;
        // Candidates (Su, section 6.2): along = first + k·spacing.
        while next_k < opts.count {
            let along_m = opts.along_m(next_k);
            let level = along(y_ref, along_m);
            if level.value(p1) < T::zero() {
                break;
            }
            let at = locate(p0, p1, &level, model);
            if list.push(Candidate::from_point(&at, along_m)).is_err() {
                next_k = opts.count;
                break;
            }
            next_k += 1;
        }
        if let (Some(c), None) = (crossing, &found) {
            let level = c.rising_level();
            let g0 = level.value(p0);
            if first_piece && g0 >= T::zero() {
                found = Some(Err(match c {
                    Plane::Height { .. } => {
                        StrikeError::InvalidInput("strike height must be above the ball radius")
                    }
                    Plane::Y { .. } => {
                        StrikeError::Infeasible("the virtual plane lies before the bounce")
                    }
                }));
            } else if g0 < T::zero() && level.value(p1) >= T::zero() {
                let at = locate(p0, p1, &level, model);
                let along = y_ref - at.state.pos.y;
                found = Some(Ok(Candidate::from_point(&at, along)));
            }
        }
        first_piece = false;
        next_k >= opts.count && (!want_crossing || found.is_some())
    };
    let (bounce, end) =
        walk_after_bounce(state, t_s, model, &opts.walk(), &mut visit).map_err(no_bounce)?;
    let found = crossing.map(|c| {
        found.unwrap_or(Err(match c {
            Plane::Height { .. } => {
                StrikeError::Infeasible("the ball does not rise to the strike height")
            }
            Plane::Y { .. } => StrikeError::Infeasible("the ball does not reach the virtual plane"),
        }))
    });
    Ok((Candidates { bounce, list, end }, found))
}

/// Points of the path at the along-track distances `alongs` (increasing), integrating on
/// from `start` (a point after the bounce, no bounce or obstacle before the last one) with
/// steps of `dt_s`, for at most `max_steps` steps. Fills `out` in order and stops when it is
/// full; returns how many were found.
pub(crate) fn points_along<T: Real>(
    start: &FlightPoint<T>,
    y_ref: T,
    alongs: &[T],
    model: &BallModel<T>,
    dt_s: T,
    max_steps: usize,
    out: &mut CandidateList<T>,
) -> usize {
    let mut p0 = *start;
    let mut n = 0;
    let mut idx = 0;
    // Targets already reached at the start (bounded by `alongs.len()`).
    while let Some(&along) = alongs.get(idx) {
        if self::along(y_ref, along).value(&p0) < T::zero() {
            break;
        }
        if out.push(Candidate::from_point(&p0, along)).is_err() {
            return n;
        }
        n += 1;
        idx += 1;
    }
    for _ in 0..max_steps {
        if idx >= alongs.len() {
            break;
        }
        let p1 = p0.advance(dt_s, model);
        // The targets reached within this step (bounded by `alongs.len()`).
        while let Some(&along) = alongs.get(idx) {
            let level = self::along(y_ref, along);
            if level.value(&p1) < T::zero() {
                break;
            }
            let at = locate(&p0, &p1, &level, model);
            if out.push(Candidate::from_point(&at, along)).is_err() {
                return n;
            }
            n += 1;
            idx += 1;
        }
        p0 = p1;
    }
    n
}

/// The exact point of the stretch `p0 → p1` where `level` reaches 0 (forward).
fn locate<T: Real>(
    p0: &FlightPoint<T>,
    p1: &FlightPoint<T>,
    level: &Level<T>,
    model: &BallModel<T>,
) -> FlightPoint<T> {
    let h = p1.t_s - p0.t_s;
    crate::predict::locate(p0, p1, h, level, model, Refine::exact(), Way::Forward).point
}

/// Why no robot-half bounce was found, as a strike error.
fn no_bounce(e: NoBounce) -> StrikeError {
    match e {
        NoBounce::Net => {
            StrikeError::Infeasible("the ball hits the net before bouncing on the robot's half")
        }
        NoBounce::EdgeOrFloor => {
            StrikeError::Infeasible("the ball does not bounce on the robot's half")
        }
        NoBounce::NotBehind => {
            StrikeError::Infeasible("no robot-half bounce found behind the ball")
        }
        NoBounce::Model(e) => model_error(e),
        // The step cap, and any later reason.
        _ => StrikeError::Infeasible("no robot-half bounce within the rollout's step cap"),
    }
}

/// A ball-model error as a strike error.
pub(crate) fn model_error(e: ModelError) -> StrikeError {
    // The model error names the value; its kind (non-finite, non-positive, out of range)
    // is in `ModelError`'s message.
    match e {
        ModelError::NonFinite(name)
        | ModelError::NonPositive(name)
        | ModelError::OutOfRange(name) => StrikeError::InvalidInput(name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_f64;
    use crate::predict::BounceFound;

    fn v3<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
        Vec3::new(lit(x), lit(y), lit(z))
    }

    /// No drag, no Magnus, no Stokes: RK4 is exact on the parabola.
    fn vacuum<T: Real>() -> BallModel<T> {
        let mut m = BallModel::<T>::default();
        m.ball = m.ball.with_drag_per_m(T::zero()).with_magnus(T::zero());
        m.ball.stokes_per_s = T::zero();
        m.ball.spin_decay_per_s = T::zero();
        m
    }

    /// A ball coming down on the robot's half (frame T).
    fn incoming<T: Real>() -> BallState<T> {
        BallState::new(v3(0.1, -0.3, 0.30), v3(0.2, -3.0, -1.0), Vec3::zeros())
    }

    /// A ball from the opponent's side with spin, before both bounces (frame T).
    fn topspin() -> BallState<f64> {
        BallState::new(
            v3(0.1, 1.2, 0.3),
            v3(-0.3, -5.0, 1.2),
            v3(-20.0, 5.0, -10.0),
        )
    }

    fn candidates_sit_exactly_at_their_along_distance<T: Real>(tol_m: f64, tol_s: f64) {
        let model = vacuum::<T>();
        let opts = CandidateOptions::<T>::su_paper();
        let c = post_bounce_candidates(&incoming::<T>(), T::zero(), &model, &opts).expect("path");
        assert_eq!(c.bounce.found, BounceFound::Ahead);
        assert_eq!(c.list.len(), 6);
        // Closed form: v_y is constant in vacuum (the bounce map changes it once); the
        // ball slides for the dwell then flies, so along(t) = |v_y| (t − t_touch).
        let b = c.bounce;
        let vy = to_f64(b.after.vel.y);
        let vz = to_f64(b.after.vel.z);
        let (g, r, dwell) = (9.81, 0.02, to_f64(model.bounce.dwell_s));
        for (k, cand) in c.list.as_slice().iter().enumerate() {
            let along = 0.07 * (k + 1) as f64;
            assert!((to_f64(cand.along_m) - along).abs() < 1e-6);
            let travelled = to_f64(b.touch.y - cand.state.pos.y);
            assert!(
                (travelled - along).abs() < tol_m,
                "k {k}: {travelled} vs {along}"
            );
            let t = to_f64(b.t_s) + along / -vy;
            assert!((to_f64(cand.t_s) - t).abs() < tol_s, "k {k}");
            let tau = t - to_f64(b.t_s) - dwell;
            let z = r + vz * tau - 0.5 * g * tau * tau;
            assert!((to_f64(cand.state.pos.z) - z).abs() < tol_m, "k {k}");
            // Robot frame: only y moves.
            let m = cand.pos_robot_m();
            assert!((to_f64(m.y - cand.state.pos.y) - 1.37).abs() < 1e-6);
        }
    }

    #[test]
    fn candidates_exact_f64() {
        candidates_sit_exactly_at_their_along_distance::<f64>(1e-10, 1e-11);
    }

    #[test]
    fn candidates_exact_f32() {
        candidates_sit_exactly_at_their_along_distance::<f32>(2e-5, 1e-5);
    }

    #[test]
    fn the_bounce_is_found_behind_a_ball_that_has_bounced() {
        let model = BallModel::<f64>::default();
        let s0 = topspin();
        let opts = CandidateOptions::<f64>::default();
        let ahead = post_bounce_candidates(&s0, 0.0, &model, &opts).expect("ahead");
        // A state 30 ms after the touch, off the rollout's grid.
        let c0 = ahead.list.get(1).expect("candidate");
        let later = c0.point().advance(0.0123, &model);
        for search in [BounceSearch::Auto, BounceSearch::Behind] {
            let o = opts.with_bounce(search);
            let behind =
                post_bounce_candidates(&later.state, later.t_s, &model, &o).expect("behind");
            assert_eq!(behind.bounce.found, BounceFound::Behind);
            // The backward search recovers the touch point and time (the dwell's slide
            // is taken back at the take-off velocity).
            let d = (behind.bounce.touch - ahead.bounce.touch).norm();
            assert!(d < 1e-6, "touch off by {d}");
            assert!((behind.bounce.t_s - ahead.bounce.t_s).abs() < 1e-7);
            for (a, b) in ahead.list.as_slice().iter().zip(behind.list.as_slice()) {
                assert!((a.state.pos - b.state.pos).norm() < 1e-5);
                assert!((a.t_s - b.t_s).abs() < 1e-6);
            }
        }
        // "Ahead" refuses it: the forward rollout meets no robot-half bounce.
        let o = opts.with_bounce(BounceSearch::Ahead);
        assert!(matches!(
            post_bounce_candidates(&later.state, later.t_s, &model, &o),
            Err(StrikeError::Infeasible(_))
        ));
    }

    #[test]
    fn balls_that_do_not_bounce_on_the_robot_half_are_infeasible() {
        let model = BallModel::<f64>::default();
        let opts = CandidateOptions::<f64>::default();
        // Into the net.
        let net = BallState::new(v3(0.0, 1.0, 0.08), v3(0.0, -5.0, 0.0), Vec3::zeros());
        assert_eq!(
            post_bounce_candidates(&net, 0.0, &model, &opts),
            Err(StrikeError::Infeasible(
                "the ball hits the net before bouncing on the robot's half"
            ))
        );
        // Away from the robot, over the opponent's half.
        let away = BallState::new(v3(0.0, 0.5, 0.3), v3(0.0, 4.0, 1.0), Vec3::zeros());
        assert!(matches!(
            post_bounce_candidates(&away, 0.0, &model, &opts),
            Err(StrikeError::Infeasible(_))
        ));
        // Long: over the robot's end line without touching the table.
        let long = BallState::new(v3(0.0, 1.0, 0.5), v3(0.0, -12.0, 2.0), Vec3::zeros());
        assert!(matches!(
            post_bounce_candidates(&long, 0.0, &model, &opts),
            Err(StrikeError::Infeasible(_))
        ));
    }

    #[test]
    fn the_path_ends_are_reported() {
        let model = BallModel::<f64>::default();
        // A short, low ball bounces twice on the robot's half.
        let short = BallState::new(v3(0.0, -0.2, 0.1), v3(0.0, -1.0, -0.5), Vec3::zeros());
        let c = post_bounce_candidates(&short, 0.0, &model, &CandidateOptions::default())
            .expect("path");
        assert_eq!(c.end, PathEnd::SecondBounce);
        assert!(c.list.len() < 12);
        // Enough candidates asked: all found.
        let c = post_bounce_candidates(
            &incoming::<f64>(),
            0.0,
            &model,
            &CandidateOptions::default().with_count(3),
        )
        .expect("path");
        assert_eq!((c.end, c.list.len()), (PathEnd::Complete, 3));
    }

    #[test]
    fn bad_options_and_states_are_invalid_input() {
        let model = BallModel::<f64>::default();
        let s = incoming::<f64>();
        let base = CandidateOptions::<f64>::default();
        for o in [
            base.with_count(0),
            base.with_count(MAX_CANDIDATES + 1),
            base.with_spacing(0.07, 0.0),
            base.with_spacing(-0.1, 0.07),
            base.with_spacing(f64::NAN, 0.07),
            base.with_rollout(RolloutOptions::default().with_dt_s(0.0)),
        ] {
            assert!(matches!(
                post_bounce_candidates(&s, 0.0, &model, &o),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        let mut bad = s;
        bad.vel.y = f64::NAN;
        assert!(matches!(
            post_bounce_candidates(&bad, 0.0, &model, &base),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            post_bounce_candidates(&s, f64::INFINITY, &model, &base),
            Err(StrikeError::InvalidInput(_))
        ));
    }

    #[test]
    fn points_along_match_the_candidates() {
        let model = BallModel::<f64>::default();
        let s0 = topspin();
        let opts = CandidateOptions::<f64>::default();
        let c = post_bounce_candidates(&s0, 0.0, &model, &opts).expect("path");
        let (a, b) = (c.list.get(2).expect("c2"), c.list.get(4).expect("c4"));
        let alongs = [a.along_m, 0.5 * (a.along_m + b.along_m), b.along_m];
        let mut out = CandidateList::new();
        let n = points_along(
            &a.point(),
            c.bounce.touch.y,
            &alongs,
            &model,
            0.004,
            100,
            &mut out,
        );
        assert_eq!(n, 3);
        let mid = c.list.get(3).expect("c3");
        // Two discretisations (4 ms steps from c2, the rollout's 20 ms): RK4's error only.
        for (p, q) in out.as_slice().iter().zip([a, mid, b]) {
            assert!((p.state.pos - q.state.pos).norm() < 1e-7, "{p:?} vs {q:?}");
            assert!((p.t_s - q.t_s).abs() < 1e-8);
        }
    }
}
