//! The referee: whether each of the robot's strokes was a legal return, and why not.
//!
//! A stroke starts when a ball comes into play toward the robot (a launch or the
//! opponent's hit). A **legal return**: the incoming ball bounced once on the robot's half
//! (y < 0), then the paddle hit it (once), and its first table contact after the hit is on
//! the opponent's half (y > 0) — so it cleared the net without touching it. The verdict is
//! given at the first event that decides it; the record holds the incoming bounce, the
//! strike (point, time, velocities, paddle face), the landing point and its distance to
//! the target, the net clearance, and for a ball never hit, its closest approach to the
//! paddle.
//!
//! Readings of the rules kept simple (documented in `docs/simulator.md`): a net touch
//! ends the ball (no let, no net-cord ball that drops over); an edge or side touch of the
//! table is a miss; a ball the robot hits before it bounced on its half is a fault
//! (`HitBeforeBounce`); an incoming ball that never bounced on the robot's half and was
//! not touched is `NotInPlay` (the opponent's fault, not counted against the robot).

use rapier3d::parry::shape::Cylinder;
use rapier3d::prelude::Pose;
use serde::Serialize;

use pingpong_core::ball::{BallState, Table};
use pingpong_core::math::Vec3;

use crate::config::RefereeConfig;
use crate::paddle::{Face, gap};
use crate::truth_ball::{BallEvent, BallEventKind};

/// Why a stroke was not a legal return.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum MissReason {
    /// The ball bounced on the robot's half and was never hit (it bounced twice, or
    /// ended on the floor or an edge).
    NoHit,
    /// The paddle hit the ball before it bounced on the robot's half.
    HitBeforeBounce,
    /// After the hit the ball touched the net.
    Net,
    /// After the hit the ball bounced on the robot's own half.
    OwnSide,
    /// After the hit the ball crossed the net plane and went beyond the opponent's end
    /// without touching the table.
    Long,
    /// After the hit the ball crossed the net plane and went off the side.
    Wide,
    /// After the hit the ball never crossed the net plane (into the floor, out).
    NotOver,
    /// After the hit the ball touched an edge or a side of the table.
    Edge,
    /// The paddle touched the ball twice.
    DoubleHit,
    /// No decision within `max_stroke_s`.
    Timeout,
}

/// A stroke's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// A legal return.
    Legal,
    /// Not a legal return, and why.
    Miss(MissReason),
    /// The incoming ball was not returnable: it never bounced on the robot's half and was
    /// not touched (not counted against the robot).
    NotInPlay,
}

impl Verdict {
    /// A short label for summaries: `legal`, `not_in_play` or the miss reason.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Legal => "legal",
            Verdict::NotInPlay => "not_in_play",
            Verdict::Miss(r) => match r {
                MissReason::NoHit => "no_hit",
                MissReason::HitBeforeBounce => "hit_before_bounce",
                MissReason::Net => "net",
                MissReason::OwnSide => "own_side",
                MissReason::Long => "long",
                MissReason::Wide => "wide",
                MissReason::NotOver => "not_over",
                MissReason::Edge => "edge",
                MissReason::DoubleHit => "double_hit",
                MissReason::Timeout => "timeout",
            },
        }
    }
}

/// A point in time and space, frame T.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimedPoint {
    /// World time, s.
    pub t_s: f64,
    /// Position, m.
    pub pos: [f64; 3],
}

/// The paddle's hit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Strike {
    /// World time of the contact, s.
    pub t_s: f64,
    /// Ball centre at the contact, frame T, m.
    pub ball_pos: [f64; 3],
    /// Ball velocity before and after, m/s.
    pub vel_in: [f64; 3],
    /// See `vel_in`.
    pub vel_out: [f64; 3],
    /// Ball spin before and after, rad/s.
    pub spin_in: [f64; 3],
    /// See `spin_in`.
    pub spin_out: [f64; 3],
    /// The paddle surface's velocity at the contact, m/s.
    pub paddle_vel: [f64; 3],
    /// Contact normal (paddle → ball).
    pub normal: [f64; 3],
    /// The part of the paddle that hit.
    pub face: Face,
}

/// Where the return landed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Landing {
    /// World time of the touch, s.
    pub t_s: f64,
    /// Ball centre at the touch, frame T, m.
    pub pos: [f64; 3],
    /// The target it was judged against, frame T (x, y), m.
    pub target: [f64; 2],
    /// Horizontal distance from the target, m.
    pub distance_to_target_m: f64,
}

/// One stroke, judged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StrokeRecord {
    /// 0 for the first stroke of the world.
    pub index: u32,
    /// The outcome.
    pub verdict: Verdict,
    /// When the ball came into play, s.
    pub t_start_s: f64,
    /// When the verdict was given, s.
    pub t_end_s: f64,
    /// The incoming ball's bounce on the robot's half.
    pub incoming_bounce: Option<TimedPoint>,
    /// The paddle's (first) hit.
    pub strike: Option<Strike>,
    /// The return's first table contact on the opponent's half (legal returns).
    pub landing: Option<Landing>,
    /// Smallest gap between the ball and the net after the hit, m: the distance from its
    /// centre to the net's box less its radius, over the return's path up to the verdict
    /// (the truth ball's rounded contact test: ≈ 0 when it touched the net, which ends it;
    /// `None` without a hit).
    pub net_clearance_m: Option<f64>,
    /// Smallest gap between the ball and the paddle before the hit, m (`None` when the
    /// paddle hit it or the ball never came to the robot's half).
    pub closest_approach_m: Option<f64>,
}

fn arr(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Incoming,
    Returned,
}

#[derive(Clone, Debug)]
struct Open {
    index: u32,
    t_start_s: f64,
    phase: Phase,
    own_bounces: u32,
    incoming_bounce: Option<TimedPoint>,
    strike: Option<Strike>,
    net_clearance_m: Option<f64>,
    crossed_net_plane: bool,
    min_gap_m: f64,
}

/// What the referee sees of one world step.
#[derive(Clone, Copy, Debug)]
pub struct StepView<'a> {
    /// World time at the end of the step, s.
    pub t_end_s: f64,
    /// The ball's events of the step, in order.
    pub events: &'a [BallEvent],
    /// The ball's `(t, position)` trace over the step.
    pub trace: &'a [(f64, Vec3<f64>)],
    /// The ball at the end of the step, if in flight.
    pub ball: Option<&'a BallState<f64>>,
    /// The paddle's pose at the end of the step.
    pub paddle_pose: &'a Pose,
    /// The paddle's shape.
    pub paddle_shape: &'a Cylinder,
}

/// The referee.
#[derive(Clone, Debug)]
pub struct Referee {
    cfg: RefereeConfig,
    table: Table<f64>,
    ball_radius_m: f64,
    open: Option<Open>,
    next_index: u32,
}

impl Referee {
    /// A referee for this table and ball, without a stroke in progress.
    pub fn new(cfg: &RefereeConfig, table: &Table<f64>, ball_radius_m: f64) -> Self {
        Self {
            cfg: cfg.clone(),
            table: *table,
            ball_radius_m,
            open: None,
            next_index: 0,
        }
    }

    /// Sets the landing target, frame T (x, y).
    pub fn set_target(&mut self, target: [f64; 2]) {
        self.cfg.target_t = target;
    }

    /// The landing target, frame T (x, y).
    pub fn target(&self) -> [f64; 2] {
        self.cfg.target_t
    }

    /// `true` while a stroke awaits its verdict.
    pub fn is_open(&self) -> bool {
        self.open.is_some()
    }

    /// A ball comes into play toward the robot at `t_s`. An undecided stroke is closed as
    /// a time-out (or `NotInPlay` if its ball never reached the robot's half).
    pub fn start(&mut self, t_s: f64, out: &mut Vec<StrokeRecord>) {
        if let Some(o) = self.open.take() {
            let v = if o.phase == Phase::Incoming && o.own_bounces == 0 {
                Verdict::NotInPlay
            } else {
                Verdict::Miss(MissReason::Timeout)
            };
            out.push(self.close(o, v, t_s, None));
        }
        self.open = Some(Open {
            index: self.next_index,
            t_start_s: t_s,
            phase: Phase::Incoming,
            own_bounces: 0,
            incoming_bounce: None,
            strike: None,
            net_clearance_m: None,
            crossed_net_plane: false,
            min_gap_m: f64::INFINITY,
        });
        self.next_index += 1;
    }

    /// Judges one world step; verdicts go to `out`.
    pub fn update(&mut self, step: &StepView<'_>, out: &mut Vec<StrokeRecord>) {
        let Some(mut o) = self.open.take() else {
            return;
        };
        let StepView {
            t_end_s,
            events,
            trace,
            ball,
            paddle_pose,
            paddle_shape,
        } = *step;
        let ball_radius_m = self.ball_radius_m;
        // After the hit (trace segments ending later than the strike): the net plane, and
        // the gap to the net (exact segment-to-box distance).
        if let (Phase::Returned, Some(st)) = (o.phase, o.strike) {
            for w in trace.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                if b.0 <= st.t_s {
                    continue;
                }
                if a.1.y < 0.0 && b.1.y >= 0.0 {
                    o.crossed_net_plane = true;
                }
                let gap = self.table.net_segment_distance_sq(&a.1, &b.1).sqrt() - ball_radius_m;
                o.net_clearance_m = Some(o.net_clearance_m.map_or(gap, |c| c.min(gap)));
            }
        }
        for ev in events {
            if let Some(v) = self.judge(&mut o, ev) {
                out.push(self.close(o, v, ev.t_s, Some(ev)));
                return;
            }
        }
        if o.phase == Phase::Incoming
            && let Some(b) = ball
            && b.pos.y < 0.5
        {
            o.min_gap_m = o
                .min_gap_m
                .min(gap(paddle_pose, paddle_shape, &b.pos, ball_radius_m));
        }
        if t_end_s - o.t_start_s > self.cfg.max_stroke_s {
            let v = if o.phase == Phase::Incoming && o.own_bounces == 0 {
                Verdict::NotInPlay
            } else {
                Verdict::Miss(MissReason::Timeout)
            };
            out.push(self.close(o, v, t_end_s, None));
            return;
        }
        self.open = Some(o);
    }

    /// The verdict an event decides, if any.
    fn judge(&self, o: &mut Open, ev: &BallEvent) -> Option<Verdict> {
        let y = ev.state.pos.y;
        match (o.phase, ev.kind) {
            (Phase::Incoming, BallEventKind::Table { .. }) => {
                if y < 0.0 {
                    o.own_bounces += 1;
                    if o.own_bounces == 1 {
                        o.incoming_bounce = Some(TimedPoint {
                            t_s: ev.t_s,
                            pos: arr(&ev.state.pos),
                        });
                    } else {
                        return Some(Verdict::Miss(MissReason::NoHit));
                    }
                }
                None
            }
            (
                Phase::Incoming,
                BallEventKind::Paddle {
                    after,
                    contact,
                    surface_vel,
                },
            ) => {
                o.strike = Some(Strike {
                    t_s: ev.t_s,
                    ball_pos: arr(&ev.state.pos),
                    vel_in: arr(&ev.state.vel),
                    vel_out: arr(&after.vel),
                    spin_in: arr(&ev.state.spin),
                    spin_out: arr(&after.spin),
                    paddle_vel: arr(&surface_vel),
                    normal: arr(&contact.normal),
                    face: contact.face,
                });
                if o.own_bounces == 0 {
                    return Some(Verdict::Miss(MissReason::HitBeforeBounce));
                }
                o.phase = Phase::Returned;
                None
            }
            (Phase::Incoming, k) if k.is_terminal() => Some(if o.own_bounces == 0 {
                Verdict::NotInPlay
            } else {
                Verdict::Miss(MissReason::NoHit)
            }),
            (Phase::Returned, BallEventKind::Paddle { .. }) => {
                Some(Verdict::Miss(MissReason::DoubleHit))
            }
            (Phase::Returned, BallEventKind::Table { .. }) => Some(if y > 0.0 {
                Verdict::Legal
            } else {
                Verdict::Miss(MissReason::OwnSide)
            }),
            (Phase::Returned, BallEventKind::Net) => Some(Verdict::Miss(MissReason::Net)),
            (Phase::Returned, BallEventKind::Edge) => Some(Verdict::Miss(MissReason::Edge)),
            (Phase::Returned, BallEventKind::Floor | BallEventKind::OutOfArena) => {
                let p = ev.state.pos;
                Some(Verdict::Miss(if !o.crossed_net_plane && p.y < 0.0 {
                    MissReason::NotOver
                } else if p.y > self.table.half_length_m {
                    MissReason::Long
                } else if p.x.abs() > self.table.half_width_m {
                    MissReason::Wide
                } else {
                    MissReason::Long
                }))
            }
            _ => None,
        }
    }

    fn close(&self, o: Open, verdict: Verdict, t_s: f64, ev: Option<&BallEvent>) -> StrokeRecord {
        let landing = match (verdict, ev) {
            (Verdict::Legal, Some(e)) => {
                let t = self.cfg.target_t;
                let p = e.state.pos;
                Some(Landing {
                    t_s: e.t_s,
                    pos: arr(&p),
                    target: t,
                    distance_to_target_m: (p.x - t[0]).hypot(p.y - t[1]),
                })
            }
            _ => None,
        };
        StrokeRecord {
            index: o.index,
            verdict,
            t_start_s: o.t_start_s,
            t_end_s: t_s,
            incoming_bounce: o.incoming_bounce,
            strike: o.strike,
            landing,
            net_clearance_m: o.net_clearance_m,
            closest_approach_m: (o.strike.is_none() && o.min_gap_m.is_finite())
                .then_some(o.min_gap_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{BallConfig, PaddleConfig};
    use crate::paddle::Contact;
    use crate::truth_ball::{TruthBall, TruthPhysics};
    use pingpong_core::testing::at_net_gap;

    fn view<'a>(
        t_end_s: f64,
        events: &'a [BallEvent],
        trace: &'a [(f64, Vec3<f64>)],
        ball: Option<&'a BallState<f64>>,
        paddle_pose: &'a Pose,
        paddle_shape: &'a Cylinder,
    ) -> StepView<'a> {
        StepView {
            t_end_s,
            events,
            trace,
            ball,
            paddle_pose,
            paddle_shape,
        }
    }

    /// Judges a crafted stroke: an incoming bounce at (0, −0.6), a paddle hit at
    /// (0, −1.2, 0.25) giving `out_vel`/`out_spin`, then the real flight of that return.
    fn judge(out_vel: [f64; 3], out_spin: [f64; 3], bounce_first: bool) -> StrokeRecord {
        judge_from([0.0, -1.2, 0.25], out_vel, out_spin, bounce_first)
    }

    /// As [`judge`], with the hit at `hit`.
    fn judge_from(
        hit: [f64; 3],
        out_vel: [f64; 3],
        out_spin: [f64; 3],
        bounce_first: bool,
    ) -> StrokeRecord {
        let cfg = BallConfig::default();
        let phys = TruthPhysics::nominal(&cfg, &PaddleConfig::default());
        let mut r = referee();
        let mut out = Vec::new();
        r.start(0.0, &mut out);
        let paddle_pose = Pose::from_translation(rapier3d::prelude::Vector::new(5.0, 0.0, 0.0));
        let shape = Cylinder::new(0.005, 0.075);
        let incoming = BallState::new(
            Vec3::new(0.0, -0.6, 0.02),
            Vec3::new(0.0, -4.0, -2.0),
            Vec3::zeros(),
        );
        let mut events = Vec::new();
        if bounce_first {
            events.push(BallEvent {
                t_s: 0.3,
                state: incoming,
                kind: BallEventKind::Table { after: incoming },
            });
        }
        let hit_pos = Vec3::from(hit);
        let before = BallState::new(hit_pos, Vec3::new(0.0, -3.0, 1.0), Vec3::zeros());
        let after = BallState::new(hit_pos, Vec3::from(out_vel), Vec3::from(out_spin));
        events.push(BallEvent {
            t_s: 0.45,
            state: before,
            kind: BallEventKind::Paddle {
                after,
                contact: Contact {
                    t_s: 0.0,
                    normal: Vec3::y(),
                    point: hit_pos,
                    face: Face::Front,
                },
                surface_vel: Vec3::new(0.0, 1.0, 0.0),
            },
        });
        r.update(
            &view(0.45, &events, &[], Some(&after), &paddle_pose, &shape),
            &mut out,
        );
        let mut ball = TruthBall::new(after, 0.45, &phys, &cfg);
        let mut k = 0;
        while out.is_empty() && k < 3000 {
            let t0 = 0.45 + k as f64 * 1e-3;
            let (mut tr, mut ev) = (vec![(t0, ball.state().pos)], Vec::new());
            ball.advance(t0, t0 + 1e-3, None, &mut tr, &mut ev);
            let b = *ball.state();
            r.update(
                &view(t0 + 1e-3, &ev, &tr, Some(&b), &paddle_pose, &shape),
                &mut out,
            );
            k += 1;
        }
        assert_eq!(out.len(), 1, "one verdict");
        out[0]
    }

    #[test]
    fn legal_return_lands_on_the_opponents_half() {
        let rec = judge([0.0, 4.5, 1.6], [0.0; 3], true);
        assert_eq!(rec.verdict, Verdict::Legal, "{rec:?}");
        let l = rec.landing.expect("a landing");
        assert!(l.pos[1] > 0.0 && l.pos[1] < 1.37);
        let [tx, ty] = RefereeConfig::default().target_t;
        assert!((l.distance_to_target_m - (l.pos[0] - tx).hypot(l.pos[1] - ty)).abs() < 1e-12);
        assert!(rec.net_clearance_m.expect("crossed") > 0.0);
        assert!(rec.strike.is_some() && rec.incoming_bounce.is_some());
    }

    #[test]
    fn into_the_net() {
        let rec = judge([0.0, 8.0, 0.0], [0.0; 3], true);
        assert_eq!(rec.verdict, Verdict::Miss(MissReason::Net), "{rec:?}");
        // It touched the net: no gap, to parry's f32 precision.
        assert!(
            rec.net_clearance_m.expect("a return").abs() < 2e-5,
            "{rec:?}"
        );
    }

    #[test]
    fn a_return_skimming_the_net_edge_by_1_mm_is_legal_and_1_mm_under_is_not() {
        // A smash dropping over the far top edge of the net at ≈ 45°: the box grown by r
        // would have stopped both.
        let cfg = BallConfig::default();
        let phys = TruthPhysics::nominal(&cfg, &PaddleConfig::default());
        let r = phys.ball.radius_m;
        let hit = BallState::new(
            Vec3::new(0.1, -1.2, 0.69),
            Vec3::new(0.0, 6.0, -1.6),
            Vec3::zeros(),
        );
        // Mirror (the helper flies toward −y), place, mirror back.
        let mirror = |s: &BallState<f64>| {
            let m = |v: &Vec3<f64>| Vec3::new(-v.x, -v.y, v.z);
            BallState::new(m(&s.pos), m(&s.vel), m(&s.spin))
        };
        for (gap, verdict) in [
            (r + 0.001, Verdict::Legal),
            (r - 0.001, Verdict::Miss(MissReason::Net)),
        ] {
            let placed = at_net_gap(mirror(&hit), &phys.ball, &phys.table, gap).expect("a bracket");
            let s = mirror(&placed);
            let p = s.pos;
            let rec = judge_from([p.x, p.y, p.z], [s.vel.x, s.vel.y, s.vel.z], [0.0; 3], true);
            assert_eq!(rec.verdict, verdict, "gap {gap}: {rec:?}");
            // 1 mm over; 0 under (the ball stops at the touch).
            let c = rec.net_clearance_m.expect("a return");
            assert!(
                (c - (gap - r).max(0.0)).abs() < 2e-5,
                "gap {gap}: clearance {c}"
            );
        }
    }

    #[test]
    fn long() {
        let rec = judge([0.0, 9.0, 2.0], [0.0; 3], true);
        assert_eq!(rec.verdict, Verdict::Miss(MissReason::Long), "{rec:?}");
    }

    #[test]
    fn wide() {
        let rec = judge([3.0, 4.0, 1.6], [0.0; 3], true);
        assert_eq!(rec.verdict, Verdict::Miss(MissReason::Wide), "{rec:?}");
    }

    #[test]
    fn own_side_and_volley() {
        let rec = judge([0.0, 1.0, -1.0], [0.0; 3], true);
        assert_eq!(rec.verdict, Verdict::Miss(MissReason::OwnSide), "{rec:?}");
        let rec = judge([0.0, 4.5, 1.6], [0.0; 3], false);
        assert_eq!(
            rec.verdict,
            Verdict::Miss(MissReason::HitBeforeBounce),
            "{rec:?}"
        );
    }

    fn referee() -> Referee {
        Referee::new(&RefereeConfig::default(), &Table::default(), 0.02)
    }

    #[test]
    fn a_ball_never_hit() {
        let mut r = referee();
        let mut out = Vec::new();
        r.start(0.0, &mut out);
        let s = BallState::new(
            Vec3::new(0.0, -0.6, 0.02),
            Vec3::new(0.0, -4.0, -2.0),
            Vec3::zeros(),
        );
        let bounce = BallEvent {
            t_s: 0.3,
            state: s,
            kind: BallEventKind::Table { after: s },
        };
        let floor = BallEvent {
            t_s: 0.9,
            state: s,
            kind: BallEventKind::Floor,
        };
        let pose = Pose::IDENTITY;
        let shape = Cylinder::new(0.005, 0.075);
        r.update(
            &view(0.3, &[bounce], &[], Some(&s), &pose, &shape),
            &mut out,
        );
        assert!(out.is_empty());
        r.update(&view(0.9, &[floor], &[], Some(&s), &pose, &shape), &mut out);
        assert_eq!(out[0].verdict, Verdict::Miss(MissReason::NoHit));
        assert!(out[0].closest_approach_m.is_some());
        // A ball that never came to the robot's half is not in play.
        r.start(1.0, &mut out);
        r.update(&view(1.5, &[floor], &[], None, &pose, &shape), &mut out);
        assert_eq!(out[1].verdict, Verdict::NotInPlay);
        assert_eq!(out[1].index, 1);
    }
}
