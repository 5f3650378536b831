//! The signal codec against cantools, the reference implementation of DBC packing: for every
//! vector cantools produced (tests/fixtures/can/make_codec_vectors.py), encoding the physical
//! value gives the same bytes, and decoding the bytes gives the same raw and physical value.

use harness::can::signal_codec::{ByteOrder, SignalLayout};

#[test]
fn encode_and_decode_match_cantools_bit_for_bit() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/can/codec_vectors.json");
    let text = std::fs::read_to_string(&path).expect("vectors exist");
    let doc: serde_json::Value = serde_json::from_str(&text).expect("vectors parse");
    let vectors = doc["vectors"].as_array().expect("a vector list");
    assert!(vectors.len() > 50, "enough vectors");
    for v in vectors {
        let layout = SignalLayout {
            start_bit: v["start_bit"].as_u64().unwrap() as u32,
            size: v["size"].as_u64().unwrap() as u32,
            byte_order: match v["byte_order"].as_str().unwrap() {
                "intel" => ByteOrder::Intel,
                _ => ByteOrder::Motorola,
            },
            signed: v["signed"].as_bool().unwrap(),
            factor: v["factor"].as_f64().unwrap(),
            offset: v["offset"].as_f64().unwrap(),
        };
        let hex = v["data"].as_str().unwrap();
        let expected: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        let physical = v["physical"].as_f64().unwrap();
        let raw = v["raw"].as_i64().unwrap();
        let mut data = vec![0u8; expected.len()];
        layout
            .encode(&mut data, physical)
            .unwrap_or_else(|e| panic!("{}: {e}", v["name"]));
        assert_eq!(data, expected, "{} raw {raw}: encode", v["name"]);
        assert_eq!(
            layout.decode_raw(&expected),
            raw as i128,
            "{} decode raw",
            v["name"]
        );
        let decoded = layout.decode(&expected);
        assert!(
            (decoded - physical).abs() <= 1e-9 * physical.abs().max(1.0),
            "{} decode {decoded} vs {physical}",
            v["name"]
        );
    }
}
