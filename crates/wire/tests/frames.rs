//! Encode/decode round trips, the typed refusals, and the decoder's resynchronisation.

mod common;

use common::{decode_all, encoded, samples};
use pingpong_wire::*;

#[test]
fn every_message_round_trips_and_ends_with_its_only_delimiter() {
    for m in samples() {
        let b = encoded(&m);
        assert!(b.len() <= MAX_FRAME, "{m:?}: {} bytes", b.len());
        assert_eq!(b.iter().filter(|x| **x == 0).count(), 1, "{m:?}");
        assert_eq!(b.last(), Some(&0));
        assert_eq!(decode_all(&b), vec![Ok(m)]);
    }
}

#[test]
fn a_stream_of_messages_decodes_in_order() {
    let ms = samples();
    let stream: Vec<u8> = ms.iter().flat_map(encoded).collect();
    let got: Vec<_> = decode_all(&stream)
        .into_iter()
        .map(|r| r.expect("ok"))
        .collect();
    assert_eq!(got, ms);
}

/// Builds a frame from raw (unstuffed) bytes with a correct or given CRC.
fn frame_of(raw: &[u8], crc: Option<u32>) -> Vec<u8> {
    let c = crc.unwrap_or_else(|| crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(raw));
    let mut r = raw.to_vec();
    r.extend_from_slice(&c.to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(r.len()) + 1];
    let n = cobs::encode(&r, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

/// The raw bytes (version, kind, payload) of a frame.
fn raw_of(m: &Message) -> Vec<u8> {
    let mut b = encoded(m);
    b.pop();
    let n = cobs::decode_in_place(&mut b).expect("cobs");
    b.truncate(n - 4);
    b
}

#[test]
fn each_kind_of_bad_frame_gets_its_typed_error_and_is_counted() {
    let tick = &samples()[3];
    let raw = raw_of(tick);
    // A flipped payload bit: bad CRC.
    let mut bad = encoded(tick);
    bad[3] ^= 0x40;
    if bad[3] == 0 {
        bad[3] = 0x55;
    }
    assert_eq!(decode_all(&bad), vec![Err(WireError::BadCrc)]);
    // Another version, a correct CRC.
    let mut v2 = raw.clone();
    v2[0] = 2;
    assert_eq!(
        decode_all(&frame_of(&v2, None)),
        vec![Err(WireError::BadVersion(2))]
    );
    // An unknown kind.
    let mut k = raw.clone();
    k[1] = 0x7f;
    assert_eq!(
        decode_all(&frame_of(&k, None)),
        vec![Err(WireError::UnknownKind(0x7f))]
    );
    // A payload cut short (the CRC recomputed over what is left).
    assert_eq!(
        decode_all(&frame_of(&raw[..raw.len() - 3], None)),
        vec![Err(WireError::Truncated)]
    );
    // Shorter than a header and a CRC.
    assert_eq!(
        decode_all(&[0x03, 0x01, 0x01, 0x00]),
        vec![Err(WireError::Truncated)]
    );
    // Trailing bytes after the payload.
    let mut t = raw.clone();
    t.push(9);
    assert_eq!(
        decode_all(&frame_of(&t, None)),
        vec![Err(WireError::Malformed)]
    );
    // A non-finite number.
    let nan = Message::Tick(Tick {
        now_us: 1,
        measured: [f32::NAN, 0.0, 0.0, 0.0, 0.0],
    });
    assert!(matches!(
        encode(&nan, &mut [0u8; MAX_FRAME]),
        Err(WireError::OutOfRange(_))
    ));
    let mut r = raw.clone();
    let at = r.len() - 4;
    r[at..].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert!(matches!(
        decode_all(&frame_of(&r, None))[..],
        [Err(WireError::OutOfRange(_))]
    ));
    // Too long: more than MAX_FRAME bytes without a delimiter, refused once.
    let mut long = vec![0x11u8; 3 * MAX_FRAME];
    long.push(0);
    assert_eq!(decode_all(&long), vec![Err(WireError::TooLong)]);
    // An output buffer too small.
    assert_eq!(encode(tick, &mut [0u8; 8]), Err(WireError::TooLong));
    // Counted.
    let mut d = Decoder::new();
    let mut stream = bad.clone();
    stream.extend(frame_of(&v2, None));
    stream.extend(&long);
    stream.extend(encoded(tick));
    d.feed(&stream, &mut |_| {});
    let c = d.counters();
    assert_eq!(
        (
            c.bad_crc,
            c.bad_version,
            c.too_long,
            c.accepted,
            c.refused()
        ),
        (1, 1, 1, 1, 3)
    );
}

#[test]
fn the_decoder_recovers_at_the_first_frame_after_garbage() {
    let ms = samples();
    for garbage in [
        vec![0xffu8; 5],
        vec![1, 2, 3, 0, 4, 5, 0, 0],
        vec![0x42; MAX_FRAME + 7],
        encoded(&ms[1])[..9].to_vec(),
    ] {
        let mut stream = garbage.clone();
        stream.push(0);
        for m in &ms {
            stream.extend(encoded(m));
        }
        let got = decode_all(&stream);
        let oks: Vec<_> = got
            .iter()
            .filter_map(|r| r.as_ref().ok())
            .copied()
            .collect();
        assert_eq!(oks, ms, "garbage {garbage:?}");
    }
}

#[test]
fn the_config_hash_depends_on_the_configuration() {
    use pingpong_core::control::ControllerConfig;
    let a = config_hash(&ControllerConfig::<f32>::default()).expect("hash");
    assert_eq!(
        a,
        config_hash(&ControllerConfig::<f32>::default()).expect("hash")
    );
    let mut c = ControllerConfig::<f32>::default();
    c.commit_s += 1e-3;
    assert_ne!(a, config_hash(&c).expect("hash"));
    // A field deep inside (the estimator's parameters) changes it too.
    let mut c = ControllerConfig::<f32>::default();
    c.estimator.meas_sigma_m *= 2.0;
    assert_ne!(a, config_hash(&c).expect("hash"));
}
