//! A tractor case file from source text to [`TractorCase`]: the `[case]` header (which
//! names a `powertrain` description where a car's case names a `vehicle`), `[initial]`,
//! `[[timeline]]`, `[[fault]]` and `[[check]]`. Every problem is located (file, line,
//! column) and says what was expected; all of a file's problems are reported at once.

use std::path::Path;

use fault_injection::tractor::{TractorFault, TractorFaultKind, TractorPin};
use fault_injection::Pattern;
use serde::Deserialize;
use toml::Spanned;

use super::case::{
    parse_range, Mode, ShuttleLever, TractorCase, TractorCheck, TractorCheckKind, TractorEvent,
    TractorInitial, TractorInput, RANGE_NAMES,
};
use super::signals::{tractor_signal, TRACTOR_SIGNALS};
use crate::case::suggest::did_you_mean;
use crate::toml_source::{Located, SourceText};

/// The inputs a timeline event may set.
pub const INPUTS: [&str; 8] = [
    "engine_target_rpm",
    "key",
    "shuttle",
    "range",
    "shift",
    "grade_pct",
    "work_force_kn",
    "brake_nm",
];

/// Longest case a file may ask for, s (an hour at 1 ms is 3.6 million rows).
const MAX_DURATION_S: f64 = 3600.0;
/// Events one file may expand to.
const MAX_EVENTS: usize = 100_000;
/// Rows a case's trace may have (20 min at 1 ms, about 0.5 GB of trace).
const MAX_ROWS: f64 = 1.2e6;

/// Whether `text` is a tractor case: its `[case]` names a `powertrain`.
pub fn is_tractor_case(text: &str) -> bool {
    text.parse::<toml::Table>().is_ok_and(|t| {
        t.get("case")
            .and_then(|c| c.as_table())
            .is_some_and(|c| c.contains_key("powertrain"))
    })
}

/// Whether the file at `path` is a tractor case (false when it cannot be read: its loader
/// then says why).
pub fn is_tractor_file(path: &std::path::Path) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| is_tractor_case(&t))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    case: RawHeader,
    initial: Option<RawInitial>,
    #[serde(default)]
    timeline: Vec<Spanned<RawEvent>>,
    #[serde(default)]
    fault: Vec<Spanned<RawFault>>,
    #[serde(default)]
    check: Vec<Spanned<RawTable>>,
}

/// A table with the place of each value (a check's keys are read by its kind).
type RawTable = std::collections::BTreeMap<String, Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    powertrain: Spanned<String>,
    duration_s: Spanned<f64>,
    step_ms: Option<Spanned<f64>>,
    #[serde(default)]
    tags: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    engine_target_rpm: Option<Spanned<f64>>,
    shuttle: Option<Spanned<String>>,
    range: Option<Spanned<String>>,
    grade_pct: Option<Spanned<f64>>,
    work_force_kn: Option<Spanned<f64>>,
    brake_nm: Option<Spanned<f64>>,
    engine: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    at_s: Spanned<f64>,
    set: Spanned<String>,
    value: Spanned<toml::Value>,
    every_s: Option<Spanned<f64>>,
    count: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFault {
    pin: Spanned<String>,
    kind: Spanned<String>,
    to: Option<Spanned<String>>,
    from_s: Spanned<f64>,
    until_s: Option<Spanned<f64>>,
    period_s: Option<f64>,
    on_s: Option<f64>,
    slot_s: Option<f64>,
    duty: Option<f64>,
    seed: Option<u64>,
}

/// A check table's keys by kind (read after `kind` chose the variant).
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum RawCheck {
    RatioInGear {
        name: String,
        tolerance_pct: f64,
    },
    VehicleSpeedInGear {
        name: String,
        tolerance_pct: f64,
    },
    EngineRecovery {
        name: String,
        within_s: f64,
        band_pct: f64,
    },
    PreselectBeforeHandover {
        name: String,
    },
    ShiftTime {
        name: String,
        max_s: f64,
    },
    SynchronizationTime {
        name: String,
        max_s: f64,
    },
    SleeveBlocked {
        name: String,
        expect: bool,
        #[serde(default = "default_hold_s")]
        hold_s: f64,
    },
    PeakAccel {
        name: String,
        max_mps2: f64,
        window_s: Option<[f64; 2]>,
    },
    ShiftShock {
        name: String,
        max_mps2: f64,
        #[serde(default)]
        rising_with_gear: bool,
    },
    GearReached {
        name: String,
        gear: u8,
    },
    FinalGear {
        name: String,
        gear: u8,
    },
    Signal {
        name: String,
        signal: String,
        min: Option<f64>,
        max: Option<f64>,
        #[serde(default = "default_mode")]
        mode: String,
        window_s: Option<[f64; 2]>,
    },
}

/// A blocked shift: the blocker ring holds the sleeve longer than the reference TCU waits
/// for a pre-selection.
fn default_hold_s() -> f64 {
    1.0
}

fn default_mode() -> String {
    "always".into()
}

/// What loading one tractor case file gave: the case when there were no problems, and
/// where its name is written (for the uniqueness check across files).
#[derive(Debug)]
pub struct TractorLoaded {
    pub case: Option<TractorCase>,
    pub name: Option<(String, usize)>,
    pub errors: Vec<Located>,
}

struct Problems<'a> {
    src: &'a SourceText,
    found: Vec<Located>,
}

impl Problems<'_> {
    fn at(&mut self, offset: usize, message: impl Into<String>) {
        self.found.push(self.src.at(offset, message));
    }

    /// `v` when it passes `ok`, else a problem at its place saying what was `expected`.
    fn number(
        &mut self,
        key: &str,
        v: &Spanned<f64>,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Option<f64> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Some(x)
        } else {
            self.at(
                v.span().start,
                format!("`{key}` = {x}: expected {expected}"),
            );
            None
        }
    }
}

/// Loads the tractor case in `src`.
pub fn load_source(src: &SourceText) -> TractorLoaded {
    let raw: RawFile = match src.deserialize() {
        Ok(r) => r,
        Err(e) => {
            return TractorLoaded {
                case: None,
                name: None,
                errors: vec![e],
            }
        }
    };
    let mut p = Problems {
        src,
        found: Vec::new(),
    };
    let h = &raw.case;
    let name = h.name.get_ref().trim().to_string();
    if name.is_empty() {
        p.at(
            h.name.span().start,
            "`name` is empty: expected the case's name",
        );
    }
    let duration_s = p.number(
        "duration_s",
        &h.duration_s,
        |d| d > 0.0 && d <= MAX_DURATION_S,
        &format!("a duration above 0 and at most {MAX_DURATION_S} s"),
    );
    let step_s = match &h.step_ms {
        Some(ms) => p
            .number(
                "step_ms",
                ms,
                |x| (0.05..=2.0).contains(&x) && ((10.0 / x) - (10.0 / x).round()).abs() < 1e-9,
                "a plant step of 0.05 to 2 ms that divides the TCU's 10 ms task (the tractor \
                 plant's sleeves and valves are stepped explicitly)",
            )
            .map(|x| x * 1e-3),
        None => Some(0.001),
    };
    if let (Some(d), Some(step)) = (duration_s, step_s) {
        if d / step > MAX_ROWS {
            p.at(
                h.duration_s.span().start,
                format!(
                    "{d} s at {} ms is {:.0} plant steps; a case takes at most {MAX_ROWS:.0} \
                     (split it, or a longer step)",
                    step * 1e3,
                    d / step
                ),
            );
        }
    }
    let powertrain = resolve(src.path(), h.powertrain.get_ref());
    if !powertrain.is_file() {
        p.at(
            h.powertrain.span().start + 1,
            format!(
                "`powertrain` = \"{}\": no such file ({}); expected a powertrain description \
                 such as cases/vehicles/dct-tractor-powertrain.toml",
                h.powertrain.get_ref(),
                powertrain.display()
            ),
        );
    }
    let initial = initial(raw.initial.as_ref(), &mut p);
    let timeline = timeline(&raw.timeline, duration_s, &mut p);
    let faults: Vec<TractorFault> = raw
        .fault
        .iter()
        .filter_map(|f| fault(f, duration_s, &mut p))
        .collect();
    let mut checks = Vec::new();
    for c in &raw.check {
        if let Some(check) = check(c, duration_s, &mut p) {
            if checks.iter().any(|k: &TractorCheck| k.name == check.name) {
                p.at(
                    c.span().start,
                    format!("a second check named `{}`; names are unique", check.name),
                );
            }
            checks.push(check);
        }
    }
    if raw.check.is_empty() {
        p.at(
            0,
            format!(
                "no [[check]]: a case judges something; check kinds: {}",
                TractorCheckKind::NAMES.join(", ")
            ),
        );
    }
    let name_at = Some((name.clone(), h.name.span().start + 1));
    let case = match (p.found.is_empty(), duration_s, step_s, initial) {
        (true, Some(duration_s), Some(step_s), Some(initial)) => Some(TractorCase {
            name,
            description: h.description.clone(),
            source: src.path().to_path_buf(),
            powertrain,
            duration_s,
            step_s,
            tags: h.tags.clone(),
            initial,
            timeline,
            faults,
            checks,
        }),
        _ => None,
    };
    TractorLoaded {
        case,
        name: name_at,
        errors: p.found,
    }
}

/// A path in a case file, relative to the file's directory.
fn resolve(file: &Path, path: &str) -> std::path::PathBuf {
    let p = Path::new(path);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        file.parent().unwrap_or(Path::new(".")).join(p)
    }
}

fn shuttle(s: &Spanned<String>, p: &mut Problems<'_>) -> Option<ShuttleLever> {
    let v = s.get_ref();
    ShuttleLever::parse(v).or_else(|| {
        p.at(
            s.span().start,
            format!(
                "shuttle \"{v}\": expected one of {} (forward, neutral, reverse)",
                ShuttleLever::NAMES.join(", ")
            ),
        );
        None
    })
}

fn range(s: &Spanned<String>, p: &mut Problems<'_>) -> Option<Option<usize>> {
    let v = s.get_ref();
    parse_range(v).or_else(|| {
        p.at(
            s.span().start,
            format!(
                "range \"{v}\": expected one of {} (creep, low, middle, high) or none",
                RANGE_NAMES.join(", ")
            ),
        );
        None
    })
}

fn initial(raw: Option<&RawInitial>, p: &mut Problems<'_>) -> Option<TractorInitial> {
    let mut out = TractorInitial::default();
    let Some(raw) = raw else { return Some(out) };
    let mut ok = true;
    let mut num = |key: &str, v: &Option<Spanned<f64>>, slot: &mut f64, lo: f64, hi: f64| {
        if let Some(v) = v {
            match p.number(key, v, |x| (lo..=hi).contains(&x), &format!("{lo} to {hi}")) {
                Some(x) => *slot = x,
                None => ok = false,
            }
        }
    };
    num(
        "engine_target_rpm",
        &raw.engine_target_rpm,
        &mut out.engine_target_rpm,
        0.0,
        3000.0,
    );
    num("grade_pct", &raw.grade_pct, &mut out.grade_pct, -60.0, 60.0);
    num(
        "work_force_kn",
        &raw.work_force_kn,
        &mut out.work_force_kn,
        0.0,
        200.0,
    );
    num("brake_nm", &raw.brake_nm, &mut out.brake_nm, 0.0, 500_000.0);
    if let Some(s) = &raw.shuttle {
        match shuttle(s, p) {
            Some(v) => out.shuttle = v,
            None => ok = false,
        }
    }
    if let Some(s) = &raw.range {
        match range(s, p) {
            Some(v) => out.range = v,
            None => ok = false,
        }
    }
    if let Some(s) = &raw.engine {
        match s.get_ref().as_str() {
            "running" => out.engine_running = true,
            "stopped" => out.engine_running = false,
            other => {
                p.at(
                    s.span().start,
                    format!("engine \"{other}\": expected \"running\" or \"stopped\""),
                );
                ok = false;
            }
        }
    }
    ok.then_some(out)
}

/// An event's value: a number in `lo..=hi`, or one of the words `input` takes.
fn input(set: &str, v: &Spanned<toml::Value>, p: &mut Problems<'_>) -> Option<TractorInput> {
    let at = v.span().start;
    let number = |lo: f64, hi: f64, p: &mut Problems<'_>| -> Option<f64> {
        let x = match v.get_ref() {
            toml::Value::Integer(i) => *i as f64,
            toml::Value::Float(f) => *f,
            other => {
                p.at(
                    at,
                    format!("`{set}` takes a number, got {}", other.type_str()),
                );
                return None;
            }
        };
        if x.is_finite() && (lo..=hi).contains(&x) {
            Some(x)
        } else {
            p.at(at, format!("`{set}` = {x}: expected {lo} to {hi}"));
            None
        }
    };
    let word = |p: &mut Problems<'_>| -> Option<Spanned<String>> {
        match v.get_ref() {
            toml::Value::String(s) => Some(Spanned::new(v.span(), s.clone())),
            other => {
                p.at(
                    at,
                    format!("`{set}` takes a word, got {}", other.type_str()),
                );
                None
            }
        }
    };
    Some(match set {
        "engine_target_rpm" => TractorInput::EngineTargetRpm(number(0.0, 3000.0, p)?),
        "grade_pct" => TractorInput::GradePct(number(-60.0, 60.0, p)?),
        "work_force_kn" => TractorInput::WorkForceKn(number(0.0, 200.0, p)?),
        "brake_nm" => TractorInput::BrakeNm(number(0.0, 500_000.0, p)?),
        "shuttle" => TractorInput::Shuttle(shuttle(&word(p)?, p)?),
        "range" => TractorInput::Range(range(&word(p)?, p)?),
        "key" => match word(p)?.get_ref().as_str() {
            "start" => TractorInput::Key { start: true },
            "on" => TractorInput::Key { start: false },
            other => {
                p.at(
                    at,
                    format!("key \"{other}\": expected \"start\" (held) or \"on\""),
                );
                return None;
            }
        },
        "shift" => match word(p)?.get_ref().as_str() {
            "up" => TractorInput::Shift { up: true },
            "down" => TractorInput::Shift { up: false },
            other => {
                p.at(
                    at,
                    format!("shift \"{other}\": expected \"up\" or \"down\""),
                );
                return None;
            }
        },
        _ => unreachable!("the input name is checked first"),
    })
}

fn timeline(
    raw: &[Spanned<RawEvent>],
    duration_s: Option<f64>,
    p: &mut Problems<'_>,
) -> Vec<TractorEvent> {
    let mut out = Vec::new();
    for e in raw {
        let e = e.get_ref();
        let set = e.set.get_ref().as_str();
        if !INPUTS.contains(&set) {
            p.at(
                e.set.span().start,
                format!(
                    "`set` = \"{set}\" is not a tractor input; expected one of: {}{}",
                    INPUTS.join(", "),
                    did_you_mean(set, INPUTS.iter().copied())
                ),
            );
            continue;
        }
        let end = duration_s.unwrap_or(f64::INFINITY);
        let Some(at_s) = p.number(
            "at_s",
            &e.at_s,
            |t| t >= 0.0 && t < end,
            "a time from 0 to before the case's end",
        ) else {
            continue;
        };
        let Some(input) = input(set, &e.value, p) else {
            continue;
        };
        let (every_s, count) = match (&e.every_s, &e.count) {
            (None, None) => (0.0, 1),
            (Some(every), Some(count)) => {
                // A button press is read once per TCU task: presses closer than a task apart
                // would merge.
                let least = if set == "shift" { 0.01 } else { 0.0 };
                let every_s = p.number(
                    "every_s",
                    every,
                    |x| x > 0.0 && x >= least,
                    "a period above 0 s (for presses, at least the TCU's 10 ms task)",
                );
                let n = *count.get_ref();
                if !(1..=MAX_EVENTS as i64).contains(&n) {
                    p.at(
                        count.span().start,
                        format!("`count` = {n}: expected 1 to {MAX_EVENTS}"),
                    );
                    continue;
                }
                let Some(every_s) = every_s else { continue };
                (every_s, n as usize)
            }
            (Some(s), None) => {
                p.at(s.span().start, "`every_s` needs `count` (how many times)");
                continue;
            }
            (None, Some(c)) => {
                p.at(c.span().start, "`count` needs `every_s` (how often)");
                continue;
            }
        };
        for k in 0..count {
            let t = at_s + every_s * k as f64;
            if t >= end {
                p.at(
                    e.at_s.span().start,
                    format!(
                        "the event's repetition {} at {t} s is past the case's end ({end} s)",
                        k + 1
                    ),
                );
                break;
            }
            out.push(TractorEvent { at_s: t, input });
        }
        if out.len() > MAX_EVENTS {
            p.at(
                e.at_s.span().start,
                format!("more than {MAX_EVENTS} events"),
            );
            break;
        }
    }
    out.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    out
}

fn pin(s: &Spanned<String>, key: &str, p: &mut Problems<'_>) -> Option<TractorPin> {
    let name = s.get_ref().as_str();
    TractorPin::parse(name).or_else(|| {
        let names: Vec<&str> = TractorPin::ALL.iter().map(|p| p.name()).collect();
        p.at(
            s.span().start + 1,
            format!(
                "`{key}` = \"{name}\" is not a pin of the tractor's box; expected one of: {}{}",
                names.join(", "),
                did_you_mean(name, names.iter().copied())
            ),
        );
        None
    })
}

fn fault(
    f: &Spanned<RawFault>,
    duration_s: Option<f64>,
    p: &mut Problems<'_>,
) -> Option<TractorFault> {
    let at = f.span().start;
    let f = f.get_ref();
    let on = pin(&f.pin, "pin", p);
    let kind = match f.kind.get_ref().as_str() {
        "open" => Some(TractorFaultKind::Open),
        "short_to_ground" => Some(TractorFaultKind::ShortToGround),
        "short_to_battery" => Some(TractorFaultKind::ShortToBattery),
        "pin_to_pin" => match &f.to {
            Some(to) => pin(to, "to", p).map(TractorFaultKind::PinToPin),
            None => {
                p.at(
                    f.kind.span().start,
                    "`pin_to_pin` needs `to` (the other pin)",
                );
                None
            }
        },
        other => {
            let names = fault_injection::FaultKind::NAMES;
            p.at(
                f.kind.span().start + 1,
                format!(
                    "`kind` = \"{other}\" is not a fault; expected one of: {}{}",
                    names.join(", "),
                    did_you_mean(other, names.iter().copied())
                ),
            );
            None
        }
    };
    if let (Some(to), false) = (&f.to, f.kind.get_ref() == "pin_to_pin") {
        p.at(
            to.span().start,
            "`to` only applies to `kind = \"pin_to_pin\"`",
        );
        return None;
    }
    let from_s = *f.from_s.get_ref();
    if duration_s.is_some_and(|d| from_s >= d) {
        p.at(
            f.from_s.span().start,
            format!("`from_s` = {from_s} is not before the end of the case"),
        );
        return None;
    }
    let pattern = match (
        f.period_s.is_some() || f.on_s.is_some(),
        f.duty.is_some() || f.slot_s.is_some() || f.seed.is_some(),
    ) {
        (false, false) => Pattern::Steady,
        (true, false) => match (f.period_s, f.on_s) {
            (Some(period_s), Some(on_s)) => Pattern::Periodic { period_s, on_s },
            _ => {
                p.at(at, "a periodic contact needs `period_s` and `on_s`");
                return None;
            }
        },
        (false, true) => match (f.duty, f.seed) {
            (Some(duty), Some(seed)) => Pattern::Chatter {
                slot_s: f.slot_s.unwrap_or(0.005),
                duty,
                seed,
            },
            _ => {
                p.at(
                    at,
                    "a chattering contact needs `duty` and `seed` (`slot_s` is optional)",
                );
                return None;
            }
        },
        (true, true) => {
            p.at(
                at,
                "a fault is periodic (`period_s`, `on_s`) or chattering (`duty`, `seed`, \
                 `slot_s`), not both",
            );
            return None;
        }
    };
    let fault = TractorFault {
        pin: on?,
        kind: kind?,
        from_s,
        until_s: f.until_s.as_ref().map_or(f64::INFINITY, |u| *u.get_ref()),
        pattern,
    };
    if let Some(problem) = fault.problem() {
        p.at(
            at,
            format!("[[fault]] on `{}`: {problem}", fault.pin.name()),
        );
        return None;
    }
    Some(fault)
}

fn window(
    w: Option<[f64; 2]>,
    at: usize,
    duration_s: Option<f64>,
    p: &mut Problems<'_>,
) -> Option<Option<(f64, f64)>> {
    let end = duration_s.unwrap_or(f64::INFINITY);
    match w {
        None => Some(None),
        Some([a, b]) if a.is_finite() && b.is_finite() && 0.0 <= a && a < b && b <= end => {
            Some(Some((a, b)))
        }
        Some([a, b]) => {
            p.at(
                at,
                format!(
                    "`window_s` = [{a}, {b}]: expected [from, to] with 0 <= from < to <= the \
                     case's duration ({end} s)"
                ),
            );
            None
        }
    }
}

fn check(
    c: &Spanned<RawTable>,
    duration_s: Option<f64>,
    p: &mut Problems<'_>,
) -> Option<TractorCheck> {
    let at = c.span().start;
    // A problem with one key's value is placed at the value; one with the table (a key
    // missing, one too many) at the table.
    let key_at = |key: &str| c.get_ref().get(key).map_or(at, |v| v.span().start);
    let table: toml::Table = c
        .get_ref()
        .iter()
        .map(|(k, v)| (k.clone(), v.get_ref().clone()))
        .collect();
    let kind_name = table.get("kind").and_then(|k| k.as_str());
    if let Some(k) = kind_name {
        if !TractorCheckKind::NAMES.contains(&k) {
            p.at(
                key_at("kind"),
                format!(
                    "[[check]] kind \"{k}\" is not a tractor check; expected one of: {}{}",
                    TractorCheckKind::NAMES.join(", "),
                    did_you_mean(k, TractorCheckKind::NAMES.iter().copied())
                ),
            );
            return None;
        }
    }
    let raw: RawCheck = match toml::Value::Table(table.clone()).try_into() {
        Ok(r) => r,
        Err(e) => {
            let what = kind_name.map_or("[[check]]".to_string(), |k| {
                format!("[[check]] of kind `{k}`")
            });
            p.at(at, format!("{what}: {}", e.message().trim()));
            return None;
        }
    };
    let positive = |key: &str, x: f64, p: &mut Problems<'_>| -> Option<f64> {
        if x.is_finite() && x > 0.0 {
            Some(x)
        } else {
            p.at(
                key_at(key),
                format!("`{key}` = {x}: expected a number above 0"),
            );
            None
        }
    };
    let gear = |g: u8, p: &mut Problems<'_>| -> Option<u8> {
        if (1..=8).contains(&g) {
            Some(g)
        } else {
            p.at(
                key_at("gear"),
                format!("`gear` = {g}: expected a main gear, 1 to 8"),
            );
            None
        }
    };
    let (name, kind) = match raw {
        RawCheck::RatioInGear {
            name,
            tolerance_pct,
        } => (
            name,
            TractorCheckKind::RatioInGear {
                tolerance_pct: positive("tolerance_pct", tolerance_pct, p)?,
            },
        ),
        RawCheck::VehicleSpeedInGear {
            name,
            tolerance_pct,
        } => (
            name,
            TractorCheckKind::VehicleSpeedInGear {
                tolerance_pct: positive("tolerance_pct", tolerance_pct, p)?,
            },
        ),
        RawCheck::EngineRecovery {
            name,
            within_s,
            band_pct,
        } => (
            name,
            TractorCheckKind::EngineRecovery {
                within_s: positive("within_s", within_s, p)?,
                band_pct: positive("band_pct", band_pct, p)?,
            },
        ),
        RawCheck::PreselectBeforeHandover { name } => {
            (name, TractorCheckKind::PreselectBeforeHandover)
        }
        RawCheck::ShiftTime { name, max_s } => (
            name,
            TractorCheckKind::ShiftTime {
                max_s: positive("max_s", max_s, p)?,
            },
        ),
        RawCheck::SynchronizationTime { name, max_s } => (
            name,
            TractorCheckKind::SynchronizationTime {
                max_s: positive("max_s", max_s, p)?,
            },
        ),
        RawCheck::SleeveBlocked {
            name,
            expect,
            hold_s,
        } => (
            name,
            TractorCheckKind::SleeveBlocked {
                expect,
                hold_s: positive("hold_s", hold_s, p)?,
            },
        ),
        RawCheck::PeakAccel {
            name,
            max_mps2,
            window_s,
        } => (
            name,
            TractorCheckKind::PeakAccel {
                max_mps2: positive("max_mps2", max_mps2, p)?,
                window_s: window(window_s, key_at("window_s"), duration_s, p)?,
            },
        ),
        RawCheck::ShiftShock {
            name,
            max_mps2,
            rising_with_gear,
        } => (
            name,
            TractorCheckKind::ShiftShock {
                max_mps2: positive("max_mps2", max_mps2, p)?,
                rising_with_gear,
            },
        ),
        RawCheck::GearReached { name, gear: g } => {
            (name, TractorCheckKind::GearReached { gear: gear(g, p)? })
        }
        RawCheck::FinalGear { name, gear: g } => {
            (name, TractorCheckKind::FinalGear { gear: gear(g, p)? })
        }
        RawCheck::Signal {
            name,
            signal,
            min,
            max,
            mode,
            window_s,
        } => {
            let Some(id) = tractor_signal(&signal) else {
                let names: Vec<&str> = TRACTOR_SIGNALS.iter().map(|s| s.name).collect();
                p.at(
                    key_at("signal"),
                    format!(
                        "`signal` = \"{signal}\" is not a tractor signal; expected one of: {}{}",
                        names.join(", "),
                        did_you_mean(&signal, names.iter().copied())
                    ),
                );
                return None;
            };
            let mode = match mode.as_str() {
                "always" => Mode::Always,
                "ever" => Mode::Ever,
                other => {
                    p.at(
                        key_at("mode"),
                        format!("`mode` = \"{other}\": expected \"always\" or \"ever\""),
                    );
                    return None;
                }
            };
            if min.iter().chain(&max).any(|v| !v.is_finite()) {
                let bad = if min.is_some_and(|v| !v.is_finite()) {
                    "min"
                } else {
                    "max"
                };
                p.at(key_at(bad), "`min` and `max` must be finite numbers");
                return None;
            }
            if min.is_none() && max.is_none() {
                p.at(at, "a `signal` check needs `min`, `max` or both");
                return None;
            }
            if let (Some(lo), Some(hi)) = (min, max) {
                if lo > hi {
                    p.at(key_at("min"), format!("`min` = {lo} is above `max` = {hi}"));
                    return None;
                }
            }
            (
                name,
                TractorCheckKind::Signal {
                    signal: id,
                    min,
                    max,
                    mode,
                    window_s: window(window_s, key_at("window_s"), duration_s, p)?,
                },
            )
        }
    };
    if name.trim().is_empty() {
        p.at(
            at,
            "[[check]] `name` is empty: expected what the check holds",
        );
        return None;
    }
    Some(TractorCheck { name, kind })
}
