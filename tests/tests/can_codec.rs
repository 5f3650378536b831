//! The signal codec against cantools, the reference implementation of DBC packing: for every
//! vector cantools produced (tests/fixtures/can/make_codec_vectors.py), encoding the physical
//! value gives the same bytes, and decoding the bytes gives the same raw and physical value.

use can_protocol::signal_codec::{ByteOrder, SignalLayout};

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
            value: can_protocol::signal_codec::ValueKind::Integer,
        };
        let expected = shiftbench_tests::hex_bytes(v["data"].as_str().unwrap());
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

#[test]
fn every_bench_dbc_message_matches_cantools_both_ways() {
    matches_cantools("harness/data/can/bench.dbc", "message_vectors.json");
}

#[test]
fn every_message_of_the_other_tcms_dbc_with_its_floats_matches_cantools_both_ways() {
    let db = matches_cantools("cases/can/other-tcm.dbc", "other_tcm_message_vectors.json");
    let floats = db
        .messages
        .iter()
        .flat_map(|m| &m.signals)
        .filter(|s| s.layout.value == can_protocol::signal_codec::ValueKind::Float32)
        .count();
    assert_eq!(floats, 5, "SIG_VALTYPE_ makes five signals IEEE floats");
}

/// Every message of the DBC at `dbc` (from the repository root) encodes to the bytes cantools
/// made for it (`tests/fixtures/can/VECTORS`) and decodes back to the values; returns the
/// database.
fn matches_cantools(dbc: &str, vectors: &str) -> can_protocol::database::Database {
    use can_protocol::database::Database;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let db = Database::load(&root.join(dbc)).expect("the DBC loads");
    let path = root.join("tests/fixtures/can").join(vectors);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let vectors = doc["vectors"].as_array().unwrap();
    let mut messages_seen = std::collections::BTreeSet::new();
    for v in vectors {
        let name = v["message"].as_str().unwrap();
        let msg = db
            .message(name)
            .unwrap_or_else(|| panic!("{name} in {dbc}"));
        messages_seen.insert(name.to_string());
        let values: Vec<(String, f64)> = v["values"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, x)| (k.clone(), x.as_f64().unwrap()))
            .collect();
        let refs: Vec<(&str, f64)> = values.iter().map(|(k, x)| (k.as_str(), *x)).collect();
        let expected = shiftbench_tests::hex_bytes(v["data"].as_str().unwrap());
        let data = msg.encode(&refs).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(data, expected, "{name} {values:?}");
        let mut decoded = msg.decode(&expected).unwrap();
        decoded.sort_by(|a, b| a.0.cmp(&b.0));
        let mut want = values.clone();
        want.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(decoded.len(), want.len(), "{name}");
        for ((dn, dv), (wn, wv)) in decoded.iter().zip(&want) {
            assert_eq!(dn, wn);
            assert!(
                (dv - wv).abs() <= 1e-9 * wv.abs().max(1.0),
                "{name}.{dn}: {dv} vs {wv}"
            );
        }
    }
    assert_eq!(
        messages_seen.len(),
        db.messages.len(),
        "every message has vectors"
    );
    db
}

#[test]
fn e2e_profiles_match_cantools_and_crccheck_byte_for_byte() {
    use can_protocol::database::Database;
    use can_protocol::e2e::{Profile, Protection};
    let db = Database::parse(
        "VERSION \"\"\n\nNS_ :\n\nBS_:\n\nBU_: A\n\nBO_ 256 M: 8 A\n \
         SG_ M_Counter : 48|4@1+ (1,0) [0|15] \"\" A\n SG_ M_CRC : 56|8@1+ (1,0) [0|255] \"\" A\n",
    )
    .expect("a one-message DBC");
    let msg = db.message("M").unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("fixtures/can/e2e_vectors.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for v in doc["vectors"].as_array().unwrap() {
        let kind = v["profile"].as_str().unwrap();
        seen.insert(kind.to_string());
        let profile = match kind {
            "autosar_p2" => {
                let ids: Vec<u8> = v["data_ids"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_u64().unwrap() as u8)
                    .collect();
                Profile::AutosarP2 {
                    data_ids: ids.try_into().unwrap(),
                }
            }
            "autosar_p5" => Profile::AutosarP5 {
                data_id: v["data_id"].as_u64().unwrap() as u16,
            },
            _ => Profile::Crc8 {
                counter: "M_Counter".into(),
                crc: "M_CRC".into(),
                data_id: v["data_id"].as_u64().unwrap() as u8,
            },
        };
        let p = Protection::with(msg, &profile).unwrap().unwrap();
        let counter = v["counter"].as_u64().unwrap() as u8;
        let mut data = shiftbench_tests::hex_bytes(v["payload"].as_str().unwrap());
        let expected = shiftbench_tests::hex_bytes(v["protected"].as_str().unwrap());
        p.protect(&mut data, counter);
        assert_eq!(data, expected, "{kind} counter {counter}");
        let modulus = p.counter_modulus();
        let previous = ((u16::from(counter) + modulus - 1) % modulus) as u8;
        assert_eq!(p.check(&expected, Some(previous)), Ok(counter), "{kind}");
        let mut flipped = expected.clone();
        flipped[5] ^= 0x04;
        assert!(
            p.check(&flipped, None).is_err(),
            "{kind}: a flipped bit is caught"
        );
    }
    assert_eq!(seen.len(), 3, "every profile has vectors");
}
