//! One case at one matrix point: the point-dependent part of `[case]` (duration, step) plus
//! `[initial]`, the timeline and the checks, assembled into a [`Case`].

use crate::case::check;
use crate::case::document::Document;
use crate::case::faults;
use crate::case::header::Header;
use crate::case::initial;
use crate::case::model::Case;
use crate::case::resolve::Ctx;
use crate::case::timeline;

/// Longest case, in seconds.
const MAX_DURATION_S: f64 = 3600.0;
/// Most plant steps a case may have: its trace is kept in memory (49 columns of f64, about
/// 2 GB at this bound).
const MAX_STEPS: f64 = 5_000_000.0;

/// The case at the point of `ctx`; `None` when anything was reported.
pub(crate) fn case_at(doc: &Document, header: &Header, ctx: &mut Ctx<'_, '_>) -> Option<Case> {
    let section = doc.case.as_ref();
    let duration_s = section
        .and_then(|c| c.require(ctx.diag, "duration_s", &c.raw.duration_s, ""))
        .and_then(|n| ctx.above_up_to("duration_s", n, 0.0, MAX_DURATION_S));
    let step_s = match section.and_then(|c| c.raw.step_ms.as_ref()) {
        None => Some(None),
        Some(n) => ctx
            .range("step_ms", n, 0.1, 10.0)
            .map(|ms| Some(ms / 1000.0)),
    };
    if let (Some(d), Some(step), Some(raw)) = (
        duration_s,
        step_s,
        section.and_then(|c| c.raw.duration_s.as_ref()),
    ) {
        let steps = d / step.unwrap_or(super::model::DEFAULT_STEP_S);
        if steps < 1.0 {
            ctx.err(
                &raw.span(),
                format!("duration_s = {d} is shorter than one plant step"),
            );
        } else if steps > MAX_STEPS {
            ctx.err(
                &raw.span(),
                format!(
                    "duration_s = {d} at this step makes {steps:.0} plant steps; at most {MAX_STEPS:.0} \
                     fit an in-memory trace (shorten the case or use a larger step_ms)"
                ),
            );
        }
    }
    let initial = initial::read(doc.initial.as_ref(), ctx);
    let timeline: Option<Vec<_>> = doc
        .timeline
        .iter()
        .map(|entry| timeline::event(entry, ctx, duration_s))
        .collect::<Vec<_>>()
        .into_iter()
        .collect();
    let faults: Option<Vec<_>> = doc
        .faults
        .iter()
        .map(|entry| faults::fault(entry, ctx, duration_s))
        .collect::<Vec<_>>()
        .into_iter()
        .collect();
    let checks: Option<Vec<_>> = check::read_all(&doc.checks, ctx, duration_s)
        .into_iter()
        .collect();
    let (name, _) = header.name.as_ref()?;
    Some(Case {
        name: format!("{name}{}", ctx.point_label()),
        description: header.description.clone(),
        source: ctx.diag.file().to_path_buf(),
        vehicle: header.vehicle.clone()?,
        initial: initial?,
        duration_s: duration_s?,
        step_s: step_s?,
        timeline: timeline?,
        faults: faults?,
        checks: checks?,
        tags: header.tags.clone(),
        matrix_point: ctx.point_values(),
        tolerances: doc.tolerances.clone(),
    })
}
