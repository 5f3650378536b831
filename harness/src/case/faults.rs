//! `[[fault]]` entries: electrical faults on the break-out box. Each names a `pin`, a `kind`
//! (`open`, `short_to_ground`, `short_to_battery`, `pin_to_pin` with `to`), when it acts
//! (`from_s`, optional `until_s`) and, optionally, how its contact switches: `period_s` with
//! `on_s` (made for `on_s` of every period), or `duty` with `seed` and optional `slot_s`
//! (a loose contact chattering at random, 5 ms slots by default).

use fault_injection::{Fault, FaultKind, Pattern, Pin};

use crate::case::raw::{RawFault, SStr};
use crate::case::resolve::Ctx;
use crate::case::section::Section;
use crate::case::suggest;

type Entry = Section<RawFault>;

/// Default chatter slot, s.
const CHATTER_SLOT_S: f64 = 0.005;

fn pin(s: &SStr, key: &str, ctx: &mut Ctx<'_, '_>) -> Option<Pin> {
    let name = s.get_ref().as_str();
    Pin::parse(name).or_else(|| {
        let names: Vec<&str> = Pin::ALL.iter().map(|p| p.name()).collect();
        ctx.err(
            &s.span(),
            format!(
                "`{key}` = \"{name}\" is not a break-out box pin; expected one of: {}{}",
                names.join(", "),
                suggest::did_you_mean(name, names.iter().copied())
            ),
        );
        None
    })
}

/// One validated fault; `None` after reporting.
pub(crate) fn fault(
    entry: &Entry,
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Option<Fault> {
    let raw = &entry.raw;
    let pin_s = entry.require(ctx.diag, "pin", &raw.pin, "");
    let kind_s = entry.require(ctx.diag, "kind", &raw.kind, "");
    let from = entry.require(ctx.diag, "from_s", &raw.from_s, "");
    let on_pin = pin_s.and_then(|p| pin(p, "pin", ctx));
    let from_s = from.and_then(|n| ctx.non_negative("from_s", n));
    let until_s = match &raw.until_s {
        Some(n) => Some(ctx.positive("until_s", n)?),
        None => Some(f64::INFINITY),
    };
    if let (Some(f), Some(d), Some(n)) = (from_s, duration_s, from) {
        if f >= d {
            ctx.err(
                &n.span(),
                format!("`from_s` = {f} is not before the end of the case (duration_s = {d})"),
            );
            return None;
        }
    }
    let kind = match kind_s.map(|k| k.get_ref().as_str()) {
        Some("open") => Some(FaultKind::Open),
        Some("short_to_ground") => Some(FaultKind::ShortToGround),
        Some("short_to_battery") => Some(FaultKind::ShortToBattery),
        Some("pin_to_pin") => {
            let to = entry.require(ctx.diag, "to", &raw.to, " (the other pin of `pin_to_pin`)");
            to.and_then(|t| pin(t, "to", ctx)).map(FaultKind::PinToPin)
        }
        Some(other) => {
            let k = kind_s.expect("present");
            ctx.err(
                &k.span(),
                format!(
                    "`kind` = \"{other}\" is not a fault; expected one of: {}{}",
                    FaultKind::NAMES.join(", "),
                    suggest::did_you_mean(other, FaultKind::NAMES.iter().copied())
                ),
            );
            None
        }
        None => None,
    };
    if raw.to.is_some() && !matches!(kind, Some(FaultKind::PinToPin(_))) && kind.is_some() {
        ctx.err(
            &entry.key_span("to"),
            "`to` only applies to `kind = \"pin_to_pin\"`",
        );
        return None;
    }
    let pattern = pattern(entry, ctx)?;
    let fault = Fault {
        pin: on_pin?,
        kind: kind?,
        from_s: from_s?,
        until_s: until_s?,
        pattern,
    };
    if let Some(problem) = fault.problem() {
        ctx.err(&entry.span, format!("{}: {problem}", entry.label));
        return None;
    }
    Some(fault)
}

fn pattern(entry: &Entry, ctx: &mut Ctx<'_, '_>) -> Option<Pattern> {
    let raw = &entry.raw;
    let periodic = raw.period_s.is_some() || raw.on_s.is_some();
    let chatter = raw.duty.is_some() || raw.seed.is_some() || raw.slot_s.is_some();
    match (periodic, chatter) {
        (false, false) => Some(Pattern::Steady),
        (true, true) => {
            ctx.err(
                &entry.span,
                format!(
                    "{} mixes a periodic contact (`period_s`, `on_s`) with a chattering one (`duty`, `seed`, `slot_s`); give one",
                    entry.label
                ),
            );
            None
        }
        (true, false) => {
            let note = " (a periodic contact needs `period_s` and `on_s`)";
            let p = entry.require(ctx.diag, "period_s", &raw.period_s, note);
            let o = entry.require(ctx.diag, "on_s", &raw.on_s, note);
            let period_s = ctx.positive("period_s", p?)?;
            let on_s = ctx.positive("on_s", o?)?;
            Some(Pattern::Periodic { period_s, on_s })
        }
        (false, true) => {
            let note = " (a chattering contact needs `duty` and an explicit `seed`)";
            let d = entry.require(ctx.diag, "duty", &raw.duty, note);
            let s = entry.require(ctx.diag, "seed", &raw.seed, note);
            let duty = ctx.above_up_to("duty", d?, 0.0, 1.0)?;
            let seed = ctx.integer("seed", s?, 0, i64::MAX)? as u64;
            let slot_s = match &raw.slot_s {
                Some(n) => ctx.positive("slot_s", n)?,
                None => CHATTER_SLOT_S,
            };
            Some(Pattern::Chatter { slot_s, duty, seed })
        }
    }
}
