//! Joining the JUnit reports of a CI job matrix (`shiftbench merge junit`): every
//! `<testsuite>` of every part under one root, numbered again in order, the root's totals
//! summed from the parts' totals. A part must be a report this bench wrote (its root carries
//! the totals); anything else is refused with the file named.

use super::junit_post::rewrite_tags;

/// The total attributes of a root, in the order they are written.
const TOTALS: [&str; 5] = ["tests", "failures", "errors", "skipped", "time"];

/// The value of attribute `name` in the tag text `tag` (`<x a="1" b="2">`).
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    tag[start..].find('"').map(|end| &tag[start..start + end])
}

/// One part: its root's totals and what the root holds.
fn split(file: &str, xml: &str) -> Result<([f64; 5], String), String> {
    let not_ours = |why: &str| format!("{file}: not a JUnit report of shiftbench run ({why})");
    let open = xml
        .find("<testsuites")
        .ok_or_else(|| not_ours("no <testsuites>"))?;
    let close = xml[open..]
        .find('>')
        .map(|i| open + i)
        .ok_or_else(|| not_ours("unterminated <testsuites>"))?;
    let tag = &xml[open..close];
    let mut totals = [0.0; 5];
    for (i, name) in TOTALS.iter().enumerate() {
        totals[i] = attribute(tag, name)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| not_ours(&format!("its root has no `{name}` total")))?;
    }
    if tag.ends_with('/') {
        return Ok((totals, String::new()));
    }
    let end = xml
        .rfind("</testsuites>")
        .filter(|&e| e > close)
        .ok_or_else(|| not_ours("no </testsuites>"))?;
    Ok((totals, xml[close + 1..end].to_string()))
}

/// `inner` with every `<testsuite id="..."` outside CDATA numbered from `next` on.
fn renumber(inner: &str, next: &mut usize) -> Result<String, String> {
    const OPEN: &str = "<testsuite id=\"";
    rewrite_tags(inner, |tag| {
        let after = tag.strip_prefix(OPEN)?;
        let quote = after.find('"')?;
        let text = format!("{OPEN}{next}{}", &after[quote..]);
        *next += 1;
        Some(text)
    })
    .map_err(|e| e.to_string())
}

/// The merged report of `parts` (file name, XML text), in their order.
pub fn merge_junit(parts: &[(String, String)]) -> Result<String, String> {
    let mut sums = [0.0; 5];
    let mut body = String::new();
    let mut next = 0;
    for (file, xml) in parts {
        let (totals, inner) = split(file, xml)?;
        for (s, t) in sums.iter_mut().zip(totals) {
            *s += t;
        }
        body.push_str(&renumber(&inner, &mut next).map_err(|e| format!("{file}: {e}"))?);
    }
    let attrs: String = TOTALS
        .iter()
        .zip(sums)
        .map(|(name, v)| format!(" {name}=\"{v}\""))
        .collect();
    let head = "<?xml version=\"1.0\" encoding=\"utf-8\"?>";
    Ok(if body.is_empty() {
        format!("{head}<testsuites{attrs}/>")
    } else {
        format!("{head}<testsuites{attrs}>{body}</testsuites>")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::junit_xml;
    use crate::report::test_support::mixed_results;

    #[test]
    fn two_parts_make_the_report_of_the_whole() {
        let all = mixed_results();
        let (a, b) = all.split_at(2);
        let merged = merge_junit(&[
            ("a.xml".into(), junit_xml(a)),
            ("b.xml".into(), junit_xml(b)),
        ])
        .unwrap();
        let whole = junit_xml(&all);
        let root = |x: &str| {
            x[x.find("<testsuites").unwrap()..]
                .split('>')
                .next()
                .unwrap()
                .to_string()
        };
        // Time totals are sums of floats; tests, failures, errors and skipped are exact.
        for name in ["tests", "failures", "errors", "skipped"] {
            assert_eq!(
                attribute(&root(&merged), name),
                attribute(&root(&whole), name),
                "{name}"
            );
        }
        assert_eq!(merged.matches("<testcase ").count(), 4);
        assert!(merged.contains("<testsuite id=\"0\"") && merged.contains("<testsuite id=\"1\""));
        assert!(
            !merged.contains("<testsuite id=\"2\""),
            "one suite per file, renumbered"
        );
    }

    #[test]
    fn a_file_that_is_not_a_report_is_named() {
        let e = merge_junit(&[("x.xml".into(), "<html/>".into())]).unwrap_err();
        assert!(e.starts_with("x.xml: not a JUnit report"), "{e}");
        let e = merge_junit(&[(
            "y.xml".into(),
            "<testsuites><testsuite/></testsuites>".into(),
        )])
        .unwrap_err();
        assert!(e.contains("no `tests` total"), "{e}");
        let cut = "<testsuites tests=\"1\" failures=\"0\" errors=\"0\" skipped=\"0\" \
                   time=\"0\"><testsuite id=\"0\"</testsuites>";
        let e = merge_junit(&[("z.xml".into(), cut.into())]).unwrap_err();
        assert!(e.starts_with("z.xml: unterminated tag"), "{e}");
    }
}
