//! Sample messages of every kind, shared by the wire tests.
#![allow(dead_code)]

use pingpong_wire::*;

pub fn servo() -> AxisDriveSpec {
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

pub fn stepper() -> AxisDriveSpec {
    AxisDriveSpec::Stepper(StepperSpec {
        full_steps_per_rev: 1,
        microsteps: 1,
        gear_ratio: 1.0,
        units_per_rev: 2.5e-5,
        invert: true,
        tick_hz: 1_000_000,
        pulse_ticks: 2,
        min_interval_ticks: 4,
        dir_setup_ticks: 2,
        max_step_rate_hz: 200_000,
    })
}

pub fn samples() -> Vec<Message> {
    vec![
        Message::Hello(Hello {
            config_hash: 0xdead_beef,
            now_us: 1_000_000,
            strategy: StrategySpec::FixedHeight { z_m: 0.22 },
            drive: [servo(), servo(), stepper(), stepper(), stepper()],
            period_us: 1000,
        }),
        Message::Frame(Frame {
            t_us: 123_456_789,
            pos: [0.1, -1.2, 0.35],
            cov: None,
        }),
        Message::Frame(Frame {
            t_us: u64::MAX,
            pos: [0.0; 3],
            cov: Some([4e-6, 0.0, 1e-7, 4e-6, 0.0, 9e-6]),
        }),
        Message::Tick(Tick {
            now_us: 42,
            measured: [0.0, 0.3, 0.25, -0.1, 0.2],
        }),
        Message::EStop(EStop { t_us: 7 }),
        Message::Commands(Commands {
            t_us: 1_001_000,
            axes: [
                AxisCommand::Velocity(-0.5),
                AxisCommand::Velocity(1.25),
                AxisCommand::Steps(-12_000),
                AxisCommand::Steps(i64::MAX),
                AxisCommand::Steps(i64::MIN),
            ],
            phase: Phase::Approach,
            plan_id: 3,
            event: Some(ControlEvent::AbandonedBallGone),
        }),
        Message::Strike(Strike {
            t_hit_us: 1_300_000,
            pose: [0.1, 0.5, 0.25, 0.0, 0.3],
            paddle_velocity: [0.0, 2.0, 0.3],
            ball: [[0.1, 0.5, 0.25], [0.0, -4.0, 1.0], [10.0, 0.0, -3.0]],
            outgoing_velocity: [0.0, 4.5, 1.5],
            strategy: StrategySpecKind::Fuzzy,
        }),
        Message::Status(Status {
            config_hash: 1,
            session: true,
            counters: Counters {
                accepted: 10,
                bad_crc: 1,
                ..Counters::default()
            },
        }),
        Message::Event(Event {
            refused: Refusal::ConfigMismatch,
            count: 2,
        }),
    ]
}

pub fn encoded(m: &Message) -> Vec<u8> {
    let mut out = [0u8; MAX_FRAME];
    let n = encode(m, &mut out).expect("encodes");
    out[..n].to_vec()
}

/// Decodes a whole stream: the messages and the refusals, in order.
pub fn decode_all(bytes: &[u8]) -> Vec<Result<Message, WireError>> {
    let mut d = Decoder::new();
    let mut v = Vec::new();
    d.feed(bytes, &mut |r| v.push(r));
    v
}
