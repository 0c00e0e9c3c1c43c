//! Su's optimal strike region and incoming-velocity ranges (section 4.1, eq 9) and the
//! stage-2 energy criteria (eqs 17-19): how a point is scored, for every strategy.

use super::error::{StrikeError, check_finite};
use crate::math::{Real, Vec3, lit};

/// Length of the table, m: the {V} → M mapping `Y_M = 2.74 − X_V` (`seed-notes.md`).
pub const TABLE_LENGTH_M: f64 = 2.74;

/// Largest deviation fed to the exponential of eq 9, in the component's units: keeps
/// `exp` finite in `f32` (a deviation of 60 m or 60 m/s is far outside anything real).
pub(crate) const MAX_DEVIATION: f64 = 60.0;

/// The form of eq 9 outside the optimal region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum RegionPenalty {
    /// `exp(|Δ|) − 1`: 0 at the border, continuous (our reading, default).
    #[default]
    ExpMinusOne,
    /// `exp(|Δ|)` as printed: jumps from 0 inside to ≥ 1 just outside.
    Printed,
}

/// The reading of the direction terms F2, F3 (eqs 18-19).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum EnergyReading {
    /// Compare V_b with the incoming velocity reflected by a paddle at rest (along-table
    /// component reversed and scaled by √k_η): minimising F prefers the least change from
    /// the passive reflection (our corrected reading, default).
    #[default]
    Mirror,
    /// The printed sign: V_b against the unreflected, scaled incoming velocity, so that
    /// minimising F prefers the largest change of direction.
    PaperLiteral,
}

/// The robot's optimal strike region and incoming-velocity ranges (Su, section 4.1), frame M.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct OptimalRegion<T: Real> {
    /// (P_x, P_y, P_z) minimum, frame M, m.
    pub pos_min_m: Vec3<T>,
    /// (P_x, P_y, P_z) maximum, frame M, m.
    pub pos_max_m: Vec3<T>,
    /// (V_x, V_y, V_z) minimum of the incoming ball, m/s.
    pub vel_min_mps: Vec3<T>,
    /// (V_x, V_y, V_z) maximum of the incoming ball, m/s.
    pub vel_max_mps: Vec3<T>,
}

impl<T: Real> Default for OptimalRegion<T> {
    /// [`OptimalRegion::derived`].
    fn default() -> Self {
        Self::derived()
    }
}

impl<T: Real> OptimalRegion<T> {
    /// Stage 1's region derived for the default gantry, racket, landing target and the ball
    /// distribution of the real rally states (issue 14): the quartiles (25 % … 75 %) of the
    /// `margin` strategy's strikes on the training split (the first 500 states of
    /// `data/deepmind/rallies-1000.json`, 427 with a strike), the robot at rest at home,
    /// rounded outward to 1 mm and 0.01 m/s. Reproduced by `pingpong-sim derive-region
    /// --states data/deepmind/rallies-1000.json` (`pingpong_sim::region`, whose test compares
    /// with these numbers; `docs/strike.md`, "The derived region"). Frame M:
    ///
    /// | | min | max |
    /// |---|---|---|
    /// | X_M, m | −0.217 | 0.359 |
    /// | Y_M, m | 0.181 | 0.417 |
    /// | Z, m | 0.233 | 0.325 |
    /// | V_x, m/s | −0.42 | 0.66 |
    /// | V_y, m/s | −3.54 | −2.68 |
    /// | V_z, m/s | 0.88 | 1.90 |
    pub fn derived() -> Self {
        let v = |x: f64, y: f64, z: f64| Vec3::new(lit::<T>(x), lit(y), lit(z));
        Self {
            pos_min_m: v(-0.217, 0.181, 0.233),
            pos_max_m: v(0.359, 0.417, 0.325),
            vel_min_mps: v(-0.42, -3.54, 0.88),
            vel_max_mps: v(0.66, -2.68, 1.90),
        }
    }

    /// Su, section 6.2, mapped from {V} into frame M with the lateral centre of the region
    /// (Y_V = 0.2975 m) on X_M = 0 (the paper does not say where {V}'s lateral origin is):
    ///
    /// | | {V} | frame M |
    /// |---|---|---|
    /// | lateral | P_y 0.110 … 0.485 | X_M −0.1875 … 0.1875 |
    /// | along | P_x 1.850 … 2.100 | Y_M 0.64 … 0.89 |
    /// | height | P_z 0.220 … 0.265 | Z 0.220 … 0.265 |
    /// | V lateral | V_y −0.14 … 0.30 | V_x −0.14 … 0.30 |
    /// | V along | V_x 1.90 … 2.30 | V_y −2.30 … −1.90 |
    /// | V up | V_z 0.30 … 1.70 | V_z 0.30 … 1.70 |
    pub fn su_paper() -> Self {
        let v = |x: f64, y: f64, z: f64| Vec3::new(lit::<T>(x), lit(y), lit(z));
        Self::from_vision_frame(
            v(1.850, 0.110, 0.220),
            v(2.100, 0.485, 0.265),
            v(1.90, -0.14, 0.30),
            v(2.30, 0.30, 1.70),
            lit(0.2975),
        )
    }

    /// Maps a region given in Su's vision frame {V} (origin on the human's side, X_V along
    /// the table toward the robot, Z up; right-handed, so Y_V runs along +X_M) into frame M:
    /// `X_M = Y_V − y_v_at_x_m0`, `Y_M = 2.74 − X_V`, `Z_M = Z_V`; velocities
    /// `V_x,M = V_y,V`, `V_y,M = −V_x,V`, `V_z,M = V_z,V`.
    pub fn from_vision_frame(
        pos_min_v: Vec3<T>,
        pos_max_v: Vec3<T>,
        vel_min_v: Vec3<T>,
        vel_max_v: Vec3<T>,
        y_v_at_x_m0: T,
    ) -> Self {
        let len = lit::<T>(TABLE_LENGTH_M);
        Self {
            pos_min_m: Vec3::new(pos_min_v.y - y_v_at_x_m0, len - pos_max_v.x, pos_min_v.z),
            pos_max_m: Vec3::new(pos_max_v.y - y_v_at_x_m0, len - pos_min_v.x, pos_max_v.z),
            vel_min_mps: Vec3::new(vel_min_v.y, -vel_max_v.x, vel_min_v.z),
            vel_max_mps: Vec3::new(vel_max_v.y, -vel_min_v.x, vel_max_v.z),
        }
    }

    /// The six lower bounds D_min (P_x, P_y, P_z, V_x, V_y, V_z).
    pub fn lower(&self) -> [T; 6] {
        let (p, v) = (&self.pos_min_m, &self.vel_min_mps);
        [p.x, p.y, p.z, v.x, v.y, v.z]
    }

    /// The six upper bounds D_max.
    pub fn upper(&self) -> [T; 6] {
        let (p, v) = (&self.pos_max_m, &self.vel_max_mps);
        [p.x, p.y, p.z, v.x, v.y, v.z]
    }

    /// Refuses NaN and empty or inverted ranges.
    pub fn validate(&self) -> Result<(), StrikeError> {
        for (lo, hi) in self.lower().into_iter().zip(self.upper()) {
            check_finite(lo, "optimal region bound is NaN or infinite")?;
            check_finite(hi, "optimal region bound is NaN or infinite")?;
            if lo >= hi {
                return Err(StrikeError::InvalidInput(
                    "optimal region: every minimum must be below its maximum",
                ));
            }
        }
        Ok(())
    }

    /// The six stage-1 criteria d_1 … d_6 of a point (Su, eqs 8-9): position (frame M) and
    /// incoming velocity against the region, 0 inside.
    pub fn criteria(&self, pos_m: &Vec3<T>, vel: &Vec3<T>, penalty: RegionPenalty) -> [T; 6] {
        // Su, eq. 8: the six criteria d_1 … d_6; eq. 9 each.
        let x = [pos_m.x, pos_m.y, pos_m.z, vel.x, vel.y, vel.z];
        let mut out = [T::zero(); 6];
        let bounds = self.lower().into_iter().zip(self.upper());
        for ((o, xi), (lo, hi)) in out.iter_mut().zip(x).zip(bounds) {
            *o = region_penalty(xi, lo, hi, penalty);
        }
        out
    }

    /// The stage-1 weights a_i = k_i / (D_i,max − D_i,min) (Su, eq. 10).
    pub fn weights(&self, k: &[T; 6]) -> [T; 6] {
        let mut a = [T::zero(); 6];
        let bounds = self.lower().into_iter().zip(self.upper());
        for ((ai, ki), (lo, hi)) in a.iter_mut().zip(k.iter()).zip(bounds) {
            // Su, eq. 10.
            *ai = *ki / (hi - lo);
        }
        a
    }

    /// Euclidean distance of a position (frame M) from the position box, m (0 inside).
    pub fn position_distance_m(&self, pos_m: &Vec3<T>) -> T {
        box_distance(pos_m, &self.pos_min_m, &self.pos_max_m)
    }

    /// Euclidean distance of an incoming velocity from the velocity box, m/s (0 inside).
    pub fn velocity_distance_mps(&self, vel: &Vec3<T>) -> T {
        box_distance(vel, &self.vel_min_mps, &self.vel_max_mps)
    }

    /// Distance of the six components (position, frame M, and incoming velocity) from the
    /// region in units of its widths: `sqrt(Σ_i (Δ_i / (D_i,max − D_i,min))²)`, Δ_i the
    /// component's distance outside `[D_i,min, D_i,max]` — the deviations weighted by eq 10's
    /// a_i with k_i = 1 (dimensionless; 0 inside).
    pub fn normalized_distance(&self, pos_m: &Vec3<T>, vel: &Vec3<T>) -> T {
        let x = [pos_m.x, pos_m.y, pos_m.z, vel.x, vel.y, vel.z];
        let bounds = self.lower().into_iter().zip(self.upper());
        let sum = x.iter().zip(bounds).fold(T::zero(), |acc, (xi, (lo, hi))| {
            let dev = if *xi < lo {
                lo - *xi
            } else if *xi > hi {
                *xi - hi
            } else {
                T::zero()
            };
            let u = dev / (hi - lo);
            acc + u * u
        });
        sum.sqrt()
    }

    /// The region criteria and distances of a point.
    pub fn score(&self, pos_m: &Vec3<T>, vel: &Vec3<T>, penalty: RegionPenalty) -> RegionScore<T> {
        RegionScore {
            criteria: self.criteria(pos_m, vel, penalty),
            position_distance_m: self.position_distance_m(pos_m),
            velocity_distance_mps: self.velocity_distance_mps(vel),
            normalized_distance: self.normalized_distance(pos_m, vel),
        }
    }
}

pub(crate) fn box_distance<T: Real>(x: &Vec3<T>, lo: &Vec3<T>, hi: &Vec3<T>) -> T {
    let out = |v: T, a: T, b: T| {
        if v < a {
            a - v
        } else if v > b {
            v - b
        } else {
            T::zero()
        }
    };
    Vec3::new(
        out(x.x, lo.x, hi.x),
        out(x.y, lo.y, hi.y),
        out(x.z, lo.z, hi.z),
    )
    .norm()
}

/// One stage-1 criterion (Su, eq. 9, with "d_i" in the condition read as the candidate's
/// i-th state component p_i): 0 in `[lo, hi]`, `exp(|p_i − D|) − 1` outside
/// ([`RegionPenalty::ExpMinusOne`]) or `exp(|p_i − D|)` as printed. The deviation is capped
/// at 60 so that the value stays finite in `f32`.
pub fn region_penalty<T: Real>(x: T, lo: T, hi: T, penalty: RegionPenalty) -> T {
    let dev = if x < lo {
        lo - x
    } else if x > hi {
        x - hi
    } else {
        return T::zero();
    };
    let dev = dev.min(lit(MAX_DEVIATION));
    match penalty {
        // Su, eq. 9 (continuous reading).
        RegionPenalty::ExpMinusOne => dev.exp_m1(),
        // Su, eq. 9 (as printed).
        RegionPenalty::Printed => dev.exp(),
    }
}

/// The stage-2 criteria (F1, F2, F3) of a point (Su, eqs 17-19), V_c = `v_in` the incoming
/// and V_b = `v_out` the desired outgoing velocity (frame M or T: same axes), `mass_kg` the
/// ball's mass m_s and `k_eta` the racket restitution k_η:
///
/// ```text
/// F1 = exp(½ m_s V_bᵀV_b − ½ k_η m_s V_cᵀV_c)                     (eq 17)
/// F2 = exp(−cos∠((σ√k_η V_cy, V_cz), (V_by, V_bz)))                (eq 18, Y-Z plane of M)
/// F3 = exp(−cos∠((σ√k_η V_cy, V_cx), (V_by, V_bx)))                (eq 19, Y-X plane of M)
/// ```
///
/// {V}'s x–z and x–y planes are M's Y–Z and Y–X planes (X_V = −Y_M, so the product
/// V_cx V_bx of {V} is V_cy V_by in M). σ = −1 for [`EnergyReading::Mirror`] (the incoming
/// velocity reflected by the paddle at rest), +1 for [`EnergyReading::PaperLiteral`]. The
/// printed eq 18 has V_cy·V_by in its x–z numerator: both readings use V_cz·V_bz
/// (`seed-notes.md`). A zero-length vector gives cos = 0.
pub fn energy_criteria<T: Real>(
    v_in: &Vec3<T>,
    v_out: &Vec3<T>,
    mass_kg: T,
    k_eta: T,
    reading: EnergyReading,
) -> [T; 3] {
    let half = lit::<T>(0.5);
    // Su, eq. 17.
    let f1 = (half * mass_kg * v_out.norm_squared() - half * k_eta * mass_kg * v_in.norm_squared())
        .exp();
    let sigma = match reading {
        EnergyReading::Mirror => -T::one(),
        EnergyReading::PaperLiteral => T::one(),
    };
    let cy = sigma * k_eta.max(T::zero()).sqrt() * v_in.y;
    // Su, eq. 18 (x–z plane of {V}).
    let f2 = (-cos2(cy, v_in.z, v_out.y, v_out.z)).exp();
    // Su, eq. 19 (x–y plane of {V}).
    let f3 = (-cos2(cy, v_in.x, v_out.y, v_out.x)).exp();
    [f1, f2, f3]
}

pub(crate) fn cos2<T: Real>(a1: T, a2: T, b1: T, b2: T) -> T {
    let na = (a1 * a1 + a2 * a2).sqrt();
    let nb = (b1 * b1 + b2 * b2).sqrt();
    let den = na * nb;
    if !den.is_finite() || den <= T::default_epsilon() {
        return T::zero();
    }
    ((a1 * b1 + a2 * b2) / den).clamp(-T::one(), T::one())
}

/// A point's standing against the optimal region.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RegionScore<T: Real> {
    /// d_1 … d_6 (Su, eq. 9) with the strategy's penalty form (fuzzy) or the default.
    pub criteria: [T; 6],
    /// Distance of the position from the region's box, m.
    pub position_distance_m: T,
    /// Distance of the incoming velocity from the velocity box, m/s.
    pub velocity_distance_mps: T,
    /// The six components' distance in region widths ([`OptimalRegion::normalized_distance`]).
    pub normalized_distance: T,
}
