//! The truth ball: the sim's own integration of the ball's flight, table bounces and its
//! contacts with the net, the paddle, the floor and the arena.
//!
//! # What it shares with the core, and what it does not
//! The flight derivative and the table's impact map are the core's functions
//! ([`rk4_step`], [`table_bounce`]): they are the validated model of DeepMind's MuJoCo
//! ball (`physics.md`), and the sim's nominal ball must reproduce that fixture. What makes
//! the sim an independent world is everything around them:
//! - **parameters drawn per trial** ([`TruthPhysics::draw`]): table restitution and
//!   friction, drag, Magnus, rubber restitution and friction, uniformly around nominal
//!   (`Randomisation`); the core never sees the drawn values;
//! - **sub-stepping** (`BallConfig::substeps`, 0.25 ms by default) with the table touch
//!   found by regula falsi on the integrator itself (not a Hermite interpolant);
//! - **the paddle** (parry time of impact against the rapier pose, the rubber model of
//!   [`crate::paddle`]), the **net** as a box that the ball touches when its centre comes
//!   within r of it (parry's point-to-cuboid distance along each sub-step: the rounded
//!   Minkowski sum, a touch kills the ball), table **edges** and sides, the
//!   **floor** and the arena bounds — all terminal except bounces and hits.
//!
//! After a table bounce the ball stays in contact for the dwell time (sliding at its new
//! tangential velocity, centre at z = r) before it takes off, as MuJoCo's soft contact
//! does (`physics.md`: 2.98 ms).

use rapier3d::parry::query::PointQuery;
use rapier3d::parry::shape::{Cuboid, Cylinder};

use pingpong_core::ball::{
    BallModel, BallParams, BallState, BounceParams, Table, rk4_step, table_bounce,
};
use pingpong_core::math::Vec3;

use crate::config::{BallConfig, PaddleConfig, Randomisation, RubberParams};
use crate::paddle::{Contact, PaddleMotion, find_contact, rubber_impact, to_glam};
use crate::rng::Rng;

/// The physical parameters of one trial (nominal or drawn).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthPhysics {
    /// The ball in the air.
    pub ball: BallParams<f64>,
    /// The table's impact map.
    pub bounce: BounceParams<f64>,
    /// The table and the net.
    pub table: Table<f64>,
    /// The paddle's rubber.
    pub rubber: RubberParams,
}

impl TruthPhysics {
    /// The nominal values of the configuration.
    pub fn nominal(ball: &BallConfig, paddle: &PaddleConfig) -> Self {
        let m = ball.model();
        Self {
            ball: m.ball,
            bounce: m.bounce,
            table: m.table,
            rubber: paddle.rubber,
        }
    }

    /// A draw around the nominal values (the nominal values when `r` is disabled). Six
    /// uniforms are consumed in a fixed order whatever the ranges.
    pub fn draw(
        ball: &BallConfig,
        paddle: &PaddleConfig,
        r: &Randomisation,
        rng: &mut Rng,
    ) -> Self {
        let mut p = Self::nominal(ball, paddle);
        let mut f = |x: f64, w: f64| {
            let u = rng.range(-1.0, 1.0);
            if r.enabled { x * (1.0 + w * u) } else { x }
        };
        p.bounce.restitution = f(p.bounce.restitution, r.table_restitution).min(1.0);
        p.bounce.friction = f(p.bounce.friction, r.table_friction);
        p.ball.drag_per_m = f(p.ball.drag_per_m, r.drag);
        p.ball.magnus = f(p.ball.magnus, r.magnus);
        p.rubber.restitution = f(p.rubber.restitution, r.paddle_restitution).min(1.0);
        p.rubber.friction = f(p.rubber.friction, r.paddle_friction);
        p
    }

    /// The drawn values, for a trial's record.
    pub fn record(&self) -> PhysicsRecord {
        PhysicsRecord {
            table_restitution: self.bounce.restitution,
            table_friction: self.bounce.friction,
            drag_per_m: self.ball.drag_per_m,
            magnus: self.ball.magnus,
            paddle_restitution: self.rubber.restitution,
            paddle_friction: self.rubber.friction,
        }
    }

    /// The ball and table part in the core's type.
    pub fn model(&self) -> BallModel<f64> {
        BallModel {
            ball: self.ball,
            bounce: self.bounce,
            table: self.table,
        }
    }
}

/// The randomised values of a trial (serde, for records).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PhysicsRecord {
    /// Table restitution e.
    pub table_restitution: f64,
    /// Table friction μ.
    pub table_friction: f64,
    /// Quadratic drag k_d, 1/m.
    pub drag_per_m: f64,
    /// Magnus coefficient k_m.
    pub magnus: f64,
    /// Rubber restitution ε.
    pub paddle_restitution: f64,
    /// Rubber friction μ.
    pub paddle_friction: f64,
}

/// What happened to the ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BallEventKind {
    /// A bounce on the table top; `after` is the state right after the impact map.
    Table {
        /// State right after the impact.
        after: BallState<f64>,
    },
    /// A paddle hit; `after` is the state right after the rubber's impact map.
    Paddle {
        /// State right after the impact.
        after: BallState<f64>,
        /// The contact.
        contact: Contact,
        /// The paddle surface's velocity at the contact point, m/s.
        surface_vel: Vec3<f64>,
    },
    /// The ball touched the net (terminal).
    Net,
    /// The ball hit an edge or a side of the table (terminal).
    Edge,
    /// The ball reached the floor (terminal).
    Floor,
    /// The ball left the arena (terminal).
    OutOfArena,
}

impl BallEventKind {
    /// `true` for the events that end the ball's flight.
    pub fn is_terminal(&self) -> bool {
        matches!(
            self,
            BallEventKind::Net
                | BallEventKind::Edge
                | BallEventKind::Floor
                | BallEventKind::OutOfArena
        )
    }
}

/// An event of the ball with its time and the state just before it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallEvent {
    /// World time, s.
    pub t_s: f64,
    /// The state at the event (before any impact).
    pub state: BallState<f64>,
    /// What happened.
    pub kind: BallEventKind,
}

/// The paddle as the ball sees it during one world step.
#[derive(Clone, Copy, Debug)]
pub struct PaddleInStep<'a> {
    /// The paddle's motion over the step (time 0 = the step's start).
    pub motion: &'a PaddleMotion,
    /// Its shape.
    pub shape: &'a Cylinder,
}

/// Events a sub-step may hold before the rest of it is integrated without checks.
const MAX_EVENTS_PER_SUBSTEP: usize = 4;
/// Iterations of the touch-time search.
const TOUCH_ITERATIONS: usize = 30;
/// Iterations of the net-touch searches (golden section, then bisection): 2⁻⁴⁰ of a
/// sub-step's chord.
const NET_ITERATIONS: usize = 40;
/// Thickness of the table top below z = 0, m (edges and sides).
const TABLE_THICKNESS_M: f64 = 0.04;

/// The ball in flight.
#[derive(Clone, Debug)]
pub struct TruthBall {
    state: BallState<f64>,
    t_s: f64,
    dwell_left_s: f64,
    alive: bool,
    physics: TruthPhysics,
    substeps: u32,
    arena: [f64; 3],
}

impl TruthBall {
    /// A ball at `state` at world time `t_s`.
    pub fn new(state: BallState<f64>, t_s: f64, physics: &TruthPhysics, cfg: &BallConfig) -> Self {
        Self {
            state,
            t_s,
            dwell_left_s: 0.0,
            alive: true,
            physics: *physics,
            substeps: cfg.substeps.max(1),
            arena: cfg.arena_half_extent_m,
        }
    }

    /// The state now.
    pub fn state(&self) -> &BallState<f64> {
        &self.state
    }

    /// World time of the state, s.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// `false` once a terminal event happened; the state is then frozen.
    pub fn alive(&self) -> bool {
        self.alive
    }

    /// `true` while the ball is sliding on the table after a bounce.
    pub fn in_table_contact(&self) -> bool {
        self.dwell_left_s > 0.0
    }

    /// The parameters it flies with.
    pub fn physics(&self) -> &TruthPhysics {
        &self.physics
    }

    /// Replaces the state (a launcher or the opponent's hit), keeping the ball alive.
    pub fn set_state(&mut self, state: BallState<f64>) {
        self.state = state;
        self.dwell_left_s = 0.0;
        self.alive = true;
    }

    /// Puts the ball at `state` at world time `t_s` (a replayed recording carries it).
    pub fn place(&mut self, state: BallState<f64>, t_s: f64) {
        self.set_state(state);
        self.t_s = t_s;
    }

    /// Advances to `t_end_s` (the end of the world step that began at `t_step_s`),
    /// sub-stepped. `trace` receives `(t, position)` at every sub-step end and event;
    /// `events` receives the events.
    pub fn advance(
        &mut self,
        t_step_s: f64,
        t_end_s: f64,
        paddle: Option<PaddleInStep<'_>>,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<BallEvent>,
    ) {
        if !self.alive {
            return;
        }
        let n = self.substeps;
        let t0 = self.t_s;
        let span = t_end_s - t0;
        if span <= 0.0 {
            return;
        }
        for k in 1..=n {
            let t_sub_end = if k == n {
                t_end_s
            } else {
                t0 + span * f64::from(k) / f64::from(n)
            };
            self.substep(t_step_s, t_sub_end, paddle, trace, events);
            if !self.alive {
                return;
            }
        }
    }

    fn substep(
        &mut self,
        t_step_s: f64,
        t_end_s: f64,
        paddle: Option<PaddleInStep<'_>>,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<BallEvent>,
    ) {
        let p = self.physics;
        let r = p.ball.radius_m;
        let mut paddle_armed = true;
        for _ in 0..MAX_EVENTS_PER_SUBSTEP {
            let h = t_end_s - self.t_s;
            if h <= 1e-12 {
                break;
            }
            if self.dwell_left_s > 0.0 {
                let used = self.dwell_left_s.min(h);
                self.state.pos.x += self.state.vel.x * used;
                self.state.pos.y += self.state.vel.y * used;
                self.state.pos.z = r;
                self.dwell_left_s -= used;
                self.t_s += used;
                continue;
            }
            let s0 = self.state;
            let s1 = rk4_step(&s0, h, &p.ball);
            // Candidate events inside (0, h]: the table top and the paddle.
            let table = self.table_touch(&s0, &s1, h);
            let hit = match (paddle, paddle_armed) {
                (Some(pd), true) => find_contact(
                    pd.motion,
                    pd.shape,
                    r,
                    &s0.pos,
                    &s1.pos,
                    self.t_s - t_step_s,
                    t_end_s - t_step_s,
                )
                .map(|c| (c, pd)),
                _ => None,
            };
            let t_hit = hit.map(|(c, _)| c.t_s + t_step_s - self.t_s);
            if let Some(tau) = self.net_touch(&s0, &s1, h)
                && table.is_none_or(|t| tau <= t)
                && t_hit.is_none_or(|t| tau <= t)
            {
                let at = rk4_step(&s0, tau, &p.ball);
                self.t_s += tau;
                self.state = at;
                self.alive = false;
                events.push(BallEvent {
                    t_s: self.t_s,
                    state: at,
                    kind: BallEventKind::Net,
                });
                trace.push((self.t_s, self.state.pos));
                return;
            }
            match (table, t_hit) {
                (Some(tau), th) if th.is_none_or(|th| tau <= th) => {
                    let mut before = rk4_step(&s0, tau, &p.ball);
                    before.pos.z = r;
                    let after = table_bounce(&before, &p.ball, &p.bounce);
                    self.t_s += tau;
                    self.state = after;
                    self.dwell_left_s = p.bounce.dwell_s;
                    events.push(BallEvent {
                        t_s: self.t_s,
                        state: before,
                        kind: BallEventKind::Table { after },
                    });
                    trace.push((self.t_s, self.state.pos));
                }
                (_, Some(tau)) => {
                    let Some((contact, pd)) = hit else { break };
                    let tau = tau.max(0.0);
                    let before = rk4_step(&s0, tau, &p.ball);
                    let t_rel = contact.t_s;
                    let surface_vel = pd.motion.velocity_at(t_rel, &contact.point);
                    let after =
                        rubber_impact(&before, &contact.normal, &surface_vel, &p.rubber, &p.ball);
                    self.t_s += tau;
                    self.state = after;
                    // One paddle contact per sub-step: the rest of it flies free.
                    paddle_armed = false;
                    if after != before {
                        events.push(BallEvent {
                            t_s: self.t_s,
                            state: before,
                            kind: BallEventKind::Paddle {
                                after,
                                contact,
                                surface_vel,
                            },
                        });
                    }
                    trace.push((self.t_s, self.state.pos));
                }
                _ => {
                    self.state = s1;
                    self.t_s = t_end_s;
                    if let Some(kind) = self.terminal(&s0, &s1) {
                        self.alive = false;
                        events.push(BallEvent {
                            t_s: self.t_s,
                            state: s1,
                            kind,
                        });
                    }
                    trace.push((self.t_s, self.state.pos));
                    return;
                }
            }
        }
        // Event cap reached (or nothing left): integrate the rest without checks.
        let h = t_end_s - self.t_s;
        if h > 1e-12 && self.dwell_left_s <= 0.0 {
            self.state = rk4_step(&self.state, h, &p.ball);
        }
        self.t_s = t_end_s;
        trace.push((self.t_s, self.state.pos));
    }

    /// Time after `s0` at which the ball touches the table top within the step `s0 → s1`
    /// of length `h`, over the top; regula falsi (Illinois) on the integrator.
    fn table_touch(&self, s0: &BallState<f64>, s1: &BallState<f64>, h: f64) -> Option<f64> {
        let p = &self.physics;
        let r = p.ball.radius_m;
        if !(s0.pos.z > r && s1.pos.z <= r) {
            return None;
        }
        let f = |tau: f64| rk4_step(s0, tau, &p.ball).pos.z - r;
        let (mut a, mut fa) = (0.0, s0.pos.z - r);
        let (mut b, mut fb) = (h, s1.pos.z - r);
        let mut side = 0i8;
        let mut tau = b;
        for _ in 0..TOUCH_ITERATIONS {
            tau = (a * fb - b * fa) / (fb - fa);
            let ft = f(tau);
            if ft.abs() < 1e-12 || (b - a) < 1e-12 {
                break;
            }
            if ft > 0.0 {
                a = tau;
                fa = ft;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            } else {
                b = tau;
                fb = ft;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            }
        }
        let at = rk4_step(s0, tau, &p.ball);
        p.table.over_top(at.pos.x, at.pos.y).then_some(tau)
    }

    /// Time after `s0` at which the ball first touches the net within the step `s0 → s1`
    /// of length `h` (`Some(0)` when it touches it already), along the chord (it departs
    /// from the path of a 0.25 ms sub-step by ≈ g h²/8 < 0.1 µm).
    ///
    /// The gap `g(τ)` = parry's distance from the centre to the net's cuboid − r is convex
    /// and 1-Lipschitz in the distance moved: no touch when `g(0) + g(1) > |chord|`;
    /// otherwise a golden-section search for the smallest gap, and a bisection for its
    /// first zero ([`NET_ITERATIONS`] each). parry's shape cast of a ball against a
    /// cuboid was not used: it misses touches on the rounded edges (a ball moving along
    /// the top edge's direction, or starting within reach).
    fn net_touch(&self, s0: &BallState<f64>, s1: &BallState<f64>, h: f64) -> Option<f64> {
        let tb = &self.physics.table;
        let r = self.physics.ball.radius_m;
        let half_h = 0.5 * tb.net_height_m;
        let net = Cuboid::new(to_glam(&Vec3::new(
            tb.net_half_span_m,
            tb.net_half_thickness_m,
            half_h,
        )));
        // Relative to the box's centre (f32 queries).
        let a = s0.pos - Vec3::new(0.0, 0.0, half_h);
        let d = s1.pos - s0.pos;
        let gap =
            |tau: f64| f64::from(net.distance_to_local_point(to_glam(&(a + d * tau)), true)) - r;
        let (g0, g1) = (gap(0.0), gap(1.0));
        if g0 <= 0.0 {
            return Some(0.0);
        }
        if g0 + g1 > d.norm() {
            return None;
        }
        // The first τ with a gap ≤ 0 (1 if it is the end).
        let mut hit = (g1 <= 0.0).then_some(1.0);
        if hit.is_none() {
            let phi = 0.5 * (5f64.sqrt() - 1.0);
            let (mut lo, mut hi) = (0.0, 1.0);
            let mut x1 = hi - phi * (hi - lo);
            let mut x2 = lo + phi * (hi - lo);
            let (mut f1, mut f2) = (gap(x1), gap(x2));
            for _ in 0..NET_ITERATIONS {
                if f1 <= 0.0 {
                    hit = Some(x1);
                    break;
                }
                if f2 <= 0.0 {
                    hit = Some(x2);
                    break;
                }
                if f1 < f2 {
                    hi = x2;
                    (x2, f2) = (x1, f1);
                    x1 = hi - phi * (hi - lo);
                    f1 = gap(x1);
                } else {
                    lo = x1;
                    (x1, f1) = (x2, f2);
                    x2 = lo + phi * (hi - lo);
                    f2 = gap(x2);
                }
            }
        }
        let mut hi = hit?;
        let mut lo = 0.0;
        for _ in 0..NET_ITERATIONS {
            let mid = 0.5 * (lo + hi);
            if gap(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi * h)
    }

    /// The terminal event of a free segment `s0 → s1`, if any (the net is
    /// [`Self::net_touch`]'s).
    fn terminal(&self, s0: &BallState<f64>, s1: &BallState<f64>) -> Option<BallEventKind> {
        let p = &self.physics;
        let tb = &p.table;
        let r = p.ball.radius_m;
        let c = s1.pos;
        // Edges and sides: entering the table's slab other than through the top.
        let in_slab = |q: &Vec3<f64>| {
            q.z < r
                && q.z > -TABLE_THICKNESS_M - r
                && q.x.abs() <= tb.half_width_m + r
                && q.y.abs() <= tb.half_length_m + r
        };
        if in_slab(&c) && (!tb.over_top(c.x, c.y) || (s0.pos.z <= r && c.z < s0.pos.z)) {
            return Some(BallEventKind::Edge);
        }
        if c.z <= tb.floor_z_m + r {
            return Some(BallEventKind::Floor);
        }
        let a = self.arena;
        if c.x.abs() > a[0] || c.y.abs() > a[1] || c.z > a[2] {
            return Some(BallEventKind::OutOfArena);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pingpong_core::testing::{NET_SKIMMERS, at_net_gap};

    fn ball_at(p: [f64; 3], v: [f64; 3]) -> TruthBall {
        let c = BallConfig::default();
        let phys = TruthPhysics::nominal(&c, &PaddleConfig::default());
        let s = BallState::new(Vec3::from(p), Vec3::from(v), Vec3::zeros());
        TruthBall::new(s, 0.0, &phys, &c)
    }

    fn run(b: &mut TruthBall, steps: usize) -> Vec<BallEvent> {
        let mut ev = Vec::new();
        let mut trace = Vec::new();
        for k in 0..steps {
            let t0 = k as f64 * 1e-3;
            b.advance(t0, t0 + 1e-3, None, &mut trace, &mut ev);
        }
        ev
    }

    #[test]
    fn vacuum_drop_touches_at_the_exact_time() {
        let mut b = ball_at([0.0, -0.5, 0.1], [0.0; 3]);
        b.physics.ball.drag_per_m = 0.0;
        b.physics.ball.stokes_per_s = 0.0;
        let ev = run(&mut b, 200);
        let t = ev
            .iter()
            .find(|e| matches!(e.kind, BallEventKind::Table { .. }))
            .map(|e| e.t_s)
            .expect("a bounce");
        let exact = (2.0 * 0.08 / 9.81f64).sqrt();
        assert!((t - exact).abs() < 1e-9, "{t} vs {exact}");
    }

    /// A ball from `p`, `v` flown for `steps` world steps: its last event's kind, the ball
    /// and every event.
    fn fly(
        p: [f64; 3],
        v: [f64; 3],
        steps: usize,
    ) -> (Option<BallEventKind>, TruthBall, Vec<BallEvent>) {
        let mut b = ball_at(p, v);
        let ev = run(&mut b, steps);
        (ev.last().map(|e| e.kind), b, ev)
    }

    #[test]
    fn low_ball_hits_the_net_and_dies() {
        let (last, b, ev) = fly([0.0, 1.0, 0.08], [0.0, -5.0, 0.0], 1000);
        assert_eq!(last, Some(BallEventKind::Net), "{ev:?}");
        assert!(!b.alive());
    }

    #[test]
    fn net_skimmers_clear_by_1_mm_and_hit_at_1_mm_under() {
        let c = BallConfig::default();
        let phys = TruthPhysics::nominal(&c, &PaddleConfig::default());
        let r = phys.ball.radius_m;
        // Where the box grown by r and the rounded shape differ (the core's net skimmers).
        for k in NET_SKIMMERS {
            let name = k.name;
            for (gap, hits) in [(r + 0.001, false), (r - 0.001, true)] {
                let start = at_net_gap(k.state(), &phys.ball, &phys.table, gap).expect(name);
                let mut b = TruthBall::new(start, 0.0, &phys, &c);
                let ev = run(&mut b, 400);
                let net = ev.iter().find(|e| e.kind == BallEventKind::Net);
                assert_eq!(net.is_some(), hits, "{name}, gap {gap}: {ev:?}");
                if let Some(e) = net {
                    // The touch: the centre at r from the box, to parry's f32 precision.
                    let d = phys.table.net_distance_sq(&e.state.pos).sqrt();
                    assert!((d - r).abs() < 2e-5, "{name}: touch at {d}");
                    assert_eq!(b.state().pos, e.state.pos);
                } else {
                    // Past the net (flying on, or bounced, or down on the floor).
                    assert!(b.state().pos.y < -0.3, "{name}: {:?} {ev:?}", b.state());
                }
            }
        }
    }

    #[test]
    fn long_ball_reaches_the_floor() {
        let (last, _, ev) = fly([0.0, 1.0, 0.5], [0.0, -9.0, 1.0], 3000);
        assert_eq!(last, Some(BallEventKind::Floor), "{ev:?}");
    }

    #[test]
    fn draws_stay_in_their_ranges_and_respect_off() {
        let (c, pc) = (BallConfig::default(), PaddleConfig::default());
        let nominal = TruthPhysics::nominal(&c, &pc);
        let r = Randomisation::default();
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let d = TruthPhysics::draw(&c, &pc, &r, &mut rng);
            let rel = |x: f64, n: f64| (x / n - 1.0).abs();
            assert!(
                rel(d.bounce.restitution, nominal.bounce.restitution)
                    <= r.table_restitution + 1e-12
            );
            assert!(d.bounce.restitution <= 1.0 && d.rubber.restitution <= 1.0);
            assert!(rel(d.ball.drag_per_m, nominal.ball.drag_per_m) <= r.drag + 1e-12);
            assert!(rel(d.rubber.friction, nominal.rubber.friction) <= r.paddle_friction + 1e-12);
        }
        let d = TruthPhysics::draw(&c, &pc, &Randomisation::off(), &mut rng);
        assert_eq!(d, nominal);
    }
}
