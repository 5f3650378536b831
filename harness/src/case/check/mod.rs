//! `[[check]]` tables: names (required, unique within the case), kinds, and which keys apply
//! to which kind. The per-kind limits are built in `build`; `kinds` is the kind table.

mod build;
pub(crate) mod kinds;

use crate::case::error::Span;
use crate::case::model::CheckSpec;
use crate::case::raw::RawCheck;
use crate::case::resolve::Ctx;
use crate::case::section::Section;
use crate::case::suggest;

/// Every check of the case at this point; `None` entries were reported.
pub(crate) fn read_all(
    checks: &[Section<RawCheck>],
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Vec<Option<CheckSpec>> {
    let mut seen: Vec<(&str, Span)> = Vec::new();
    for check in checks {
        let Some(name) = &check.raw.name else {
            continue;
        };
        match seen.iter().find(|(n, _)| *n == name.get_ref()) {
            Some((_, first)) => {
                let (line, col) = ctx.diag.line_col(first.start);
                ctx.err(
                    &name.span(),
                    format!(
                        "duplicate check name `{}`; the first is at line {line}, column {col}",
                        name.get_ref()
                    ),
                );
            }
            None => seen.push((name.get_ref(), name.span())),
        }
    }
    checks.iter().map(|c| one(c, ctx, duration_s)).collect()
}

fn one(
    check: &Section<RawCheck>,
    ctx: &mut Ctx<'_, '_>,
    duration_s: Option<f64>,
) -> Option<CheckSpec> {
    let name = check.require(ctx.diag, "name", &check.raw.name, "");
    let kind = check.require(ctx.diag, "kind", &check.raw.kind, "")?;
    let Some(def) = kinds::find(kind.get_ref()) else {
        let names: Vec<&str> = kinds::names().collect();
        ctx.err(
            &kind.span(),
            format!(
                "unknown check kind `{}`; expected one of: {}{}",
                kind.get_ref(),
                names.join(", "),
                suggest::did_you_mean(kind.get_ref(), names.iter().copied())
            ),
        );
        return None;
    };
    let mut keys_ok = true;
    for (key, span) in &check.keys {
        if key != "name" && key != "kind" && !def.keys.contains(&key.as_str()) {
            keys_ok = false;
            ctx.err(
                span,
                format!(
                    "key `{key}` does not apply to a check of kind `{}`; it takes: {}",
                    def.name,
                    def.keys.join(", ")
                ),
            );
        }
    }
    let kind = build::kind(def, check, ctx, duration_s);
    Some(CheckSpec {
        name: name?.get_ref().clone(),
        kind: kind.filter(|_| keys_ok)?,
        location: ctx.diag.location(check.span.start),
    })
}
