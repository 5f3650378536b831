//! The reference TCM's cyclic identity message, when the map's DBC has one named
//! `TCM_Identity` (the bench's does: multiplexed, every 1000 ms): page 0 the software version
//! (major, minor, patch), page 1 a calibration identifier (FNV-1a of the calibration the TCM
//! runs), page 2 the latched DTC count and the first one's three-byte number. One page per
//! cycle, in turn, so a listener has all three every three seconds. A tester reads the same
//! identity over UDS; this is what a bus logger sees without asking.

use can_protocol::database::MessageDef;
use can_protocol::frame::CanFrame;
use tcm::Tcm;

use super::frames::{due_at_task, FrameError};
use super::signal_map::SignalMap;

/// The DBC message's name.
pub const IDENTITY_MESSAGE: &str = "TCM_Identity";

/// The identity message of `map`, if its DBC has one with the bench's signals.
pub fn identity_message(map: &SignalMap) -> Option<&MessageDef> {
    let m = map.db.message(IDENTITY_MESSAGE)?;
    let has = |n: &str| m.signals.iter().any(|s| s.name == n);
    let all = [
        "IdentityPage",
        "SoftwareMajor",
        "SoftwareMinor",
        "SoftwarePatch",
        "CalibrationId",
        "DtcCount",
        "DtcFirst",
    ];
    all.iter().all(|n| has(n)).then_some(m)
}

/// FNV-1a (32 bits) of `bytes`.
fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811C_9DC5u32, |h, b| {
        (h ^ u32::from(*b)).wrapping_mul(0x0100_0193)
    })
}

/// The frame to send after task `task` (0 the first), if the message is due then.
pub fn identity_frame(
    msg: &MessageDef,
    tcm: &Tcm,
    task: u64,
) -> Option<Result<CanFrame, FrameError>> {
    let period_s = tcm.calibration().period_s;
    if !due_at_task(msg, task, period_s) {
        return None;
    }
    let every = msg.cycle_ms.filter(|ms| *ms > 0).map_or(1, |ms| {
        ((ms as f64 / 1000.0 / period_s).round() as u64).max(1)
    });
    let page = (task / every) % 3;
    let version: Vec<f64> = env!("CARGO_PKG_VERSION")
        .split('.')
        .map(|p| p.parse::<f64>().unwrap_or(0.0).min(255.0))
        .chain(std::iter::repeat(0.0))
        .take(3)
        .collect();
    let bits = tcm.outputs_now().dtc_bits;
    let codes = contract::dtc::codes(bits);
    let first = codes
        .first()
        .and_then(|c| can_protocol::uds::dtc_number(c).ok())
        .unwrap_or(0);
    let values: Vec<(&str, f64)> = match page {
        0 => vec![
            ("IdentityPage", 0.0),
            ("SoftwareMajor", version[0]),
            ("SoftwareMinor", version[1]),
            ("SoftwarePatch", version[2]),
        ],
        1 => vec![
            ("IdentityPage", 1.0),
            (
                "CalibrationId",
                f64::from(fnv1a(format!("{:?}", tcm.calibration()).as_bytes())),
            ),
        ],
        _ => vec![
            ("IdentityPage", 2.0),
            ("DtcCount", codes.len().min(255) as f64),
            ("DtcFirst", f64::from(first)),
        ],
    };
    let data = match msg.encode(&values) {
        Ok(d) => d,
        Err(e) => return Some(Err(e.into())),
    };
    Some(
        CanFrame::for_message(msg.id, msg.extended, &data)
            .ok_or_else(|| FrameError::OutOfRange(msg.name.clone())),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pages_take_turns_once_a_cycle() {
        let map = super::super::defaults::signal_map();
        let msg = identity_message(&map).expect("the bench's DBC has it");
        let tcm = Tcm::new(
            tcm::Calibration::default(),
            tcm::Variant::Reference,
            contract::io::Lever::Park,
            0,
        );
        let pages: Vec<u8> = (0..400)
            .filter_map(|k| identity_frame(msg, &tcm, k))
            .map(|f| f.unwrap().data()[0])
            .collect();
        assert_eq!(pages, [0, 1, 2, 0], "every 1000 ms at 10 ms tasks");
        let decoded = msg
            .decode(identity_frame(msg, &tcm, 0).unwrap().unwrap().data())
            .unwrap();
        let major = decoded
            .iter()
            .find(|(n, _)| n == "SoftwareMinor")
            .unwrap()
            .1;
        assert_eq!(
            major.to_string(),
            env!("CARGO_PKG_VERSION").split('.').nth(1).unwrap()
        );
    }
}
