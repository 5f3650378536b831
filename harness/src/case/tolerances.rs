//! `[tolerances]` of a case file: the case's own bands for `shiftbench compare`, one table
//! per metric (the names of [`crate::compare::tolerance`]), `abs` and `rel` as in a tolerance
//! file:
//!
//! ```toml
//! [tolerances.shift_time_s]
//! abs = 0.08
//! [tolerances.flare_rpm]
//! rel = 0.3
//! ```
//!
//! Every problem is reported at its place: not a table, an unknown metric (with the nearest
//! name), an unknown key, a value that is not a finite number >= 0.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::de::DeValue;
use toml::Spanned;

use crate::case::error::Diag;
use crate::case::section::{self, Keys, Section};
use crate::compare::tolerance::{band_value_ok, known, unknown_metric, Band, BAND_VALUE_EXPECTED};

/// The keys of one metric's band.
const BAND_KEYS: &[&str] = &["abs", "rel"];

/// The bands of `[tolerances]`; the ones with errors are left out (the errors reported).
pub(crate) fn read(value: &Spanned<DeValue<'_>>, diag: &mut Diag<'_>) -> BTreeMap<String, Band> {
    let mut out = BTreeMap::new();
    let DeValue::Table(table) = value.get_ref() else {
        diag.at(
            &value.span(),
            format!(
                "`tolerances` must be a table of metrics (write [tolerances.METRIC] headers), found {}",
                value.get_ref().type_str()
            ),
        );
        return out;
    };
    for (key, entry) in table.iter() {
        let metric: &str = key.get_ref();
        if !known(metric) {
            diag.at(&key.span(), unknown_metric(metric, " in [tolerances]"));
            continue;
        }
        if let Some(band) = band(metric, entry, diag) {
            out.insert(metric.to_string(), band);
        }
    }
    out
}

/// One metric's table as read.
#[derive(Debug, Deserialize)]
struct RawBand {
    abs: Option<Spanned<f64>>,
    rel: Option<Spanned<f64>>,
}

/// One metric's `{abs, rel}`.
fn band(metric: &str, entry: &Spanned<DeValue<'_>>, diag: &mut Diag<'_>) -> Option<Band> {
    let keys = Keys {
        allowed: BAND_KEYS,
        expected: BAND_KEYS,
    };
    let section: Section<RawBand> =
        section::read(entry, format!("[tolerances.{metric}]"), keys, diag)?;
    let mut ok = !section.had_unknown_keys && section.bad_keys.is_empty();
    let mut value = |field: &Option<Spanned<f64>>, name: &str| match field {
        Some(v) if !band_value_ok(*v.get_ref()) => {
            diag.at(
                &v.span(),
                format!(
                    "[tolerances.{metric}] `{name}` = {}: expected {BAND_VALUE_EXPECTED}",
                    v.get_ref()
                ),
            );
            ok = false;
            0.0
        }
        Some(v) => *v.get_ref(),
        None => 0.0,
    };
    let band = Band {
        abs: value(&section.raw.abs, "abs"),
        rel: value(&section.raw.rel, "rel"),
    };
    ok.then_some(band)
}
