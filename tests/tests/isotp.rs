//! ISO-TP against can-isotp, an independent implementation: for every exchange it made on a
//! virtual bus (`tests/fixtures/can/make_isotp_vectors.py`: messages of 1 to 4095 bytes,
//! block sizes 0 to 8, STmin in milliseconds and microseconds, with and without padding, on
//! classic CAN and on CAN FD with TX_DL 12 and 64),
//! the bench's sender and receiver put the same frames on the bus in the same order, the
//! receiver answers can-isotp's frames with can-isotp's flow controls, and the message
//! arrives whole.

use can_protocol::isotp::{Received, ReceiverConfig, Sender, StMin, CLASSIC_DL};
use shiftbench_tests::hex_bytes as bytes;

fn exchanges() -> Vec<serde_json::Value> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/can/isotp_vectors.json");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("vectors exist"))
            .expect("vectors parse");
    doc["exchanges"]
        .as_array()
        .expect("a list of exchanges")
        .clone()
}

#[test]
fn frames_and_flow_control_match_can_isotp_both_ways() {
    let exchanges = exchanges();
    assert!(exchanges.len() >= 17);
    assert!(exchanges.iter().filter(|x| x["tx_dl"] == 64).count() >= 5);
    for (i, x) in exchanges.iter().enumerate() {
        let payload = bytes(x["payload"].as_str().unwrap());
        let padding = x["padding"].as_u64().map(|p| p as u8);
        let tx_dl = x["tx_dl"].as_u64().map_or(CLASSIC_DL, |d| d as usize);
        let config = ReceiverConfig {
            block_size: x["block_size"].as_u64().unwrap() as u8,
            st_min: StMin(x["st_min"].as_u64().unwrap() as u8),
            padding,
            tx_dl,
            ..Default::default()
        };
        // can-isotp on CAN FD sends every frame as an FD frame, the short ones too.
        for f in x["frames"].as_array().unwrap() {
            assert_eq!(f["fd"].as_bool(), Some(tx_dl > CLASSIC_DL), "exchange {i}");
        }
        let (tester, tcm) = (
            x["sender_id"].as_u64().unwrap(),
            x["receiver_id"].as_u64().unwrap(),
        );
        let expected: Vec<(u64, Vec<u8>)> = x["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["id"].as_u64().unwrap(),
                    bytes(f["data"].as_str().unwrap()),
                )
            })
            .collect();

        // The bench on both sides: the same frames in the same order.
        let mut receiver = can_protocol::isotp::Receiver::new(config);
        let (mut sender, mut step) = Sender::start_on(&payload, padding, tx_dl).unwrap();
        let mut bus: Vec<(u64, Vec<u8>)> = Vec::new();
        let mut message = None;
        while message.is_none() {
            let mut reply = None;
            for f in &step.frames {
                bus.push((tester, f.clone()));
                match receiver.frame(f).unwrap() {
                    Received::Message(m) => message = Some(m),
                    Received::FlowControl(fc) => reply = Some(fc),
                    Received::Nothing => {}
                }
            }
            if message.is_none() {
                let fc = reply.unwrap_or_else(|| panic!("exchange {i}: no flow control"));
                bus.push((tcm, fc.clone()));
                step = sender.flow_control(&fc).unwrap();
                if step.frames.len() > 1 {
                    assert_eq!(step.separation, config.st_min.duration(), "exchange {i}");
                }
            }
        }
        assert_eq!(message.as_deref(), Some(&payload[..]), "exchange {i}");
        assert_eq!(bus.len(), expected.len(), "exchange {i}: frame count");
        for (k, (got, want)) in bus.iter().zip(&expected).enumerate() {
            assert_eq!(got, want, "exchange {i}, frame {k}");
        }

        // The bench's receiver fed can-isotp's sender: can-isotp's flow controls back.
        let mut receiver = can_protocol::isotp::Receiver::new(config);
        let mut received = None;
        for (k, (id, data)) in expected.iter().enumerate() {
            if *id != tester {
                continue;
            }
            match receiver.frame(data).unwrap() {
                Received::FlowControl(fc) => {
                    assert_eq!(expected[k + 1], (tcm, fc), "exchange {i}, after frame {k}")
                }
                Received::Message(m) => received = Some(m),
                Received::Nothing => {}
            }
        }
        assert_eq!(received.as_deref(), Some(&payload[..]), "exchange {i}");
    }
}

#[test]
fn mutated_frame_sequences_are_answered_never_panicked_on() {
    // Each input is a bus's worth of frames, 8 bytes at a time (the last one shorter): fed
    // to a receiver, and to a sender of a long message as its flow controls.
    let corpus: Vec<Vec<u8>> = exchanges()
        .iter()
        .take(8)
        .map(|x| {
            x["frames"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|f| {
                    let mut b = bytes(f["data"].as_str().unwrap());
                    b.resize(8, 0);
                    b
                })
                .collect()
        })
        .collect();
    shiftbench_tests::fuzz::fuzz("isotp", &corpus, |input| {
        let mut receiver = can_protocol::isotp::Receiver::new(ReceiverConfig {
            block_size: 3,
            ..Default::default()
        });
        let (mut sender, _) = Sender::start(&[7; 300], Some(0xCC)).unwrap();
        for frame in input.chunks(8) {
            let _ = receiver.frame(frame);
            let _ = sender.flow_control(frame);
        }
        // The same bytes as CAN FD frames of 64 and of 12 bytes.
        let mut fd = can_protocol::isotp::Receiver::new(ReceiverConfig {
            tx_dl: 64,
            ..Default::default()
        });
        let (mut fd_sender, _) = Sender::start_on(&[7; 300], None, 64).unwrap();
        for frame in input.chunks(64).chain(input.chunks(12)) {
            let _ = fd.frame(frame);
            let _ = fd_sender.flow_control(frame);
        }
    });
}
