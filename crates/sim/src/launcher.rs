//! Incoming balls: the real post-hit states of DeepMind's data set, and a parametric
//! launcher that aims balls at a bounce point on the robot's half.
//!
//! Aiming ([`aim`]) is the launcher's own business, not the truth: it shoots through the
//! core's nominal rollout (drag, Magnus, the given spin) and corrects the aim point until
//! the first bounce lands within 1 mm of the target, over the net. The truth ball then
//! flies with the trial's drawn physics, so a launched ball lands near — not exactly on —
//! its target, as a real launcher's would.

use pingpong_core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use pingpong_core::math::Vec3;

use crate::config::LauncherConfig;
use crate::rng::Rng;
use crate::states::RealState;

/// Aim corrections tried before giving up.
const AIM_ITERATIONS: usize = 12;
/// Draws tried by [`Launcher::draw`] before it gives up.
const DRAW_ATTEMPTS: usize = 64;

/// A ball coming into play.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launch {
    /// The ball's state when it comes into play, frame T.
    pub state: BallState<f64>,
    /// Where it was aimed to bounce (nominal physics), frame T (x, y); `None` for a real
    /// state.
    pub aimed_bounce: Option<[f64; 2]>,
    /// The data set's id for a real state.
    pub real_id: Option<u64>,
}

impl Launch {
    /// A real state from the data set, as recorded.
    pub fn real(s: &RealState) -> Self {
        Self {
            state: s.state,
            aimed_bounce: None,
            real_id: Some(s.id),
        }
    }
}

/// Why a launch could not be made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LaunchError {
    /// No aim at this speed reaches the target over the net.
    Unreachable,
}

impl core::fmt::Display for LaunchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LaunchError::Unreachable => {
                write!(f, "no aim at this speed reaches the target over the net")
            }
        }
    }
}

impl std::error::Error for LaunchError {}

/// The launch velocity (magnitude `speed`) from `origin` whose first bounce, flown with
/// `model` and `spin`, lands at `bounce` (frame T, x, y) after clearing the net; the flat
/// solution is tried before the lob.
pub fn aim(
    origin: &Vec3<f64>,
    bounce: [f64; 2],
    speed: f64,
    spin: &Vec3<f64>,
    model: &BallModel<f64>,
) -> Result<BallState<f64>, LaunchError> {
    for lob in [false, true] {
        let mut target = bounce;
        for _ in 0..AIM_ITERATIONS {
            let Some(vel) = vacuum_velocity(origin, target, speed, model, lob) else {
                break;
            };
            let s = BallState::new(*origin, vel, *spin);
            let Some(landed) = first_bounce(&s, model) else {
                break;
            };
            let err = [bounce[0] - landed[0], bounce[1] - landed[1]];
            if err[0].hypot(err[1]) < 1e-3 {
                return Ok(s);
            }
            target[0] += err[0];
            target[1] += err[1];
        }
    }
    Err(LaunchError::Unreachable)
}

/// The vacuum ballistic velocity of magnitude `speed` from `o` to the touch at `t`
/// (centre at z = r): `tan θ` solves `A T² − d T + (Δz + A) = 0`, `A = g d² / (2 s²)`.
fn vacuum_velocity(
    o: &Vec3<f64>,
    t: [f64; 2],
    speed: f64,
    model: &BallModel<f64>,
    lob: bool,
) -> Option<Vec3<f64>> {
    let g = model.ball.gravity_m_s2;
    let (dx, dy) = (t[0] - o.x, t[1] - o.y);
    let d = dx.hypot(dy);
    if d < 1e-6 {
        return None;
    }
    let dz = model.ball.radius_m - o.z;
    let a = g * d * d / (2.0 * speed * speed);
    let disc = d * d - 4.0 * a * (dz + a);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let tan = if lob {
        (d + root) / (2.0 * a)
    } else {
        (d - root) / (2.0 * a)
    };
    let cos = 1.0 / (1.0 + tan * tan).sqrt();
    let sin = tan * cos;
    Some(Vec3::new(
        speed * cos * dx / d,
        speed * cos * dy / d,
        speed * sin,
    ))
}

/// The first bounce of `s` with `model`, if it is on the robot's half (y < 0) and nothing
/// (the net, an edge) came first.
fn first_bounce(s: &BallState<f64>, model: &BallModel<f64>) -> Option<[f64; 2]> {
    let opts = RolloutOptions::default().with_max_steps(3000);
    let r = Rollout::new(*s, 0.0, model, opts).ok()?;
    for x in r {
        match x.event {
            Some(Event::Bounce { before, .. }) => {
                return (before.pos.y < 0.0).then_some([before.pos.x, before.pos.y]);
            }
            Some(_) => return None,
            None => {}
        }
    }
    None
}

/// The parametric launcher with its own random stream.
#[derive(Clone, Debug)]
pub struct Launcher {
    cfg: LauncherConfig,
    model: BallModel<f64>,
    rng: Rng,
}

impl Launcher {
    /// A launcher aiming with `model` (the nominal one: the launcher does not know the
    /// trial's drawn physics either).
    pub fn new(cfg: &LauncherConfig, model: &BallModel<f64>, rng: Rng) -> Self {
        Self {
            cfg: cfg.clone(),
            model: *model,
            rng,
        }
    }

    /// A ball drawn from the configured ranges and aimed at a drawn bounce point.
    pub fn draw(&mut self) -> Result<Launch, LaunchError> {
        let c = &self.cfg;
        for _ in 0..DRAW_ATTEMPTS {
            let [ol, oh] = c.origin_m;
            let origin = Vec3::new(
                self.rng.range(ol[0], oh[0]),
                self.rng.range(ol[1], oh[1]),
                self.rng.range(ol[2], oh[2]),
            );
            let [bl, bh] = c.bounce_m;
            let bounce = [self.rng.range(bl[0], bh[0]), self.rng.range(bl[1], bh[1])];
            let speed = self.rng.range(c.speed_m_s[0], c.speed_m_s[1]);
            let [sl, sh] = c.spin_rad_s;
            let spin = Vec3::new(
                self.rng.range(sl[0], sh[0]),
                self.rng.range(sl[1], sh[1]),
                self.rng.range(sl[2], sh[2]),
            );
            if let Ok(state) = aim(&origin, bounce, speed, &spin, &self.model) {
                return Ok(Launch {
                    state,
                    aimed_bounce: Some(bounce),
                    real_id: None,
                });
            }
        }
        Err(LaunchError::Unreachable)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aimed_ball_bounces_on_target() {
        let model = BallModel::<f64>::default();
        let o = Vec3::new(0.2, 1.6, 0.3);
        let spin = Vec3::new(50.0, 0.0, 10.0);
        let s = aim(&o, [-0.3, -0.7], 6.0, &spin, &model).expect("reachable");
        assert!((s.vel.norm() - 6.0).abs() < 1e-9);
        let b = first_bounce(&s, &model).expect("bounces on the robot's half");
        assert!((b[0] + 0.3).hypot(b[1] + 0.7) < 1e-3, "{b:?}");
        // Too slow to get there at all.
        assert_eq!(
            aim(&o, [0.0, -1.2], 1.0, &spin, &model),
            Err(LaunchError::Unreachable)
        );
    }

    #[test]
    fn draws_are_seeded_and_land_in_the_box() {
        let cfg = LauncherConfig::default();
        let model = BallModel::<f64>::default();
        let mut a = Launcher::new(&cfg, &model, Rng::new(5));
        let mut b = Launcher::new(&cfg, &model, Rng::new(5));
        for _ in 0..20 {
            let la = a.draw().expect("a launch");
            assert_eq!(la, b.draw().expect("a launch"));
            let [x, y] = la.aimed_bounce.expect("aimed");
            assert!((-0.5..=0.5).contains(&x) && (-1.1..=-0.35).contains(&y));
            assert!(la.state.vel.y < 0.0);
        }
    }
}
