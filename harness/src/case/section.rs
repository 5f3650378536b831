//! Reading one TOML table into its raw struct: every unknown key is reported (with the
//! expected keys and a suggestion), the known keys are deserialized, and serde's type errors
//! become one-line messages naming the key.

use serde::de::IntoDeserializer;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::case::error::{Diag, Span};
use crate::case::suggest;

/// A table of the file, deserialized, with what the validators need to place errors.
#[derive(Debug)]
pub(crate) struct Section<T> {
    /// Where the table starts (its `[header]`, or the inline table).
    pub span: Span,
    /// How messages name the table: `[case]`, `[[check]] "1-2 time"`, `[[timeline]] #2`.
    pub label: String,
    /// The known keys present, with their spans.
    pub keys: Vec<(String, Span)>,
    /// Some key was unknown (likely a typo): "missing key" errors would only repeat it.
    pub had_unknown_keys: bool,
    /// Keys dropped because their value had the wrong type (already reported).
    pub bad_keys: Vec<String>,
    pub raw: T,
}

impl<T> Section<T> {
    /// The span of a key, or of the table when the key is absent.
    pub(crate) fn key_span(&self, key: &str) -> Span {
        self.keys
            .iter()
            .find(|(k, _)| k == key)
            .map_or_else(|| self.span.clone(), |(_, s)| s.clone())
    }

    /// `field`, or an error at the table's start when it is absent. `note` (may be empty)
    /// says why the key is needed, e.g. " (needed by `set`)". No error is reported when the
    /// table had unknown keys: the missing key is most likely one of them, misspelt.
    pub(crate) fn require<'r, V>(
        &self,
        diag: &mut Diag<'_>,
        key: &str,
        field: &'r Option<V>,
        note: &str,
    ) -> Option<&'r V> {
        let reported = self.had_unknown_keys || self.bad_keys.iter().any(|k| k == key);
        if field.is_none() && !reported {
            diag.at(
                &self.span,
                format!("{} is missing required key `{key}`{note}", self.label),
            );
        }
        field.as_ref()
    }
}

/// What a table may contain, and what to list when it contains something else.
pub(crate) struct Keys<'k> {
    pub allowed: &'k [&'k str],
    pub expected: &'k [&'k str],
}

/// Reads `value` as the table `label`. `None` when it is not a table or does not
/// deserialize; the errors are in `diag`.
pub(crate) fn read<T>(
    value: &Spanned<DeValue<'_>>,
    label: String,
    keys: Keys<'_>,
    diag: &mut Diag<'_>,
) -> Option<Section<T>>
where
    T: for<'de> Deserialize<'de>,
{
    let DeValue::Table(table) = value.get_ref() else {
        diag.at(
            &value.span(),
            format!(
                "{label} must be a table, found {}",
                value.get_ref().type_str()
            ),
        );
        return None;
    };
    let mut known = DeTable::new();
    let mut present = Vec::new();
    let mut had_unknown_keys = false;
    for (key, item) in table.iter() {
        let name: &str = key.get_ref();
        if keys.allowed.contains(&name) {
            known.insert(key.clone(), item.clone());
            present.push((name.to_string(), key.span()));
        } else {
            had_unknown_keys = true;
            diag.at(&key.span(), unknown_key(name, &label, keys.expected));
        }
    }
    // Deserialize; on a type error report it, drop that key and retry, so every bad value
    // of the table is reported and the rest still validates.
    let mut bad_keys = Vec::new();
    loop {
        let spanned = Spanned::new(value.span(), DeValue::Table(known.clone()));
        let error = match T::deserialize(spanned.into_deserializer()) {
            Ok(raw) => {
                present.retain(|(k, _)| !bad_keys.contains(k));
                present.sort_by_key(|(_, span)| span.start);
                return Some(Section {
                    span: value.span(),
                    label,
                    keys: present,
                    had_unknown_keys,
                    bad_keys,
                    raw,
                });
            }
            Err(error) => error,
        };
        let span = error.span().unwrap_or_else(|| value.span());
        let key = key_containing(&known, &span);
        diag.at(&span, serde_message(error.message(), key, &label));
        let key = key?.to_string();
        known.remove(key.as_str());
        bad_keys.push(key);
    }
}

/// "unknown key `x` in [initial]; expected one of: a, b; did you mean `y`?"
pub(crate) fn unknown_key(key: &str, label: &str, expected: &[&str]) -> String {
    format!(
        "unknown key `{key}` in {label}; expected one of: {}{}",
        expected.join(", "),
        suggest::did_you_mean(key, expected.iter().copied())
    )
}

/// The key whose name or value contains `span`.
fn key_containing<'t>(table: &'t DeTable<'_>, span: &Span) -> Option<&'t str> {
    table
        .iter()
        .find(|(key, value)| {
            let value_span = value.span();
            key.span() == *span || (value_span.start <= span.start && span.end <= value_span.end)
        })
        .map(|(key, _)| {
            let name: &str = key.get_ref();
            name
        })
}

/// A one-line message for a serde error, naming the key when known.
pub(crate) fn serde_message(message: &str, key: Option<&str>, label: &str) -> String {
    let (what, detail) = match expected_found(message) {
        Some((kind, text)) => (kind, text),
        None => ("invalid value", message.replace('\n', " ")),
    };
    match key {
        Some(key) => format!("{what} for `{key}` in {label}: {detail}"),
        None => format!("{what} in {label}: {detail}"),
    }
}

/// Rewrites serde's "invalid type: X, expected Y" as ("wrong type", "expected Y, found X").
fn expected_found(message: &str) -> Option<(&'static str, String)> {
    let (what, rest) = if let Some(rest) = message.strip_prefix("invalid type: ") {
        ("wrong type", rest)
    } else {
        ("invalid value", message.strip_prefix("invalid value: ")?)
    };
    let (found, expected) = rest.split_once(", expected ")?;
    Some((
        what,
        format!("expected {}, found {}", plain(expected), plain(found)),
    ))
}

/// serde's Rust-flavoured type names in TOML terms.
fn plain(text: &str) -> String {
    match text {
        "f64" | "f32" => "a number".into(),
        "a sequence" => "an array".into(),
        "sequence" => "an array".into(),
        "map" => "a table".into(),
        "a map" => "a table".into(),
        other => other.replace('\n', " "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewrites_serde_type_errors() {
        assert_eq!(
            serde_message(
                "invalid type: string \"x\", expected a number or a \"$variable\"",
                Some("duration_s"),
                "[case]"
            ),
            "wrong type for `duration_s` in [case]: expected a number or a \"$variable\", \
             found string \"x\""
        );
        assert_eq!(
            serde_message(
                "invalid type: map, expected a sequence",
                Some("tags"),
                "[case]"
            ),
            "wrong type for `tags` in [case]: expected an array, found a table"
        );
        assert_eq!(
            serde_message("something else", None, "[initial]"),
            "invalid value in [initial]: something else"
        );
    }

    #[test]
    fn unknown_key_lists_expected_and_suggests() {
        assert_eq!(
            unknown_key("gera", "[initial]", &["speed_kph", "gear"]),
            "unknown key `gera` in [initial]; expected one of: speed_kph, gear; \
             did you mean `gear`?"
        );
    }
}
