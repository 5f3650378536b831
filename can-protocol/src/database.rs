//! A CAN database loaded from a DBC file: messages with their identifiers, lengths, cycle
//! times and signals (layout, multiplexing, unit, range). Parsing is can-dbc's; packing is
//! [`crate::signal_codec`]. Encoding and decoding are driven by the file at run time.

use std::path::Path;

use can_dbc::{ByteOrder as DbcOrder, Dbc, MessageId, MultiplexIndicator, ValueType};

use crate::signal_codec::{ByteOrder, CodecError, SignalLayout, ValueKind};

/// How a signal takes part in multiplexing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mux {
    /// Always present.
    Plain,
    /// The multiplexor: its value selects which multiplexed signals are present.
    Selector,
    /// Present when the selector has this value.
    When(u64),
}

/// One signal of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalDef {
    pub name: String,
    pub layout: SignalLayout,
    pub mux: Mux,
    pub unit: String,
    pub min: f64,
    pub max: f64,
    /// The DBC's value table for the signal (`VAL_`): raw value and its name.
    pub values: Vec<(i64, String)>,
}

/// One message.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageDef {
    pub id: u32,
    pub extended: bool,
    pub name: String,
    pub len: usize,
    /// `GenMsgCycleTime`, when the file gives one.
    pub cycle_ms: Option<u64>,
    pub signals: Vec<SignalDef>,
}

/// What is wrong with a DBC file, or with values for one of its messages.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DbcError {
    #[error("{path}: cannot read DBC file: {reason}")]
    Read { path: String, reason: String },
    /// A problem in the file at `path`.
    #[error("{path}: {error}")]
    InFile { path: String, error: Box<DbcError> },
    #[error("not a valid DBC file: {0}")]
    Syntax(String),
    /// A signal whose layout the bench cannot use.
    #[error("message {message} signal {signal}: {reason}")]
    Layout {
        message: String,
        signal: String,
        reason: String,
    },
    #[error("message {message}: {len} bytes is no CAN length (0-8, or CAN FD's 12, 16, 20, 24, 32, 48, 64)")]
    Length { message: String, len: usize },
    #[error("{message}: missing signal {signal}")]
    MissingSignal { message: String, signal: String },
    #[error("{message}: missing multiplexor {signal}")]
    MissingSelector { message: String, signal: String },
    /// A value that does not fit its signal.
    #[error("{message}.{signal}: {error}")]
    Value {
        message: String,
        signal: String,
        error: CodecError,
    },
    #[error("{message}: signals not in this message (or page): {names}")]
    Unknown { message: String, names: String },
    #[error("{message}: {got} bytes, the message has {len}")]
    Short {
        message: String,
        got: usize,
        len: usize,
    },
}

/// All messages of a DBC file.
#[derive(Debug, Clone, PartialEq)]
pub struct Database {
    pub messages: Vec<MessageDef>,
}

impl Database {
    /// Reads and parses a DBC file.
    pub fn load(path: &Path) -> Result<Self, DbcError> {
        let text = std::fs::read_to_string(path).map_err(|e| DbcError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::parse(&text).map_err(|e| DbcError::InFile {
            path: path.display().to_string(),
            error: Box::new(e),
        })
    }

    /// Parses DBC text; every signal's layout is checked against its message length.
    pub fn parse(text: &str) -> Result<Self, DbcError> {
        let dbc = Dbc::try_from(text).map_err(|e| DbcError::Syntax(format!("{e:?}")))?;
        let mut messages = Vec::new();
        for m in &dbc.messages {
            let (id, extended) = match m.id {
                MessageId::Standard(id) => (u32::from(id), false),
                MessageId::Extended(id) => (id, true),
            };
            let cycle_ms = match dbc.message_attribute(m.id, "GenMsgCycleTime") {
                Some(can_dbc::AttributeValue::Uint(v)) => Some(*v),
                Some(can_dbc::AttributeValue::Int(v)) if *v >= 0 => Some(*v as u64),
                Some(can_dbc::AttributeValue::Double(v)) if *v >= 0.0 => Some(*v as u64),
                _ => None,
            };
            let len = m.size as usize;
            if !crate::frame::is_fd_len(len) {
                return Err(DbcError::Length {
                    message: m.name.clone(),
                    len,
                });
            }
            let mut signals = Vec::new();
            for s in &m.signals {
                let layout = SignalLayout {
                    start_bit: s.start_bit as u32,
                    size: s.size as u32,
                    byte_order: match s.byte_order {
                        DbcOrder::LittleEndian => ByteOrder::Intel,
                        DbcOrder::BigEndian => ByteOrder::Motorola,
                    },
                    signed: s.value_type == ValueType::Signed,
                    factor: s.factor,
                    offset: s.offset,
                    value: match dbc.extended_value_type_for_signal(m.id, &s.name) {
                        Some(can_dbc::SignalExtendedValueType::IEEEfloat32Bit) => {
                            ValueKind::Float32
                        }
                        Some(can_dbc::SignalExtendedValueType::IEEEdouble64bit) => {
                            ValueKind::Float64
                        }
                        _ => ValueKind::Integer,
                    },
                };
                let layout_error = |reason: String| DbcError::Layout {
                    message: m.name.clone(),
                    signal: s.name.clone(),
                    reason,
                };
                layout.check(len).map_err(|e| layout_error(e.to_string()))?;
                let mux = match s.multiplexer_indicator {
                    MultiplexIndicator::Plain => Mux::Plain,
                    MultiplexIndicator::Multiplexor => Mux::Selector,
                    MultiplexIndicator::MultiplexedSignal(v) => Mux::When(v),
                    MultiplexIndicator::MultiplexorAndMultiplexedSignal(_) => {
                        return Err(layout_error(
                            "extended (nested) multiplexing is not supported".into(),
                        ))
                    }
                };
                signals.push(SignalDef {
                    name: s.name.clone(),
                    layout,
                    mux,
                    unit: s.unit.clone(),
                    min: numeric(&s.min),
                    max: numeric(&s.max),
                    values: dbc
                        .value_descriptions_for_signal(m.id, &s.name)
                        .unwrap_or_default()
                        .iter()
                        .map(|v| (v.id, v.description.clone()))
                        .collect(),
                });
            }
            messages.push(MessageDef {
                id,
                extended,
                name: m.name.clone(),
                len,
                cycle_ms,
                signals,
            });
        }
        Ok(Database { messages })
    }

    pub fn message(&self, name: &str) -> Option<&MessageDef> {
        self.messages.iter().find(|m| m.name == name)
    }

    pub fn message_by_id(&self, id: u32, extended: bool) -> Option<&MessageDef> {
        self.messages
            .iter()
            .find(|m| m.id == id && m.extended == extended)
    }
}

fn numeric(v: &can_dbc::NumericValue) -> f64 {
    match v {
        can_dbc::NumericValue::Uint(u) => *u as f64,
        can_dbc::NumericValue::Int(i) => *i as f64,
        can_dbc::NumericValue::Double(d) => *d,
    }
}

impl MessageDef {
    /// The multiplexor signal, if the message is multiplexed.
    pub fn selector(&self) -> Option<&SignalDef> {
        self.signals.iter().find(|s| s.mux == Mux::Selector)
    }

    /// Signals present for a selector value (all plain ones when not multiplexed).
    fn present(&self, page: Option<u64>) -> impl Iterator<Item = &SignalDef> {
        self.signals.iter().filter(move |s| match s.mux {
            Mux::Plain | Mux::Selector => true,
            Mux::When(v) => Some(v) == page,
        })
    }

    /// Encodes physical values by signal name. Every signal present on the selected page
    /// must be given (and nothing else); unused bits are zero.
    pub fn encode(&self, values: &[(&str, f64)]) -> Result<Vec<u8>, DbcError> {
        let get = |name: &str| values.iter().find(|(n, _)| *n == name).map(|(_, v)| *v);
        let value_error = |signal: &str, error: CodecError| DbcError::Value {
            message: self.name.clone(),
            signal: signal.to_string(),
            error,
        };
        let page = match self.selector() {
            Some(sel) => {
                let v = get(&sel.name).ok_or_else(|| DbcError::MissingSelector {
                    message: self.name.clone(),
                    signal: sel.name.clone(),
                })?;
                Some(
                    sel.layout
                        .raw_for(v)
                        .map_err(|e| value_error(&sel.name, e))? as u64,
                )
            }
            None => None,
        };
        let mut data = vec![0u8; self.len];
        let mut used = 0;
        for s in self.present(page) {
            let v = get(&s.name).ok_or_else(|| DbcError::MissingSignal {
                message: self.name.clone(),
                signal: s.name.clone(),
            })?;
            s.layout
                .encode(&mut data, v)
                .map_err(|e| value_error(&s.name, e))?;
            used += 1;
        }
        if used != values.len() {
            let extra: Vec<&str> = values
                .iter()
                .map(|(n, _)| *n)
                .filter(|n| !self.present(page).any(|s| s.name == *n))
                .collect();
            return Err(DbcError::Unknown {
                message: self.name.clone(),
                names: extra.join(", "),
            });
        }
        Ok(data)
    }

    /// Decodes every signal present in `data` (by its multiplexor), physical values.
    pub fn decode(&self, data: &[u8]) -> Result<Vec<(String, f64)>, DbcError> {
        if data.len() < self.len {
            return Err(DbcError::Short {
                message: self.name.clone(),
                got: data.len(),
                len: self.len,
            });
        }
        let page = self.selector().map(|s| s.layout.decode_raw(data) as u64);
        Ok(self
            .present(page)
            .map(|s| (s.name.clone(), s.layout.decode(data)))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BENCH: &str = include_str!("../../harness/data/can/bench.dbc");

    #[test]
    fn the_bench_database_loads_with_cycle_times_and_multiplexing() {
        let db = Database::parse(BENCH).unwrap();
        let engine = db.message("ECM_Engine").unwrap();
        assert_eq!((engine.id, engine.len, engine.cycle_ms), (200, 8, Some(10)));
        let id = db.message("TCM_Identity").unwrap();
        assert_eq!(id.selector().unwrap().name, "IdentityPage");
        let bytes = id
            .encode(&[("IdentityPage", 1.0), ("CalibrationId", 305419896.0)])
            .unwrap();
        let decoded = id.decode(&bytes).unwrap();
        assert_eq!(
            decoded,
            vec![
                ("IdentityPage".to_string(), 1.0),
                ("CalibrationId".to_string(), 305419896.0)
            ]
        );
    }

    #[test]
    fn bad_input_is_reported() {
        assert!(Database::parse("this is not a dbc").is_err());
        let db = Database::parse(BENCH).unwrap();
        let status = db.message("TCM_Status").unwrap();
        let err = status.encode(&[("GearCommanded", 3.0)]).unwrap_err();
        assert!(
            matches!(&err, DbcError::MissingSignal { signal, .. } if signal == "GearSelected")
                || err.to_string().contains("missing signal"),
            "{err}"
        );
        let too_big = BENCH.replace("SG_ SyncStep : 0|16@1+", "SG_ SyncStep : 8|16@1+");
        let err = Database::parse(&too_big).unwrap_err();
        assert!(matches!(err, DbcError::Layout { .. }), "{err}");
        assert!(err.to_string().contains("does not fit"), "{err}");
    }
}
