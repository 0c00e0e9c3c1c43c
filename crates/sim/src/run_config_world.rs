//! The world's sections of the run configuration (`run_config.rs` declares this module):
//! `[gantry]` and `[controller]`, and the keys of `[ball]`, `[paddle]` and `[referee]` (the
//! world's `BallConfig`, `PaddleConfig` and `RefereeConfig` themselves).

use core::marker::PhantomData;

use serde::{Deserialize, Serialize};

use pingpong_core::ball::BallModel;
use pingpong_core::robot::{Axis, GantryLimits};

use crate::config::{AxisConfig, BallConfig, Drive, GantryConfig};

/// Accepted acceleration limits of the controller's plans, m/s² (X, Y, Z) or rad/s² (S, P)
/// (`gantry.<axis>.max_accel`).
pub const ACCEL_RANGE: (f64, f64) = (1e-3, 1e4);

/// One axis of `[gantry]` (`[gantry.x]` … `[gantry.p]`): the world's travel, speed limit,
/// limit monitor, end stops and drive (`crate::config::AxisConfig`), and the controller's
/// acceleration limit. Frame M; m, m/s, m/s² for X, Y, Z and rad, rad/s, rad/s² for S, P.
/// `A` names the axis ([`AxisName`]): a key missing from the table takes that axis's
/// default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, bound(deserialize = "A: AxisName"))]
pub struct AxisSection<A: AxisName> {
    /// Lower end of the travel (the world's and the controller's).
    pub min: f64,
    /// Upper end of the travel.
    pub max: f64,
    /// Speed limit (the world's limit monitor and the controller's plans).
    pub max_speed: f64,
    /// The controller's acceleration limit (its plans; the world has none: the drives
    /// limit the force).
    pub max_accel: f64,
    /// A position beyond the travel by more than this counts as a violation.
    pub travel_tolerance: f64,
    /// The mechanical end stops sit this far beyond the travel.
    pub end_stop_margin: f64,
    /// The drive: `kind = "servo"` or `"stepper"` and every key of that kind
    /// (`crate::config::ServoDrive`, `StepperDrive`).
    pub drive: Drive,
    #[serde(skip)]
    axis: PhantomData<A>,
}

/// The axis of an [`AxisSection`] (a type, so that each axis has its own defaults).
pub trait AxisName: Copy + core::fmt::Debug + PartialEq {
    /// The axis.
    const AXIS: Axis;
}

macro_rules! axis_names {
    ($($(#[$doc:meta])* $name:ident => $axis:ident,)*) => {$(
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name;
        impl AxisName for $name {
            const AXIS: Axis = Axis::$axis;
        }
    )*};
}

axis_names! {
    /// `[gantry.x]`.
    AxisX => X,
    /// `[gantry.y]`.
    AxisY => Y,
    /// `[gantry.z]`.
    AxisZ => Z,
    /// `[gantry.s]`.
    AxisS => S,
    /// `[gantry.p]`.
    AxisP => P,
}

impl<A: AxisName> Default for AxisSection<A> {
    /// The world's axis ([`GantryConfig::default`]) with the controller's acceleration
    /// limit ([`GantryLimits::default`]).
    fn default() -> Self {
        let w = *GantryConfig::default().axis(A::AXIS);
        let c = *GantryLimits::<f64>::default().axis(A::AXIS);
        Self {
            min: w.min,
            max: w.max,
            max_speed: w.max_speed,
            max_accel: c.acc_max,
            travel_tolerance: w.travel_tolerance,
            end_stop_margin: w.end_stop_margin,
            drive: w.drive,
            axis: PhantomData,
        }
    }
}

/// The plain values of one axis's section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct AxisValues {
    pub(super) world: AxisConfig,
    pub(super) max_accel: f64,
}

impl<A: AxisName> AxisSection<A> {
    fn values(&self) -> AxisValues {
        AxisValues {
            world: AxisConfig {
                min: self.min,
                max: self.max,
                max_speed: self.max_speed,
                travel_tolerance: self.travel_tolerance,
                end_stop_margin: self.end_stop_margin,
                drive: self.drive,
            },
            max_accel: self.max_accel,
        }
    }
}

/// `[gantry]`: the robot's five axes (`[gantry.x]`, `[gantry.y]`, `[gantry.z]`, `[gantry.s]`,
/// `[gantry.p]`) and its home pose. The world and the controller share them: the controller
/// plans within the world's travel and speed limits, so a narrowed gantry narrows the
/// controller's limits too (`TrialSetup::new` checks that they fit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GantrySection {
    /// The pose at which the gantry starts and to which the controller returns, frame M,
    /// `[X, Y, Z, S, P]` (m, rad); inside every axis's travel.
    pub home: [f64; 5],
    /// The X rail.
    pub x: AxisSection<AxisX>,
    /// The Y rail.
    pub y: AxisSection<AxisY>,
    /// The Z slide.
    pub z: AxisSection<AxisZ>,
    /// The wrist's yaw S.
    pub s: AxisSection<AxisS>,
    /// The wrist's pitch P.
    pub p: AxisSection<AxisP>,
}

impl Default for GantrySection {
    fn default() -> Self {
        Self {
            home: GantryConfig::default().home,
            x: AxisSection::default(),
            y: AxisSection::default(),
            z: AxisSection::default(),
            s: AxisSection::default(),
            p: AxisSection::default(),
        }
    }
}

impl GantrySection {
    /// The keys, in file order.
    pub const KEYS: &'static [&'static str] = &["home", "x", "y", "z", "s", "p"];

    /// The axes with their table names, in [`Axis`] order.
    pub(super) fn axes(&self) -> [(Axis, &'static str, AxisValues); 5] {
        [
            (Axis::X, "x", self.x.values()),
            (Axis::Y, "y", self.y.values()),
            (Axis::Z, "z", self.z.values()),
            (Axis::S, "s", self.s.values()),
            (Axis::P, "p", self.p.values()),
        ]
    }

    /// The controller's limits: the world's travel and speed, this file's accelerations
    /// (no jerk limit, as [`GantryLimits::default`]).
    pub fn limits(&self) -> GantryLimits<f64> {
        let mut l = GantryLimits::<f64>::default();
        for (a, _, v) in self.axes() {
            let c = &mut l.axes[a.index()];
            c.min = v.world.min;
            c.max = v.world.max;
            c.vel_max = v.world.max_speed;
            c.acc_max = v.max_accel;
        }
        l
    }
}

/// The ball model the controller's estimator and predictions use (`controller.ball_model`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerModel {
    /// The core's default model (`BallModel::default`: DeepMind's MuJoCo ball, which is
    /// also the truth ball's default).
    #[default]
    Default,
    /// The truth ball's nominal physics of this file's `[ball]`: a controller that knows the
    /// simulated ball.
    Truth,
    /// The preset fitted to the real flights of `data/real-flights-125hz`
    /// (`BallModel::real_flights_125hz`, `docs/real-flights.md`).
    #[serde(rename = "real-flights-125hz")]
    RealFlights125hz,
}

impl ControllerModel {
    /// The names as written in the file.
    pub const NAMES: &'static str = "one of default, truth, real-flights-125hz";
}

/// `[controller]`: the controller's own choices (its limits, home, target and paddle come
/// from `[gantry]`, `[referee]`, `[ball]` and `[paddle]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSection {
    /// The ball model of the controller's estimator and predictions.
    pub ball_model: ControllerModel,
}

impl ControllerSection {
    /// The keys, in file order.
    pub const KEYS: &'static [&'static str] = &["ball_model"];

    /// The controller's ball model; `truth` is the world's ball `ball`.
    pub fn model(&self, ball: &BallConfig) -> BallModel<f64> {
        match self.ball_model {
            ControllerModel::Default => BallModel::default(),
            ControllerModel::Truth => ball.model(),
            ControllerModel::RealFlights125hz => BallModel::real_flights_125hz(),
        }
    }
}

/// `[paddle]` keys, in file order (the section is the world's
/// [`PaddleConfig`](crate::config::PaddleConfig)).
pub(super) const PADDLE_KEYS: &[&str] = &["radius_m", "half_thickness_m", "rubber"];

/// `[ball]` keys, in file order (the section is the world's [`BallConfig`]).
pub(super) const BALL_KEYS: &[&str] = &[
    "mass_kg",
    "radius_m",
    "gravity_m_s2",
    "drag_per_m",
    "stokes_per_s",
    "magnus",
    "spin_decay_per_s",
    "table_restitution",
    "table_friction",
    "table_alpha_max",
    "table_lever",
    "table_dwell_s",
    "substeps",
    "arena_half_extent_m",
];

/// `[referee]` keys, in file order (the section is the world's
/// [`RefereeConfig`](crate::config::RefereeConfig)).
pub(super) const REFEREE_KEYS: &[&str] = &["target_t", "max_stroke_s"];
