//! The reachability oracle (see the module docs of [`crate::trial`]): flies the truth ball
//! without the paddle and looks for a feasible strike on its post-bounce path.

use serde::Serialize;

use pingpong_core::ball::BallState;
use pingpong_core::control::ExecutedReach;
use pingpong_core::frames::table_y_to_robot;
use pingpong_core::math::Vec3;
use pingpong_core::motion::AxisState;
use pingpong_core::strike::{Candidate, ReachCheck, Robot, SelectParams, check_strike_point};

use super::TrialSetup;
use crate::truth_ball::{BallEventKind, TruthBall, TruthPhysics};

/// The reachability oracle's settings (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oracle {
    /// The robot starts from home at rest this long after the launch, s (default 50 ms:
    /// the camera's 20 ms latency and three frames).
    pub reaction_s: f64,
    /// Sampling of the true path, s (default 2 ms).
    pub step_s: f64,
}

impl Default for Oracle {
    fn default() -> Self {
        Self {
            reaction_s: 0.05,
            step_s: 0.002,
        }
    }
}

/// What the oracle found.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OracleRecord {
    /// A feasible strike exists (the trial's "reachable").
    pub reachable: bool,
    /// The true ball bounced on the robot's half.
    pub own_bounce: bool,
    /// After that bounce its centre passed through the workspace box.
    pub in_box: bool,
    /// First and last time in the box, s after the launch.
    pub box_window_s: Option<[f64; 2]>,
    /// The first sampled time with a feasible strike, s after the launch.
    pub first_feasible_s: Option<f64>,
    /// Why not reachable (`"reachable"` when it is).
    pub reason: &'static str,
}

/// The oracle (see the module docs): flies the truth ball without the paddle and looks for
/// a feasible strike on its post-bounce path.
pub fn reachability(
    setup: &TrialSetup,
    physics: &TruthPhysics,
    state: &BallState<f64>,
) -> OracleRecord {
    reachability_of(
        setup,
        &mut TruthBall::new(*state, 0.0, physics, &setup.sim.ball),
    )
}

/// The truth ball as the oracle flies it, without the paddle, from world t = 0.
pub trait OracleBall {
    /// Advances from `t0_s` to `t1_s` (as [`TruthBall::advance`] without the paddle).
    fn advance(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<crate::truth_ball::BallEvent>,
    );
    /// The state now.
    fn state(&self) -> &BallState<f64>;
    /// `false` after a terminal event.
    fn alive(&self) -> bool;
    /// Sliding on the table after a bounce.
    fn in_table_contact(&self) -> bool;
}

impl OracleBall for TruthBall {
    fn advance(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<crate::truth_ball::BallEvent>,
    ) {
        TruthBall::advance(self, t0_s, t1_s, None, trace, events);
    }
    fn state(&self) -> &BallState<f64> {
        TruthBall::state(self)
    }
    fn alive(&self) -> bool {
        TruthBall::alive(self)
    }
    fn in_table_contact(&self) -> bool {
        TruthBall::in_table_contact(self)
    }
}

/// [`reachability`] of any truth path (a replay's: `crate::replay`).
pub fn reachability_of(setup: &TrialSetup, ball: &mut dyn OracleBall) -> OracleRecord {
    let cfg = &setup.controller;
    let lim = &cfg.limits;
    let dt = setup.oracle.step_s.max(1e-4);
    let mut trace = Vec::with_capacity(16);
    let mut events = Vec::with_capacity(4);
    let mut rec = OracleRecord {
        reachable: false,
        own_bounce: false,
        in_box: false,
        box_window_s: None,
        first_feasible_s: None,
        reason: "no bounce on the robot's half",
    };
    // The robot at rest at home; a point is checked as the strategies check theirs, with the
    // controller's reach check (the executed pose: refined for the ball's spin, offset by
    // the paddle's thickness, the controller's home and follow-through).
    let robot = Robot {
        limits: *lim,
        current: cfg.home.map(|pos| AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        }),
        home: cfg.home,
    };
    let reach = ExecutedReach::new(cfg);
    // The planner always has the last word here, whatever the strategies are told.
    let select = SelectParams {
        reach: ReachCheck::BoundThenPlanner,
        ..cfg.select
    };
    let mut touch_y = None;
    let steps = (3.0 / dt) as usize;
    let mut t = 0.0;
    'flight: for _ in 0..steps {
        let t1 = t + dt;
        trace.clear();
        events.clear();
        ball.advance(t, t1, &mut trace, &mut events);
        t = t1;
        for e in &events {
            match e.kind {
                BallEventKind::Table { .. } if e.state.pos.y < 0.0 => {
                    if rec.own_bounce {
                        break 'flight;
                    }
                    rec.own_bounce = true;
                    touch_y = Some(e.state.pos.y);
                }
                k if k.is_terminal() => break 'flight,
                _ => {}
            }
        }
        if !ball.alive() {
            break;
        }
        if !rec.own_bounce || ball.in_table_contact() {
            continue;
        }
        let b = *ball.state();
        let m = [b.pos.x, table_y_to_robot(b.pos.y), b.pos.z];
        let inside = (0..3).all(|i| lim.axes[i].contains(m[i], 0.0));
        if !inside {
            continue;
        }
        rec.in_box = true;
        rec.box_window_s = Some(match rec.box_window_s {
            Some([a, _]) => [a, t],
            None => [t, t],
        });
        if rec.first_feasible_s.is_some() {
            continue;
        }
        let t_now = setup.oracle.reaction_s;
        if t <= t_now {
            continue;
        }
        let point = Candidate {
            t_s: t,
            along_m: touch_y.map_or(0.0, |y| y - b.pos.y),
            state: b,
            dwell_left_s: 0.0,
        };
        let checked = check_strike_point(
            &point,
            t_now,
            &cfg.model,
            &robot,
            &cfg.target,
            &select,
            &reach,
        );
        if checked.is_ok() {
            rec.first_feasible_s = Some(t);
            rec.reachable = true;
        }
    }
    rec.reason = if rec.reachable {
        "reachable"
    } else if !rec.own_bounce {
        "no bounce on the robot's half"
    } else if !rec.in_box {
        "never in the workspace box"
    } else {
        "no feasible strike in the box"
    };
    rec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::setup::default_setup;

    #[test]
    fn the_oracle_sees_the_box_and_the_bounce() {
        let s = default_setup();
        let nominal = TruthPhysics::nominal(&s.sim.ball, &s.sim.paddle);
        // A rally ball toward the middle of the robot's half: reachable.
        let good = BallState::new(
            Vec3::new(0.1, 1.2, 0.40),
            Vec3::new(-0.3, -5.0, 0.8),
            Vec3::new(-20.0, 0.0, 5.0),
        );
        let r = reachability(&s, &nominal, &good);
        assert!(r.reachable && r.own_bounce && r.in_box, "{r:?}");
        let [a, b] = r.box_window_s.expect("a window");
        let first = r.first_feasible_s.expect("feasible");
        assert!(a <= first && first <= b, "{r:?}");
        // A ball going away from the robot never bounces on its half.
        let away = BallState::new(
            Vec3::new(0.0, 0.5, 0.3),
            Vec3::new(0.0, 4.0, 1.0),
            Vec3::zeros(),
        );
        let r = reachability(&s, &nominal, &away);
        assert!(!r.reachable && !r.own_bounce, "{r:?}");
        assert_eq!(r.reason, "no bounce on the robot's half");
        // A ball far to the side bounces but leaves the travel box sideways.
        let wide = BallState::new(
            Vec3::new(0.6, 1.2, 0.35),
            Vec3::new(2.5, -5.0, 0.8),
            Vec3::zeros(),
        );
        let r = reachability(&s, &nominal, &wide);
        assert!(!r.reachable, "{r:?}");
    }
}
