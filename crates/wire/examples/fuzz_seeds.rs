//! Writes the fuzz target's seed corpus (valid streams) into the directory given:
//! `cargo run -p pingpong-wire --example fuzz_seeds -- crates/wire/fuzz/seeds`.

use std::path::PathBuf;

use pingpong_core::control::ControllerConfig;
use pingpong_wire::convert::session_config;
use pingpong_wire::*;

fn servo() -> AxisDriveSpec {
    AxisDriveSpec::Servo(ServoSpec {
        rate_hz: 1000,
        kp: 50.0,
        max_correction: 0.5,
        max_velocity: 3.0,
        max_accel: 60.0,
        full_steps_per_rev: 1,
        microsteps: 1,
        gear_ratio: 1.0,
        units_per_rev: 1e-6,
        invert: false,
        delay_s: 0.001,
        time_constant_s: 0.003,
    })
}

fn stepper() -> AxisDriveSpec {
    AxisDriveSpec::Stepper(StepperSpec {
        full_steps_per_rev: 1,
        microsteps: 1,
        gear_ratio: 1.0,
        units_per_rev: 2.5e-5,
        invert: false,
        tick_hz: 1_000_000,
        pulse_ticks: 2,
        min_interval_ticks: 4,
        dir_setup_ticks: 2,
        max_step_rate_hz: 200_000,
    })
}

fn frame(m: &Message) -> Vec<u8> {
    let mut out = [0u8; MAX_FRAME];
    match encode(m, &mut out) {
        Ok(n) => out[..n].to_vec(),
        Err(e) => panic!("{m:?}: {e}"),
    }
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "seeds".into()));
    std::fs::create_dir_all(&dir).expect("seed directory");
    let strategy = StrategySpec::Fuzzy;
    let hash = config_hash(&session_config(
        &ControllerConfig::<f32>::default(),
        strategy,
    ))
    .expect("the default configuration hashes");
    let hello = Message::Hello(Hello {
        config_hash: hash,
        now_us: 0,
        strategy,
        drive: [servo(), servo(), stepper(), stepper(), stepper()],
        period_us: 1000,
    });
    let tick = |k: u64| {
        Message::Tick(Tick {
            now_us: 1000 * k,
            measured: [0.0, 0.3, 0.25, 0.0, 0.0],
        })
    };
    let ball = |k: u64| {
        Message::Frame(Frame {
            t_us: 1000 * k,
            pos: [0.0, 1.2 - 0.004 * k as f32, 0.3],
            cov: k
                .is_multiple_of(2)
                .then_some([4e-6, 0.0, 0.0, 4e-6, 0.0, 4e-6]),
        })
    };
    let mut session = frame(&hello);
    for k in 1..20 {
        session.extend(frame(&ball(k)));
        session.extend(frame(&tick(k)));
    }
    session.extend(frame(&Message::EStop(EStop { t_us: 20_000 })));
    session.extend(frame(&tick(21)));
    let mut garbage = vec![0x5a, 0x00, 0xff, 0x01];
    garbage.extend(frame(&tick(1)));
    garbage.extend(&session[..40]);
    let seeds: [(&str, Vec<u8>); 3] = [
        ("session", session),
        ("hello", frame(&hello)),
        ("garbage", garbage),
    ];
    for (name, bytes) in seeds {
        std::fs::write(dir.join(name), bytes).expect("write a seed");
    }
}
