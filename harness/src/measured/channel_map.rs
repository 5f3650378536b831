//! A channel map: which recorder channel is which bench column, as a calibration tool names
//! them (the seed's VTINSPDF is `tiss_rpm`, VOUTSPDF `toss_rpm`, VRPM `engine_rpm`, AUTCURA..
//! the solenoid currents). TOML:
//!
//! ```toml
//! [channels]
//! tiss_rpm = "VTINSPDF"
//! toss_rpm = "VOUTSPDF"
//! engine_rpm = "VRPM"
//! ```
//!
//! Keys are the schema's column names; values the recorder's channel names. Columns not in
//! the map keep their schema name.

use std::collections::BTreeMap;
use std::path::Path;

use toml::de::DeValue;

use super::schema::{element_columns, COLUMNS};
use crate::toml_source::{LoadErrors, SourceText};

/// Bench column -> recorder channel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChannelMap {
    pub channels: BTreeMap<String, String>,
}

impl ChannelMap {
    pub fn load(path: &Path) -> Result<ChannelMap, LoadErrors> {
        let src = SourceText::read(path, "channel map")?;
        Self::parse(src.text(), &path.display().to_string())
    }

    pub fn parse(text: &str, source: &str) -> Result<ChannelMap, LoadErrors> {
        let known: Vec<String> = COLUMNS
            .iter()
            .map(|c| c.name.to_string())
            .chain(element_columns().into_iter().map(|(_, n)| n))
            .collect();
        Self::parse_for(text, source, &known)
    }

    /// A map whose keys are `known`'s names (another recording's columns: the tractor's).
    pub fn parse_for(text: &str, source: &str, known: &[String]) -> Result<ChannelMap, LoadErrors> {
        let src = SourceText::new(Path::new(source), text);
        let at = |offset: usize, message: String| src.at(offset, message);
        let doc = src.document()?;
        let mut errors = Vec::new();
        let mut map = ChannelMap::default();
        for (key, value) in doc.get_ref().iter() {
            let name = key.get_ref().as_ref();
            if name != "channels" {
                errors.push(at(
                    key.span().start,
                    format!("unknown table `{name}`; expected `[channels]`"),
                ));
                continue;
            }
            let DeValue::Table(table) = value.get_ref() else {
                errors.push(at(value.span().start, "`channels` must be a table".into()));
                continue;
            };
            for (k, v) in table.iter() {
                let column = k.get_ref().as_ref();
                if !known.iter().any(|n| n == column) {
                    errors.push(at(
                        k.span().start,
                        format!(
                            "unknown bench column `{column}`; expected one of: {}",
                            known.join(", ")
                        ),
                    ));
                    continue;
                }
                match v.get_ref() {
                    DeValue::String(s) => {
                        map.channels.insert(column.to_string(), s.to_string());
                    }
                    _ => errors.push(at(
                        v.span().start,
                        "expected the recorder's channel name as a string".into(),
                    )),
                }
            }
        }
        if errors.is_empty() {
            Ok(map)
        } else {
            Err(LoadErrors(errors))
        }
    }

    /// The bench column a recorder channel stands for (itself when unmapped).
    pub fn bench_name<'a>(&'a self, channel: &'a str) -> &'a str {
        self.channels
            .iter()
            .find(|(_, c)| c.as_str() == channel)
            .map_or(channel, |(b, _)| b.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_renames_recorder_channels() {
        let m = ChannelMap::parse(
            "[channels]\ntiss_rpm = \"VTINSPDF\"\nud_current_ma = \"AUTCURB\"\n",
            "m.toml",
        )
        .unwrap();
        assert_eq!(m.bench_name("VTINSPDF"), "tiss_rpm");
        assert_eq!(m.bench_name("AUTCURB"), "ud_current_ma");
        assert_eq!(m.bench_name("toss_rpm"), "toss_rpm");
    }

    #[test]
    fn errors_are_located() {
        let e = ChannelMap::parse("[channels]\ntiss_rad_s = \"X\"\ntoss_rpm = 3\n", "m.toml")
            .unwrap_err()
            .lines();
        assert!(
            e[0].starts_with("m.toml:2:1: unknown bench column `tiss_rad_s`"),
            "{e:?}"
        );
        assert!(
            e[1].starts_with("m.toml:3:12: expected the recorder's channel name"),
            "{e:?}"
        );
        let e = ChannelMap::parse("[chanels]\n", "m.toml")
            .unwrap_err()
            .lines();
        assert!(
            e[0].starts_with("m.toml:1:2: unknown table `chanels`"),
            "{e:?}"
        );
    }
}
