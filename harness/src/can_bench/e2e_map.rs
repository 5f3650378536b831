//! The `[e2e]` table of a signal map: each message's end-to-end protection profile, where
//! the bench's naming convention (`<message>_Counter` and `<message>_CRC`, CRC-8 SAE J1850
//! over the identifier's low byte) is not what the TCM does.
//!
//! ```toml
//! [e2e]
//! HIL_Cabin = { profile = "crc8", data_id = 0x31 }      # counter and CRC by the convention's names
//! TCU_Gear = { profile = "crc8", counter = "Alive", crc = "Chk", data_id = 0x20 }
//! TCU_Valves = { profile = "autosar_p2", data_ids = [0x11, 0x22, ...] }   # 16 of them
//! HIL_Engine = { profile = "autosar_p5", data_id = 0x1234 }
//! HIL_Cabin2 = { profile = "counter", counter = "Alive" }
//! TCU_Other = { profile = "none" }
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;

use can_protocol::database::Database;
use can_protocol::e2e::{Profile, Protection};

use crate::case::suggest::did_you_mean;
use crate::toml_source::{Located, SourceText};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawE2e {
    profile: String,
    #[serde(default)]
    data_id: Option<u16>,
    #[serde(default)]
    data_ids: Option<Vec<u8>>,
    #[serde(default)]
    counter: Option<String>,
    #[serde(default)]
    crc: Option<String>,
}

const PROFILES: [&str; 5] = ["none", "counter", "crc8", "autosar_p2", "autosar_p5"];

/// Every message's profile: the table's where it names one, the convention elsewhere.
pub(super) fn profiles(
    raw: Option<&BTreeMap<String, RawE2e>>,
    db: &Database,
    src: &SourceText,
    errors: &mut Vec<Located>,
) -> BTreeMap<String, Profile> {
    let mut out: BTreeMap<String, Profile> = db
        .messages
        .iter()
        .map(|m| (m.name.clone(), Profile::convention(m)))
        .collect();
    for (name, r) in raw.into_iter().flatten() {
        let at = src.key_path_offset(&["e2e", name]).unwrap_or(0);
        let mut err = |message: String| errors.push(src.at(at, format!("e2e.{name}: {message}")));
        let Some(msg) = db.message(name) else {
            let names = db.messages.iter().map(|m| m.name.as_str());
            err(format!(
                "no message `{name}` in the DBC{}",
                did_you_mean(name, names)
            ));
            continue;
        };
        let named = |which: &Option<String>, suffix: &str| {
            which.clone().unwrap_or_else(|| format!("{name}_{suffix}"))
        };
        let profile = match r.profile.as_str() {
            "none" => Profile::None,
            "counter" => Profile::Counter {
                counter: named(&r.counter, "Counter"),
            },
            "crc8" => match r.data_id.map(u8::try_from) {
                Some(Ok(data_id)) => Profile::Crc8 {
                    counter: named(&r.counter, "Counter"),
                    crc: named(&r.crc, "CRC"),
                    data_id,
                },
                Some(Err(_)) => {
                    err("crc8 takes a one-byte `data_id` (0..=255)".into());
                    continue;
                }
                None => Profile::Crc8 {
                    counter: named(&r.counter, "Counter"),
                    crc: named(&r.crc, "CRC"),
                    data_id: (msg.id & 0xFF) as u8,
                },
            },
            "autosar_p2" => {
                match r.data_ids.as_deref().map(<[u8; 16]>::try_from) {
                    Some(Ok(data_ids)) => Profile::AutosarP2 { data_ids },
                    _ => {
                        err("autosar_p2 needs `data_ids`, a list of 16 bytes (one per counter value)".into());
                        continue;
                    }
                }
            }
            "autosar_p5" => match r.data_id {
                Some(data_id) => Profile::AutosarP5 { data_id },
                None => {
                    err("autosar_p5 needs a 16-bit `data_id`".into());
                    continue;
                }
            },
            other => {
                err(format!(
                    "unknown profile \"{other}\"; expected one of: {}{}",
                    PROFILES.join(", "),
                    did_you_mean(other, PROFILES.iter().copied())
                ));
                continue;
            }
        };
        out.insert(name.clone(), profile);
    }
    for (name, profile) in &out {
        let msg = db.message(name).expect("from the DBC");
        if let Err(e) = Protection::with(msg, profile) {
            let at = src.key_path_offset(&["e2e", name]).unwrap_or(0);
            errors.push(src.at(at, format!("e2e.{name}: {e}")));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::defaults::{BENCH_DBC, BENCH_SIGNALS};
    use super::super::signal_map::SignalMap;
    use can_protocol::database::Database;
    use can_protocol::e2e::Profile;
    use std::path::{Path, PathBuf};

    fn parse(extra: &str) -> Result<SignalMap, Vec<String>> {
        let text = format!("{BENCH_SIGNALS}\n[e2e]\n{extra}\n");
        SignalMap::parse_with(&text, Path::new("map.toml"), &|_| {
            Ok((PathBuf::from("bench.dbc"), Database::parse(BENCH_DBC)?))
        })
        .map_err(|e| e.lines())
    }

    #[test]
    fn the_table_overrides_the_convention_message_by_message() {
        let map = parse("TCM_Status = { profile = \"crc8\", data_id = 0x42 }\nECM_Engine = { profile = \"none\" }").unwrap();
        assert_eq!(
            map.e2e["TCM_Status"],
            Profile::Crc8 {
                counter: "TCM_Status_Counter".into(),
                crc: "TCM_Status_CRC".into(),
                data_id: 0x42
            }
        );
        assert_eq!(map.e2e["ECM_Engine"], Profile::None);
        let convention = map.e2e["TCM_SolenoidsA"].clone();
        assert_eq!(
            convention,
            Profile::Crc8 {
                counter: "TCM_SolenoidsA_Counter".into(),
                crc: "TCM_SolenoidsA_CRC".into(),
                data_id: 0x80
            },
            "384 = 0x180: the low byte"
        );
        assert_eq!(map.e2e["Bench_Sync"], Profile::None);
    }

    #[test]
    fn bad_entries_are_located_errors() {
        let errs = parse(
            "TCM_Statu = { profile = \"crc8\" }\nTCM_Status = { profile = \"autosar_p3\" }\n\
             TCM_Diag = { profile = \"autosar_p2\", data_ids = [1, 2] }\n\
             ECM_Engine = { profile = \"counter\", counter = \"Alive\" }",
        )
        .unwrap_err();
        let has = |s: &str| {
            errs.iter()
                .any(|e| e.contains(s) && e.starts_with("map.toml:"))
        };
        assert!(
            has("no message `TCM_Statu` in the DBC; did you mean `TCM_Status`?"),
            "{errs:?}"
        );
        assert!(has("unknown profile \"autosar_p3\""), "{errs:?}");
        assert!(has("a list of 16 bytes"), "{errs:?}");
        assert!(has("message ECM_Engine has no signal `Alive`"), "{errs:?}");
    }
}
