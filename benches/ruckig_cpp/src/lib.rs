//! Bench-only shim: C++ Ruckig with a **minimum duration** and compile-time DOFs.
//!
//! The `ruckig` crate's Rust wrapper has no `minimum_duration` setter (so it cannot state
//! "arrive at t_hit") and uses `Ruckig<0>` (dynamic DOFs: `std::vector`s copied on every
//! call). This shim calls the same C++ library (the static library the `ruckig` crate's
//! build script compiles) through `ruckig::Ruckig<5>`, the form a C++ user would write, with
//! `InputParameter::minimum_duration` available. Second-order problems only (infinite
//! jerk), which is what `benches/plan.rs` compares against.

// The C++ static library compiled by the `ruckig` crate's build script: link it.
extern crate ruckig as _;

use core::ffi::{c_int, c_void};

unsafe extern "C" {
    fn pp_ruckig_new() -> *mut c_void;
    fn pp_ruckig_free(planner: *mut c_void);
    fn pp_ruckig_set(
        planner: *mut c_void,
        cur_pos: *const f64,
        cur_vel: *const f64,
        cur_acc: *const f64,
        target_pos: *const f64,
        target_vel: *const f64,
        vel_max: *const f64,
        acc_max: *const f64,
        min_duration_s: f64,
    );
    fn pp_ruckig_calculate(planner: *mut c_void, duration_s: *mut f64) -> c_int;
    fn pp_ruckig_position_at(planner: *const c_void, t_s: f64, pos: *mut f64);
}

/// Degrees of freedom of the shim (`ruckig::Ruckig<5>`).
pub const DOFS: usize = 5;

/// One target-state problem for [`CppRuckig::set`], arrays over the 5 DOFs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Problem {
    /// Current position, velocity, acceleration.
    pub current: [[f64; DOFS]; 3],
    /// Target position and velocity (target acceleration 0).
    pub target: [[f64; DOFS]; 2],
    /// Velocity limit per DOF.
    pub vel_max: [f64; DOFS],
    /// Acceleration limit per DOF.
    pub acc_max: [f64; DOFS],
    /// Minimum duration, s; `None` = time-optimal.
    pub minimum_duration_s: Option<f64>,
}

/// An owned `ruckig::Ruckig<5>` with its input and trajectory.
pub struct CppRuckig {
    ptr: *mut c_void,
}

impl CppRuckig {
    /// Allocates the planner (once; `calculate` does not allocate).
    pub fn new() -> Self {
        // SAFETY: returns a fresh heap object owned by `Self`, freed in `Drop`.
        let ptr = unsafe { pp_ruckig_new() };
        assert!(!ptr.is_null(), "C++ Ruckig allocation failed");
        Self { ptr }
    }

    /// Copies `p` into the C++ input parameter.
    pub fn set(&mut self, p: &Problem) {
        let [pos, vel, acc] = &p.current;
        let [tp, tv] = &p.target;
        // SAFETY: `ptr` is live; every pointer is to a `[f64; 5]` the callee reads 5 of.
        unsafe {
            pp_ruckig_set(
                self.ptr,
                pos.as_ptr(),
                vel.as_ptr(),
                acc.as_ptr(),
                tp.as_ptr(),
                tv.as_ptr(),
                p.vel_max.as_ptr(),
                p.acc_max.as_ptr(),
                p.minimum_duration_s.unwrap_or(0.0),
            );
        }
    }

    /// `Ruckig::calculate(input, trajectory)` on the problem set last: the duration, s, or
    /// Ruckig's (negative) error code.
    pub fn calculate(&mut self) -> Result<f64, i32> {
        let mut duration = f64::NAN;
        // SAFETY: `ptr` is live and `duration` is a valid out-pointer.
        let code = unsafe { pp_ruckig_calculate(self.ptr, &mut duration) };
        if code >= 0 { Ok(duration) } else { Err(code) }
    }

    /// Positions of the last calculated trajectory at `t_s`.
    pub fn position_at(&self, t_s: f64) -> [f64; DOFS] {
        let mut pos = [0.0; DOFS];
        // SAFETY: `ptr` is live; `pos` has room for the 5 values written.
        unsafe { pp_ruckig_position_at(self.ptr, t_s, pos.as_mut_ptr()) };
        pos
    }
}

impl Default for CppRuckig {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for CppRuckig {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from `pp_ruckig_new` and is freed once.
        unsafe { pp_ruckig_free(self.ptr) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_duration_is_met_and_the_target_reached() {
        let mut r = CppRuckig::new();
        let mut p = Problem {
            vel_max: [3.5, 4.0, 1.0, 12.0, 12.0],
            acc_max: [20.0, 20.0, 10.0, 200.0, 200.0],
            ..Problem::default()
        };
        p.target[0] = [0.3, 0.5, 0.25, 0.1, -0.1];
        p.target[1] = [1.0, 2.0, 0.0, 0.0, 0.0];
        let fastest = r.calculate_problem(&p).expect("time-optimal");
        p.minimum_duration_s = Some(fastest + 0.2);
        let slow = r.calculate_problem(&p).expect("with a minimum duration");
        assert!((slow - fastest - 0.2).abs() < 1e-9, "{fastest} {slow}");
        let end = r.position_at(slow);
        for (e, t) in end.iter().zip(p.target[0].iter()) {
            assert!((e - t).abs() < 1e-9, "{end:?}");
        }
    }

    impl CppRuckig {
        fn calculate_problem(&mut self, p: &Problem) -> Result<f64, i32> {
            self.set(p);
            self.calculate()
        }
    }
}
