//! `[[timeline]]` entries: exactly one trigger (`at_s` or `when` + `delay_s`) and exactly one
//! action (`set`, `ramp`, `profile`, `lever`, `engine`) with its parameters.

use crate::case::expr::Expr;
use crate::case::inputs::{self, InputDef};
use crate::case::model::{Action, TimelineEvent, Trigger, UdsAction};
use crate::case::raw::{RawEvent, SNum, SStr};
use crate::case::resolve::Ctx;
use crate::case::section::Section;
use crate::case::suggest;

type Entry = Section<RawEvent>;

/// One validated event; `None` after reporting.
pub(crate) fn event(
    entry: &Entry,
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Option<TimelineEvent> {
    let trigger = trigger(entry, ctx, duration_s);
    let action = action(entry, ctx);
    Some(TimelineEvent {
        trigger: trigger?,
        action: action?,
        location: ctx.diag.location(entry.span.start),
    })
}

fn trigger(entry: &Entry, ctx: &mut Ctx<'_, '_>, duration_s: Option<f64>) -> Option<Trigger> {
    let raw = &entry.raw;
    match (&raw.at_s, &raw.when) {
        (Some(_), Some(_)) => {
            let later = later_key(entry, "at_s", "when");
            ctx.err(
                &entry.key_span(later),
                format!(
                    "{} has both `at_s` and `when`; give exactly one trigger",
                    entry.label
                ),
            );
            None
        }
        (None, None) => {
            if !entry.had_unknown_keys {
                ctx.err(
                    &entry.span,
                    format!(
                        "{} has no trigger; give `at_s = <time>` or `when = \"<condition>\"`",
                        entry.label
                    ),
                );
            }
            None
        }
        (Some(at), None) => {
            if raw.delay_s.is_some() {
                ctx.err(
                    &entry.key_span("delay_s"),
                    "`delay_s` only applies to `when` triggers; add the delay to `at_s`",
                );
            }
            let time_s = at_time(at, ctx, duration_s);
            if raw.delay_s.is_some() {
                return None;
            }
            Some(Trigger::At { time_s: time_s? })
        }
        (None, Some(when)) => {
            let condition = condition(when, ctx);
            let delay_s = raw
                .delay_s
                .as_ref()
                .map_or(Some(0.0), |n| ctx.non_negative("delay_s", n));
            Some(Trigger::When {
                condition: condition?,
                delay_s: delay_s?,
            })
        }
    }
}

/// `at_s` with `0 <= at_s < duration_s`.
fn at_time(at: &SNum, ctx: &mut Ctx<'_, '_>, duration_s: Option<f64>) -> Option<f64> {
    let val = ctx.num(at)?;
    let problem = if val.v < 0.0 {
        Some("is negative".to_string())
    } else {
        duration_s
            .filter(|d| val.v >= *d)
            .map(|d| format!("is not before the end of the case (duration_s = {d})"))
    };
    match problem {
        None => Some(val.v),
        Some(problem) => {
            let message = format!("`at_s` = {} {problem}", val.v);
            ctx.err_vals(&val.span, &[&val], message);
            None
        }
    }
}

/// Parses a `when` string; errors point at the offending character inside the string.
fn condition(when: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<Expr> {
    match Expr::parse(when.get_ref()) {
        Ok(expr) => Some(expr),
        Err(error) => {
            let start = when.span().start;
            let quote = match ctx.diag.src().get(start..) {
                Some(rest) if rest.starts_with("\"\"\"") || rest.starts_with("'''") => 3,
                _ => 1,
            };
            ctx.diag
                .at_offset(start + quote + error.offset, error.message);
            None
        }
    }
}

fn action(entry: &Entry, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let raw = &entry.raw;
    let mut given: Vec<&str> = [
        ("set", raw.set.is_some()),
        ("ramp", raw.ramp.is_some()),
        ("profile", raw.profile.is_some()),
        ("lever", raw.lever.is_some()),
        ("engine", raw.engine.is_some()),
        ("uds", raw.uds.is_some()),
    ]
    .iter()
    .filter(|(_, present)| *present)
    .map(|(key, _)| *key)
    .collect();
    given.sort_by_key(|key| entry.key_span(key).start);
    let chosen = match given.as_slice() {
        [] => {
            if !entry.had_unknown_keys {
                ctx.err(
                    &entry.span,
                    format!(
                        "{} has no action; give one of `set`, `ramp`, `profile`, `lever`, \
                         `engine` or `uds`",
                        entry.label
                    ),
                );
            }
            return None;
        }
        [one] => *one,
        [first, second, ..] => {
            ctx.err(
                &entry.key_span(second),
                format!(
                    "{} has two actions, `{first}` and `{second}`; give exactly one",
                    entry.label
                ),
            );
            return None;
        }
    };
    let params_ok = parameters_belong(entry, chosen, ctx);
    let action = match chosen {
        "set" => set(entry, ctx),
        "ramp" => ramp(entry, ctx),
        "profile" => profile(entry, ctx),
        "lever" => raw.lever.as_ref().and_then(|l| lever(l, ctx)),
        "uds" => raw.uds.as_ref().and_then(|u| uds(u, ctx)),
        _ => raw.engine.as_ref().and_then(|e| engine(e, ctx)),
    };
    action.filter(|_| params_ok)
}

/// Reports `value`, `to`, `over_s` given with an action they do not belong to.
fn parameters_belong(entry: &Entry, chosen: &str, ctx: &mut Ctx<'_, '_>) -> bool {
    let raw = &entry.raw;
    let params = [
        ("value", raw.value.is_some(), "set"),
        ("to", raw.to.is_some(), "ramp"),
        ("over_s", raw.over_s.is_some(), "ramp"),
        ("points", raw.points.is_some(), "profile"),
    ];
    let mut ok = true;
    for (key, present, owner) in params {
        if present && owner != chosen {
            ok = false;
            ctx.err(
                &entry.key_span(key),
                format!("`{key}` only applies to `{owner}`, not to `{chosen}`"),
            );
        }
    }
    ok
}

fn set(entry: &Entry, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let raw = &entry.raw;
    let def = raw.set.as_ref().and_then(|name| input(name, ctx));
    let value = entry.require(ctx.diag, "value", &raw.value, " (needed by `set`)");
    let value = match (def, value) {
        (Some(def), Some(value)) => input_value(def, "value", value, ctx),
        _ => None,
    };
    Some(Action::Set {
        input: def?.input,
        value: value?,
    })
}

fn ramp(entry: &Entry, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let raw = &entry.raw;
    let def = raw.ramp.as_ref().and_then(|name| input(name, ctx));
    if let (Some(def), Some(name)) = (def, &raw.ramp) {
        if def.switch {
            ctx.err(
                &name.span(),
                format!(
                    "`{}` is a switch: it can be `set` to 0 or 1, not ramped",
                    def.name
                ),
            );
            return None;
        }
    }
    let to = entry.require(ctx.diag, "to", &raw.to, " (needed by `ramp`)");
    let over_s = entry.require(ctx.diag, "over_s", &raw.over_s, " (needed by `ramp`)");
    let to = match (def, to) {
        (Some(def), Some(to)) => input_value(def, "to", to, ctx),
        _ => None,
    };
    let duration_s = over_s.and_then(|n| ctx.positive("over_s", n));
    Some(Action::Ramp {
        input: def?.input,
        to: to?,
        duration_s: duration_s?,
    })
}

/// `profile = "<input>"`, `points = [[t, v], ...]`: times after the trigger, strictly
/// increasing from 0 or later; values in the input's user unit and range.
fn profile(entry: &Entry, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let raw = &entry.raw;
    let def = raw.profile.as_ref().and_then(|name| input(name, ctx));
    if let (Some(def), Some(name)) = (def, &raw.profile) {
        if def.switch {
            ctx.err(
                &name.span(),
                format!(
                    "`{}` is a switch: it can be `set` to 0 or 1, not profiled",
                    def.name
                ),
            );
            return None;
        }
    }
    let points = entry.require(ctx.diag, "points", &raw.points, " (needed by `profile`)")?;
    let def = def?;
    if points.get_ref().len() < 2 {
        ctx.err(
            &points.span(),
            "`points` needs at least two [time_s, value] pairs",
        );
        return None;
    }
    let mut out = Vec::with_capacity(points.get_ref().len());
    let mut ok = true;
    for pair in points.get_ref() {
        let [t, v] = pair.get_ref().as_slice() else {
            ctx.err(&pair.span(), "each point is [time_s, value]: two numbers");
            ok = false;
            continue;
        };
        let (Some(t), Some(v)) = (
            ctx.non_negative("points time", t),
            input_value(def, "points value", v, ctx),
        ) else {
            ok = false;
            continue;
        };
        if out.last().is_some_and(|(prev, _): &(f64, f64)| t <= *prev) {
            ctx.err(
                &pair.span(),
                format!("profile times must increase; {t} s does not"),
            );
            ok = false;
            continue;
        }
        out.push((t, v));
    }
    ok.then_some(Action::Profile {
        input: def.input,
        points: out,
    })
}

fn input(name: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<&'static InputDef> {
    let def = inputs::input(name.get_ref());
    if def.is_none() {
        let names: Vec<&str> = inputs::input_names().collect();
        ctx.err(
            &name.span(),
            format!(
                "unknown input `{}`; expected one of: {}{}",
                name.get_ref(),
                names.join(", "),
                suggest::did_you_mean(name.get_ref(), names.iter().copied())
            ),
        );
    }
    def
}

/// A value for `def` in its user unit, range-checked and converted to SI.
fn input_value(def: &InputDef, key: &str, n: &SNum, ctx: &mut Ctx<'_, '_>) -> Option<f64> {
    let val = ctx.num(n)?;
    let problem = if def.switch {
        (val.v != 0.0 && val.v != 1.0).then(|| "must be 0 or 1".to_string())
    } else {
        (!(def.lo..=def.hi).contains(&val.v))
            .then(|| format!("is out of range {}..={}", def.lo, def.hi))
    };
    match problem {
        None => Some(val.v * def.to_si),
        Some(problem) => {
            let message = format!("`{key}` = {} for `{}` {problem}", val.v, def.name);
            ctx.err_vals(&val.span, &[&val], message);
            None
        }
    }
}

fn lever(name: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let position = inputs::lever(name.get_ref());
    if position.is_none() {
        ctx.err(
            &name.span(),
            format!(
                "`lever` = \"{}\" is not a lever position; expected one of: P, R, N, D, L",
                name.get_ref()
            ),
        );
    }
    position.map(Action::Lever)
}

fn engine(mode: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    if mode.get_ref() == "torque" {
        return Some(Action::EngineTorqueSource);
    }
    ctx.err(
        &mode.span(),
        format!(
            "`engine` = \"{}\" is not an engine mode; the only one is \"torque\" (back to \
             torque source)",
            mode.get_ref()
        ),
    );
    None
}

fn uds(name: &SStr, ctx: &mut Ctx<'_, '_>) -> Option<Action> {
    let found = UdsAction::ALL
        .iter()
        .find(|(n, _)| *n == name.get_ref().as_str());
    if found.is_none() {
        let names = UdsAction::ALL.map(|(n, _)| n);
        ctx.err(
            &name.span(),
            format!(
                "`uds` = \"{}\" is not a tester request; expected one of: {}{}",
                name.get_ref(),
                names.join(", "),
                suggest::did_you_mean(name.get_ref(), names.iter().copied())
            ),
        );
    }
    found.map(|(_, a)| Action::Uds(*a))
}

/// Of two keys present in `entry`, the one written later.
fn later_key<'k>(entry: &Entry, a: &'k str, b: &'k str) -> &'k str {
    if entry.key_span(a).start > entry.key_span(b).start {
        a
    } else {
        b
    }
}
