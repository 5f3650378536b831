//! Loader errors: [`CaseError`] (the harness's located error) and the per-file [`Diag`]
//! collector that turns byte spans into 1-based `line:col` positions.

use std::ops::Range;
use std::path::Path;

/// A byte range in a case file.
pub(crate) type Span = Range<usize>;

/// One problem in a case file, located at `file:line:col` (1-based; columns count
/// characters): the harness's one located error ([`crate::toml_source::Located`]).
pub use crate::toml_source::Located as CaseError;

/// Collects the errors of one source text and knows how to locate byte offsets in it.
pub(crate) struct Diag<'s> {
    file: &'s Path,
    src: &'s str,
    /// Byte offset of the start of each line.
    line_starts: Vec<usize>,
    errors: Vec<CaseError>,
}

impl<'s> Diag<'s> {
    pub(crate) fn new(file: &'s Path, src: &'s str) -> Diag<'s> {
        let line_starts = std::iter::once(0)
            .chain(src.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Diag {
            file,
            src,
            line_starts,
            errors: Vec::new(),
        }
    }

    pub(crate) fn file(&self) -> &'s Path {
        self.file
    }

    pub(crate) fn src(&self) -> &'s str {
        self.src
    }

    /// 1-based line and column (in characters) of a byte offset; clamps past-the-end offsets.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.src.len());
        let line = self.line_starts.partition_point(|&start| start <= offset);
        let start = self.line_starts[line - 1];
        let col = self
            .src
            .get(start..offset)
            .map_or(offset - start, |text| text.chars().count());
        (line, col + 1)
    }

    /// `file:line:col` of a byte offset, as stored in the model's `location` fields.
    pub(crate) fn location(&self, offset: usize) -> String {
        let (line, col) = self.line_col(offset);
        format!("{}:{}:{}", self.file.display(), line, col)
    }

    /// Records an error at the start of `span`.
    pub(crate) fn at(&mut self, span: &Span, message: impl Into<String>) {
        self.at_offset(span.start, message);
    }

    /// Records an error at a byte offset.
    pub(crate) fn at_offset(&mut self, offset: usize, message: impl Into<String>) {
        let (line, col) = self.line_col(offset);
        self.errors.push(CaseError {
            file: self.file.to_path_buf(),
            line,
            col,
            message: message.into(),
        });
    }

    #[cfg(test)]
    pub(crate) fn error_count(&self) -> usize {
        self.errors.len()
    }

    /// The errors sorted by position, exact duplicates (e.g. from several matrix points)
    /// removed.
    pub(crate) fn finish(self) -> Vec<CaseError> {
        let mut errors = self.errors;
        errors.sort_by_key(|e| (e.line, e.col));
        let mut unique: Vec<CaseError> = Vec::with_capacity(errors.len());
        for error in errors {
            if !unique.contains(&error) {
                unique.push(error);
            }
        }
        unique
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn offsets_map_to_one_based_line_and_char_column() {
        let src = "a = 1\nbé = 2\n";
        let diag = Diag::new(Path::new("x.toml"), src);
        assert_eq!(diag.line_col(0), (1, 1));
        assert_eq!(diag.line_col(4), (1, 5));
        assert_eq!(diag.line_col(6), (2, 1));
        // "bé" is 3 bytes; the `=` after "bé " is the 4th character of line 2.
        assert_eq!(diag.line_col(10), (2, 4));
        assert_eq!(diag.line_col(1000), (3, 1));
    }

    #[test]
    fn display_is_file_line_col_message() {
        let e = CaseError {
            file: PathBuf::from("cases/a.toml"),
            line: 3,
            col: 9,
            message: "boom".into(),
        };
        assert_eq!(e.to_string(), "cases/a.toml:3:9: boom");
    }

    #[test]
    fn finish_sorts_and_dedupes() {
        let mut diag = Diag::new(Path::new("x.toml"), "ab\ncd\n");
        diag.at_offset(4, "second");
        diag.at_offset(0, "first");
        diag.at_offset(4, "second");
        let errors = diag.finish();
        let messages: Vec<_> = errors.iter().map(|e| e.message.as_str()).collect();
        assert_eq!(messages, ["first", "second"]);
    }
}
