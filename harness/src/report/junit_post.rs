//! What CI readers expect of JUnit beyond what `junit-report` 0.9 writes, added to its output:
//! `<properties>` as each suite's first child, a `skipped` count on each suite, totals
//! (`tests`, `failures`, `errors`, `skipped`, `time`) on the root `<testsuites>`, and the
//! second and later `<failure>` elements of a test case (the crate writes one result per
//! case; one failure per failed check is what Jenkins, GitLab and the README show). The
//! scan skips CDATA sections, so no text of a case (check names, messages) can be taken for
//! a tag; attribute values are escaped, so the first `>` after a tag's name closes it.

use std::io;

/// What to add, in document order.
#[derive(Debug, Clone, Default)]
pub struct Additions {
    /// Per `<testsuite>`: the `<properties>` element and its skipped count.
    pub suites: Vec<(String, usize)>,
    /// Per `<testcase>`: elements to put first inside it (the extra failures).
    pub cases: Vec<String>,
    /// Attributes of the root (` tests="3" ...`).
    pub totals: String,
}

/// The end of the tag that starts at `at` (the index of its `>`).
fn tag_end(xml: &str, at: usize) -> io::Result<usize> {
    xml[at..]
        .find('>')
        .map(|i| at + i)
        .ok_or_else(|| io::Error::other("unterminated tag in rendered JUnit"))
}

/// `xml` with each tag outside CDATA passed to `f` (the tag's text from `<` to `>` both
/// included): `Some(text)` is written in its place, `None` keeps it. CDATA sections are
/// copied as they are. The one scan both the additions here and the merge of reports use.
pub(super) fn rewrite_tags(
    xml: &str,
    mut f: impl FnMut(&str) -> Option<String>,
) -> io::Result<String> {
    let mut out = String::with_capacity(xml.len() + xml.len() / 8);
    let mut i = 0;
    while let Some(lt) = xml[i..].find('<').map(|k| i + k) {
        out.push_str(&xml[i..lt]);
        let rest = &xml[lt..];
        if rest.starts_with("<![CDATA[") {
            let end = rest.find("]]>").map_or(xml.len(), |e| lt + e + 3);
            out.push_str(&xml[lt..end]);
            i = end;
            continue;
        }
        let close = tag_end(xml, lt)?;
        let tag = &xml[lt..=close];
        match f(tag) {
            Some(text) => out.push_str(&text),
            None => out.push_str(tag),
        }
        i = close + 1;
    }
    out.push_str(&xml[i..]);
    Ok(out)
}

/// `xml` with `add` applied.
pub fn apply(xml: &str, add: &Additions) -> io::Result<String> {
    let (mut suite, mut case) = (0, 0);
    rewrite_tags(xml, |tag| {
        let tag = &tag[..tag.len() - 1];
        let self_closing = tag.ends_with('/');
        let body = if self_closing {
            &tag[..tag.len() - 1]
        } else {
            tag
        };
        let name_end = body[1..].find([' ', '/']).map_or(body.len(), |k| k + 1);
        let name = &body[1..name_end];
        let (attrs, inside): (String, String) = match name {
            "testsuites" => (add.totals.clone(), String::new()),
            "testsuite" => {
                let (props, skipped) = add.suites.get(suite).cloned().unwrap_or_default();
                suite += 1;
                (format!(" skipped=\"{skipped}\""), props)
            }
            "testcase" => {
                let inner = add.cases.get(case).cloned().unwrap_or_default();
                case += 1;
                (String::new(), inner)
            }
            _ => return None,
        };
        let mut out = format!("{body}{attrs}");
        match (self_closing, inside.is_empty()) {
            (true, true) => out.push_str("/>"),
            (true, false) => out.push_str(&format!(">{inside}</{name}>")),
            (false, _) => out.push_str(&format!(">{inside}")),
        }
        Some(out)
    })
}
