//! The device's message loop on any bytes (through the decoder): no panic, no hang, every
//! message it sends valid, at most a strike, a refusal and commands per message.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pingpong_core::control::ControllerConfig;
use pingpong_wire::{Decoder, Device, Message};

fuzz_target!(|data: &[u8]| {
    let mut dec = Decoder::new();
    let mut dev = Device::new(ControllerConfig::<f32>::default()).expect("the default hashes");
    for b in data {
        if let Some(r) = dec.push(*b) {
            let mut sent: u32 = 0;
            dev.handle(r, &mut |m: &Message| {
                assert!(m.validate().is_ok());
                sent += 1;
            });
            assert!(sent <= 3);
        }
    }
});
