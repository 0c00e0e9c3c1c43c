//! A simple opponent for rallies: it returns every ball the robot lands on its half.
//!
//! Once a ball moving away from the robot (v_y > 0) has bounced on the opponent's half,
//! the opponent hits it as it comes down through `hit_height_m` after its apex, or as soon
//! as it gets `hit_y_m` along +y. The hit is an ideal paddle: the ball's velocity and spin
//! are replaced by a shot aimed (nominal physics, [`crate::launcher::aim`]) at a bounce
//! point drawn in the launcher's bounce box, with the launcher's speed and spin ranges.
//! With `miss_probability` — or when no drawn shot is reachable from there — it misses
//! and the ball flies on.

use pingpong_core::ball::{BallModel, BallState};

use crate::config::{LauncherConfig, OpponentConfig};
use crate::launcher::{Launch, aim};
use crate::rng::Rng;
use crate::truth_ball::{BallEvent, BallEventKind};

/// Shots the opponent tries before it gives the ball up.
const SHOT_ATTEMPTS: usize = 16;

/// What the opponent did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpponentAction {
    /// It hit the ball: the new state and its aimed bounce.
    Hit(Launch),
    /// It missed the ball (the rally's point goes to the robot).
    Miss,
}

/// The opponent, with its own random stream.
#[derive(Clone, Debug)]
pub struct Opponent {
    cfg: OpponentConfig,
    shots: LauncherConfig,
    model: BallModel<f64>,
    rng: Rng,
    armed: bool,
}

impl Opponent {
    /// An opponent aiming with `model` into the launcher's ranges.
    pub fn new(
        cfg: &OpponentConfig,
        shots: &LauncherConfig,
        model: &BallModel<f64>,
        rng: Rng,
    ) -> Self {
        Self {
            cfg: cfg.clone(),
            shots: shots.clone(),
            model: *model,
            rng,
            armed: false,
        }
    }

    /// `true` while a ball on its half is waiting to be hit.
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// Watches the ball's events: a bounce on its half of a ball going away from the robot
    /// arms it; a terminal event disarms it.
    pub fn observe(&mut self, ev: &BallEvent) {
        match ev.kind {
            BallEventKind::Table { .. } if ev.state.pos.y > 0.0 && ev.state.vel.y > 0.0 => {
                self.armed = true;
            }
            k if k.is_terminal() => self.armed = false,
            _ => {}
        }
    }

    /// Called once per world step with the ball's state: hits (or misses) when the ball
    /// reaches its hitting point.
    pub fn act(&mut self, ball: &BallState<f64>) -> Option<OpponentAction> {
        if !self.armed {
            return None;
        }
        let descending_at_height = ball.vel.z < 0.0 && ball.pos.z <= self.cfg.hit_height_m;
        if !(descending_at_height || ball.pos.y >= self.cfg.hit_y_m) {
            return None;
        }
        self.armed = false;
        if self.rng.chance(self.cfg.miss_probability) {
            return Some(OpponentAction::Miss);
        }
        let c = &self.shots;
        for _ in 0..SHOT_ATTEMPTS {
            let [bl, bh] = c.bounce_m;
            let bounce = [self.rng.range(bl[0], bh[0]), self.rng.range(bl[1], bh[1])];
            let speed = self.rng.range(c.speed_m_s[0], c.speed_m_s[1]);
            let [sl, sh] = c.spin_rad_s;
            let spin = pingpong_core::math::Vec3::new(
                self.rng.range(sl[0], sh[0]),
                self.rng.range(sl[1], sh[1]),
                self.rng.range(sl[2], sh[2]),
            );
            if let Ok(state) = aim(&ball.pos, bounce, speed, &spin, &self.model) {
                return Some(OpponentAction::Hit(Launch {
                    state,
                    aimed_bounce: Some(bounce),
                    real_id: None,
                }));
            }
        }
        Some(OpponentAction::Miss)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pingpong_core::math::Vec3;

    #[test]
    fn returns_a_ball_that_bounced_on_its_half() {
        let model = BallModel::<f64>::default();
        let cfg = OpponentConfig {
            enabled: true,
            miss_probability: 0.0,
            ..OpponentConfig::default()
        };
        let mut o = Opponent::new(&cfg, &LauncherConfig::default(), &model, Rng::new(1));
        let at_bounce = BallState::new(
            Vec3::new(0.0, 0.8, 0.02),
            Vec3::new(0.0, 4.0, -2.0),
            Vec3::zeros(),
        );
        assert_eq!(o.act(&at_bounce), None);
        o.observe(&BallEvent {
            t_s: 0.0,
            state: at_bounce,
            kind: BallEventKind::Table { after: at_bounce },
        });
        assert!(o.armed());
        // Still rising: no hit yet.
        let rising = BallState::new(
            Vec3::new(0.0, 1.0, 0.15),
            Vec3::new(0.0, 4.0, 1.0),
            Vec3::zeros(),
        );
        assert_eq!(o.act(&rising), None);
        let falling = BallState::new(
            Vec3::new(0.0, 1.5, 0.24),
            Vec3::new(0.0, 4.0, -0.5),
            Vec3::zeros(),
        );
        match o.act(&falling) {
            Some(OpponentAction::Hit(l)) => {
                assert!(l.state.vel.y < 0.0);
                assert_eq!(l.state.pos, falling.pos);
            }
            other => panic!("expected a hit, got {other:?}"),
        }
        assert!(!o.armed());
    }
}
