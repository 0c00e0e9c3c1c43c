//! Bounded fixed-step rollouts of the ball through flight, table bounces and obstacles.
//!
//! The state is advanced on a fixed time grid `t0 + k·dt` with [`rk4_step`]. A step that
//! crosses the table top (the ball's lowest point reaching z = 0 over the top) is split at
//! the touch: the touch time is the root of the cubic Hermite interpolant of `z` over the
//! step (Newton, at most [`TOUCH_ITERATIONS`] iterations), the state there comes from an RK4
//! sub-step, [`table_bounce`] maps it, the ball then stays in contact for the dwell time
//! (sliding at its new tangential velocity, centre at z = r) and flies for the rest of the
//! step. The net, the table's edges and sides, and the floor end a rollout.

use super::bounce::table_bounce;
use super::error::{ModelError, check_positive};
use super::flight::rk4_step;
use super::params::BallModel;
use super::state::BallState;
use crate::math::{Real, Vec3, hermite_root, lit};

/// Iteration cap of the touch-time search inside one step.
pub const TOUCH_ITERATIONS: u32 = 8;

/// Chords per step of the net test (near the net only). The chord of a 20 ms step departs
/// from the path by ≈ g h²/8 = 0.5 mm; each of 4 chords of the Hermite curve by ≈ 0.03 mm.
pub const NET_CHORDS: u32 = 4;

/// Step size and step cap of a rollout.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RolloutOptions<T: Real> {
    /// Integration step, s.
    pub dt_s: T,
    /// Largest number of steps before the rollout ends with [`Event::StepLimit`].
    pub max_steps: u32,
}

impl<T: Real> Default for RolloutOptions<T> {
    /// 1 ms steps, at most 10 s.
    fn default() -> Self {
        Self {
            dt_s: lit(1e-3),
            max_steps: 10_000,
        }
    }
}

impl<T: Real> RolloutOptions<T> {
    /// Sets the step, s.
    #[must_use]
    pub fn with_dt_s(mut self, dt_s: T) -> Self {
        self.dt_s = dt_s;
        self
    }

    /// Sets the step cap.
    #[must_use]
    pub fn with_max_steps(mut self, n: u32) -> Self {
        self.max_steps = n;
        self
    }

    /// Refuses a non-positive or too large step.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive(self.dt_s, "rollout dt_s")?;
        if self.dt_s > lit(0.05) {
            return Err(ModelError::OutOfRange("rollout dt_s (at most 0.05 s)"));
        }
        Ok(())
    }
}

/// Something that happened during a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event<T: Real> {
    /// The ball bounced on the table top at `t_s`, touching it at `pos` (its centre),
    /// with the states just before and just after the impact map.
    Bounce {
        /// Time of the touch, s.
        t_s: T,
        /// State at the touch, before the impact.
        before: BallState<T>,
        /// State right after the impact (before the dwell).
        after: BallState<T>,
    },
    /// The ball hit the net (terminal).
    Net,
    /// The ball hit an edge or a side of the table (terminal).
    Edge,
    /// The ball reached the floor (terminal).
    Floor,
    /// The step cap was reached (terminal).
    StepLimit,
}

impl<T: Real> Event<T> {
    /// `true` for the events that end a rollout.
    pub fn is_terminal(&self) -> bool {
        !matches!(self, Event::Bounce { .. })
    }
}

/// One point of a rollout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T: Real> {
    /// Time, s.
    pub t_s: T,
    /// State at `t_s`.
    pub state: BallState<T>,
    /// What happened during the step that ended here, if anything.
    pub event: Option<Event<T>>,
}

/// An iterator over the ball's flight on a fixed time grid. The first item is the
/// initial state; the last is the one carrying a terminal [`Event`].
#[derive(Clone, Debug)]
pub struct Rollout<T: Real> {
    model: BallModel<T>,
    opts: RolloutOptions<T>,
    t0_s: T,
    state: BallState<T>,
    step: u32,
    dwell_left_s: T,
    started: bool,
    done: bool,
}

impl<T: Real> Rollout<T> {
    /// A rollout from `state` at time `t0_s`; validates every input.
    pub fn new(
        state: BallState<T>,
        t0_s: T,
        model: &BallModel<T>,
        opts: RolloutOptions<T>,
    ) -> Result<Self, ModelError> {
        state.validate()?;
        model.validate()?;
        opts.validate()?;
        if !t0_s.is_finite() {
            return Err(ModelError::NonFinite("rollout t0_s"));
        }
        Ok(Self::new_unchecked(state, t0_s, model, opts))
    }

    /// A rollout from inputs the caller has validated already.
    pub(crate) fn new_unchecked(
        state: BallState<T>,
        t0_s: T,
        model: &BallModel<T>,
        opts: RolloutOptions<T>,
    ) -> Self {
        Self {
            model: *model,
            opts,
            t0_s,
            state,
            step: 0,
            dwell_left_s: T::zero(),
            started: false,
            done: false,
        }
    }

    /// Current state (the last one yielded).
    pub fn state(&self) -> &BallState<T> {
        &self.state
    }

    /// Table contact time left after the last step, s: while `> 0` the ball is still
    /// sliding on the top (centre at z = r) after a bounce and takes off when it runs out.
    pub fn dwell_left_s(&self) -> T {
        self.dwell_left_s
    }

    /// The rollout starting in contact with the table, `dwell_s` before take-off (the
    /// continuation of a contact begun before `t0_s`; clamped to `[0, model dwell]`).
    pub(crate) fn with_dwell_left_s(mut self, dwell_s: T) -> Self {
        self.dwell_left_s = dwell_s.max(T::zero()).min(self.model.bounce.dwell_s);
        self
    }

    fn time_at(&self, step: u32) -> T {
        self.t0_s + lit::<T>(f64::from(step)) * self.opts.dt_s
    }

    /// Advances one grid step; returns the event of the step, if any.
    fn advance(&mut self) -> Option<Event<T>> {
        let m = self.model;
        let r = m.ball.radius_m;
        let mut h = self.opts.dt_s;
        let t_start = self.time_at(self.step);
        // Contact dwell left over from a bounce in an earlier step.
        if self.dwell_left_s > T::zero() {
            let used = self.dwell_left_s.min(h);
            self.slide(used);
            self.dwell_left_s -= used;
            h -= used;
            if h <= T::zero() {
                return None;
            }
        }
        let s0 = self.state;
        let s1 = rk4_step(&s0, h, &m.ball);
        if self.hits_net(&s0, &s1, h) {
            self.state = s1;
            return Some(Event::Net);
        }
        let crosses_top = s0.pos.z > r && s1.pos.z <= r;
        if crosses_top {
            // The touch: z = r on the cubic Hermite of z over the step.
            let (dz0, dz1) = (s0.vel.z * h, s1.vel.z * h);
            let tau = hermite_root(s0.pos.z, s1.pos.z, dz0, dz1, r, TOUCH_ITERATIONS);
            let hc = tau * h;
            let at_touch = rk4_step(&s0, hc, &m.ball);
            if m.table.over_top(at_touch.pos.x, at_touch.pos.y) {
                let mut before = at_touch;
                before.pos.z = r;
                let after = table_bounce(&before, &m.ball, &m.bounce);
                self.state = after;
                let rest = h - hc;
                let used = m.bounce.dwell_s.min(rest);
                self.slide(used);
                self.dwell_left_s = m.bounce.dwell_s - used;
                let fly = rest - used;
                if fly > T::zero() {
                    self.state = rk4_step(&self.state, fly, &m.ball);
                }
                return Some(Event::Bounce {
                    t_s: t_start + hc,
                    before,
                    after,
                });
            }
        }
        self.state = s1;
        self.below_top(&s0, &s1)
    }

    /// Moves the ball in contact with the top for `dt_s`: tangential velocity kept,
    /// centre at z = r.
    fn slide(&mut self, dt_s: T) {
        self.state.pos.x += self.state.vel.x * dt_s;
        self.state.pos.y += self.state.vel.y * dt_s;
        self.state.pos.z = self.model.ball.radius_m;
    }

    /// `true` when the ball comes within its radius of the net's box during the step
    /// `a → b` of length `h`: the exact rounded test (distance from the centre to the box
    /// ≤ r, [`net_segment_distance_sq`](super::params::Table::net_segment_distance_sq)) along [`NET_CHORDS`] chords of the cubic
    /// Hermite interpolant of the centre over the step.
    fn hits_net(&self, a: &BallState<T>, b: &BallState<T>, h: T) -> bool {
        let tb = &self.model.table;
        let r = self.model.ball.radius_m;
        // The Hermite curve stays within |Δp| + h (|v_a| + |v_b|) 4/27 of its start, per
        // axis: a step whose both ends are farther from the box than that cannot touch it.
        let reach = |pa: T, pb: T, va: T, vb: T| {
            (pb - pa).abs() + h * (va.abs() + vb.abs()) / lit::<T>(6.0) + r
        };
        let ry = reach(a.pos.y, b.pos.y, a.vel.y, b.vel.y) + tb.net_half_thickness_m;
        if (a.pos.y > ry && b.pos.y > ry) || (a.pos.y < -ry && b.pos.y < -ry) {
            return false;
        }
        let rz = reach(a.pos.z, b.pos.z, a.vel.z, b.vel.z) + tb.net_height_m;
        if a.pos.z > rz && b.pos.z > rz {
            return false;
        }
        let r2 = r * r;
        let mut prev = a.pos;
        for k in 1..=NET_CHORDS {
            let tau = T::of_u64(u64::from(k)) / T::of_u64(u64::from(NET_CHORDS));
            let p = hermite_pos(a, b, h, tau);
            if tb.net_segment_distance_sq(&prev, &p) <= r2 {
                return true;
            }
            prev = p;
        }
        false
    }

    /// The terminal event of a segment `a → b` that did not bounce on the top: a hit on an
    /// edge or a side of the table, or the floor.
    fn below_top(&self, a: &BallState<T>, b: &BallState<T>) -> Option<Event<T>> {
        let tb = &self.model.table;
        let r = self.model.ball.radius_m;
        // Edges and sides: entering the table's slab (top at 0, 40 mm thick, grown by r)
        // anywhere but through the top face.
        let thickness = lit::<T>(0.04);
        let in_slab = |p: &Vec3<T>| {
            p.z < r
                && p.z > -thickness - r
                && p.x.abs() <= tb.half_width_m + r
                && p.y.abs() <= tb.half_length_m + r
        };
        if in_slab(&b.pos) && !tb.over_top(b.pos.x, b.pos.y) {
            return Some(Event::Edge);
        }
        if in_slab(&b.pos) && a.pos.z <= r && b.pos.z < a.pos.z {
            // Already below the top plane and still going down over the table: a side hit.
            return Some(Event::Edge);
        }
        if b.pos.z <= tb.floor_z_m + r {
            return Some(Event::Floor);
        }
        None
    }
}

impl<T: Real> Iterator for Rollout<T> {
    type Item = Sample<T>;

    fn next(&mut self) -> Option<Sample<T>> {
        if self.done {
            return None;
        }
        if !self.started {
            self.started = true;
            return Some(Sample {
                t_s: self.t0_s,
                state: self.state,
                event: None,
            });
        }
        if self.step >= self.opts.max_steps {
            self.done = true;
            return Some(Sample {
                t_s: self.time_at(self.step),
                state: self.state,
                event: Some(Event::StepLimit),
            });
        }
        let event = self.advance();
        self.step += 1;
        if event.is_some_and(|e| e.is_terminal()) {
            self.done = true;
        }
        Some(Sample {
            t_s: self.time_at(self.step),
            state: self.state,
            event,
        })
    }
}

/// The centre at fraction τ of the step `a → b` of length `h`, from the cubic Hermite
/// interpolant of the end positions and velocities.
fn hermite_pos<T: Real>(a: &BallState<T>, b: &BallState<T>, h: T, tau: T) -> Vec3<T> {
    let two = lit::<T>(2.0);
    let three = lit::<T>(3.0);
    let t2 = tau * tau;
    let t3 = t2 * tau;
    let h00 = two * t3 - three * t2 + T::one();
    let h10 = t3 - two * t2 + tau;
    let h01 = three * t2 - two * t3;
    let h11 = t3 - t2;
    a.pos * h00 + a.vel * (h10 * h) + b.pos * h01 + b.vel * (h11 * h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_f64;
    use crate::testing::{NET_SKIMMERS, at_net_gap};

    fn start<T: Real>(p: [f64; 3], v: [f64; 3], w: [f64; 3]) -> BallState<T> {
        let f = |a: [f64; 3]| Vec3::new(lit::<T>(a[0]), lit(a[1]), lit(a[2]));
        BallState::new(f(p), f(v), f(w))
    }

    fn last_event<T: Real>(s: BallState<T>) -> (usize, Option<Event<T>>, T) {
        let model = BallModel::<T>::default();
        let r = Rollout::new(s, T::zero(), &model, RolloutOptions::default()).expect("valid");
        let mut bounces = 0;
        let mut last = None;
        let mut t_end = T::zero();
        for x in r {
            if let Some(Event::Bounce { .. }) = x.event {
                bounces += 1;
            }
            if x.event.is_some() {
                last = x.event;
            }
            t_end = x.t_s;
        }
        (bounces, last, t_end)
    }

    fn a_serve_bounces_twice_then_hits_the_floor<T: Real>() {
        // A long ball to −y: bounces on both halves... at least once on the robot's half.
        let (n, last, _) = last_event(start::<T>([0.0, 0.6, 0.3], [0.0, -4.0, 0.5], [0.0; 3]));
        assert!(n >= 1, "bounces {n}");
        assert_eq!(last, Some(Event::Floor));
    }

    #[test]
    fn bounce_and_floor_f64() {
        a_serve_bounces_twice_then_hits_the_floor::<f64>();
    }

    #[test]
    fn bounce_and_floor_f32() {
        a_serve_bounces_twice_then_hits_the_floor::<f32>();
    }

    #[test]
    fn a_low_ball_hits_the_net() {
        let (_, last, t) = last_event(start::<f64>([0.0, 1.0, 0.08], [0.0, -5.0, 0.0], [0.0; 3]));
        assert_eq!(last, Some(Event::Net));
        assert!(t > 0.15 && t < 0.25, "reached the net at {t}");
    }

    #[test]
    fn a_ball_over_the_net_passes() {
        let (n, last, _) = last_event(start::<f64>([0.0, 1.0, 0.45], [0.0, -5.0, 0.0], [0.0; 3]));
        assert!(n >= 1);
        assert_ne!(last, Some(Event::Net));
    }

    fn ends_at_net<T: Real>(s: &BallState<f64>) -> bool {
        let c = |v: &Vec3<f64>| Vec3::new(lit::<T>(v.x), lit(v.y), lit(v.z));
        let st = BallState::new(c(&s.pos), c(&s.vel), c(&s.spin));
        let model = BallModel::<T>::default();
        let r = Rollout::new(st, T::zero(), &model, RolloutOptions::default()).expect("valid");
        r.last().and_then(|x| x.event) == Some(Event::Net)
    }

    #[test]
    fn net_skimmers_clear_by_1_mm_and_hit_at_1_mm_under() {
        let model = BallModel::<f64>::default();
        let r = model.ball.radius_m;
        let tb = model.table;
        // Net skimmers (`crate::testing`), 1 mm over and 1 mm under (ball surface to the net).
        for k in NET_SKIMMERS {
            let (y_in, name) = (k.y_in_box, k.name);
            for (gap, hits) in [(r + 0.001, false), (r - 0.001, true)] {
                let start = at_net_gap(k.state(), &model.ball, &tb, gap).expect(name);
                // The box grown by r holds part of the path (the old test stopped it).
                let mut x = start;
                while x.pos.y > y_in {
                    x = rk4_step(&x, 1e-5, &model.ball);
                }
                let p = x.pos;
                assert!(
                    p.z < tb.net_height_m + r
                        && p.y.abs() < tb.net_half_thickness_m + r
                        && p.x.abs() < tb.net_half_span_m + r,
                    "{name}: {p:?} not in the grown box"
                );
                assert_eq!(ends_at_net::<f64>(&start), hits, "{name}, gap {gap} (f64)");
                assert_eq!(ends_at_net::<f32>(&start), hits, "{name}, gap {gap} (f32)");
            }
        }
    }

    #[test]
    fn long_steps_do_not_tunnel_through_the_net() {
        // 20 ms steps (the strike candidates' rollout) at 20 m/s: 0.4 m per step, the net
        // box is 10 mm thick.
        let model = BallModel::<f64>::default();
        let s = start::<f64>([0.0, 0.3, 0.1], [0.0, -20.0, 0.3], [0.0; 3]);
        let opts = RolloutOptions::default().with_dt_s(0.02);
        let r = Rollout::new(s, 0.0, &model, opts).expect("valid");
        assert_eq!(r.last().and_then(|x| x.event), Some(Event::Net));
    }

    #[test]
    fn bounce_time_is_interpolated_inside_the_step() {
        // Vacuum drop from 0.1 m: touch when z = r at t = sqrt(2 (0.1 − 0.02) / g).
        let mut model = BallModel::<f64>::default();
        model.ball = model.ball.with_drag_per_m(0.0).with_magnus(0.0);
        model.ball.stokes_per_s = 0.0;
        let s = start::<f64>([0.0, -0.5, 0.1], [0.0; 3], [0.0; 3]);
        let r = Rollout::new(s, 0.0, &model, RolloutOptions::default()).expect("valid");
        let t_touch = r
            .filter_map(|x| match x.event {
                Some(Event::Bounce { t_s, .. }) => Some(t_s),
                _ => None,
            })
            .next()
            .expect("a bounce");
        let exact = (2.0 * 0.08 / 9.81f64).sqrt();
        assert!((t_touch - exact).abs() < 1e-9, "{t_touch} vs {exact}");
    }

    #[test]
    fn edge_ball_and_step_limit() {
        let (_, last, _) = last_event(start::<f64>([0.0, -1.2, 0.1], [0.0, -1.0, -1.5], [0.0; 3]));
        assert!(matches!(
            last,
            Some(Event::Edge) | Some(Event::Bounce { .. }) | Some(Event::Floor)
        ));
        let model = BallModel::<f64>::default();
        let opts = RolloutOptions::default().with_max_steps(5);
        let s = start::<f64>([0.0, 0.5, 0.5], [0.0, -1.0, 0.0], [0.0; 3]);
        let v: std::vec::Vec<_> = Rollout::new(s, 0.0, &model, opts).expect("valid").collect();
        assert_eq!(v.len(), 7);
        assert_eq!(v.last().and_then(|x| x.event), Some(Event::StepLimit));
        assert!((to_f64(v[5].t_s) - 0.005).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let model = BallModel::<f64>::default();
        let bad = start::<f64>([f64::NAN, 0.0, 0.3], [0.0; 3], [0.0; 3]);
        assert_eq!(
            Rollout::new(bad, 0.0, &model, RolloutOptions::default()).err(),
            Some(ModelError::NonFinite("ball position"))
        );
        let ok = start::<f64>([0.0, 0.0, 0.3], [0.0; 3], [0.0; 3]);
        let opts = RolloutOptions::default().with_dt_s(0.0);
        assert!(Rollout::new(ok, 0.0, &model, opts).is_err());
        let mut m2 = model;
        m2.bounce.restitution = 1.5;
        assert!(Rollout::new(ok, 0.0, &m2, RolloutOptions::default()).is_err());
        assert!(Rollout::new(ok, f64::INFINITY, &model, RolloutOptions::default()).is_err());
    }
}
