//! The streaming decoder on any bytes: no panic, no hang, bounded memory, every accepted
//! message valid and re-encoded to itself, every refusal counted. (`device` adds the
//! device's message loop; it runs the controller, about 1,000 times slower.)
#![no_main]

use libfuzzer_sys::fuzz_target;
use pingpong_wire::{Decoder, MAX_FRAME, decode_frame, encode};

fuzz_target!(|data: &[u8]| {
    let mut dec = Decoder::new();
    let mut results = 0u32;
    for b in data {
        if let Some(r) = dec.push(*b) {
            results += 1;
            if let Ok(m) = &r {
                assert!(m.validate().is_ok());
                let mut out = [0u8; MAX_FRAME];
                let n = encode(m, &mut out).expect("a decoded message re-encodes");
                let frame = &mut out[..n - 1];
                assert_eq!(decode_frame(frame).as_ref(), Ok(m));
            }
        }
        assert!(dec.pending() < MAX_FRAME);
    }
    let c = dec.counters();
    assert_eq!(c.accepted + c.refused(), results);
});
