//! Building each kind's [`CheckKind`] from the raw check at one matrix point: required keys,
//! shift selection, windows, phase order and unit conversion.

use super::kinds::{Kind, KindDef};
use crate::case::inputs::rpm_to_rad_s;
use crate::case::model::{BoundMode, CheckKind, Phase, PhaseWindow, ShiftSel, Window};
use crate::case::raw::{RawCheck, SNum, SNumList, SStr};
use crate::case::resolve::{Ctx, Val};
use crate::case::section::Section;
use crate::case::suggest;
use crate::signals::{signal_by_name, SIGNALS};

type Check = Section<RawCheck>;

/// Required-key lookups that name the kind in their error.
struct Need<'c> {
    check: &'c Check,
    note: String,
}

impl<'c> Need<'c> {
    fn get<'r, V>(&self, ctx: &mut Ctx<'_, '_>, key: &str, field: &'r Option<V>) -> Option<&'r V> {
        self.check.require(ctx.diag, key, field, &self.note)
    }
}

/// The kind-specific part of a check; `None` after reporting.
pub(super) fn kind(
    def: &KindDef,
    check: &Check,
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Option<CheckKind> {
    let raw = &check.raw;
    let need = Need {
        check,
        note: format!(" (for kind `{}`)", def.name),
    };
    let window = |ctx: &mut Ctx<'_, '_>| optional_window(&raw.window_s, ctx, duration_s);
    Some(match def.kind {
        Kind::ShiftOccurs => {
            let shift = shift(&need, ctx);
            let window = need
                .get(ctx, "window_s", &raw.window_s)
                .and_then(|w| ctx.window("window_s", w, duration_s));
            CheckKind::ShiftOccurs {
                shift: shift?,
                window: window?,
            }
        }
        Kind::ShiftTime => {
            let shift = shift(&need, ctx);
            let max_s = required(&need, ctx, "max_s", &raw.max_s, |c, k, n| c.positive(k, n));
            CheckKind::ShiftTime {
                shift: shift?,
                max_s: max_s?,
            }
        }
        Kind::Phases => {
            let shift = shift(&need, ctx);
            let (order, windows) = phases(check, ctx)?;
            CheckKind::Phases {
                shift: shift?,
                order,
                windows,
            }
        }
        Kind::PhaseAgreement => {
            let shift = shift(&need, ctx);
            let ms = required(&need, ctx, "tolerance_ms", &raw.tolerance_ms, |c, k, n| {
                c.positive(k, n)
            });
            CheckKind::PhaseAgreement {
                shift: shift?,
                tolerance_s: ms? / 1000.0,
            }
        }
        Kind::SpeedRatio => {
            let pct = need
                .get(ctx, "tolerance_pct", &raw.tolerance_pct)
                .and_then(|n| ctx.above_up_to("tolerance_pct", n, 0.0, 50.0));
            let window = window(ctx);
            let min_toss_rpm = raw
                .min_toss_rpm
                .as_ref()
                .map_or(Some(200.0), |n| ctx.non_negative("min_toss_rpm", n));
            CheckKind::SpeedRatio {
                window: window?,
                tolerance_frac: pct? / 100.0,
                min_toss_rad_s: rpm_to_rad_s(min_toss_rpm?),
            }
        }
        Kind::Flare => {
            let shift = optional_shift(&need, ctx);
            let rpm = required(&need, ctx, "max_rpm", &raw.max_rpm, |c, k, n| {
                c.non_negative(k, n)
            });
            CheckKind::Flare {
                shift: shift?,
                max_rad_s: rpm_to_rad_s(rpm?),
            }
        }
        Kind::TieUp => {
            let shift = optional_shift(&need, ctx);
            let max_nm = required(&need, ctx, "max_nm", &raw.max_nm, |c, k, n| {
                c.non_negative(k, n)
            });
            CheckKind::TieUp {
                shift: shift?,
                max_nm: max_nm?,
            }
        }
        Kind::PeakJerk => {
            let max = required(&need, ctx, "max_mps3", &raw.max_mps3, |c, k, n| {
                c.positive(k, n)
            });
            let window = window(ctx);
            CheckKind::PeakJerk {
                window: window?,
                max_mps3: max?,
            }
        }
        Kind::PeakAccel => {
            let max = required(&need, ctx, "max_mps2", &raw.max_mps2, |c, k, n| {
                c.positive(k, n)
            });
            let window = window(ctx);
            CheckKind::PeakAccel {
                window: window?,
                max_mps2: max?,
            }
        }
        Kind::FinalGear => {
            let gear = need.get(ctx, "gear", &raw.gear)?;
            CheckKind::FinalGear {
                gear: ctx.gear("gear", gear)?,
            }
        }
        Kind::Signal => bounds(&need, ctx, duration_s)?,
        Kind::ShiftSpeed => {
            let shift = shift(&need, ctx);
            let (min, max) = pair(
                &need,
                ctx,
                ("min_kph", &raw.min_kph),
                ("max_kph", &raw.max_kph),
                true,
            )?;
            CheckKind::ShiftSpeed {
                shift: shift?,
                min_mps: min.map(|v| v / 3.6),
                max_mps: max.map(|v| v / 3.6),
            }
        }
        Kind::RatioProgress => {
            let shift = optional_shift(&need, ctx);
            let pct = required(
                &need,
                ctx,
                "max_reversal_pct",
                &raw.max_reversal_pct,
                |c, k, n| c.non_negative(k, n),
            );
            CheckKind::RatioProgress {
                shift: shift?,
                max_reversal_frac: pct? / 100.0,
            }
        }
        Kind::TorqueExcursion => {
            let shift = optional_shift(&need, ctx);
            let (swell, dip) = pair(
                &need,
                ctx,
                ("max_swell_pct", &raw.max_swell_pct),
                ("max_dip_pct", &raw.max_dip_pct),
                false,
            )?;
            CheckKind::TorqueExcursion {
                shift: shift?,
                max_swell_frac: swell.map(|v| v / 100.0),
                max_dip_frac: dip.map(|v| v / 100.0),
            }
        }
        Kind::Dtc => {
            let code = need
                .get(ctx, "code", &raw.code)
                .and_then(|c| dtc_code(c, ctx));
            let set = raw.set.as_ref().is_none_or(|s| *s.get_ref());
            let window = window(ctx);
            CheckKind::Dtc {
                code: code?,
                set,
                window: window?,
            }
        }
    })
}

/// A DTC of the bench's vocabulary, `unlisted` (one outside it), or `any`.
fn dtc_code(c: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<Option<&'static str>> {
    let name = c.get_ref().as_str();
    if name == "any" {
        return Some(None);
    }
    if name == contract::dtc::UNLISTED {
        return Some(Some(contract::dtc::UNLISTED));
    }
    match contract::dtc::DTCS.iter().find(|d| d.code == name) {
        Some(d) => Some(Some(d.code)),
        None => {
            let codes: Vec<&str> = contract::dtc::DTCS.iter().map(|d| d.code).collect();
            ctx.err(
                &c.span(),
                format!(
                    "`code` = \"{name}\" is not a DTC of the bench's vocabulary; expected `any`, `unlisted` (a DTC outside it, read over UDS) or one of: {}{}",
                    codes.join(", "),
                    suggest::did_you_mean(name, codes.iter().copied())
                ),
            );
            None
        }
    }
}

/// Two optional non-negative numbers of which at least one is given; with `ordered`, the
/// first no greater than the second (a band).
fn pair(
    need: &Need<'_>,
    ctx: &mut Ctx<'_, '_>,
    a: (&str, &Option<SNum>),
    b: (&str, &Option<SNum>),
    ordered: bool,
) -> Option<(Option<f64>, Option<f64>)> {
    let check = need.check;
    if a.1.is_none() && b.1.is_none() {
        ctx.err(
            &check.span,
            format!("{} needs `{}`, `{}` or both", check.label, a.0, b.0),
        );
        return None;
    }
    let x = a.1.as_ref().map(|n| ctx.non_negative(a.0, n));
    let y = b.1.as_ref().map(|n| ctx.non_negative(b.0, n));
    if matches!(x, Some(None)) || matches!(y, Some(None)) {
        return None;
    }
    let (x, y) = (x.flatten(), y.flatten());
    if let (true, Some(lo), Some(hi)) = (ordered, x, y) {
        if lo > hi {
            ctx.err(
                &check.key_span(b.0),
                format!("`{}` = {lo} is greater than `{}` = {hi}", a.0, b.0),
            );
            return None;
        }
    }
    Some((x, y))
}

/// A required number checked by `rule` (one of the [`Ctx`] range methods).
fn required(
    need: &Need<'_>,
    ctx: &mut Ctx<'_, '_>,
    key: &str,
    field: &Option<SNum>,
    rule: impl FnOnce(&mut Ctx<'_, '_>, &str, &SNum) -> Option<f64>,
) -> Option<f64> {
    let n = need.get(ctx, key, field)?;
    rule(ctx, key, n)
}

/// `Some(None)` when absent, `None` when invalid.
fn optional_window(
    field: &Option<SNumList>,
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Option<Option<Window>> {
    match field {
        None => Some(None),
        Some(list) => ctx.window("window_s", list, duration_s).map(Some),
    }
}

/// `from`, `to` (required, different) and `occurrence` (default 1).
fn shift(need: &Need<'_>, ctx: &mut Ctx<'_, '_>) -> Option<ShiftSel> {
    let raw = &need.check.raw;
    let from = need
        .get(ctx, "from", &raw.from)
        .and_then(|g| ctx.gear("from", g));
    let to_field = need.get(ctx, "to", &raw.to);
    let to = to_field.and_then(|g| ctx.gear("to", g));
    let occurrence = raw
        .occurrence
        .as_ref()
        .map_or(Some(1), |n| ctx.count("occurrence", n));
    let (from, to) = (from?, to?);
    if from == to {
        if let Some(field) = to_field {
            ctx.err(
                &field.span(),
                format!("`from` and `to` are the same gear ({from}); a shift changes gear"),
            );
        }
        return None;
    }
    Some(ShiftSel {
        from,
        to,
        occurrence: occurrence?,
    })
}

/// Both `from` and `to`, or neither (every shift); `None` when invalid.
fn optional_shift(need: &Need<'_>, ctx: &mut Ctx<'_, '_>) -> Option<Option<ShiftSel>> {
    let check = need.check;
    match (&check.raw.from, &check.raw.to) {
        (Some(_), Some(_)) => shift(need, ctx).map(Some),
        (None, None) if check.raw.occurrence.is_some() => {
            ctx.err(
                &check.key_span("occurrence"),
                "`occurrence` needs `from` and `to`",
            );
            None
        }
        (None, None) => Some(None),
        (Some(_), None) | (None, Some(_)) => {
            let given = if check.raw.from.is_some() {
                "from"
            } else {
                "to"
            };
            ctx.err(
                &check.key_span(given),
                "give both `from` and `to`, or neither to check every shift",
            );
            None
        }
    }
}

const PHASES: [(Phase, &str); 4] = [
    (Phase::Fill, "fill_s"),
    (Phase::Torque, "torque_s"),
    (Phase::Inertia, "inertia_s"),
    (Phase::End, "end_s"),
];

/// `order` (default all four) and the duration windows given for phases in it.
fn phases(check: &Check, ctx: &mut Ctx<'_, '_>) -> Option<(Vec<Phase>, Vec<PhaseWindow>)> {
    let raw = &check.raw;
    let order = match &raw.order {
        None => Some(PHASES.iter().map(|(p, _)| *p).collect()),
        Some(list) => phase_order(list.get_ref(), &list.span(), ctx),
    };
    let fields = [&raw.fill_s, &raw.torque_s, &raw.inertia_s, &raw.end_s];
    let mut ok = true;
    let mut windows = Vec::new();
    for ((phase, key), field) in PHASES.iter().zip(fields) {
        let Some(list) = field else {
            continue;
        };
        if order
            .as_ref()
            .is_some_and(|o: &Vec<Phase>| !o.contains(phase))
        {
            ok = false;
            ctx.err(
                &check.key_span(key),
                format!(
                    "`{key}` is given but phase `{}` is not in `order`",
                    phase.name()
                ),
            );
            continue;
        }
        match phase_window(key, list, ctx) {
            Some((min_s, max_s)) => windows.push(PhaseWindow {
                phase: *phase,
                min_s,
                max_s,
            }),
            None => ok = false,
        }
    }
    Some((order?, windows)).filter(|_| ok)
}

fn phase_order(
    items: &[SStr],
    span: &crate::case::error::Span,
    ctx: &mut Ctx<'_, '_>,
) -> Option<Vec<Phase>> {
    if items.is_empty() {
        ctx.err(span, "`order` must name at least one phase");
        return None;
    }
    let names = || PHASES.iter().map(|(p, _)| p.name());
    let mut order = Vec::new();
    let mut ok = true;
    for item in items {
        match PHASES.iter().find(|(p, _)| p.name() == item.get_ref()) {
            Some((phase, _)) if order.contains(phase) => {
                ok = false;
                ctx.err(
                    &item.span(),
                    format!("phase `{}` appears twice in `order`", item.get_ref()),
                );
            }
            Some((phase, _)) => order.push(*phase),
            None => {
                ok = false;
                ctx.err(
                    &item.span(),
                    format!(
                        "unknown phase `{}` in `order`; expected one of: {}{}",
                        item.get_ref(),
                        names().collect::<Vec<_>>().join(", "),
                        suggest::did_you_mean(item.get_ref(), names())
                    ),
                );
            }
        }
    }
    ok.then_some(order)
}

/// A phase duration window `[min, max]` with `0 <= min <= max`.
fn phase_window(key: &str, list: &SNumList, ctx: &mut Ctx<'_, '_>) -> Option<(f64, f64)> {
    let (min, max) = ctx.pair(key, list)?;
    if min.v >= 0.0 && min.v <= max.v {
        return Some((min.v, max.v));
    }
    let message = format!(
        "impossible phase window `{key}` = [{}, {}]: needs 0 <= min <= max",
        min.v, max.v
    );
    ctx.err_vals(&list.span(), &[&min, &max], message);
    None
}

/// `kind = "signal"`: a registry signal, `min` and/or `max`, a mode and an optional window.
fn bounds(need: &Need<'_>, ctx: &mut Ctx<'_, '_>, duration_s: Option<f64>) -> Option<CheckKind> {
    let check = need.check;
    let raw = &check.raw;
    let signal = need.get(ctx, "signal", &raw.signal).and_then(|s| {
        let id = signal_by_name(s.get_ref());
        if id.is_none() {
            ctx.err(
                &s.span(),
                format!(
                    "unknown signal `{}`{}",
                    s.get_ref(),
                    suggest::did_you_mean(s.get_ref(), SIGNALS.iter().map(|d| d.name))
                ),
            );
        }
        id
    });
    if raw.min.is_none() && raw.max.is_none() {
        ctx.err(
            &check.span,
            format!("{} needs `min`, `max` or both", check.label),
        );
    }
    let min: Option<Option<Val>> = raw.min.as_ref().map(|n| ctx.num(n));
    let max: Option<Option<Val>> = raw.max.as_ref().map(|n| ctx.num(n));
    let mut ok = !matches!(min, Some(None)) && !matches!(max, Some(None));
    if let (Some(Some(lo)), Some(Some(hi))) = (&min, &max) {
        if lo.v > hi.v {
            ok = false;
            let message = format!("`min` = {} is greater than `max` = {}", lo.v, hi.v);
            ctx.err_vals(&hi.span, &[lo, hi], message);
        }
    }
    let mode = need.get(ctx, "mode", &raw.mode).and_then(|m| mode(m, ctx));
    let window = optional_window(&raw.window_s, ctx, duration_s);
    if !ok || (raw.min.is_none() && raw.max.is_none()) {
        return None;
    }
    Some(CheckKind::Bounds {
        signal: signal?,
        min: min.flatten().map(|v| v.v),
        max: max.flatten().map(|v| v.v),
        mode: mode?,
        window: window?,
    })
}

fn mode(mode: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<BoundMode> {
    const MODES: [(&str, BoundMode); 3] = [
        ("always", BoundMode::Always),
        ("eventually", BoundMode::Eventually),
        ("never", BoundMode::Never),
    ];
    let found = MODES.iter().find(|(n, _)| *n == mode.get_ref());
    if found.is_none() {
        ctx.err(
            &mode.span(),
            format!(
                "unknown mode `{}`; expected one of: always, eventually, never{}",
                mode.get_ref(),
                suggest::did_you_mean(mode.get_ref(), MODES.iter().map(|(n, _)| *n))
            ),
        );
    }
    found.map(|(_, m)| *m)
}
