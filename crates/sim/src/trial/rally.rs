//! Rallies against the world's opponent ([`run_rally`]).

use std::collections::VecDeque;
use std::time::Instant;

use serde::Serialize;

use pingpong_core::control::Phase;

use super::run::Loop;
use super::{ControllerRecord, TrialError, TrialSetup, reachability};
use crate::gantry::LimitReport;
use crate::referee::{StrokeRecord, Verdict};
use crate::world::WorldEvent;

/// One rally against the world's opponent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RallyRecord {
    /// The world's seed.
    pub seed: u64,
    /// The controller's strategy.
    pub strategy: &'static str,
    /// The robot's strokes, judged, in order.
    pub strokes: Vec<StrokeRecord>,
    /// Per stroke, whether the oracle found its incoming ball reachable (from the launch or
    /// the opponent's hit).
    pub strokes_reachable: Vec<bool>,
    /// Legal returns by the robot.
    pub legal_returns: u32,
    /// The opponent's returns.
    pub opponent_hits: u32,
    /// How the rally ended: `robot_missed`, `opponent_missed` (the opponent's miss),
    /// `opponent_fault` (its ball did not bounce on the robot's half), `max_strokes`,
    /// `ball_dead`, `time_limit`.
    pub end: &'static str,
    /// The world's limit monitor.
    pub limits: LimitReport,
    /// Travel + speed violation steps.
    pub limit_violations: u64,
    /// The controller's counters.
    pub controller: ControllerRecord,
    /// World time simulated, s.
    pub sim_time_s: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// A rally: the opponent enabled, a first ball from the launcher, then robot and opponent
/// in turn until a miss, `max_strokes` robot strokes, or a time limit.
pub fn run_rally(
    setup: &TrialSetup,
    seed: u64,
    max_strokes: u32,
) -> Result<RallyRecord, TrialError> {
    if max_strokes == 0 {
        return Err(TrialError::Setup("max_strokes must be >= 1"));
    }
    let wall = Instant::now();
    let mut sim = setup.sim.clone();
    sim.opponent.enabled = true;
    let mut l = Loop::new(setup, sim, seed, &crate::remote::ControllerChoice::F64)?;
    let first = l.world.launch_drawn().map_err(TrialError::Launch)?;
    let mut reach = VecDeque::new();
    reach.push_back(reachability(setup, l.world.physics(), &first.state).reachable);
    let dt_s = setup.sim.dt_s();
    let max_steps = (f64::from(max_strokes) * setup.max_time_s / dt_s).ceil() as u64;
    let mut strokes = Vec::new();
    let mut strokes_reachable = Vec::new();
    let mut verdicts = Vec::with_capacity(2);
    let mut opponent_hits = 0u32;
    let mut end = "time_limit";
    let mut dead_steps = 0u32;
    for _ in 0..max_steps {
        verdicts.clear();
        let opponent_missed = l.step(&mut verdicts)?;
        for e in &l.world.output().events {
            if let WorldEvent::OpponentHit(hit) = e {
                opponent_hits += 1;
                reach.push_back(reachability(setup, l.world.physics(), &hit.state).reachable);
            }
        }
        let mut stop = None;
        for v in &verdicts {
            strokes.push(*v);
            strokes_reachable.push(reach.pop_front().unwrap_or(false));
            match v.verdict {
                Verdict::Legal => {}
                Verdict::NotInPlay => stop = Some("opponent_fault"),
                Verdict::Miss(_) => stop = Some("robot_missed"),
            }
        }
        if let Some(e) = stop {
            end = e;
            break;
        }
        if opponent_missed {
            end = "opponent_missed";
            break;
        }
        if strokes.len() >= max_strokes as usize {
            end = "max_strokes";
            break;
        }
        dead_steps = if l.world.ball().is_none() {
            dead_steps + 1
        } else {
            0
        };
        if dead_steps > 500 {
            end = "ball_dead";
            break;
        }
    }
    l.stats.home_at_end = l.ctrl.phase() == Phase::Waiting;
    let limits = *l.world.limits();
    Ok(RallyRecord {
        seed,
        strategy: setup.controller.strategy.kind().name(),
        legal_returns: strokes
            .iter()
            .filter(|s| s.verdict == Verdict::Legal)
            .count() as u32,
        strokes,
        strokes_reachable,
        opponent_hits,
        end,
        limit_violations: limits.violations(),
        limits,
        controller: l.stats,
        sim_time_s: l.world.time_s(),
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}
