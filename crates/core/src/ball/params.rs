//! Ball, bounce and table parameters.
//!
//! Defaults are DeepMind's system-identified MuJoCo ball and table model reduced to the
//! closed-form terms of our flight model (`docs/physics.md`).

use super::error::{ModelError, check_finite, check_positive, check_range};
use crate::math::{Real, Vec3, lit};

/// The ball and the air: mass, size and the coefficients of the flight model
/// `a = g − (k_d|v| + c_v) v + k_m ω×v`, `dω/dt = −c_w ω`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BallParams<T: Real> {
    /// Mass, kg (ITTF: 2.7 g).
    pub mass_kg: T,
    /// Radius, m (ITTF: 20 mm).
    pub radius_m: T,
    /// Gravity magnitude, m/s², acting along −z.
    pub gravity_m_s2: T,
    /// Quadratic drag k_d = C_D ρ π r² / (2 m), 1/m.
    pub drag_per_m: T,
    /// Linear (Stokes) drag c_v, 1/s.
    pub stokes_per_s: T,
    /// Magnus coefficient k_m (dimensionless: a = k_m ω×v).
    pub magnus: T,
    /// Spin decay c_w, 1/s.
    pub spin_decay_per_s: T,
}

impl<T: Real> Default for BallParams<T> {
    /// DeepMind's MuJoCo ball: fluidcoef 0.235 (blunt drag), 0.25 (Kutta lift → Magnus),
    /// ρ = 1.225 kg/m³, μ = 1.8e-5 Pa·s; reduced as in `docs/physics.md`.
    fn default() -> Self {
        Self {
            mass_kg: lit(2.7e-3),
            radius_m: lit(0.02),
            gravity_m_s2: lit(9.81),
            drag_per_m: lit(0.13398),
            stokes_per_s: lit(0.002513),
            magnus: lit(0.0076019),
            spin_decay_per_s: lit(0.005027),
        }
    }
}

impl<T: Real> BallParams<T> {
    /// Moment of inertia of the hollow shell, `I = 2/3 m r²`, kg·m².
    pub fn inertia_kg_m2(&self) -> T {
        lit::<T>(2.0 / 3.0) * self.mass_kg * self.radius_m * self.radius_m
    }

    /// The gravity vector, m/s².
    pub fn gravity(&self) -> Vec3<T> {
        Vec3::new(T::zero(), T::zero(), -self.gravity_m_s2)
    }

    /// Refuses non-finite, non-positive or unphysical values.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_range(self.mass_kg, lit(1e-4), lit(1.0), "ball mass_kg")?;
        check_range(self.radius_m, lit(1e-3), lit(0.5), "ball radius_m")?;
        check_range(self.gravity_m_s2, T::zero(), lit(100.0), "gravity_m_s2")?;
        check_range(self.drag_per_m, T::zero(), lit(10.0), "drag_per_m")?;
        check_range(self.stokes_per_s, T::zero(), lit(10.0), "stokes_per_s")?;
        check_range(self.magnus, lit(-1.0), lit(1.0), "magnus")?;
        check_range(
            self.spin_decay_per_s,
            T::zero(),
            lit(100.0),
            "spin_decay_per_s",
        )?;
        Ok(())
    }

    /// Fitted to the real flights of `data/real-flights-125hz` (`docs/ball-physics.md`,
    /// "Against real flights"): k_d pooled over the 98 pre-bounce segments in the bounces'
    /// plane, 0.1382 ± 0.0003 1/m. k_m is not separable from the unknown spin on
    /// position-only tracks and stays at the default.
    pub fn real_flights_125hz() -> Self {
        Self {
            drag_per_m: lit(0.1382),
            ..Self::default()
        }
    }

    /// Sets the quadratic drag coefficient, 1/m.
    #[must_use]
    pub fn with_drag_per_m(mut self, k_d: T) -> Self {
        self.drag_per_m = k_d;
        self
    }

    /// Sets the Magnus coefficient.
    #[must_use]
    pub fn with_magnus(mut self, k_m: T) -> Self {
        self.magnus = k_m;
        self
    }
}

/// The table-bounce impact map (see [`super::bounce`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BounceParams<T: Real> {
    /// Normal coefficient of restitution e: `v_z' = −e v_z`.
    pub restitution: T,
    /// Coulomb friction coefficient μ of the ball on the table.
    pub friction: T,
    /// Upper bound of the tangential impulse ratio α (a hollow shell rolls at 2/5).
    pub alpha_max: T,
    /// Lever factor λ of the contact point (1 for a rigid ball).
    pub lever: T,
    /// Time the ball stays in contact before it takes off, s.
    pub dwell_s: T,
}

impl<T: Real> Default for BounceParams<T> {
    /// The row "matched to the MuJoCo contact" of `docs/physics.md`.
    fn default() -> Self {
        Self {
            restitution: lit(0.9736),
            friction: lit(0.0997),
            alpha_max: lit(0.187),
            lever: lit(0.935),
            dwell_s: lit(0.00298),
        }
    }
}

impl<T: Real> BounceParams<T> {
    /// The textbook hollow shell: α_max = 2/5, λ = 1 (`docs/physics.md`, first row).
    pub fn textbook_shell() -> Self {
        Self {
            restitution: lit(0.9736),
            friction: lit(0.084),
            alpha_max: lit(0.4),
            lever: T::one(),
            dwell_s: T::zero(),
        }
    }

    /// Fitted to the real flights of `data/real-flights-125hz` (`docs/ball-physics.md`,
    /// "Against real flights"): the e, μ and α_max that best carry the 98 pre-bounce fits
    /// to the post-bounce fits (take-off velocity, least squares); λ and the dwell as the
    /// default. Real balls keep 0.83 of their tangential speed (median); this map keeps 0.83
    /// of it on the same balls, the default map 0.87.
    pub fn real_flights_125hz() -> Self {
        Self {
            restitution: lit(0.8752),
            friction: lit(0.1326),
            alpha_max: lit(0.2375),
            ..Self::default()
        }
    }

    /// Refuses non-finite or unphysical values.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_range(self.restitution, T::zero(), T::one(), "bounce restitution")?;
        check_range(self.friction, T::zero(), lit(2.0), "bounce friction")?;
        check_range(self.alpha_max, T::zero(), T::one(), "bounce alpha_max")?;
        check_range(self.lever, T::zero(), lit(2.0), "bounce lever")?;
        check_range(self.dwell_s, T::zero(), lit(0.05), "bounce dwell_s")?;
        Ok(())
    }
}

/// The table: an ITTF table with its top at z = 0, centred at the origin of frame T,
/// the long side along y, and the net across it at y = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Table<T: Real> {
    /// Half of the length (along y), m.
    pub half_length_m: T,
    /// Half of the width (along x), m.
    pub half_width_m: T,
    /// Height of the net's top above the table top, m.
    pub net_height_m: T,
    /// Half of the net's span along x (it overhangs the table), m.
    pub net_half_span_m: T,
    /// Half of the net's thickness along y, m.
    pub net_half_thickness_m: T,
    /// Height of the floor, m (negative: below the table top).
    pub floor_z_m: T,
}

impl<T: Real> Default for Table<T> {
    fn default() -> Self {
        Self {
            half_length_m: lit(crate::frames::TABLE_HALF_LENGTH_M),
            half_width_m: lit(0.7625),
            net_height_m: lit(0.1525),
            net_half_span_m: lit(0.915),
            net_half_thickness_m: lit(0.005),
            floor_z_m: lit(-0.76),
        }
    }
}

impl<T: Real> Table<T> {
    /// `true` when the point (x, y) lies over the table top (edges included).
    pub fn over_top(&self, x: T, y: T) -> bool {
        x.abs() <= self.half_width_m && y.abs() <= self.half_length_m
    }

    /// Refuses non-finite or non-positive dimensions.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive(self.half_length_m, "table half_length_m")?;
        check_positive(self.half_width_m, "table half_width_m")?;
        check_positive(self.net_height_m, "table net_height_m")?;
        check_positive(self.net_half_span_m, "table net_half_span_m")?;
        check_positive(self.net_half_thickness_m, "table net_half_thickness_m")?;
        check_finite(self.floor_z_m, "table floor_z_m")?;
        if self.floor_z_m >= T::zero() {
            return Err(ModelError::OutOfRange(
                "table floor_z_m must be below the top",
            ));
        }
        Ok(())
    }
}

/// Everything the flight and bounce need.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BallModel<T: Real> {
    /// The ball and the air.
    pub ball: BallParams<T>,
    /// The table-bounce impact map.
    pub bounce: BounceParams<T>,
    /// The table, the net and the floor.
    pub table: Table<T>,
}

impl<T: Real> BallModel<T> {
    /// The real-flights preset: [`BallParams::real_flights_125hz`],
    /// [`BounceParams::real_flights_125hz`] and the ITTF table. The defaults stay the
    /// MuJoCo-matched model (`docs/ball-physics.md`, "Against real flights", says why).
    pub fn real_flights_125hz() -> Self {
        Self {
            ball: BallParams::real_flights_125hz(),
            bounce: BounceParams::real_flights_125hz(),
            table: Table::default(),
        }
    }

    /// Checks every part.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.ball.validate()?;
        self.bounce.validate()?;
        self.table.validate()
    }
}
