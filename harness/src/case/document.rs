//! One case file as raw sections: TOML syntax errors, the top-level table layout
//! (`[case]`, `[initial]`, `[[timeline]]`, `[[check]]`, `[matrix]`, `[tolerances]`) and the
//! dispatch of each
//! table to [`section::read`].

use serde::de::IntoDeserializer;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::case::check::kinds;
use crate::case::error::{Diag, Span};
use crate::case::raw::{
    RawCase, RawCheck, RawEvent, RawFault, RawInitial, SNumList, CASE_KEYS, CHECK_KEYS, EVENT_KEYS,
    FAULT_KEYS, INITIAL_KEYS, TOP_KEYS,
};
use crate::case::section::{self, Keys, Section};
use crate::case::suggest;
use crate::case::value::variable;

/// `[matrix]`: the variables in declaration order.
#[derive(Debug)]
pub(crate) struct MatrixDecl {
    pub span: Span,
    /// (name with the key's span, values).
    pub vars: Vec<(Spanned<String>, SNumList)>,
}

/// The raw sections of one file. Tables that failed to read are absent (their errors are
/// reported).
#[derive(Debug, Default)]
pub(crate) struct Document {
    pub case: Option<Section<RawCase>>,
    /// A `case` key exists (so a missing `case` section means it failed to read).
    pub has_case_key: bool,
    pub initial: Option<Section<RawInitial>>,
    pub timeline: Vec<Section<RawEvent>>,
    pub faults: Vec<Section<RawFault>>,
    pub checks: Vec<Section<RawCheck>>,
    pub matrix: Option<MatrixDecl>,
    /// `[tolerances]`: the case's own bands for `compare`, by metric.
    pub tolerances: std::collections::BTreeMap<String, crate::compare::tolerance::Band>,
    /// Every `"$name"` string anywhere outside `[matrix]`, valid or not, so "never used"
    /// does not depend on which tables validated.
    pub var_refs: Vec<String>,
}

/// Parses the source of `diag`. `None` on TOML syntax errors (all are reported).
pub(crate) fn read(diag: &mut Diag<'_>) -> Option<Document> {
    let (root, errors) = DeTable::parse_recoverable(diag.src());
    if !errors.is_empty() {
        for error in &errors {
            let span = error.span().unwrap_or(0..0);
            let message = error.message().replace('\n', " ");
            diag.at(&span, format!("TOML syntax error: {message}"));
        }
        return None;
    }
    // A vehicle file given where a case is expected: one clear error instead of one per
    // table.
    let top: Vec<&str> = root
        .get_ref()
        .iter()
        .map(|(k, _)| k.get_ref().as_ref())
        .collect();
    if !top.contains(&"case") && top.contains(&"engine") && top.contains(&"gearbox") {
        diag.at_offset(
            0,
            "this is a vehicle file ([engine], [gearbox], ...), not a case; cases name their \
             vehicle file with `vehicle = \"...\"` under [case] (directories named `vehicles` are \
             skipped when a directory is given)",
        );
        return None;
    }
    let mut doc = Document::default();
    for (key, value) in root.get_ref().iter() {
        let name: &str = key.get_ref();
        if name != "matrix" {
            collect_var_refs(value.get_ref(), &mut doc.var_refs);
        }
        match name {
            "case" => {
                doc.has_case_key = true;
                let keys = Keys {
                    allowed: CASE_KEYS,
                    expected: CASE_KEYS,
                };
                doc.case = section::read(value, "[case]".into(), keys, diag);
            }
            "initial" => {
                let keys = Keys {
                    allowed: INITIAL_KEYS,
                    expected: INITIAL_KEYS,
                };
                doc.initial = section::read(value, "[initial]".into(), keys, diag);
            }
            "timeline" => {
                for (i, item) in array_of_tables(name, value, diag).iter().enumerate() {
                    let keys = Keys {
                        allowed: EVENT_KEYS,
                        expected: EVENT_KEYS,
                    };
                    let label = format!("[[timeline]] #{}", i + 1);
                    if let Some(s) = section::read(item, label, keys, diag) {
                        doc.timeline.push(s);
                    }
                }
            }
            "fault" => {
                for (i, item) in array_of_tables(name, value, diag).iter().enumerate() {
                    let keys = Keys {
                        allowed: FAULT_KEYS,
                        expected: FAULT_KEYS,
                    };
                    let label = format!("[[fault]] #{}", i + 1);
                    if let Some(s) = section::read(item, label, keys, diag) {
                        doc.faults.push(s);
                    }
                }
            }
            "check" => {
                for (i, item) in array_of_tables(name, value, diag).iter().enumerate() {
                    let expected = kinds::expected_keys(string_key(item, "kind"));
                    let keys = Keys {
                        allowed: CHECK_KEYS,
                        expected: &expected,
                    };
                    let label = check_label(item, i);
                    if let Some(s) = section::read(item, label, keys, diag) {
                        doc.checks.push(s);
                    }
                }
            }
            "matrix" => doc.matrix = matrix(value, diag),
            "tolerances" => doc.tolerances = crate::case::tolerances::read(value, diag),
            other => {
                let hint = if CASE_KEYS.contains(&other) {
                    format!("; `{other}` belongs under the [case] header")
                } else {
                    suggest::did_you_mean(other, TOP_KEYS.iter().copied())
                };
                diag.at(
                    &key.span(),
                    format!(
                        "unknown key `{other}` at top level; expected one of: {}{hint}",
                        TOP_KEYS.join(", ")
                    ),
                );
            }
        }
    }
    Some(doc)
}

/// Pushes the name of every `"$name"` string in `value`.
fn collect_var_refs(value: &DeValue<'_>, out: &mut Vec<String>) {
    match value {
        DeValue::String(s) => {
            if let Some(name) = variable(s) {
                out.push(name.to_string());
            }
        }
        DeValue::Array(items) => {
            for item in items.iter() {
                collect_var_refs(item.get_ref(), out);
            }
        }
        DeValue::Table(table) => {
            for (_, item) in table.iter() {
                collect_var_refs(item.get_ref(), out);
            }
        }
        _ => {}
    }
}

/// The entries of `[[name]]`; an error (and nothing) when `name` is something else.
fn array_of_tables<'v, 'i>(
    name: &str,
    value: &'v Spanned<DeValue<'i>>,
    diag: &mut Diag<'_>,
) -> &'v [Spanned<DeValue<'i>>] {
    match value.get_ref() {
        DeValue::Array(items) => items,
        other => {
            diag.at(
                &value.span(),
                format!(
                    "`{name}` must be an array of tables (write [[{name}]] headers), found {}",
                    other.type_str()
                ),
            );
            &[]
        }
    }
}

/// A string value of a table entry, if present.
fn string_key<'v>(item: &'v Spanned<DeValue<'_>>, key: &str) -> Option<&'v str> {
    item.get_ref().get(key).and_then(|v| v.get_ref().as_str())
}

/// `[[check]] "name"`, or `[[check]] #n` when the check has no readable name.
fn check_label(item: &Spanned<DeValue<'_>>, index: usize) -> String {
    match string_key(item, "name") {
        Some(name) => format!("[[check]] \"{name}\""),
        None => format!("[[check]] #{}", index + 1),
    }
}

fn matrix(value: &Spanned<DeValue<'_>>, diag: &mut Diag<'_>) -> Option<MatrixDecl> {
    let DeValue::Table(table) = value.get_ref() else {
        diag.at(
            &value.span(),
            format!(
                "[matrix] must be a table, found {}",
                value.get_ref().type_str()
            ),
        );
        return None;
    };
    let mut vars = Vec::new();
    for (key, values) in table.iter() {
        let name: &str = key.get_ref();
        match SNumList::deserialize(values.clone().into_deserializer()) {
            Ok(list) => vars.push((Spanned::new(key.span(), name.to_string()), list)),
            Err(error) => {
                diag.at(
                    &error.span().unwrap_or_else(|| values.span()),
                    format!(
                        "matrix variable `{name}` must be a list of numbers such as \
                         `{name} = [10, 20]`"
                    ),
                );
            }
        }
    }
    vars.sort_by_key(|(name, _)| name.span().start);
    Some(MatrixDecl {
        span: value.span(),
        vars,
    })
}
