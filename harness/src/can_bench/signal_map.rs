//! The signal map: which bench signal travels in which DBC message and signal, and in what
//! unit. A TOML file (`harness/data/can/bench-signals.toml` is the bench's own), so a user can point the
//! bench at a real TCM's DBC by writing a map, not code. Loading checks every reference
//! against the DBC; errors name file, line and column.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use can_protocol::database::{Database, DbcError, MessageDef};

use super::e2e_map::{self, RawE2e};
use super::uds_map::{RawUds, UdsConfig};
use crate::toml_source::{LoadErrors, SourceText};
use can_protocol::e2e::{Profile, Protection};

/// How a DBC physical value relates to the bench's SI value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// rpm in the DBC, rad/s in the bench.
    Rpm,
    /// % in the DBC, a fraction in the bench.
    Percent,
    /// mA in the DBC, A in the bench.
    MilliAmp,
    /// The same number on both sides (N m, deg C, codes, flags).
    AsIs,
}

impl Unit {
    fn parse(text: &str) -> Option<Unit> {
        Some(match text {
            "rpm" => Unit::Rpm,
            "%" => Unit::Percent,
            "mA" => Unit::MilliAmp,
            "" | "Nm" | "deg C" => Unit::AsIs,
            _ => return None,
        })
    }

    /// DBC value for a bench value.
    pub fn to_dbc(self, si: f64) -> f64 {
        match self {
            Unit::Rpm => si * 30.0 / std::f64::consts::PI,
            Unit::Percent => si * 100.0,
            Unit::MilliAmp => si * 1000.0,
            Unit::AsIs => si,
        }
    }

    /// Bench value for a DBC value.
    pub fn to_si(self, dbc: f64) -> f64 {
        match self {
            Unit::Rpm => dbc * std::f64::consts::PI / 30.0,
            Unit::Percent => dbc / 100.0,
            Unit::MilliAmp => dbc / 1000.0,
            Unit::AsIs => dbc,
        }
    }
}

/// A signal of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub message: String,
    pub signal: String,
    pub unit: Unit,
}

/// The TFT sensor's transfer curve, temperature to ADC counts (monotonic).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    pub temp_c: Vec<f64>,
    pub counts: Vec<f64>,
}

impl Sensor {
    /// The temperatures the curve spans, deg C.
    pub fn range_c(&self) -> (f64, f64) {
        let lo = self.temp_c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .temp_c
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }
}

use contract::table::interpolate;

impl Sensor {
    pub fn counts_for(&self, temp_c: f64) -> f64 {
        interpolate(&self.temp_c, &self.counts, temp_c)
    }

    /// Temperature for a reading (the curve inverted; counts may fall with temperature).
    pub fn temp_for(&self, counts: f64) -> f64 {
        if self.counts[0] > self.counts[self.counts.len() - 1] {
            let xs: Vec<f64> = self.counts.iter().rev().copied().collect();
            let ys: Vec<f64> = self.temp_c.iter().rev().copied().collect();
            interpolate(&xs, &ys, counts)
        } else {
            interpolate(&self.counts, &self.temp_c, counts)
        }
    }
}

/// Where every bench input goes (bench to TCM).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub tiss: Target,
    pub toss: Target,
    pub engine_speed: Target,
    pub engine_torque: Target,
    pub throttle: Target,
    pub brake_switch: Target,
    pub lever: Target,
    /// Lever code for P, R, N, D, L.
    pub lever_codes: [f64; 5],
    pub tft: Target,
    pub tft_sensor: Sensor,
    /// The solenoid drivers' current feedback in the TCM's solenoid order, when the map
    /// carries it (the bench's electrical simulation of the TCM's sense circuits; a real
    /// TCM measures its own).
    pub solenoid_sense: Option<[Target; 6]>,
}

/// Where every TCM output comes from (TCM to bench).
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// Solenoid currents in the TCM's solenoid order (UD, OD, 2-6, 3-5-R, LR, TCC).
    pub currents: [Target; 6],
    pub gear_cmd: Target,
    pub gear: Target,
    pub phase: Target,
    pub shift_begin: Target,
    pub syr: Target,
    pub shift_finish: Target,
    /// Latched DTC bits and limp home, when the map carries them.
    pub dtc_bits: Option<Target>,
    pub limp_home: Option<Target>,
    /// The engine torque reduction the TCM asks the ECM for, when the map carries it (a
    /// TCM without torque intervention leaves it out: no reduction).
    pub engine_torque_reduction: Option<Target>,
}

/// Finds the database a map names (`dbc = "NAME"`): the path that names it in messages, and
/// the database.
pub type DbcResolver<'a> = dyn Fn(&str) -> Result<(PathBuf, Database), DbcError> + 'a;

/// A validated map with its database.
#[derive(Debug, Clone)]
pub struct SignalMap {
    pub db: Database,
    pub dbc_path: PathBuf,
    /// The bench's lockstep SYNC, when the map has one (a TCM that runs free has none: it
    /// is run in real time on its own messages).
    pub sync: Option<Target>,
    /// The bench's reset message (lever, gear), when the map has one.
    pub reset: Option<(Target, Target)>,
    pub inputs: Inputs,
    pub outputs: Outputs,
    /// Diagnostics over UDS on ISO-TP, when the map has a `[uds]` table.
    pub uds: Option<UdsConfig>,
    /// Every message's end-to-end protection (the `[e2e]` table, else the convention).
    pub e2e: BTreeMap<String, Profile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    dbc: String,
    #[serde(default)]
    sync: Option<RawRef>,
    reset: Option<RawReset>,
    inputs: RawInputs,
    outputs: RawOutputs,
    #[serde(default)]
    uds: Option<RawUds>,
    #[serde(default)]
    e2e: Option<BTreeMap<String, RawE2e>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRef {
    message: String,
    signal: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReset {
    message: String,
    lever: String,
    gear: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSig {
    message: String,
    signal: String,
    unit: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLever {
    message: String,
    signal: String,
    /// Left out: the DBC's value table for the signal names them.
    #[serde(default)]
    codes: Option<BTreeMap<String, f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSensor {
    temp_c: Vec<f64>,
    counts: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTft {
    message: String,
    signal: String,
    sensor: RawSensor,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInputs {
    tiss: RawSig,
    toss: RawSig,
    engine_speed: RawSig,
    engine_torque: RawSig,
    throttle: RawSig,
    brake_switch: RawSig,
    lever: RawLever,
    tft: RawTft,
    #[serde(default)]
    solenoid_sense: Option<RawSense>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSense {
    ud: RawSig,
    od: RawSig,
    b26: RawSig,
    c35r: RawSig,
    lr: RawSig,
    tcc: RawSig,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutputs {
    ud_current: RawSig,
    od_current: RawSig,
    b26_current: RawSig,
    c35r_current: RawSig,
    lr_current: RawSig,
    tcc_current: RawSig,
    gear_cmd: RawSig,
    gear: RawSig,
    phase: RawSig,
    shift_begin: RawSig,
    syr: RawSig,
    shift_finish: RawSig,
    #[serde(default)]
    dtc_bits: Option<RawSig>,
    #[serde(default)]
    limp_home: Option<RawSig>,
    #[serde(default)]
    engine_torque_reduction: Option<RawSig>,
}

impl SignalMap {
    /// Loads a map and the DBC it names (relative to the map's directory).
    pub fn load(path: &Path) -> Result<Self, LoadErrors> {
        let src = SourceText::read(path, "signal map")?;
        Self::parse(src.text(), path)
    }

    /// Parses map text; `path` names it in errors and anchors the DBC path (the DBC is read
    /// from the file the map names, relative to the map's directory).
    pub fn parse(text: &str, path: &Path) -> Result<Self, LoadErrors> {
        Self::parse_with(text, path, &|name: &str| {
            let dbc_path = path.parent().unwrap_or(Path::new("")).join(name);
            let db = Database::load(&dbc_path)?;
            Ok((dbc_path, db))
        })
    }

    /// Parses map text with `dbc` resolving the map's `dbc = "NAME"` to a database (and the
    /// path that names it in messages).
    pub fn parse_with(text: &str, path: &Path, dbc: &DbcResolver<'_>) -> Result<Self, LoadErrors> {
        let src = SourceText::new(path, text);
        // A problem at the first quoted mention of `word` (a message, a signal, a unit).
        let at = |word: &str, message: String| src.at(src.quoted(word).unwrap_or(0), message);
        let raw: RawMap = src.deserialize()?;
        let (dbc_path, db) = dbc(&raw.dbc).map_err(|e| at(&raw.dbc, e.to_string()))?;
        let mut errors = Vec::new();
        let mut check = |key: &str, message: &str, signal: &str, unit: &str| -> Option<Target> {
            let Some(m) = db.message(message) else {
                errors.push(at(
                    message,
                    format!("{key}: no message `{message}` in {}", dbc_path.display()),
                ));
                return None;
            };
            if !m.signals.iter().any(|s| s.name == signal) {
                errors.push(at(
                    signal,
                    format!("{key}: message `{message}` has no signal `{signal}`"),
                ));
                return None;
            }
            let Some(unit) = Unit::parse(unit) else {
                errors.push(at(
                    unit,
                    format!(
                        "{key}: unknown unit `{unit}`; expected one of: rpm, %, mA, Nm, deg C, \"\""
                    ),
                ));
                return None;
            };
            Some(Target {
                message: message.into(),
                signal: signal.into(),
                unit,
            })
        };
        let sig =
            |key: &str,
             s: &RawSig,
             check: &mut dyn FnMut(&str, &str, &str, &str) -> Option<Target>| {
                check(key, &s.message, &s.signal, &s.unit)
            };
        let i = &raw.inputs;
        let o = &raw.outputs;
        let sync = raw
            .sync
            .as_ref()
            .map(|s| check("sync", &s.message, &s.signal, ""));
        let reset = raw.reset.as_ref().map(|r| {
            (
                check("reset.lever", &r.message, &r.lever, ""),
                check("reset.gear", &r.message, &r.gear, ""),
            )
        });
        let tiss = sig("inputs.tiss", &i.tiss, &mut check);
        let toss = sig("inputs.toss", &i.toss, &mut check);
        let engine_speed = sig("inputs.engine_speed", &i.engine_speed, &mut check);
        let engine_torque = sig("inputs.engine_torque", &i.engine_torque, &mut check);
        let throttle = sig("inputs.throttle", &i.throttle, &mut check);
        let brake_switch = sig("inputs.brake_switch", &i.brake_switch, &mut check);
        let lever = check("inputs.lever", &i.lever.message, &i.lever.signal, "");
        let tft = check("inputs.tft", &i.tft.message, &i.tft.signal, "");
        let currents = [
            sig("outputs.ud_current", &o.ud_current, &mut check),
            sig("outputs.od_current", &o.od_current, &mut check),
            sig("outputs.b26_current", &o.b26_current, &mut check),
            sig("outputs.c35r_current", &o.c35r_current, &mut check),
            sig("outputs.lr_current", &o.lr_current, &mut check),
            sig("outputs.tcc_current", &o.tcc_current, &mut check),
        ];
        let gear_cmd = sig("outputs.gear_cmd", &o.gear_cmd, &mut check);
        let gear = sig("outputs.gear", &o.gear, &mut check);
        let phase = sig("outputs.phase", &o.phase, &mut check);
        let shift_begin = sig("outputs.shift_begin", &o.shift_begin, &mut check);
        let syr = sig("outputs.syr", &o.syr, &mut check);
        let shift_finish = sig("outputs.shift_finish", &o.shift_finish, &mut check);
        let dtc_bits = o
            .dtc_bits
            .as_ref()
            .map(|s| sig("outputs.dtc_bits", s, &mut check));
        let limp_home = o
            .limp_home
            .as_ref()
            .map(|s| sig("outputs.limp_home", s, &mut check));
        let engine_torque_reduction = o
            .engine_torque_reduction
            .as_ref()
            .map(|s| sig("outputs.engine_torque_reduction", s, &mut check));
        let sense = i.solenoid_sense.as_ref().map(|s| {
            [
                sig("inputs.solenoid_sense.ud", &s.ud, &mut check),
                sig("inputs.solenoid_sense.od", &s.od, &mut check),
                sig("inputs.solenoid_sense.b26", &s.b26, &mut check),
                sig("inputs.solenoid_sense.c35r", &s.c35r, &mut check),
                sig("inputs.solenoid_sense.lr", &s.lr, &mut check),
                sig("inputs.solenoid_sense.tcc", &s.tcc, &mut check),
            ]
        });
        // The lever's codes: the map's, or the names of the DBC's value table.
        let table: BTreeMap<String, f64> = db
            .message(&i.lever.message)
            .and_then(|m| m.signals.iter().find(|s| s.name == i.lever.signal))
            .map(|s| {
                s.values
                    .iter()
                    .map(|(v, name)| (name.trim().to_string(), *v as f64))
                    .collect()
            })
            .unwrap_or_default();
        let codes = i.lever.codes.as_ref().unwrap_or(&table);
        let mut lever_codes = [0.0; 5];
        for (k, name) in ["P", "R", "N", "D", "L"].iter().enumerate() {
            match codes.get(*name) {
                Some(v) => lever_codes[k] = *v,
                None if i.lever.codes.is_some() => errors.push(src.at(
                    text.find("codes").unwrap_or(0),
                    format!("inputs.lever.codes lacks `{name}`"),
                )),
                None => errors.push(src.at(
                    src.quoted(&i.lever.signal).unwrap_or(0),
                    format!(
                        "inputs.lever: no `codes`, and the DBC's value table for `{}` has no \
                         `{name}` (it names: {})",
                        i.lever.signal,
                        table.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                )),
            }
        }
        let s = &i.tft.sensor;
        let sensor_ok = s.temp_c.len() == s.counts.len()
            && s.temp_c.len() >= 2
            && s.temp_c.windows(2).all(|w| w[1] > w[0])
            && (s.counts.windows(2).all(|w| w[1] > w[0])
                || s.counts.windows(2).all(|w| w[1] < w[0]));
        if !sensor_ok {
            errors.push(src.at(
                text.find("sensor").unwrap_or(0),
                "inputs.tft.sensor needs as many counts as temp_c values (at least two), \
                 temperatures increasing and counts strictly monotonic",
            ));
        }
        let uds = raw
            .uds
            .as_ref()
            .and_then(|u| u.validate(&src, o.dtc_bits.is_some(), &mut errors));
        let e2e = e2e_map::profiles(raw.e2e.as_ref(), &db, &src, &mut errors);
        if !errors.is_empty() {
            return Err(LoadErrors(errors));
        }
        let currents = currents.map(|c| c.expect("checked"));
        Ok(SignalMap {
            sync: sync.map(|s| s.expect("checked")),
            reset: reset.map(|(l, g)| (l.expect("checked"), g.expect("checked"))),
            inputs: Inputs {
                tiss: tiss.expect("checked"),
                toss: toss.expect("checked"),
                engine_speed: engine_speed.expect("checked"),
                engine_torque: engine_torque.expect("checked"),
                throttle: throttle.expect("checked"),
                brake_switch: brake_switch.expect("checked"),
                lever: lever.expect("checked"),
                lever_codes,
                tft: tft.expect("checked"),
                tft_sensor: Sensor {
                    temp_c: s.temp_c.clone(),
                    counts: s.counts.clone(),
                },
                solenoid_sense: sense.map(|s| s.map(|t| t.expect("checked"))),
            },
            outputs: Outputs {
                currents,
                gear_cmd: gear_cmd.expect("checked"),
                gear: gear.expect("checked"),
                phase: phase.expect("checked"),
                shift_begin: shift_begin.expect("checked"),
                syr: syr.expect("checked"),
                shift_finish: shift_finish.expect("checked"),
                dtc_bits: dtc_bits.map(|t| t.expect("checked")),
                limp_home: limp_home.map(|t| t.expect("checked")),
                engine_torque_reduction: engine_torque_reduction.map(|t| t.expect("checked")),
            },
            uds,
            e2e,
            db,
            dbc_path,
        })
    }

    /// A message's protection (checked when the map loaded); `None` when unprotected.
    pub fn protection<'a>(&'a self, msg: &'a MessageDef) -> Option<Protection<'a>> {
        let profile = self.e2e.get(&msg.name)?;
        Protection::with(msg, profile).ok().flatten()
    }

    /// The message a target lives in.
    pub fn message(&self, t: &Target) -> &MessageDef {
        self.db.message(&t.message).expect("validated at load")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bench_map_path() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/can/bench-signals.toml")
    }

    #[test]
    fn the_bench_map_loads() {
        let map = SignalMap::load(&bench_map_path()).unwrap();
        assert_eq!(map.inputs.tiss.unit, Unit::Rpm);
        assert_eq!(map.outputs.currents[5].signal, "TCC_Current");
        assert_eq!(map.inputs.lever_codes, [0.0, 1.0, 2.0, 3.0, 4.0]);
        let s = &map.inputs.tft_sensor;
        assert!((s.temp_for(s.counts_for(37.0)) - 37.0).abs() < 1e-9);
    }

    #[test]
    fn lever_codes_come_from_the_dbcs_value_table_when_the_map_gives_none() {
        let other =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases/can/other-tcm-signals.toml");
        let map = SignalMap::load(&other).unwrap();
        assert_eq!(map.inputs.lever_codes, [8.0, 7.0, 6.0, 5.0, 1.0]);
        // The bench's DBC names its lever positions too; a signal whose table names others
        // cannot be the lever without codes.
        let text = std::fs::read_to_string(bench_map_path()).unwrap();
        let bare = text.replace(", codes = { P = 0, R = 1, N = 2, D = 3, L = 4 }", "");
        assert_ne!(bare, text);
        let map = SignalMap::parse(&bare, &bench_map_path()).unwrap();
        assert_eq!(map.inputs.lever_codes, [0.0, 1.0, 2.0, 3.0, 4.0]);
        let phase = bare.replace(
            "lever = { message = \"Bench_Inputs\", signal = \"LeverPosition\" }",
            "lever = { message = \"TCM_Status\", signal = \"ShiftPhase\" }",
        );
        assert_ne!(phase, bare);
        let errs = SignalMap::parse(&phase, &bench_map_path())
            .unwrap_err()
            .lines();
        assert!(
            errs.iter().any(|e| e.contains(
                "inputs.lever: no `codes`, and the DBC's value table for `ShiftPhase` has no \
                 `P` (it names: End, Fill, Inertia, None, Torque)"
            )),
            "{errs:?}"
        );
    }

    #[test]
    fn bad_references_are_reported_with_their_location() {
        let text = std::fs::read_to_string(bench_map_path()).unwrap();
        let bad = text
            .replace("signal = \"TurbineSpeed\"", "signal = \"TurbinSpeed\"")
            .replace("unit = \"mA\" }\nod", "unit = \"amps\" }\nod");
        let errs = SignalMap::parse(&bad, &bench_map_path())
            .unwrap_err()
            .lines();
        assert!(
            errs.iter()
                .any(|e| e.contains("has no signal `TurbinSpeed`")
                    && e.contains("bench-signals.toml:")),
            "{errs:?}"
        );
        assert!(
            errs.iter().any(|e| e.contains("unknown unit `amps`")),
            "{errs:?}"
        );
        let typo = text.replace("[sync]", "[synk]");
        let errs = SignalMap::parse(&typo, &bench_map_path()).unwrap_err();
        assert!(errs.0[0].message.contains("synk"), "{errs:?}");
    }

    #[test]
    fn a_uds_table_with_a_tx_dl_iso_tp_cannot_use_is_located() {
        let text = std::fs::read_to_string(bench_map_path()).unwrap();
        let fd = text.replacen("[uds]\n", "[uds]\ntx_dl = 64\n", 1);
        assert_ne!(fd, text);
        let map = SignalMap::parse(&fd, &bench_map_path()).unwrap();
        assert_eq!(map.uds.as_ref().map(|u| u.tx_dl), Some(64));
        let bad = text.replacen("[uds]\n", "[uds]\ntx_dl = 10\n", 1);
        let errs = SignalMap::parse(&bad, &bench_map_path())
            .unwrap_err()
            .lines();
        assert!(
            errs.iter()
                .any(|e| e.contains("uds.tx_dl: 10; expected 8 (classic CAN)")
                    && e.contains("bench-signals.toml:")),
            "{errs:?}"
        );
    }
}
