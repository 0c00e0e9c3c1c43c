//! A trial's trace: one closed-loop trial ([`trace_trial`]) run exactly as
//! [`run_trial`](crate::trial::run_trial) runs it (the same loop, through
//! [`run_trial_observed`]), with what happened at every control tick recorded for plots: the
//! truth ball, the camera frames, the controller's planned reference and the gantry's
//! executed joints, and the strike selection behind the strike that was executed.
//!
//! Times are world time, s (0 at the launch); positions of the ball and frames in frame T;
//! the axes `[X, Y, Z, S, P]` in frame M (m, rad; m/s, rad/s).

use pingpong_core::control::{ControlEvent, Controller};
use pingpong_core::motion::AxisState;
use pingpong_core::robot::AXES;
use pingpong_core::strike::StrikeEvaluation;

use crate::trial::{Incoming, Tick, TrialError, TrialRecord, TrialSetup, run_trial_observed};

/// The strike selection behind the executed strike: the controller's last plan of the
/// stroke, evaluated with every candidate ([`Controller::evaluate_selection`]).
///
/// [`Controller::evaluate_selection`]: pingpong_core::control::Controller::evaluate_selection
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionTrace {
    /// World time of the tick that planned, s: the evaluation's times are relative to it.
    pub t_s: f64,
    /// The strategy's evaluation (candidates, criteria, the chosen strike).
    pub evaluation: StrikeEvaluation<f64>,
}

/// One traced trial: its record and one row per control tick (1 kHz).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialTrace {
    /// The trial's record, the same as [`run_trial`](crate::trial::run_trial)'s (but for
    /// the wall time).
    pub record: TrialRecord,
    /// World time of each tick, s.
    pub t_s: Vec<f64>,
    /// The truth ball's centre, frame T (NaN while no ball is in play).
    pub ball: Vec<[f64; 3]>,
    /// Camera frames delivered in the step before each tick.
    pub frames_delivered: Vec<u32>,
    /// The controller's reference at each tick (the active plan's sample there), frame M.
    pub planned_pos: Vec<[f64; AXES]>,
    /// Its velocity.
    pub planned_vel: Vec<[f64; AXES]>,
    /// The controller's ball estimate after each tick: world time of its frame, s, position
    /// (m) and velocity (m/s), frame T, and its largest per-axis position and velocity σ (m,
    /// m/s); NaN while the estimator has no track.
    pub estimate: Vec<[f64; 9]>,
    /// The controller's events with their tick's world time, s (tracking, planned, hit, …).
    pub events: Vec<(f64, ControlEvent)>,
    /// The gantry's joint positions at each tick (the simulated axes), frame M.
    pub executed_pos: Vec<[f64; AXES]>,
    /// Their velocities.
    pub executed_vel: Vec<[f64; AXES]>,
    /// Every delivered frame: world time of its timestamp, s, and the measured ball centre,
    /// frame T.
    pub frames: Vec<[f64; 4]>,
    /// World times of the ticks that issued a plan, s (the first plan and the re-plans).
    pub plan_t_s: Vec<f64>,
    /// The selection behind the last strike plan, if one was made.
    pub selection: Option<SelectionTrace>,
}

/// A planning tick: the controller after it, its camera-clock time, the reference before it
/// and its world time.
struct PlanTick {
    controller: Controller<f64>,
    now_us: u64,
    before: [AxisState<f64>; AXES],
    t_s: f64,
}

/// Runs trial `index` of a run seeded `seed` with `incoming` (see
/// [`run_trial`](crate::trial::run_trial)) and records it.
pub fn trace_trial(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    incoming: &Incoming,
) -> Result<TrialTrace, TrialError> {
    let n = (setup.max_time_s / setup.sim.dt_s()).ceil() as usize;
    let offset_us = setup.sim.vision.clock_offset_us;
    let world_s = move |t_us: u64| t_us.saturating_sub(offset_us) as f64 * 1e-6;
    let mut t_s = Vec::with_capacity(n);
    let mut ball = Vec::with_capacity(n);
    let mut frames_delivered = Vec::with_capacity(n);
    let (mut planned_pos, mut planned_vel) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut executed_pos, mut executed_vel) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut frames = Vec::new();
    let mut estimate = Vec::with_capacity(n);
    let mut events = Vec::new();
    let mut plan_t_s = Vec::new();
    // The controller as it was at the last planning tick, evaluated once at the end.
    let mut last_plan: Option<PlanTick> = None;
    let mut observe = |k: &Tick<'_>| {
        let t = k.world.time_s();
        t_s.push(t);
        ball.push(
            k.world
                .ball()
                .map_or([f64::NAN; 3], |b| [b.pos.x, b.pos.y, b.pos.z]),
        );
        let out = k.world.output();
        frames_delivered.push(out.frames.len() as u32);
        frames.extend(
            out.frames
                .iter()
                .map(|f| [world_s(f.t_us), f.pos.x, f.pos.y, f.pos.z]),
        );
        let r = &k.commands.reference;
        planned_pos.push(r.map(|a| a.pos));
        planned_vel.push(r.map(|a| a.vel));
        executed_pos.push(out.joints.pos);
        executed_vel.push(out.joints.vel);
        estimate.push(
            k.controller
                .estimator()
                .estimate()
                .map_or([f64::NAN; 9], |e| {
                    let (p, v) = (e.state.pos, e.state.vel);
                    let t = world_s(e.t_us);
                    [
                        t,
                        p.x,
                        p.y,
                        p.z,
                        v.x,
                        v.y,
                        v.z,
                        e.pos_sigma_m,
                        e.vel_sigma_m_s,
                    ]
                }),
        );
        if let Some(e) = k.commands.event {
            events.push((t, e));
        }
        if k.commands.event == Some(ControlEvent::Planned) {
            plan_t_s.push(t);
            last_plan = Some(PlanTick {
                controller: k.controller.clone(),
                now_us: out.now_us,
                before: *k.reference_before,
                t_s: t,
            });
        }
    };
    let record = run_trial_observed(setup, seed, index, incoming, &mut observe)?;
    let selection = last_plan.and_then(|p| {
        p.controller
            .evaluate_selection(p.now_us, p.before)
            .ok()
            .map(|evaluation| SelectionTrace {
                t_s: p.t_s,
                evaluation,
            })
    });
    Ok(TrialTrace {
        record,
        t_s,
        ball,
        frames_delivered,
        planned_pos,
        planned_vel,
        executed_pos,
        executed_vel,
        estimate,
        events,
        frames,
        plan_t_s,
        selection,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimConfig;
    use crate::trial::run_trial;
    use pingpong_core::ball::BallState;
    use pingpong_core::control::ControllerConfig;
    use pingpong_core::math::Vec3;
    use pingpong_core::strike::Strategy;

    use crate::states::RealState;

    fn ball() -> Incoming {
        Incoming::Real(RealState {
            id: 0,
            state: BallState::new(
                Vec3::new(0.1, 1.2, 0.40),
                Vec3::new(-0.3, -5.0, 0.8),
                Vec3::new(-20.0, 0.0, 5.0),
            ),
        })
    }

    /// The trace is the trial: the same record as `run_trial`, one row per tick, the
    /// planned and executed paths close at the hit, the selection's strike the executed one.
    #[test]
    fn a_trace_is_the_trial_recorded() {
        for strategy in [Strategy::default(), Strategy::fixed_height()] {
            let setup = TrialSetup::new(SimConfig::default(), ControllerConfig::default())
                .expect("fits")
                .with_strategy(strategy);
            let mut plain = run_trial(&setup, 5, 2, &ball()).expect("runs");
            let tr = trace_trial(&setup, 5, 2, &ball()).expect("runs");
            let mut rec = tr.record.clone();
            rec.wall_time_s = 0.0;
            plain.wall_time_s = 0.0;
            assert_eq!(rec, plain);
            assert!(plain.legal, "{:?}", plain.verdict);
            let n = tr.t_s.len();
            assert!(n > 500, "{n}");
            for len in [
                tr.ball.len(),
                tr.estimate.len(),
                tr.frames_delivered.len(),
                tr.planned_pos.len(),
                tr.executed_vel.len(),
            ] {
                assert_eq!(len, n);
            }
            assert!((rec.sim_time_s - tr.t_s[n - 1]).abs() < 1e-9);
            let delivered: u32 = tr.frames_delivered.iter().sum();
            assert_eq!(delivered as usize, tr.frames.len());
            assert_eq!(tr.plan_t_s.len() as u32, rec.controller.plans);
            // The events: one `Planned` per plan, the hit, and an estimate near the truth at it.
            let planned: Vec<f64> = tr
                .events
                .iter()
                .filter(|(_, e)| *e == ControlEvent::Planned)
                .map(|(t, _)| *t)
                .collect();
            assert_eq!(planned, tr.plan_t_s);
            assert!(tr.events.iter().any(|(_, e)| *e == ControlEvent::Hit));
            let tracked = tr.estimate.iter().filter(|e| e[0].is_finite()).count();
            assert!(tracked > 100, "{tracked}");
            // Each estimate is near the truth at its frame's time (before the hit).
            let hit_t = rec.strike.and_then(|s| s.actual_t_s).expect("a hit");
            for e in tr
                .estimate
                .iter()
                .filter(|e| e[0].is_finite() && e[0] < hit_t)
            {
                let j = tr
                    .t_s
                    .iter()
                    .position(|t| *t >= e[0] - 1e-9)
                    .expect("in the trace");
                let b = tr.ball[j];
                let d =
                    ((e[1] - b[0]).powi(2) + (e[2] - b[1]).powi(2) + (e[3] - b[2]).powi(2)).sqrt();
                assert!(d < 0.03, "estimate at {} s off by {d} m", e[0]);
            }
            // Planned against executed at the predicted hit time.
            let s = rec.strike.expect("a strike");
            let k = tr
                .t_s
                .iter()
                .position(|t| *t >= s.predicted_t_s)
                .expect("in the trace");
            for a in 0..3 {
                let e = (tr.planned_pos[k][a] - tr.executed_pos[k][a]).abs();
                assert!(e < 0.005, "axis {a}: {e} m");
            }
            // The selection's strike is the executed one (same ball centre).
            let sel = tr.selection.expect("a selection");
            let chosen = sel.evaluation.strike.expect("feasible");
            let p = chosen.ball.pos;
            let q = s.predicted_pos;
            let d = ((p.x - q[0]).powi(2) + (p.y - q[1]).powi(2) + (p.z - q[2]).powi(2)).sqrt();
            assert!(d < 1e-9, "{d}");
            assert!(!sel.evaluation.tables.stage1.is_empty());
            assert!((sel.t_s + chosen.time_left_s - s.predicted_t_s).abs() < 1e-5);
        }
    }
}
