//! The point-independent part of `[case]`: name, description, vehicle file (resolved and
//! checked to exist) and tags.

use std::path::{Component, Path, PathBuf};

use crate::case::document::Document;
use crate::case::error::{Diag, Span};

/// What `[case]` says regardless of the matrix point.
#[derive(Debug, Default)]
pub(crate) struct Header {
    /// The base name and the span of its value.
    pub name: Option<(String, Span)>,
    pub description: String,
    pub vehicle: Option<PathBuf>,
    pub tags: Vec<String>,
}

/// Reads the header of `doc`; errors go to `diag`.
pub(crate) fn read(doc: &Document, diag: &mut Diag<'_>) -> Header {
    let Some(case) = &doc.case else {
        if !doc.has_case_key {
            diag.at_offset(
                0,
                "missing [case] table; a case file needs [case] with `name`, `vehicle` and \
                 `duration_s`",
            );
        }
        return Header::default();
    };
    let raw = &case.raw;
    let name = case.require(diag, "name", &raw.name, "").and_then(|name| {
        match name_problem(name.get_ref()) {
            None => Some((name.get_ref().clone(), name.span())),
            Some(problem) => {
                diag.at(&name.span(), problem);
                None
            }
        }
    });
    let vehicle = case
        .require(diag, "vehicle", &raw.vehicle, "")
        .and_then(|v| {
            let path = resolve(diag.file(), v.get_ref());
            if v.get_ref().is_empty() {
                diag.at(&v.span(), "`vehicle` must name a vehicle file");
                None
            } else if path.is_file() {
                Some(path)
            } else {
                diag.at(
                    &v.span(),
                    format!(
                        "vehicle file `{}` not found (looked for {})",
                        v.get_ref(),
                        path.display()
                    ),
                );
                None
            }
        });
    Header {
        name,
        description: raw
            .description
            .as_ref()
            .map(|d| d.get_ref().clone())
            .unwrap_or_default(),
        vehicle,
        tags: raw
            .tags
            .iter()
            .flatten()
            .map(|t| t.get_ref().clone())
            .collect(),
    }
}

/// Why `name` is not a valid case name, if it is not.
fn name_problem(name: &str) -> Option<String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '+' | '-');
    if name.is_empty() {
        return Some("the case name must not be empty".into());
    }
    name.chars().find(|c| !allowed(*c)).map(|bad| {
        format!(
            "invalid character `{bad}` in case name `{name}`; use only letters, digits and \
             `_ . + -`"
        )
    })
}

/// `vehicle` relative to the directory of the case file, with `dir/..` pairs folded away
/// (so every case naming the same file reports, and shares, the same path).
fn resolve(case_file: &Path, vehicle: &str) -> PathBuf {
    let joined = case_file
        .parent()
        .unwrap_or_else(|| Path::new(""))
        .join(vehicle);
    let mut out = PathBuf::new();
    for part in joined.components() {
        match part {
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}
