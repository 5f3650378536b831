//! The tractor's signal map: which of the tractor TCU's signals (the contract's
//! [`contract::tractor`] inputs and outputs) travels in which message and signal of a CAN
//! database, in what unit and with what codes. A TOML file
//! (`harness/data/can/tractor-signals.toml` is the bench's own, over the built-in
//! `tractor.dbc`), so a tractor TCU with its own identifiers, names, scalings and codes takes
//! the reference's place by a map, not code. Loading checks every name against the
//! database and every unit and code against the signal's kind; errors name the file, line
//! and column and say what was expected.
//!
//! The message that carries the input `task` starts a task and is sent last of the bench's;
//! the one that carries the output `task` (the number of the task answered) ends the TCU's
//! answer. The other messages go in the order the map first names them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use can_protocol::database::{Database, MessageDef};
use serde::Deserialize;

use crate::can_bench::signal_map::DbcResolver;
use crate::case::suggest;
use crate::toml_source::{LoadErrors, Located, SourceText};

/// What a signal is, which says the units it may be in and whether it has codes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A shaft or engine speed: rad/s on the bench.
    Speed,
    /// A sleeve position: mm on the bench.
    Position,
    /// A clutch pressure: kPa on the bench.
    Pressure,
    /// A valve current: mA on the bench.
    Current,
    /// A number as it is (a gear, a flag, the task's number).
    Plain,
    /// A choice, its codes named (the bench's defaults, or the map's `codes`).
    Code(&'static [(&'static str, f64)]),
}

impl Kind {
    /// The units allowed, each with how many of it make one of the bench's unit.
    fn units(self) -> &'static [(&'static str, f64)] {
        const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;
        match self {
            Kind::Speed => &[("rpm", RPM_PER_RAD_S), ("rad/s", 1.0)],
            Kind::Position => &[("mm", 1.0), ("m", 0.001)],
            Kind::Pressure => &[("kPa", 1.0), ("bar", 0.01), ("Pa", 1000.0)],
            Kind::Current => &[("mA", 1.0), ("A", 0.001)],
            Kind::Plain | Kind::Code(_) => &[("", 1.0)],
        }
    }
}

/// The shuttle's codes on the bench: neutral, forward, reverse.
pub const SHUTTLE_CODES: &[(&str, f64)] = &[("N", 0.0), ("F", 1.0), ("R", 2.0)];
/// The range lever's and the range command's codes on the bench.
pub const RANGE_CODES: &[(&str, f64)] = &[
    ("creep", 0.0),
    ("low", 1.0),
    ("middle", 2.0),
    ("high", 3.0),
    ("none", 7.0),
];
/// The TCU's phase codes on the bench (as [`contract::tractor::TractorPhase::code`]).
pub const PHASE_CODES: &[(&str, f64)] = &[
    ("idle", 0.0),
    ("preselect", 1.0),
    ("torque", 2.0),
    ("inertia", 3.0),
];

/// The bench's inputs to the TCU, by the map's names.
pub const INPUTS: &[(&str, Kind)] = &[
    ("engine_speed", Kind::Speed),
    ("odd_shaft_speed", Kind::Speed),
    ("even_shaft_speed", Kind::Speed),
    ("range_shaft_speed", Kind::Speed),
    ("rear_shaft_speed", Kind::Speed),
    ("sleeve13_position", Kind::Position),
    ("sleeve24_position", Kind::Position),
    ("sleeve57_position", Kind::Position),
    ("sleeve68_position", Kind::Position),
    ("fwd_pressure", Kind::Pressure),
    ("rev_pressure", Kind::Pressure),
    ("odd_pressure", Kind::Pressure),
    ("even_pressure", Kind::Pressure),
    ("shift_up", Kind::Plain),
    ("shift_down", Kind::Plain),
    ("shuttle", Kind::Code(SHUTTLE_CODES)),
    ("range_lever", Kind::Code(RANGE_CODES)),
    ("target_engine_speed", Kind::Speed),
    ("task", Kind::Plain),
];

/// The TCU's outputs to the bench, by the map's names.
pub const OUTPUTS: &[(&str, Kind)] = &[
    ("fwd_current", Kind::Current),
    ("rev_current", Kind::Current),
    ("odd_current", Kind::Current),
    ("even_current", Kind::Current),
    ("sync13_a_current", Kind::Current),
    ("sync13_b_current", Kind::Current),
    ("sync24_a_current", Kind::Current),
    ("sync24_b_current", Kind::Current),
    ("sync57_a_current", Kind::Current),
    ("sync57_b_current", Kind::Current),
    ("sync68_a_current", Kind::Current),
    ("sync68_b_current", Kind::Current),
    ("gear", Kind::Plain),
    ("target_gear", Kind::Plain),
    ("range_command", Kind::Code(RANGE_CODES)),
    ("phase", Kind::Code(PHASE_CODES)),
    ("range_refused", Kind::Plain),
    ("preselect_failed", Kind::Plain),
    ("engine_target_speed", Kind::Speed),
    ("task", Kind::Plain),
];

/// Where one signal travels.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Index into its direction's [`TractorSignalMap::messages`].
    pub message: usize,
    pub signal: String,
    /// The database's value is the bench's times this (its unit per the bench's).
    pub per_bench: f64,
    /// The codes of a choice, in its kind's order of names.
    pub codes: Vec<f64>,
    /// The signal's range in the DBC, which a value sent is held within; `None` where the
    /// DBC gives none (`[0|0]`, or one upside down).
    pub range: Option<(f64, f64)>,
}

/// One direction's messages and routes.
#[derive(Debug, Clone)]
pub struct Direction {
    /// The messages sent each task, the one that starts (or ends) it last.
    pub messages: Vec<MessageDef>,
    /// Each signal's route, in the order of [`INPUTS`] or [`OUTPUTS`].
    pub routes: Vec<Route>,
}

/// A validated tractor signal map.
#[derive(Debug, Clone)]
pub struct TractorSignalMap {
    pub dbc_path: PathBuf,
    /// Bench to TCU.
    pub inputs: Direction,
    /// TCU to bench.
    pub outputs: Direction,
}

const BUILT_IN_MAP: &str = include_str!("../../data/can/tractor-signals.toml");
const BUILT_IN_DBC: &str = include_str!("../../data/can/tractor.dbc");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    dbc: String,
    inputs: BTreeMap<String, toml::Spanned<RawRoute>>,
    outputs: BTreeMap<String, toml::Spanned<RawRoute>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoute {
    message: String,
    signal: String,
    /// Left out: the database's unit for the signal.
    unit: Option<String>,
    codes: Option<BTreeMap<String, f64>>,
}

impl TractorSignalMap {
    /// The bench's own map over the built-in tractor DBC (constants of the binary, tested to
    /// load), loaded once.
    pub fn built_in() -> Arc<TractorSignalMap> {
        static BUILT_IN: OnceLock<Arc<TractorSignalMap>> = OnceLock::new();
        BUILT_IN
            .get_or_init(|| {
                let path = Path::new("harness/data/can/tractor-signals.toml");
                let map = Self::parse_with(BUILT_IN_MAP, path, &|name: &str| {
                    Ok((PathBuf::from(name), Database::parse(BUILT_IN_DBC)?))
                })
                .expect("the built-in tractor signal map loads");
                Arc::new(map)
            })
            .clone()
    }

    /// Loads a map and the DBC it names (relative to the map's directory).
    pub fn load(path: &Path) -> Result<TractorSignalMap, LoadErrors> {
        let src = SourceText::read(path, "tractor signal map")?;
        Self::parse_with(src.text(), path, &|name: &str| {
            let dbc_path = path.parent().unwrap_or(Path::new("")).join(name);
            Ok((dbc_path.clone(), Database::load(&dbc_path)?))
        })
    }

    /// Parses map text; `dbc` resolves its `dbc = "NAME"` to a database and the path that
    /// names it in messages.
    pub fn parse_with(
        text: &str,
        path: &Path,
        dbc: &DbcResolver<'_>,
    ) -> Result<TractorSignalMap, LoadErrors> {
        let src = SourceText::new(path, text);
        let raw: RawMap = src.deserialize()?;
        let (dbc_path, db) =
            dbc(&raw.dbc).map_err(|e| src.at(src.quoted(&raw.dbc).unwrap_or(0), e.to_string()))?;
        let mut errors = Vec::new();
        let inputs = direction(
            &src,
            &db,
            &dbc_path,
            "inputs",
            INPUTS,
            &raw.inputs,
            &mut errors,
        );
        let outputs = direction(
            &src,
            &db,
            &dbc_path,
            "outputs",
            OUTPUTS,
            &raw.outputs,
            &mut errors,
        );
        if let (Some(i), Some(o)) = (&inputs, &outputs) {
            for m in &i.messages {
                if let Some(o) = o.messages.iter().find(|o| o.id == m.id) {
                    errors.push(src.at(
                        src.quoted(&o.name).unwrap_or(0),
                        format!(
                            "`{}` and `{}` share the identifier {:#x}: a message goes one way, \
                             bench to TCU or TCU to bench",
                            m.name, o.name, m.id
                        ),
                    ));
                }
            }
        }
        match (inputs, outputs) {
            (Some(inputs), Some(outputs)) if errors.is_empty() => Ok(TractorSignalMap {
                dbc_path,
                inputs,
                outputs,
            }),
            _ => Err(LoadErrors(errors)),
        }
    }
}

/// One direction of the map, checked: every signal of `expected` routed, nothing else.
fn direction(
    src: &SourceText,
    db: &Database,
    dbc_path: &Path,
    table: &str,
    expected: &[(&str, Kind)],
    raw: &BTreeMap<String, toml::Spanned<RawRoute>>,
    errors: &mut Vec<Located>,
) -> Option<Direction> {
    let before = errors.len();
    let table_at = src.key_offset(table).unwrap_or(0);
    for key in raw.keys() {
        if !expected.iter().any(|(n, _)| n == key) {
            let hint = suggest::did_you_mean(key, expected.iter().map(|(n, _)| *n));
            errors.push(src.at(
                src.key_path_offset(&[table, key]).unwrap_or(table_at),
                format!(
                    "{table}: unknown signal `{key}`{hint}; expected one of: {}",
                    names(expected)
                ),
            ));
        }
    }
    let mut messages: Vec<MessageDef> = Vec::new();
    let mut routes: Vec<Route> = Vec::new();
    // The names routed so far, beside their routes.
    let mut routed: Vec<&str> = Vec::new();
    for (name, kind) in expected {
        let Some(r) = raw.get(*name) else {
            errors.push(src.at(
                table_at,
                format!(
                    "{table}: no route for `{name}` (every one of {} is needed)",
                    names(expected)
                ),
            ));
            continue;
        };
        let at = r.span().start;
        let r = r.get_ref();
        let key = format!("{table}.{name}");
        let Some(m) = db.message(&r.message) else {
            let hint = suggest::did_you_mean(&r.message, db_messages(db));
            errors.push(src.at(
                at,
                format!(
                    "{key}: no message `{}` in {}{hint}",
                    r.message,
                    dbc_path.display()
                ),
            ));
            continue;
        };
        let Some(s) = m.signals.iter().find(|s| s.name == r.signal) else {
            let hint = suggest::did_you_mean(&r.signal, m.signals.iter().map(|s| s.name.as_str()));
            errors.push(src.at(
                at,
                format!(
                    "{key}: message `{}` has no signal `{}`{hint}",
                    m.name, r.signal
                ),
            ));
            continue;
        };
        let unit = r.unit.as_deref().unwrap_or(s.unit.as_str());
        let Some(&(_, per_bench)) = kind.units().iter().find(|(u, _)| *u == unit) else {
            let allowed: Vec<String> = kind
                .units()
                .iter()
                .map(|(u, _)| format!("\"{u}\""))
                .collect();
            let whose = if r.unit.is_some() {
                ""
            } else {
                " (the DBC's; give `unit` to say)"
            };
            errors.push(src.at(
                at,
                format!(
                    "{key}: unit \"{unit}\"{whose} is not one for this signal; expected one of: {}",
                    allowed.join(", ")
                ),
            ));
            continue;
        };
        let codes = match (kind, &r.codes) {
            (Kind::Code(defaults), None) => defaults.iter().map(|&(_, v)| v).collect(),
            (Kind::Code(defaults), Some(given)) => match codes_of(&key, defaults, given) {
                Ok(c) => c,
                Err(e) => {
                    errors.push(src.at(at, e));
                    continue;
                }
            },
            (_, Some(_)) => {
                errors.push(src.at(at, format!("{key}: `codes` are for a choice (shuttle, range_lever, range_command, phase)")));
                continue;
            }
            (_, None) => Vec::new(),
        };
        if let Some((other, _)) = routed
            .iter()
            .zip(&routes)
            .find(|(_, x)| messages[x.message].id == m.id && x.signal == s.name)
        {
            errors.push(src.at(
                at,
                format!(
                    "{key}: `{}.{}` already carries `{other}`; each signal carries one",
                    m.name, s.name
                ),
            ));
            continue;
        }
        let index = match messages.iter().position(|x| x.id == m.id) {
            Some(i) => i,
            None => {
                messages.push(m.clone());
                messages.len() - 1
            }
        };
        routed.push(name);
        routes.push(Route {
            message: index,
            signal: s.name.clone(),
            per_bench,
            codes,
            range: (s.min < s.max).then_some((s.min, s.max)),
        });
    }
    if errors.len() > before {
        return None;
    }
    // The message with the task's number goes last: it starts (or ends) the task; the
    // others keep their order.
    let task = routes.last().expect("the task is routed").message;
    let moved = messages.remove(task);
    messages.push(moved);
    let last = messages.len() - 1;
    for r in &mut routes {
        r.message = match r.message {
            m if m == task => last,
            m if m > task => m - 1,
            m => m,
        };
    }
    Some(Direction { messages, routes })
}

fn names(expected: &[(&str, Kind)]) -> String {
    expected
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

fn db_messages(db: &Database) -> impl Iterator<Item = &str> {
    db.messages.iter().map(|m| m.name.as_str())
}

/// A choice's codes from the map's table: every name, no other, no two the same.
fn codes_of(
    key: &str,
    defaults: &[(&str, f64)],
    given: &BTreeMap<String, f64>,
) -> Result<Vec<f64>, String> {
    let expected: Vec<&str> = defaults.iter().map(|(n, _)| *n).collect();
    if let Some(other) = given.keys().find(|k| !expected.contains(&k.as_str())) {
        return Err(format!(
            "{key}.codes: unknown name `{other}`{}; expected: {}",
            suggest::did_you_mean(other, expected.iter().copied()),
            expected.join(", ")
        ));
    }
    let codes: Vec<f64> = expected
        .iter()
        .map(|n| {
            given
                .get(*n)
                .copied()
                .ok_or_else(|| format!("{key}.codes lacks `{n}`"))
        })
        .collect::<Result<_, _>>()?;
    for (i, a) in codes.iter().enumerate() {
        if codes[..i].contains(a) {
            return Err(format!("{key}.codes: {a} names two choices"));
        }
    }
    Ok(codes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
    }

    #[test]
    fn the_built_in_map_is_the_repositorys_file_and_the_other_tcus_loads() {
        let built_in = TractorSignalMap::built_in();
        let file =
            TractorSignalMap::load(&root().join("harness/data/can/tractor-signals.toml")).unwrap();
        assert_eq!(built_in.inputs.routes, file.inputs.routes);
        assert_eq!(built_in.outputs.routes, file.outputs.routes);
        let names = |d: &Direction| {
            d.messages
                .iter()
                .map(|m| m.name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(&built_in.inputs),
            [
                "TRC_Speeds",
                "TRC_RearSpeed",
                "TRC_Sleeves",
                "TRC_Pressures",
                "TRC_Driver"
            ]
        );
        assert_eq!(names(&built_in.outputs).last().unwrap(), "TCU_Status");
        let other = TractorSignalMap::load(&root().join("cases/can/other-tractor-signals.toml"))
            .unwrap_or_else(|e| panic!("{:?}", e.lines()));
        // The task's counter alone in its message, sent last; the buttons elsewhere.
        assert_eq!(names(&other.inputs).last().unwrap(), "HIL_Task");
        let rpm = other.inputs.routes[0].per_bench;
        assert_eq!(rpm, 1.0, "rad/s from the DBC's unit");
        assert_eq!(other.inputs.routes[9].per_bench, 0.01, "bar");
        assert_eq!(other.outputs.routes[0].per_bench, 0.001, "A");
        assert_eq!(other.inputs.routes[15].codes, [2.0, 1.0, 3.0], "N, F, R");
    }

    #[test]
    fn a_dbc_range_holds_what_is_sent_and_an_empty_one_does_not() {
        use crate::tractor::can_frames::{LatestFrames, TractorDbc};
        let built_in = TractorSignalMap::built_in();
        assert_eq!(built_in.inputs.routes[9].range, Some((-3276.8, 3276.7)));
        let path = root().join("harness/data/can/tractor-signals.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let dbc = BUILT_IN_DBC.replace(
            "SG_ TRC_FwdPressure : 0|16@1- (0.1,0) [-3276.8|3276.7]",
            "SG_ TRC_FwdPressure : 0|16@1- (0.1,0) [0|0]",
        );
        assert_ne!(dbc, BUILT_IN_DBC);
        let map = TractorSignalMap::parse_with(&text, &path, &|_| {
            Ok((PathBuf::from("tractor.dbc"), Database::parse(&dbc)?))
        })
        .unwrap();
        assert_eq!(map.inputs.routes[9].range, None);
        let inputs = contract::tractor::TcuInputs {
            clutch_kpa: [1500.0, 0.0, 0.0, 4000.0],
            ..Default::default()
        };
        let sent = |m: Arc<TractorSignalMap>| {
            let d = TractorDbc::new(m);
            let frames = d.input_frames(&inputs, 1).unwrap();
            let latest: LatestFrames = frames.iter().map(|f| (f.id(), *f)).collect();
            d.decode_inputs(&latest, frames.last().unwrap())
                .unwrap()
                .0
                .clutch_kpa
        };
        // Held at the range's end, or sent as it is where the DBC gives no range.
        let held = sent(built_in);
        assert!((held[3] - 3276.7).abs() < 0.06, "{held:?}");
        let free = sent(Arc::new(map));
        assert!((free[0] - 1500.0).abs() < 0.06, "{free:?}");
    }

    #[test]
    fn a_code_the_receivers_map_lacks_is_an_error_not_a_default() {
        use crate::tractor::can_frames::{LatestFrames, TractorDbc};
        use can_protocol::frame::CanFrame;
        use contract::tractor::{Shuttle, TcuOutputs};
        let path = root().join("harness/data/can/tractor-signals.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        // A sender whose range lever and range command give "high" the code 5.
        let edited = text
            .replace(
                "range_lever = { message = \"TRC_Driver\", signal = \"TRC_RangeLever\" }",
                "range_lever = { message = \"TRC_Driver\", signal = \"TRC_RangeLever\", codes = { creep = 0, low = 1, middle = 2, high = 5, none = 7 } }",
            )
            .replace(
                "range_command = { message = \"TCU_Status\", signal = \"TCU_RangeCommand\" }",
                "range_command = { message = \"TCU_Status\", signal = \"TCU_RangeCommand\", codes = { creep = 0, low = 1, middle = 2, high = 5, none = 7 } }",
            );
        assert_eq!(
            edited.matches("codes = {").count(),
            text.matches("codes = {").count() + 2
        );
        let sender = TractorDbc::new(Arc::new(
            TractorSignalMap::parse_with(&edited, &path, &|_| {
                Ok((PathBuf::from("tractor.dbc"), Database::parse(BUILT_IN_DBC)?))
            })
            .unwrap_or_else(|e| panic!("{:?}", e.lines())),
        ));
        let receiver = TractorDbc::built_in();
        let latest =
            |frames: &[CanFrame]| -> LatestFrames { frames.iter().map(|f| (f.id(), *f)).collect() };
        let inputs = contract::tractor::TcuInputs {
            range_lever: Some(3),
            shuttle: Shuttle::Reverse,
            ..Default::default()
        };
        let frames = sender.input_frames(&inputs, 1).unwrap();
        let err = receiver
            .decode_inputs(&latest(&frames), frames.last().unwrap())
            .unwrap_err();
        assert_eq!(
            err,
            "the bench's range lever is none of the map's codes (0, 1, 2, 3, 7)"
        );
        // Middle has the same code on both: read as middle.
        let middle = contract::tractor::TcuInputs {
            range_lever: Some(2),
            ..inputs
        };
        let frames = sender.input_frames(&middle, 1).unwrap();
        let (read, _) = receiver
            .decode_inputs(&latest(&frames), frames.last().unwrap())
            .unwrap();
        assert_eq!(
            (read.range_lever, read.shuttle),
            (Some(2), Shuttle::Reverse)
        );
        let out = TcuOutputs {
            range: Some(3),
            ..Default::default()
        };
        let frames = sender.output_frames(&out, 1).unwrap();
        let err = receiver
            .decode_outputs(&latest(&frames), frames.last().unwrap())
            .unwrap_err();
        assert_eq!(
            err,
            "the TCU's range command is none of the map's codes (0, 1, 2, 3, 7)"
        );
    }

    fn errors_of(edit: impl Fn(String) -> String) -> Vec<String> {
        let path = root().join("harness/data/can/tractor-signals.toml");
        let text = edit(std::fs::read_to_string(&path).unwrap());
        match TractorSignalMap::parse_with(&text, &path, &|_| {
            Ok((PathBuf::from("tractor.dbc"), Database::parse(BUILT_IN_DBC)?))
        }) {
            Ok(_) => Vec::new(),
            Err(e) => e.lines(),
        }
    }

    #[test]
    fn every_mistake_is_located_and_says_what_was_expected() {
        let cases: &[(&str, &str, &str)] = &[
            (
                "engine_speed = {",
                "engine_sped = {",
                "unknown signal `engine_sped`; did you mean `engine_speed`?",
            ),
            ("engine_speed = {", "engine_sped = {", "no route for `engine_speed`"),
            (
                "\"TRC_RearSpeed\", signal",
                "\"TRC_RearSped\", signal",
                "no message `TRC_RearSped` in tractor.dbc; did you mean `TRC_RearSpeed`?",
            ),
            (
                "\"TRC_Sleeve13\"",
                "\"TRC_Sleeve31\"",
                "message `TRC_Sleeves` has no signal `TRC_Sleeve31`",
            ),
            (
                "signal = \"TRC_FwdPressure\"",
                "signal = \"TRC_FwdPressure\", unit = \"psi\"",
                "inputs.fwd_pressure: unit \"psi\" is not one for this signal; expected one of: \"kPa\", \"bar\", \"Pa\"",
            ),
            (
                "signal = \"TCU_Gear\"",
                "signal = \"TCU_Gear\", codes = { one = 1 }",
                "outputs.gear: `codes` are for a choice",
            ),
            (
                "signal = \"TRC_Shuttle\"",
                "signal = \"TRC_Shuttle\", codes = { N = 0, F = 1 }",
                "inputs.shuttle.codes lacks `R`",
            ),
            (
                "signal = \"TRC_Shuttle\"",
                "signal = \"TRC_Shuttle\", codes = { N = 0, F = 1, R = 1 }",
                "inputs.shuttle.codes: 1 names two choices",
            ),
            (
                "signal = \"TRC_Shuttle\"",
                "signal = \"TRC_Shuttle\", codes = { N = 0, F = 1, R = 2, P = 3 }",
                "unknown name `P`",
            ),
            (
                "shift_down = { message = \"TRC_Driver\", signal = \"TRC_ShiftDown\"",
                "shift_down = { message = \"TRC_Driver\", signal = \"TRC_ShiftUp\"",
                "inputs.shift_down: `TRC_Driver.TRC_ShiftUp` already carries `shift_up`",
            ),
            (
                "gear = { message = \"TCU_Status\", signal = \"TCU_Gear\"",
                "gear = { message = \"TRC_Driver\", signal = \"TRC_ShiftUp\"",
                "`TRC_Driver` and `TRC_Driver` share the identifier 0x500: a message goes one way",
            ),
        ];
        for (old, new, expected) in cases {
            let errors = errors_of(|t| {
                assert!(t.contains(old), "{old}");
                t.replacen(old, new, 1)
            });
            assert!(
                errors.iter().any(|e| e.contains(expected)),
                "{new}: {errors:?}"
            );
            // Each at a line and column of the map.
            assert!(
                errors.iter().all(|e| e.contains("tractor-signals.toml:")),
                "{errors:?}"
            );
        }
        // The DBC's own unit when the map gives none, and one that does not fit is said so.
        let errors = errors_of(|t| {
            t.replacen(
                "sleeve13_position = { message = \"TRC_Sleeves\", signal = \"TRC_Sleeve13\" }",
                "sleeve13_position = { message = \"TRC_Pressures\", signal = \"TRC_FwdPressure\" }",
                1,
            )
        });
        assert!(
            errors.iter().any(|e| e.contains(
                "inputs.sleeve13_position: unit \"kPa\" (the DBC's; give `unit` to say) is not one for this signal"
            )),
            "{errors:?}"
        );
    }
}
