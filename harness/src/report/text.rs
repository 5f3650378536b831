//! Small text helpers shared by the reporters: verdict labels, check descriptions and
//! ellipsis truncation.

use crate::result::{CheckResult, Verdict};

/// `PASS`, `FAIL` or `ERROR`.
pub fn verdict_label(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::Error => "ERROR",
    }
}

/// `name: measured X, limit Y — detail` (the ` — detail` part only when there is a detail).
pub fn describe_check(check: &CheckResult) -> String {
    let mut s = format!(
        "{}: measured {}, limit {}",
        check.name, check.measured, check.limit
    );
    if !check.detail.is_empty() {
        s.push_str(" — ");
        s.push_str(&check.detail);
    }
    s
}

/// `text` cut to at most `max` characters, ending in `…` when it was cut.
pub fn truncate_ellipsis(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_string();
    }
    let mut s: String = text.chars().take(max.saturating_sub(1)).collect();
    s.push('…');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::check;

    #[test]
    fn describe_check_omits_empty_detail() {
        let pass = check("time", "shift_time", true, "");
        assert_eq!(
            describe_check(&pass),
            "time: measured 0.62 s, limit <= 0.80 s"
        );
        let fail = check("flare", "flare", false, "flare");
        assert_eq!(
            describe_check(&fail),
            "flare: measured 1.10 s, limit <= 0.80 s — flare"
        );
    }

    #[test]
    fn truncation_counts_characters() {
        assert_eq!(truncate_ellipsis("abcdef", 6), "abcdef");
        assert_eq!(truncate_ellipsis("abcdefg", 6), "abcde…");
        assert_eq!(truncate_ellipsis("ääääääää", 4).chars().count(), 4);
    }
}
