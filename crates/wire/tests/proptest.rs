//! Property tests of the decoder (issue 17: 10⁵ cases each): no panic and only typed errors
//! on any bytes, bounded memory, resynchronisation within one frame after garbage, and
//! round trips of arbitrary messages.

mod common;

use common::{decode_all, encoded, samples};
use pingpong_wire::*;
use proptest::prelude::*;

const CASES: u32 = 100_000;

fn finite() -> impl Strategy<Value = f32> {
    prop::num::f32::NORMAL | prop::num::f32::ZERO | prop::num::f32::SUBNORMAL
}

fn message() -> impl Strategy<Value = Message> {
    let axis = prop_oneof![
        any::<i64>().prop_map(AxisCommand::Steps),
        finite().prop_map(AxisCommand::Velocity),
    ];
    prop_oneof![
        (
            any::<u64>(),
            prop::array::uniform3(finite()),
            prop::option::of(prop::array::uniform6(finite()))
        )
            .prop_map(|(t_us, pos, cov)| Message::Frame(Frame { t_us, pos, cov })),
        (any::<u64>(), prop::array::uniform5(finite()))
            .prop_map(|(now_us, measured)| Message::Tick(Tick { now_us, measured })),
        (
            any::<u64>(),
            prop::array::uniform5(axis),
            any::<u32>(),
            0usize..6
        )
            .prop_map(|(t_us, axes, plan_id, k)| Message::Commands(Commands {
                t_us,
                axes,
                phase: [
                    Phase::Waiting,
                    Phase::Tracking,
                    Phase::Approach,
                    Phase::FollowThrough,
                    Phase::Return,
                    Phase::EStop
                ][k],
                plan_id,
                event: (k > 2).then_some(ControlEvent::Hit),
            })),
        any::<u64>().prop_map(|t_us| Message::EStop(EStop { t_us })),
        (0usize..9).prop_map(|i| samples()[i]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, ..ProptestConfig::default() })]

    /// Any bytes: no panic, typed errors only, never more than MAX_FRAME held, and every
    /// message returned is valid (finite numbers) and re-encodes to a frame that decodes
    /// to it.
    #[test]
    fn any_bytes_are_refused_or_decoded_never_a_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let mut d = Decoder::new();
        let mut n = 0u32;
        for b in &bytes {
            if let Some(r) = d.push(*b) {
                n += 1;
                if let Ok(m) = r {
                    prop_assert!(m.validate().is_ok());
                    prop_assert_eq!(decode_all(&encoded(&m)), vec![Ok(m)]);
                }
            }
            prop_assert!(d.pending() < MAX_FRAME);
        }
        prop_assert_eq!(d.counters().accepted + d.counters().refused(), n);
    }

    /// Garbage before a stream of frames costs at most the first frame (the garbage and the
    /// first frame read as one), and nothing after a delimiter.
    #[test]
    fn garbage_costs_at_most_one_frame(
        garbage in prop::collection::vec(any::<u8>(), 0..400),
        ms in prop::collection::vec(message(), 1..5),
        delimited in any::<bool>(),
    ) {
        let mut stream = garbage.clone();
        if delimited {
            stream.push(0);
        }
        for m in &ms {
            stream.extend(encoded(m));
        }
        let oks: Vec<Message> = decode_all(&stream).into_iter().filter_map(Result::ok).collect();
        let need = if delimited { &ms[..] } else { &ms[1..] };
        prop_assert!(oks.ends_with(need), "{:?} vs {:?}", oks, ms);
    }

    /// Arbitrary messages round-trip, alone and in a stream.
    #[test]
    fn messages_round_trip(ms in prop::collection::vec(message(), 1..4)) {
        let stream: Vec<u8> = ms.iter().flat_map(encoded).collect();
        let got: Vec<Result<Message, WireError>> = decode_all(&stream);
        prop_assert_eq!(got, ms.into_iter().map(Ok).collect::<Vec<_>>());
    }
}
