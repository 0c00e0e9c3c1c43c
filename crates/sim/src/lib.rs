//! pingpong-sim: host-side tools around the core (placeholder for the rapier simulator).
