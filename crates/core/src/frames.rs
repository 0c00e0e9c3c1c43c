//! The two frames of the core, their constants and the transforms between them.
//!
//! - Table frame T: origin at the centre of the table top, x across the table, y along its
//!   length toward the opponent's half, z up.
//! - Robot frame M: origin at the centre of the robot's end line, on the table top; the same
//!   axes as T (X_M = x_T, Y_M toward the opponent, Z_M up), so M = T shifted by
//!   (0, −[`TABLE_HALF_LENGTH_M`], 0) and velocities (and any direction) are equal in both.
//!
//! Positions change frame only through [`table_to_robot`] / [`robot_to_table`] (or their
//! scalar forms for the y coordinate); nothing else types the offset.

use crate::math::{Real, Vec3, lit};

/// Half of the table's length (ITTF: 2.74 m), m: the distance from the net to each end line.
pub const TABLE_HALF_LENGTH_M: f64 = 1.37;

/// y of the robot frame's origin in frame T, m: `p_M = p_T − (0, ROBOT_ORIGIN_Y_T_M, 0)`.
pub const ROBOT_ORIGIN_Y_T_M: f64 = -TABLE_HALF_LENGTH_M;

/// A y coordinate of frame T in frame M (`Y_M = y_T + 1.37`).
#[inline]
pub fn table_y_to_robot<T: Real>(y_t: T) -> T {
    y_t - lit::<T>(ROBOT_ORIGIN_Y_T_M)
}

/// A y coordinate of frame M in frame T (`y_T = Y_M − 1.37`).
#[inline]
pub fn robot_y_to_table<T: Real>(y_m: T) -> T {
    y_m + lit::<T>(ROBOT_ORIGIN_Y_T_M)
}

/// A position in frame T expressed in frame M.
#[inline]
pub fn table_to_robot<T: Real>(p_t: &Vec3<T>) -> Vec3<T> {
    Vec3::new(p_t.x, table_y_to_robot(p_t.y), p_t.z)
}

/// A position in frame M expressed in frame T.
#[inline]
pub fn robot_to_table<T: Real>(p_m: &Vec3<T>) -> Vec3<T> {
    Vec3::new(p_m.x, robot_y_to_table(p_m.y), p_m.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_the_net_in_m() {
        let p = Vec3::new(0.3_f64, -0.9, 0.25);
        let m = table_to_robot(&p);
        assert!((m.y - p.y - 1.37).abs() < 1e-15);
        assert_eq!((m.x, m.z), (p.x, p.z));
        assert_eq!(robot_to_table(&m), p);
        // The net (y_T = 0) is at Y_M = 1.37, the robot's end line (y_T = −1.37) at Y_M = 0.
        assert_eq!(table_y_to_robot(0.0_f64), 1.37);
        assert_eq!(table_y_to_robot(-1.37_f64), 0.0);
        assert_eq!(robot_y_to_table(0.0_f32), -1.37_f32);
    }
}
