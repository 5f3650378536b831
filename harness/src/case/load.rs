//! One file from source text to cases: read the document, the header and the matrix, then
//! validate every matrix point, then report unused matrix variables.

use std::path::Path;

use crate::case::document;
use crate::case::error::{CaseError, Diag};
use crate::case::header;
use crate::case::matrix;
use crate::case::model::Case;
use crate::case::resolve::Ctx;
use crate::case::validate;

/// Where a file's case name is written, for the cross-file uniqueness check.
#[derive(Debug, Clone)]
pub(crate) struct NameAt {
    pub name: String,
    pub line: usize,
    pub col: usize,
}

/// The outcome for one file: cases only when there are no errors.
#[derive(Debug)]
pub(crate) struct Loaded {
    pub cases: Vec<Case>,
    pub name: Option<NameAt>,
    pub errors: Vec<CaseError>,
}

/// Loads the cases of one source text; `file` names it in errors and locates the vehicle.
pub(crate) fn load_source(src: &str, file: &Path) -> Loaded {
    let mut diag = Diag::new(file, src);
    let Some(doc) = document::read(&mut diag) else {
        return Loaded {
            cases: Vec::new(),
            name: None,
            errors: diag.finish(),
        };
    };
    let header = header::read(&doc, &mut diag);
    let name = header.name.as_ref().map(|(name, span)| {
        let (line, col) = diag.line_col(span.start);
        NameAt {
            name: name.clone(),
            line,
            col,
        }
    });
    let matrix = matrix::declare(doc.matrix.as_ref(), &mut diag);
    let mut cases = Vec::new();
    for point in matrix.points(&mut diag) {
        let mut ctx = Ctx::new(&mut diag, &matrix, &point);
        cases.extend(validate::case_at(&doc, &header, &mut ctx));
    }
    for var in &matrix.vars {
        if !doc.var_refs.contains(&var.name) {
            diag.at(
                &var.span,
                format!(
                    "matrix variable `{0}` is never used; use it as \"${0}\" or remove it",
                    var.name
                ),
            );
        }
    }
    let errors = diag.finish();
    if !errors.is_empty() {
        cases.clear();
    }
    Loaded {
        cases,
        name,
        errors,
    }
}
