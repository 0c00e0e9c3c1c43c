//! The 5-DOF Cartesian gantry in rapier3d: a multibody chain base → Y → X → Z → S → P
//! with motors following the controller's commands, and the paddle disc on the P link.
//!
//! # Geometry
//! Rapier's world frame is the table frame T (z up, gravity −z). The fixed base sits at
//! the origin of frame M, T point (0, −1.37, 0) (`pingpong_core::frames`). Every joint anchor is at its link's
//! origin, so the joint coordinates *are* the axes' positions in frame M and the P link's
//! origin — the paddle's centre, on both wrist axes — is at (X, Y − 1.37, Z) in T. The
//! wrist follows the core's racket convention (`strike::racket`): at S = P = 0 the paddle
//! faces +y (toward the opponent); S turns about +z, P about the yawed x axis, so the
//! normal is `R_z(S) R_x(P) (0, 1, 0) = (−sin S cos P, cos S cos P, sin P)`.
//!
//! # Links and contacts
//! Links carry explicit mass properties ([`crate::config::LinkConfig`]) and **no
//! colliders**: the ball is not a rapier body (the sim integrates it itself), nothing else
//! touches the gantry, and colliders on intermediate links would only risk the chain
//! stalling on self-contacts. The paddle's shape is a parry cylinder posed at the P
//! link's rapier pose each step ([`Gantry::paddle_pose`]). No link sleeps.
//!
//! # Drives
//! Each joint has a force-based rapier motor (implicit spring-damper, force-limited):
//! - **stepper** ([`StepperDrive`]): the commanded count (× scale) is where the field is
//!   at the end of the step; the motor gets the previous count as its position target and
//!   the velocity that carries it to the new one, stiffness `k` = the detent slope, damping
//!   `2ζ√(k m)`, force limit from the torque–speed curve at the current speed; a lag beyond
//!   `stall_full_steps` is reported as a stall;
//! - **servo** ([`ServoDrive`]): the velocity command (delayed by the motion card's
//!   cycle, clamped to the drive's speed) through a first-order loop `d = m / τ`,
//!   force-limited at `max_force`.
//!
//! Rapier runs one solver substep per world step: there are no contacts, the chain is
//! solved in reduced coordinates, and with several substeps the motors' position term acts
//! on the start-of-step position in each of them, which lags a moving target by ~0.4 ms.
//!
//! The mechanical end stops are rapier joint limits `end_stop_margin` beyond the travel;
//! the [`LimitMonitor`] counts every step where an axis is beyond its travel (by more than
//! `travel_tolerance`) or faster than its speed limit (by more than 2 %).

use pingpong_core::frames::ROBOT_ORIGIN_Y_T_M;
use rapier3d::parry::shape::Cylinder;
use rapier3d::prelude::*;

use crate::config::{Drive, GantryConfig, SPEED_TOLERANCE, ServoDrive, StepperDrive};

use pingpong_core::robot::Axis;

/// One axis's command for the next world step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AxisCommand {
    /// Keep the previous command (a stepper holds its count, a servo its velocity).
    #[default]
    Hold,
    /// A stepper axis's absolute step count at the *end* of this step: the step's pulses
    /// bring the count there, so the field moves uniformly from the previous count over
    /// the step (0 = axis coordinate 0 of frame M; the axis position is
    /// `steps · units_per_step · direction`).
    StepperSteps(i64),
    /// A servo axis's velocity command from the start of this step (it reaches the drive
    /// after the drive's `delay_steps`), m/s or rad/s.
    ServoVelocity(f64),
}

/// The commands of all five axes for one world step, in [`Axis`] order.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AxisCommands(pub [AxisCommand; 5]);

impl AxisCommands {
    /// Every axis holds.
    pub const fn hold() -> Self {
        Self([AxisCommand::Hold; 5])
    }

    /// Sets one axis's command.
    #[must_use]
    pub fn with(mut self, axis: Axis, cmd: AxisCommand) -> Self {
        self.0[axis.index()] = cmd;
        self
    }
}

impl core::ops::Index<Axis> for AxisCommands {
    type Output = AxisCommand;
    fn index(&self, a: Axis) -> &AxisCommand {
        &self.0[a.index()]
    }
}

impl core::ops::IndexMut<Axis> for AxisCommands {
    fn index_mut(&mut self, a: Axis) -> &mut AxisCommand {
        &mut self.0[a.index()]
    }
}

/// The measured joint state (encoder-like: exact rapier coordinates), frame M, [`Axis`]
/// order.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointState {
    /// Positions, m or rad.
    pub pos: [f64; 5],
    /// Velocities, m/s or rad/s.
    pub vel: [f64; 5],
}

/// The paddle's rigid pose and velocity from rapier, frame T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaddlePose {
    /// Pose of the disc (centre; its local +y is the face normal).
    pub pose: Pose,
    /// Linear velocity of the centre, m/s.
    pub linvel: Vector,
    /// Angular velocity, rad/s.
    pub angvel: Vector,
}

/// What a step of the monitor found on one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LimitKind {
    /// Beyond the travel by more than the tolerance; `value` is the position.
    Travel,
    /// Faster than the limit by more than 2 %; `value` is the velocity.
    Speed,
    /// A stepper lagging its command by more than `stall_full_steps`; `value` is the lag.
    Stall,
}

/// A limit excursion that started in this step (one per episode, not per step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitEvent {
    /// The axis.
    pub axis: Axis,
    /// What was exceeded.
    pub kind: LimitKind,
    /// The offending value.
    pub value: f64,
}

/// Per-axis counters of the limit monitor, [`Axis`] order.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct LimitReport {
    /// Steps with the axis beyond its travel.
    pub travel_violation_steps: [u64; 5],
    /// Steps with the axis faster than its limit.
    pub speed_violation_steps: [u64; 5],
    /// Steps with a stepper lagging beyond its stall threshold.
    pub stall_steps: [u64; 5],
    /// Smallest distance to the nearer end of the travel seen, m or rad (negative: beyond).
    pub min_travel_margin: [f64; 5],
    /// Largest |v| / v_max seen.
    pub max_speed_ratio: [f64; 5],
    /// Steps monitored.
    pub steps: u64,
}

impl LimitReport {
    /// Total violation steps (travel + speed) over all axes.
    pub fn violations(&self) -> u64 {
        self.travel_violation_steps.iter().sum::<u64>()
            + self.speed_violation_steps.iter().sum::<u64>()
    }
}

/// Counts limit violations every step.
#[derive(Clone, Debug)]
pub struct LimitMonitor {
    report: LimitReport,
    active: [[bool; 3]; 5],
}

impl LimitMonitor {
    fn new() -> Self {
        Self {
            report: LimitReport {
                min_travel_margin: [f64::INFINITY; 5],
                ..LimitReport::default()
            },
            active: [[false; 3]; 5],
        }
    }

    /// The counters so far.
    pub fn report(&self) -> &LimitReport {
        &self.report
    }

    fn check(
        &mut self,
        cfg: &GantryConfig,
        js: &JointState,
        lag: &[Option<f64>; 5],
        out: &mut Vec<LimitEvent>,
    ) {
        self.report.steps += 1;
        for a in Axis::ALL {
            let i = a.index();
            let c = cfg.axis(a);
            let (p, v) = (js.pos[i], js.vel[i]);
            let margin = (p - c.min).min(c.max - p);
            let r = &mut self.report;
            r.min_travel_margin[i] = r.min_travel_margin[i].min(margin);
            r.max_speed_ratio[i] = r.max_speed_ratio[i].max(v.abs() / c.max_speed);
            let travel = margin < -c.travel_tolerance;
            let speed = v.abs() > c.max_speed * (1.0 + SPEED_TOLERANCE);
            let stall = match (lag[i], c.drive) {
                (Some(l), Drive::Stepper(s)) => l.abs() > s.stall_full_steps * s.full_step,
                _ => false,
            };
            for (k, (hit, kind, value)) in [
                (travel, LimitKind::Travel, p),
                (speed, LimitKind::Speed, v),
                (stall, LimitKind::Stall, lag[i].unwrap_or(0.0)),
            ]
            .into_iter()
            .enumerate()
            {
                if hit {
                    match kind {
                        LimitKind::Travel => r.travel_violation_steps[i] += 1,
                        LimitKind::Speed => r.speed_violation_steps[i] += 1,
                        LimitKind::Stall => r.stall_steps[i] += 1,
                    }
                    if !self.active[i][k] {
                        out.push(LimitEvent {
                            axis: a,
                            kind,
                            value,
                        });
                    }
                }
                self.active[i][k] = hit;
            }
        }
    }
}

/// The rapier gantry.
pub struct Gantry {
    cfg: GantryConfig,
    dt_s: f64,
    world: PhysicsWorld,
    /// Joint handles in [`Axis`] order.
    joints: [MultibodyJointHandle; 5],
    /// The links' bodies in [`Axis`] order.
    bodies: [RigidBodyHandle; 5],
    paddle_body: RigidBodyHandle,
    paddle_shape: Cylinder,
    /// Latest stepper targets (axis units) in [`Axis`] order; `None` for servos.
    stepper_target: [Option<f64>; 5],
    /// The previous step's stepper target (for the target velocity).
    stepper_prev: [Option<f64>; 5],
    /// Latest servo velocity command per axis and the delay line.
    servo_cmd: [f64; 5],
    servo_queue: [std::collections::VecDeque<f64>; 5],
    state: JointState,
    monitor: LimitMonitor,
    mismatches: u64,
}

impl core::fmt::Debug for Gantry {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Gantry")
            .field("state", &self.state)
            .field("limits", self.monitor.report())
            .finish_non_exhaustive()
    }
}

fn link_props(l: &crate::config::LinkConfig) -> MassProperties {
    let i = l.inertia_kg_m2;
    MassProperties::new(
        Vector::ZERO,
        l.mass_kg as f32,
        Vector::new(i[0] as f32, i[1] as f32, i[2] as f32),
    )
}

fn joint_axis(a: Axis) -> JointAxis {
    if a.is_rotary() {
        JointAxis::AngX
    } else {
        JointAxis::LinX
    }
}

impl Gantry {
    /// Builds the chain at its home pose. `cfg` must have been validated.
    pub fn new(cfg: &GantryConfig, paddle: &crate::config::PaddleConfig, dt_s: f64) -> Self {
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -9.81),
            ..PhysicsWorld::default()
        };
        world.integration_parameters.dt = dt_s as f32;
        world.integration_parameters.num_solver_iterations = 1;
        let m_origin = Vector::new(0.0, ROBOT_ORIGIN_Y_T_M as f32, 0.0);
        let base = world.insert_body(RigidBodyBuilder::fixed().translation(m_origin));
        let mut bodies = [base; 5];
        let mut joints_h: [Option<MultibodyJointHandle>; 5] = [None; 5];
        let mut parent = base;
        for a in GantryConfig::CHAIN {
            let link = &cfg.links[a.index()];
            let body = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(m_origin)
                    .additional_mass_properties(link_props(link))
                    .can_sleep(false),
            );
            let c = cfg.axis(a);
            let stops = [
                (c.min - c.end_stop_margin) as f32,
                (c.max + c.end_stop_margin) as f32,
            ];
            let joint: GenericJoint = match a {
                Axis::X | Axis::Y | Axis::Z => {
                    let dir = match a {
                        Axis::X => Vector::X,
                        Axis::Y => Vector::Y,
                        _ => Vector::Z,
                    };
                    PrismaticJointBuilder::new(dir)
                        .limits(stops)
                        .motor_model(MotorModel::ForceBased)
                        .build()
                        .into()
                }
                Axis::S | Axis::P => {
                    let dir = if a == Axis::S { Vector::Z } else { Vector::X };
                    RevoluteJointBuilder::new(dir)
                        .limits(stops)
                        .motor_model(MotorModel::ForceBased)
                        .build()
                        .into()
                }
            };
            joints_h[a.index()] = world.insert_multibody_joint(parent, body, joint);
            bodies[a.index()] = body;
            parent = body;
        }
        let joints = joints_h.map(|h| h.expect("a chain from a fixed base is a valid multibody"));
        let mut g = Self {
            cfg: cfg.clone(),
            dt_s,
            world,
            joints,
            bodies,
            paddle_body: bodies[Axis::P.index()],
            paddle_shape: Cylinder::new(paddle.half_thickness_m as f32, paddle.radius_m as f32),
            stepper_target: [None; 5],
            stepper_prev: [None; 5],
            servo_cmd: [0.0; 5],
            servo_queue: Default::default(),
            state: JointState::default(),
            monitor: LimitMonitor::new(),
            mismatches: 0,
        };
        g.set_pose(&cfg.home);
        for a in Axis::ALL {
            let i = a.index();
            match cfg.axis(a).drive {
                Drive::Stepper(_) => {
                    g.stepper_target[i] = Some(cfg.home[i]);
                    g.stepper_prev[i] = Some(cfg.home[i]);
                }
                Drive::Servo(s) => {
                    g.servo_queue[i] = std::iter::repeat_n(0.0, s.delay_steps as usize).collect();
                }
            }
        }
        g.read_state();
        g
    }

    /// Puts the chain at rest at `pos` (frame M, [`Axis`] order).
    fn set_pose(&mut self, pos: &[f64; 5]) {
        let ids = self.link_ids();
        let w = &mut self.world;
        let Some((mb, _)) = w.multibody_joints.get_mut(self.joints[0]) else {
            return;
        };
        // Generalized coordinates are laid out link after link (`assembly_id` is the
        // running sum of the earlier links' DOFs); the fixed root has none.
        let mut disp = vec![0.0f32; mb.ndofs()];
        let mut first_dof = Vec::with_capacity(mb.num_links());
        let mut acc = 0;
        for l in mb.links() {
            first_dof.push(acc);
            acc += l.joint().ndofs();
        }
        for a in Axis::ALL {
            let id = ids[a.index()];
            if let (Some(link), Some(&k)) = (mb.link(id), first_dof.get(id)) {
                let cur = coord(link, a);
                if let Some(d) = disp.get_mut(k) {
                    *d = pos[a.index()] as f32 - cur;
                }
            }
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&w.bodies, true);
        mb.update_rigid_bodies(&mut w.bodies, true);
    }

    /// The step count of a stepper axis at `pos` (for a controller's initial counters);
    /// `None` for a servo axis.
    pub fn steps_for(&self, axis: Axis, pos: f64) -> Option<i64> {
        match self.cfg.axis(axis).drive {
            Drive::Stepper(s) => Some(s.steps_for(pos)),
            Drive::Servo(_) => None,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &GantryConfig {
        &self.cfg
    }

    /// The measured joint state after the last step.
    pub fn state(&self) -> &JointState {
        &self.state
    }

    /// The limit monitor's counters.
    pub fn limits(&self) -> &LimitReport {
        self.monitor.report()
    }

    /// Commands whose kind did not match the axis's drive (ignored as `Hold`).
    pub fn command_mismatches(&self) -> u64 {
        self.mismatches
    }

    /// The paddle's shape (a parry cylinder; local y is its axis, the face normal).
    pub fn paddle_shape(&self) -> &Cylinder {
        &self.paddle_shape
    }

    /// The pose of the link that `axis` moves, now (its origin is the joint's anchor).
    pub fn link_pose(&self, axis: Axis) -> Pose {
        *self.world.bodies[self.bodies[axis.index()]].position()
    }

    /// The paddle's pose and velocity now, from rapier.
    pub fn paddle_pose(&self) -> PaddlePose {
        let b = &self.world.bodies[self.paddle_body];
        PaddlePose {
            pose: *b.position(),
            linvel: b.linvel(),
            angvel: b.angvel(),
        }
    }

    /// Applies `cmds` and advances rapier by one step; limit events of the step are
    /// appended to `events`. Returns the number of command mismatches in this step.
    pub fn step(&mut self, cmds: &AxisCommands, events: &mut Vec<LimitEvent>) -> u32 {
        let mut mismatched = 0;
        let dt = self.dt_s;
        let mut lag: [Option<f64>; 5] = [None; 5];
        for a in Axis::ALL {
            let i = a.index();
            let drive = self.cfg.axis(a).drive;
            match (drive, cmds[a]) {
                (Drive::Stepper(s), AxisCommand::StepperSteps(n)) => {
                    self.stepper_target[i] = Some(s.position_of(n));
                }
                (Drive::Servo(_), AxisCommand::ServoVelocity(v)) if v.is_finite() => {
                    self.servo_cmd[i] = v;
                }
                (_, AxisCommand::Hold) => {}
                _ => mismatched += 1,
            }
            let (pos, vel) = (self.state.pos[i], self.state.vel[i]);
            match drive {
                Drive::Stepper(s) => {
                    // The field moves uniformly from the previous count (where it is at
                    // the start of the step) to the new one (at its end): rapier's motor
                    // takes the position target *now* and the velocity that carries it.
                    let target = self.stepper_target[i].unwrap_or(pos);
                    let prev = self.stepper_prev[i].unwrap_or(target);
                    let v_target = (target - prev) / dt;
                    self.stepper_prev[i] = Some(target);
                    self.set_stepper(a, &s, prev, v_target, vel);
                }
                Drive::Servo(s) => {
                    let q = &mut self.servo_queue[i];
                    q.push_back(self.servo_cmd[i]);
                    let v = q.pop_front().unwrap_or(0.0);
                    self.set_servo(a, &s, v);
                }
            }
        }
        self.mismatches += u64::from(mismatched);
        self.world.step();
        self.read_state();
        // The lag against the target this step aimed at.
        for a in Axis::ALL {
            let i = a.index();
            if let Some(t) = self.stepper_target[i] {
                lag[i] = Some(t - self.state.pos[i]);
            }
        }
        let state = self.state;
        self.monitor.check(&self.cfg, &state, &lag, events);
        mismatched
    }

    fn set_stepper(&mut self, a: Axis, s: &StepperDrive, target: f64, v_target: f64, v: f64) {
        let k = s.stiffness();
        let d = 2.0 * s.damping_ratio * (k * self.cfg.carried(a)).sqrt();
        let f = s.force_at(v);
        self.set_motor(a, target, v_target, k, d, f);
    }

    fn set_servo(&mut self, a: Axis, s: &ServoDrive, v_cmd: f64) {
        let v = v_cmd.clamp(-s.max_speed_command, s.max_speed_command);
        let d = self.cfg.carried(a) / s.time_constant_s;
        self.set_motor(a, 0.0, v, 0.0, d, s.max_force);
    }

    fn set_motor(&mut self, a: Axis, pos: f64, vel: f64, k: f64, d: f64, f_max: f64) {
        let h = self.joints[a.index()];
        if let Some((mb, id)) = self.world.multibody_joints.get_mut(h)
            && let Some(link) = mb.link_mut(id)
        {
            let ax = joint_axis(a);
            link.joint
                .data
                .set_motor(ax, pos as f32, vel as f32, k as f32, d as f32)
                .set_motor_max_force(ax, f_max as f32);
        }
    }

    /// The multibody link id of each axis's joint, [`Axis`] order.
    fn link_ids(&self) -> [usize; 5] {
        self.joints
            .map(|h| self.world.multibody_joints.get(h).map_or(0, |(_, id)| id))
    }

    fn read_state(&mut self) {
        let ids = self.link_ids();
        let Some((mb, _)) = self.world.multibody_joints.get(self.joints[0]) else {
            return;
        };
        for a in Axis::ALL {
            if let Some(link) = mb.link(ids[a.index()]) {
                self.state.pos[a.index()] = f64::from(coord(link, a));
                let v = mb.joint_velocity(link);
                self.state.vel[a.index()] = v.get(0).copied().map_or(0.0, f64::from);
            }
        }
    }
}

fn coord(link: &MultibodyLink, a: Axis) -> f32 {
    let c = link.joint().coords();
    if a.is_rotary() { c[3] } else { c[0] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;

    fn gantry() -> Gantry {
        let c = SimConfig::default();
        Gantry::new(&c.gantry, &c.paddle, c.dt_s())
    }

    #[test]
    fn starts_at_home_and_holds() {
        let mut g = gantry();
        let home = g.config().home;
        for (p, h) in g.state().pos.iter().zip(home) {
            assert!((p - h).abs() < 1e-6, "{p} vs {h}");
        }
        let pose = g.paddle_pose().pose;
        assert!(
            (pose.translation - Vector::new(0.0, 0.3 - 1.37, 0.3)).length() < 1e-5,
            "{pose:?}"
        );
        let mut ev = Vec::new();
        for _ in 0..500 {
            g.step(&AxisCommands::hold(), &mut ev);
        }
        // Gravity on Z is held by the stepper's spring: sag = m g / k.
        let sag = g.config().home[2] - g.state().pos[2];
        assert!(sag.abs() < 5e-5, "Z sag {sag}");
        for i in [0, 1, 3, 4] {
            assert!(
                (g.state().pos[i] - home[i]).abs() < 1e-5,
                "axis {i} drifted"
            );
        }
        assert!(ev.is_empty(), "{ev:?}");
        assert_eq!(g.limits().violations(), 0);
    }

    #[test]
    fn wrist_follows_the_racket_convention() {
        let mut g = gantry();
        let s = 0.4f64;
        let p = 0.3f64;
        let steps = |a: Axis, x: f64| AxisCommand::StepperSteps(g.steps_for(a, x).unwrap_or(0));
        let cmds = AxisCommands::hold()
            .with(Axis::S, steps(Axis::S, s))
            .with(Axis::P, steps(Axis::P, p));
        let mut ev = Vec::new();
        // A jump of 0.4 rad: the stepper pulls it in (and reports the stall it would be).
        for _ in 0..300 {
            g.step(&cmds, &mut ev);
        }
        let (s, p) = (g.state().pos[3], g.state().pos[4]);
        let n = g.paddle_pose().pose.rotation * Vector::Y;
        let expect = Vector::new(
            (-s.sin() * p.cos()) as f32,
            (s.cos() * p.cos()) as f32,
            p.sin() as f32,
        );
        assert!((n - expect).length() < 1e-4, "{n:?} vs {expect:?}");
        assert!((s - 0.4).abs() < 1e-3 && (p - 0.3).abs() < 1e-3, "{s} {p}");
    }
}
