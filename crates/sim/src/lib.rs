//! pingpong-sim: the host side around the core: real ball-state data sets now, the
//! closed-loop rapier simulator as it lands.
//!
//! - [`states`]: loader of DeepMind's real post-hit ball states (JSON).

pub mod states;
