//! The comparison as a person reads it in a terminal: one header line, the regressions (case,
//! what moved, from, to, band), the improvements and notes, then each shift type's figures in
//! both runs (median [min, max]).

use std::fmt::Write;

use super::diff::{short, unit_of, CaseStatus, Comparison, Finding, Severity, Spread};

fn line(f: &Finding) -> String {
    let label = match f.severity {
        Severity::Regression => "REGRESSION",
        Severity::Improvement => "IMPROVED  ",
        Severity::Note => "NOTE      ",
    };
    format!("{label} {}  {}: {}\n", f.case, f.subject, f.message)
}

fn spread_text(s: &Option<Spread>) -> String {
    match s {
        Some(s) => format!("{} [{}, {}]", short(s.median), short(s.min), short(s.max)),
        None => "-".into(),
    }
}

/// The whole summary.
pub fn summary_text(c: &Comparison) -> String {
    let mut out = String::new();
    let count = |s: CaseStatus| c.cases.iter().filter(|x| x.1 == s).count();
    let with_regressions = c
        .cases
        .iter()
        .filter(|(name, _)| c.of_case(name).any(|f| f.severity == Severity::Regression))
        .count();
    let _ = writeln!(
        out,
        "compare {} (baseline) -> {} (candidate): {} cases compared, {} new, {} missing; \
         {} regressions in {} cases, {} improvements",
        c.baseline_tcm,
        c.candidate_tcm,
        count(CaseStatus::Both),
        count(CaseStatus::New),
        count(CaseStatus::Missing),
        c.regressions().count(),
        with_regressions,
        c.findings
            .iter()
            .filter(|f| f.severity == Severity::Improvement)
            .count()
    );
    let mut sorted: Vec<&Finding> = c.findings.iter().collect();
    sorted.sort_by_key(|f| f.severity);
    for f in sorted {
        out.push_str(&line(f));
    }
    if !c.distributions.is_empty() {
        out.push_str("\nshift figures per type, median [min, max]: baseline -> candidate\n");
        for d in &c.distributions {
            let n = |i: usize| {
                d.figures
                    .first()
                    .and_then(|f| if i == 0 { &f.1 } else { &f.2 }.as_ref())
                    .map_or(0, |s| s.count)
            };
            let _ = writeln!(out, "  {} ({} -> {} shifts)", d.shift, n(0), n(1));
            for (metric, b, k) in &d.figures {
                let _ = writeln!(
                    out,
                    "    {metric:<30} {} -> {} {}",
                    spread_text(b),
                    spread_text(k),
                    unit_of(metric)
                );
            }
        }
    }
    if c.regressions().next().is_none() {
        out.push_str("\nno regression\n");
    }
    out
}
