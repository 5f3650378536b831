//! Located TOML: every file a user writes (cases, vehicle files, signal maps, channel maps,
//! tolerance and candidate files) is read through here, so that every problem in it is
//! reported the same way, as `file:line:column: what was expected`.
//!
//! - [`Located`]: one problem at a place in a file (1-based line, column in characters).
//! - [`SourceText`]: a file's text with its line starts; reads files (an unreadable or
//!   non-UTF-8 file is a located error too), deserializes TOML with the parser's span, and
//!   finds the place of a dotted key for errors found after parsing.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};

/// One problem in a file, located at `file:line:col` (1-based; columns count characters).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Located {
    pub file: PathBuf,
    pub line: usize,
    pub col: usize,
    pub message: String,
}

impl Located {
    /// A problem with the file as a whole (unreadable, missing, ...), placed at 1:1.
    pub fn whole_file(file: &Path, message: impl Into<String>) -> Located {
        Located {
            file: file.to_path_buf(),
            line: 1,
            col: 1,
            message: message.into(),
        }
    }
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file.display(),
            self.line,
            self.col,
            self.message
        )
    }
}

impl std::error::Error for Located {}

/// Every problem of a file, or of several files, one per line when shown.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadErrors(pub Vec<Located>);

impl fmt::Display for LoadErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for LoadErrors {}

impl LoadErrors {
    /// Each problem as shown (`file:line:col: message`).
    pub fn lines(&self) -> Vec<String> {
        self.0.iter().map(ToString::to_string).collect()
    }
}

impl From<Located> for LoadErrors {
    fn from(e: Located) -> Self {
        LoadErrors(vec![e])
    }
}

/// 1-based line and column (in characters) of a byte offset of `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A file's text, named by its path in every message.
#[derive(Debug, Clone)]
pub struct SourceText {
    path: PathBuf,
    text: String,
}

/// Longest text file a loader reads (case, vehicle file, signal map, candidates), bytes.
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// Reads `path` whole unless it holds more than `max` bytes (a larger file is an error, read
/// no further than `max + 1` bytes: a device or a runaway file cannot exhaust memory).
pub fn read_at_most(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} MiB, the most it may be", max >> 20),
        ));
    }
    Ok(bytes)
}

impl SourceText {
    pub fn new(path: &Path, text: impl Into<String>) -> SourceText {
        SourceText {
            path: path.to_path_buf(),
            text: text.into(),
        }
    }

    /// Reads `path`; `what` names the kind of file in the message when it cannot be read
    /// ("vehicle file", "signal map"). Text that is not UTF-8 is located at its first bad
    /// byte.
    pub fn read(path: &Path, what: &str) -> Result<SourceText, Located> {
        Self::read_at_most(path, what, MAX_TEXT_FILE_BYTES)
    }

    /// [`SourceText::read`] of a file that may hold up to `max` bytes.
    pub fn read_at_most(path: &Path, what: &str, max: u64) -> Result<SourceText, Located> {
        let bytes = read_at_most(path, max)
            .map_err(|e| Located::whole_file(path, format!("cannot read {what}: {e}")))?;
        match String::from_utf8(bytes) {
            Ok(text) => Ok(SourceText::new(path, text)),
            Err(e) => {
                let good = e.utf8_error().valid_up_to();
                let bytes = e.into_bytes();
                let text = String::from_utf8_lossy(&bytes[..good]);
                let (line, col) = line_col(&text, good);
                Err(Located {
                    file: path.to_path_buf(),
                    line,
                    col,
                    message: format!("{what} is not UTF-8 text (byte {good} is not)"),
                })
            }
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// A problem at byte `offset`.
    pub fn at(&self, offset: usize, message: impl Into<String>) -> Located {
        let (line, col) = line_col(&self.text, offset);
        Located {
            file: self.path.clone(),
            line,
            col,
            message: message.into(),
        }
    }

    /// The text deserialized as `T`; a syntax or type error is located where the parser
    /// stopped.
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, Located> {
        toml::from_str(&self.text).map_err(|e| {
            self.at(
                e.span().map_or(0, |s| s.start),
                e.message().trim().to_string(),
            )
        })
    }

    /// The document with the places of its keys and values.
    pub fn document(&self) -> Result<toml::Spanned<DeTable<'_>>, Located> {
        DeTable::parse(&self.text).map_err(|e| {
            self.at(
                e.span().map_or(0, |s| s.start),
                e.message().trim().to_string(),
            )
        })
    }

    /// Byte offset of the value at dotted `key` (`body.mass_kg`, `elements.ud.clutch_gain`),
    /// or of the deepest table on the way that exists.
    pub fn key_offset(&self, key: &str) -> Option<usize> {
        self.key_path_offset(&key.split('.').collect::<Vec<_>>())
    }

    /// [`Self::key_offset`] with the key given as its parts (for keys that hold a dot).
    pub fn key_path_offset(&self, parts: &[&str]) -> Option<usize> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut table = doc.get_ref();
        let mut found = None;
        for &part in parts {
            let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
            found = Some(value.span().start);
            match value.get_ref() {
                DeValue::Table(t) => table = t,
                _ => break,
            }
        }
        found
    }

    /// Byte offset of the first quoted occurrence of `word` (for errors about a value that
    /// names something, like a DBC message).
    pub fn quoted(&self, word: &str) -> Option<usize> {
        self.text.find(&format!("\"{word}\"")).map(|o| o + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_larger_than_its_limit_is_refused_without_reading_it_all() {
        let path = std::env::temp_dir().join(format!("shiftbench-at-most-{}", std::process::id()));
        std::fs::write(&path, [b'x'; 10]).unwrap();
        assert_eq!(read_at_most(&path, 10).unwrap().len(), 10);
        let e = read_at_most(&path, 9).unwrap_err();
        assert!(e.to_string().contains("larger than"), "{e}");
        let _ = std::fs::remove_file(&path);
        // A device with no end.
        #[cfg(unix)]
        assert!(read_at_most(Path::new("/dev/zero"), 1 << 20).is_err());
    }

    #[test]
    fn places_are_one_based_and_count_characters() {
        let text = "a = 1\nb = \"ä\" x\n";
        assert_eq!(line_col(text, 0), (1, 1));
        assert_eq!(line_col(text, 6), (2, 1));
        // After the two-byte `ä` the column counts one character.
        let x = text.find('x').unwrap();
        assert_eq!(line_col(text, x), (2, 9));
        assert_eq!(line_col(text, 10_000), (3, 1));
    }

    #[test]
    fn a_type_error_is_located_where_the_parser_stopped() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            a: f64,
        }
        let src = SourceText::new(Path::new("t.toml"), "\n\na = \"x\"\n");
        let e = src.deserialize::<T>().unwrap_err();
        assert_eq!((e.line, e.col), (3, 5), "{e}");
        assert!(e.to_string().starts_with("t.toml:3:5: "), "{e}");
    }

    #[test]
    fn text_that_is_not_utf8_is_located_at_its_first_bad_byte() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, b"a = 1\nb = \"\xff\"\n").unwrap();
        let e = SourceText::read(&path, "vehicle file").unwrap_err();
        assert_eq!((e.line, e.col), (2, 6), "{e}");
        assert!(e.message.contains("not UTF-8"), "{e}");
    }

    #[test]
    fn a_dotted_key_is_found_at_its_value() {
        let src = SourceText::new(Path::new("v.toml"), "[body]\nmass_kg = 5\n");
        let o = src.key_offset("body.mass_kg").unwrap();
        assert_eq!(&src.text()[o..o + 1], "5");
        assert!(src.key_offset("body.missing").is_none());
    }
}
