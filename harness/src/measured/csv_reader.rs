//! Reads a recording from CSV: one header row of column names (see [`super::schema`]), then
//! one row per sample. Columns the schema does not know are ignored (a bench trace has many
//! more); a required column that is missing, a column in the wrong unit, a value that is not a
//! finite number or is out of its plausible range, and time that does not increase or jumps by
//! more than [`MAX_SAMPLE_GAP_S`] are errors
//! naming the file, line, column and what was expected. Every error is reported at once (up to
//! a limit).

use std::path::Path;

use contract::io::SOLENOID_COUNT;

use super::channel_map::ChannelMap;
use super::schema::{base_name, element_columns, element_range, to_si, Column, COLUMNS};
use super::{Recording, RecordingErrors};
use crate::toml_source::SourceText;

/// Errors reported before giving up.
pub(super) const MAX_ERRORS: usize = 20;

/// A column found in the header (or, for MDF4, a channel found in the file).
pub(super) struct Found {
    pub column: Column,
    pub name: String,
    /// 0-based field index (CSV) or channel order (MDF4).
    pub index: usize,
    pub min: f64,
    pub max: f64,
}

/// Reads and checks a CSV recording whose headers are renamed by `map`.
pub fn read_csv(path: &Path, map: &ChannelMap) -> Result<Recording, RecordingErrors> {
    let src = SourceText::read_at_most(path, "recording", super::MAX_RECORDING_BYTES)
        .map_err(|e| vec![e.to_string()])?;
    Ok(parse_csv_mapped(
        &path.display().to_string(),
        src.text(),
        map,
    )?)
}

/// Parses CSV text with schema column names; `source` names it in errors.
pub fn parse_csv(source: &str, text: &str) -> Result<Recording, RecordingErrors> {
    Ok(parse_csv_mapped(source, text, &ChannelMap::default())?)
}

/// Parses CSV text whose headers are renamed by `map`.
pub fn parse_csv_mapped(
    source: &str,
    text: &str,
    map: &ChannelMap,
) -> Result<Recording, Vec<String>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let headers: csv::StringRecord = reader
        .headers()
        .map_err(|e| vec![format!("{source}:1:1: cannot read the header row: {e}")])?
        .iter()
        .map(|h| map.bench_name(h).to_string())
        .collect();
    let found = find_columns(source, &headers)?;
    let mut series: Vec<Vec<f64>> = vec![Vec::new(); found.len()];
    let mut errors = Vec::new();
    let mut last_time: Option<f64> = None;
    let time_index = found
        .iter()
        .position(|f| f.column == Column::Time)
        .expect("time is required");
    for record in reader.records() {
        if errors.len() >= MAX_ERRORS {
            errors.push(format!("{source}: more errors not shown"));
            break;
        }
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line());
                errors.push(format!("{source}:{line}:1: {e}"));
                continue;
            }
        };
        let line = record.position().map_or(0, |p| p.line());
        for (k, f) in found.iter().enumerate() {
            let raw = record.get(f.index).unwrap_or("");
            let at = format!("{source}:{line}:{}: column `{}`", f.index + 1, f.name);
            let v = match raw.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                Ok(_) => {
                    errors.push(format!("{at}: expected a finite number, got `{raw}`"));
                    continue;
                }
                Err(_) => {
                    errors.push(format!("{at}: expected a number, got `{raw}`"));
                    continue;
                }
            };
            if let Some(why) = value_problem(f, v) {
                errors.push(format!("{at}: {why}"));
                continue;
            }
            if k == time_index {
                if let Some(why) = last_time.and_then(|t0| time_step_problem(t0, v)) {
                    errors.push(format!("{at}: {why}"));
                }
                last_time = Some(v);
            }
            series[k].push(to_si(f.column, v));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    if series[time_index].len() < 2 {
        // At the row after the last one there is (the header is line 1).
        let n = series[time_index].len();
        return Err(vec![format!(
            "{source}:{}:1: expected at least two rows of samples, got {n}",
            n + 2
        )]);
    }
    let mut plausibility = unit_plausibility(&found, &series, |f| {
        format!("{source}:2:{}: column `{}`", f.index + 1, f.name)
    });
    if !plausibility.is_empty() {
        plausibility.truncate(MAX_ERRORS);
        return Err(plausibility);
    }
    Ok(assemble(source, &found, series))
}

/// Longest gap between two samples of a recording, s: play-back fills a gap by holding and
/// interpolating, which over more than this is no measurement; a longer pause is two
/// recordings.
pub const MAX_SAMPLE_GAP_S: f64 = 1.0;

/// What is wrong with a sample at time `t` after one at `t0`, s: time that does not increase,
/// or a gap over [`MAX_SAMPLE_GAP_S`].
pub(super) fn time_step_problem(t0: f64, t: f64) -> Option<String> {
    if t <= t0 {
        Some(format!(
            "time must increase from row to row, got {t} after {t0}"
        ))
    } else if t - t0 > MAX_SAMPLE_GAP_S {
        Some(format!(
            "time jumps by {:.3} s from {t0} to {t}: gaps over {MAX_SAMPLE_GAP_S} s are not \
             a recording (split it there)",
            t - t0
        ))
    } else {
        None
    }
}

/// Every schema column with its plausible range: (column, name, required, min, max).
pub(super) fn wanted_columns() -> Vec<(Column, String, bool, f64, f64)> {
    let mut wanted: Vec<(Column, String, bool, f64, f64)> = COLUMNS
        .iter()
        .map(|d| (d.column, d.name.to_string(), d.required, d.min, d.max))
        .collect();
    for (column, name) in element_columns() {
        let (min, max) = element_range(column);
        wanted.push((column, name, false, min, max));
    }
    wanted
}

/// Locates every schema column in the header.
fn find_columns(source: &str, headers: &csv::StringRecord) -> Result<Vec<Found>, Vec<String>> {
    let names: Vec<&str> = headers.iter().collect();
    let mut errors = Vec::new();
    let mut found = Vec::new();
    for (column, name, required, min, max) in wanted_columns() {
        let hits: Vec<usize> = (0..names.len()).filter(|&i| names[i] == name).collect();
        if hits.len() > 1 {
            errors.push(format!(
                "{source}:1:{}: column `{name}` appears {} times",
                hits[1] + 1,
                hits.len()
            ));
            continue;
        }
        if let Some(&index) = hits.first() {
            found.push(Found {
                column,
                name,
                index,
                min,
                max,
            });
            continue;
        }
        // A column for this signal in another unit?
        let base = base_name(&name).unwrap_or(&name);
        let other = names
            .iter()
            .enumerate()
            .find(|(_, h)| base_name(h) == Some(base) && **h != name);
        if let Some((i, h)) = other {
            errors.push(format!(
                "{source}:1:{}: column `{h}`: this schema takes `{name}` (convert the values \
                 and name the column so)",
                i + 1
            ));
        } else if required {
            errors.push(format!(
                "{source}:1:1: missing required column `{name}` (the header has: {})",
                names.join(", ")
            ));
        }
    }
    if errors.is_empty() {
        Ok(found)
    } else {
        Err(errors)
    }
}

/// Why a single value is not acceptable, if it is not.
pub(super) fn value_problem(f: &Found, v: f64) -> Option<String> {
    match f.column {
        Column::GearCmd if v.fract() != 0.0 || !(-1.0..=6.0).contains(&v) => {
            Some(format!("expected a gear -1..6 (an integer), got {v}"))
        }
        Column::BrakeOn if v != 0.0 && v != 1.0 => Some(format!("expected 0 or 1, got {v}")),
        _ if v < f.min || v > f.max => Some(format!(
            "{v} is outside the plausible range {}..{} of this column's unit",
            f.min, f.max
        )),
        _ => None,
    }
}

/// Whole-column checks for values recorded in another unit than the name says, on the
/// columns' SI series; `at` says where a column is.
pub(super) fn unit_plausibility(
    found: &[Found],
    series: &[Vec<f64>],
    at: impl Fn(&Found) -> String,
) -> Vec<String> {
    let mut errors = Vec::new();
    for (f, s) in found.iter().zip(series) {
        let max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let at = at(f);
        match f.column {
            Column::Throttle if max > 0.0 && max <= 0.01 => errors.push(format!(
                "{at}: every value is within 0..1: looks like a fraction; expected percent 0..100"
            )),
            Column::EngineSpeed if max > 0.0 && max < plant::units::rpm_to_rad_s(400.0) => errors
                .push(format!(
                    "{at}: never reaches 400: looks like rad/s or krpm; expected rpm"
                )),
            Column::Current(_) if max > 0.0 && max <= 0.0012 => errors.push(format!(
                "{at}: every value is within 0..1.2: looks like amperes; expected mA"
            )),
            _ => {}
        }
    }
    errors
}

/// Builds the recording from the columns' SI series.
pub(super) fn assemble(source: &str, found: &[Found], series: Vec<Vec<f64>>) -> Recording {
    let mut rec = Recording {
        source: source.to_string(),
        time_s: Vec::new(),
        throttle_frac: Vec::new(),
        gear_cmd: Vec::new(),
        brake_on: Vec::new(),
        engine_torque_nm: Vec::new(),
        engine_rad_s: Vec::new(),
        brake_torque_nm: Vec::new(),
        tiss_rad_s: Vec::new(),
        toss_rad_s: Vec::new(),
        speed_mps: Vec::new(),
        tft_c: None,
        grade_frac: None,
        current_a: std::array::from_fn(|_| None),
        pressure_kpa: std::array::from_fn(|_| None),
    };
    for (f, s) in found.iter().zip(series) {
        match f.column {
            Column::Time => rec.time_s = s,
            Column::Throttle => rec.throttle_frac = s,
            Column::GearCmd => rec.gear_cmd = s.iter().map(|&g| g as i8).collect(),
            Column::BrakeOn => rec.brake_on = s.iter().map(|&b| b != 0.0).collect(),
            Column::EngineTorque => rec.engine_torque_nm = s,
            Column::EngineSpeed => rec.engine_rad_s = s,
            Column::BrakeTorque => rec.brake_torque_nm = s,
            Column::Tiss => rec.tiss_rad_s = s,
            Column::Toss => rec.toss_rad_s = s,
            Column::VehicleSpeed => rec.speed_mps = s,
            Column::Tft => rec.tft_c = Some(s),
            Column::Grade => rec.grade_frac = Some(s),
            Column::Current(i) if i < SOLENOID_COUNT => rec.current_a[i] = Some(s),
            Column::Pressure(i) if i < SOLENOID_COUNT => rec.pressure_kpa[i] = Some(s),
            _ => {}
        }
    }
    rec
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "time_s,throttle_pct,gear_cmd,brake_on,engine_torque_nm,engine_rpm,\
                          brake_torque_nm,tiss_rpm,toss_rpm,vehicle_speed_kph";

    fn rows(body: &str) -> String {
        format!("{HEADER}\n{body}")
    }

    #[test]
    fn a_good_file_reads_in_si() {
        let text =
            rows("0.000,20,1,0,100,1500,0,1200,300,10\n0.005,21,1,0,101,1510,0,1210,302,10.1\n");
        let r = parse_csv("d.csv", &text).expect("valid");
        assert_eq!(r.len(), 2);
        assert_eq!(r.gear_cmd, [1, 1]);
        assert!((r.throttle_frac[1] - 0.21).abs() < 1e-12);
        assert!((r.speed_mps[0] - 10.0 / 3.6).abs() < 1e-12);
        assert!(r.tft_c.is_none() && !r.has_all_currents());
    }

    #[test]
    fn a_missing_column_is_named() {
        let text = "time_s,throttle_pct\n0,1\n1,2\n";
        let e = parse_csv("d.csv", text).unwrap_err();
        assert!(
            e.iter()
                .any(|m| m.starts_with("d.csv:1:1: missing required column `gear_cmd`")),
            "{e:?}"
        );
    }

    #[test]
    fn a_column_in_the_wrong_unit_is_named() {
        let text = HEADER.replace("tiss_rpm", "tiss_rad_s") + "\n0,0,1,0,0,800,0,0,0,0\n";
        let e = parse_csv("d.csv", &text).unwrap_err();
        assert!(
            e.iter().any(|m| m.contains("d.csv:1:8: column `tiss_rad_s`: this schema takes `tiss_rpm`")),
            "{e:?}"
        );
    }

    #[test]
    fn a_gap_in_time_is_a_located_error_not_an_allocation() {
        let text = rows(
            "0.000,20,1,0,100,1500,0,1200,300,10\n\
             0.0105,20,1,0,100,1500,0,1200,300,10\n\
             999999999,20,1,0,100,1500,0,1200,300,10\n",
        );
        let e = parse_csv("d.csv", &text).unwrap_err();
        assert!(
            e.iter().any(
                |m| m.starts_with("d.csv:4:1: column `time_s`: time jumps by")
                    && m.contains("split it there")
            ),
            "{e:?}"
        );
    }

    #[test]
    fn bad_values_name_line_and_column() {
        let text = rows(
            "0.000,20,1,0,100,1500,0,1200,300,10\n\
             0.005,NaN,1,0,100,1500,0,1200,300,10\n\
             0.004,20,2.5,0,100,1500,0,1200,300,10\n\
             0.010,20,1,3,100,1500,0,1200,300,x\n",
        );
        let e = parse_csv("d.csv", &text).unwrap_err();
        let want = [
            "d.csv:3:2: column `throttle_pct`: expected a finite number, got `NaN`",
            "d.csv:4:1: column `time_s`: time must increase from row to row, got 0.004 after 0.005",
            "d.csv:4:3: column `gear_cmd`: expected a gear -1..6 (an integer), got 2.5",
            "d.csv:5:4: column `brake_on`: expected 0 or 1, got 3",
            "d.csv:5:10: column `vehicle_speed_kph`: expected a number, got `x`",
        ];
        for w in want {
            assert!(e.iter().any(|m| m == w), "missing {w:?} in {e:?}");
        }
    }

    #[test]
    fn values_in_another_unit_than_the_name_are_caught() {
        let text = rows("0,0.2,1,0,100,1500,0,1200,300,10\n1,0.3,1,0,100,1500,0,1200,300,10\n");
        let e = parse_csv("d.csv", &text).unwrap_err();
        assert!(
            e[0].contains("looks like a fraction; expected percent"),
            "{e:?}"
        );
        let text = rows("0,20,1,0,100,150,0,120,30,10\n1,20,1,0,100,157,0,120,30,10\n");
        let e = parse_csv("d.csv", &text).unwrap_err();
        assert!(
            e[0].contains("looks like rad/s or krpm; expected rpm"),
            "{e:?}"
        );
    }

    #[test]
    fn a_ragged_row_is_an_error() {
        let text = rows("0,20,1,0,100,1500,0,1200,300,10\n1,20,1\n");
        let e = parse_csv("d.csv", &text).unwrap_err();
        assert!(e[0].starts_with("d.csv:3:1:"), "{e:?}");
    }
}
