//! Sim speed: µs per world step (1 ms) with the gantry moving and a ball in play.
//!
//! `cargo run --release -p pingpong-sim --example speed [trials]` (default 200 worlds of
//! 1.5 s, after 200 000 steps of the gantry alone).

use std::time::Instant;

use pingpong_core::robot::Axis;
use pingpong_sim::config::SimConfig;
use pingpong_sim::gantry::{AxisCommand, AxisCommands};
use pingpong_sim::world::World;

fn commands(w: &World, k: u64) -> AxisCommands {
    let t = k as f64 * 1e-3;
    let s = |a: Axis, x: f64| AxisCommand::StepperSteps(w.gantry().steps_for(a, x).unwrap_or(0));
    let wave = (core::f64::consts::TAU * t).sin();
    AxisCommands::hold()
        .with(Axis::X, AxisCommand::ServoVelocity(0.5 * wave))
        .with(Axis::Y, AxisCommand::ServoVelocity(0.3 * wave))
        .with(Axis::Z, s(Axis::Z, 0.3 + 0.05 * wave))
        .with(Axis::S, s(Axis::S, 0.4 * wave))
        .with(Axis::P, s(Axis::P, 0.2 * wave))
}

fn main() {
    // The gantry alone (no ball in play).
    let trials: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let mut w = World::new(SimConfig::default(), 0).expect("valid config");
    let n = 1000 * trials;
    let t0 = Instant::now();
    for k in 0..n {
        let c = commands(&w, k % 1500);
        w.step(&c);
    }
    let gantry_us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
    println!("gantry only: {gantry_us:.2} µs per 1 ms step");

    let steps_per_trial = 1500u64;
    let mut total_steps = 0u64;
    let mut frames = 0usize;
    let mut build = 0.0f64;
    let t_all = Instant::now();
    for seed in 0..trials {
        let t_build = Instant::now();
        let mut w = World::new(SimConfig::default(), seed).expect("valid config");
        w.launch_drawn().expect("a launch");
        build += t_build.elapsed().as_secs_f64();
        for k in 0..steps_per_trial {
            let c = commands(&w, k);
            frames += w.step(&c).frames.len();
            if w.ball().is_none() {
                w.launch_drawn().expect("a launch");
            }
        }
        total_steps += steps_per_trial;
    }
    let secs = t_all.elapsed().as_secs_f64();
    let us_per_step = (secs - build) / total_steps as f64 * 1e6;
    println!(
        "{trials} worlds × {steps_per_trial} steps ({frames} frames): {us_per_step:.2} µs per 1 ms step \
         (gantry + ball + camera + referee), {:.0}× real time; World::new {:.2} ms",
        1e3 / us_per_step,
        build / trials as f64 * 1e3
    );
}
