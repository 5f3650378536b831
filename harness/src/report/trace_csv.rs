//! A recorded [`Trace`] as CSV: a header row with the signal names of
//! [`SIGNALS`](crate::signals::SIGNALS) (which carry their units), then one row per sample.
//!
//! Formatting per column: `time_s` with 6 decimals; the integral code signals (`brake_on`,
//! `prndl`, `gear_cmd`, `gear`, `tcm_phase` and the shift flags) as integers; everything else
//! as the shortest decimal that parses back to the identical `f64` (exponent notation for
//! very small or very large magnitudes). Rows are built in one reused buffer, so writing does
//! not allocate per value.

use std::io::{self, Write};
use std::path::Path;

use super::atomic::write_atomic_with;
use super::number_text::{push_int, push_micro, push_shortest};
use crate::signals::{
    BRAKE_ON, GEAR, GEAR_CMD, PRNDL, SHIFT_BEGIN, SHIFT_FINISH, SIGNALS, SIGNAL_COUNT, SYR,
    TCM_PHASE, TIME_S,
};
use crate::trace::Trace;

/// Signals holding small integer codes or flags, printed without a fractional part.
const INTEGER_SIGNALS: [usize; 8] = [
    BRAKE_ON,
    PRNDL,
    GEAR_CMD,
    GEAR,
    TCM_PHASE,
    SHIFT_BEGIN,
    SYR,
    SHIFT_FINISH,
];

/// How one column's values are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    /// Fixed 6 decimals (time).
    Micro,
    /// Integer when the value is integral, float otherwise.
    Integer,
    /// Shortest round-trip float.
    Float,
}

fn column_format(id: usize) -> Format {
    if id == TIME_S {
        Format::Micro
    } else if INTEGER_SIGNALS.contains(&id) {
        Format::Integer
    } else {
        Format::Float
    }
}

/// Writes `trace` to `path` as CSV, atomically (see
/// [`write_atomic_with`](super::write_atomic_with)).
///
/// An empty trace (`Trace::default()`) yields the header only.
pub fn write_trace_csv(trace: &Trace, path: &Path) -> io::Result<()> {
    write_atomic_with(path, |w| write_csv(trace, w))
}

/// Streams header and rows of a trace into `w`.
pub fn write_csv(trace: &Trace, w: &mut impl Write) -> io::Result<()> {
    let mut line: Vec<u8> = Vec::with_capacity(SIGNAL_COUNT * 24);
    for (i, s) in SIGNALS.iter().enumerate() {
        if i > 0 {
            line.push(b',');
        }
        line.extend_from_slice(s.name.as_bytes());
    }
    line.push(b'\n');
    w.write_all(&line)?;

    let formats: Vec<Format> = (0..SIGNAL_COUNT).map(column_format).collect();
    let columns: Vec<&[f64]> = trace.columns().collect();
    for row in 0..trace.len() {
        line.clear();
        for (i, (col, fmt)) in columns.iter().zip(&formats).enumerate() {
            if i > 0 {
                line.push(b',');
            }
            push_value(&mut line, col[row], *fmt)?;
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

fn push_value(buf: &mut Vec<u8>, v: f64, fmt: Format) -> io::Result<()> {
    match fmt {
        Format::Micro => push_micro(buf, v),
        // Exactly representable integers (|v| < 2^53) convert to i64 losslessly.
        Format::Integer if v.fract() == 0.0 && v.abs() < 9_007_199_254_740_992.0 => {
            push_int(buf, v as i64)
        }
        Format::Integer | Format::Float => push_float(buf, v)?,
    }
    Ok(())
}

/// Shortest round-trip decimal; exponent form below 1e-4 and from 1e16 up, where the plain
/// form would be long.
fn push_float(buf: &mut Vec<u8>, v: f64) -> io::Result<()> {
    let a = v.abs();
    if a == 0.0 {
        buf.extend_from_slice(if v.is_sign_negative() { b"-0" } else { b"0" });
        Ok(())
    } else if !a.is_finite() {
        write!(buf, "{v}")
    } else {
        push_shortest(buf, v, (1e-4..1e16).contains(&a));
        Ok(())
    }
}

/// The trace file of case `case_name`: `<stem>.csv` ([`crate::case::file_name::stem`]).
pub fn trace_file_name(case_name: &str) -> String {
    format!("{}.csv", crate::case::file_name::stem(case_name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::TestDir;
    use crate::signals::{ENGINE_RPM, JERK_MPS3, TISS_RPM};

    fn sample_row(t: f64) -> [f64; SIGNAL_COUNT] {
        let mut row = [0.0; SIGNAL_COUNT];
        for (i, v) in row.iter_mut().enumerate() {
            // Awkward values: non-terminating binary fractions of varied magnitude.
            *v = (i as f64 + 1.0) / 3.0 * 10f64.powi(i as i32 % 7 - 3) + t;
        }
        for id in INTEGER_SIGNALS {
            row[id] = 1.0;
        }
        row[TIME_S] = t;
        row[GEAR] = 3.0;
        row[GEAR_CMD] = -1.0;
        row[PRNDL] = 3.0;
        row[SHIFT_BEGIN] = 1.0;
        row[TISS_RPM] = 2_345.678_901_234_5;
        row[ENGINE_RPM] = 1.0e-7 / 3.0;
        row[JERK_MPS3] = -0.1 - 0.2;
        row
    }

    #[test]
    fn header_and_rows_round_trip_bit_exactly() {
        let dir = TestDir::new("csv-roundtrip");
        let mut trace = Trace::with_capacity(0.001, 2);
        let rows = [sample_row(0.001), sample_row(1.234_567_891)];
        for r in &rows {
            trace.push(r);
        }
        let path = dir.path().join("t.csv");
        write_trace_csv(&trace, &path).expect("write");
        let text = std::fs::read_to_string(&path).expect("read");
        let mut lines = text.lines();

        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let names: Vec<&str> = SIGNALS.iter().map(|s| s.name).collect();
        assert_eq!(header, names);
        assert_eq!(header[0], "time_s");

        for expected in &rows {
            let fields: Vec<&str> = lines.next().expect("row").split(',').collect();
            assert_eq!(fields.len(), SIGNAL_COUNT);
            assert_eq!(fields[TIME_S], format!("{:.6}", expected[TIME_S]));
            for id in INTEGER_SIGNALS {
                assert!(
                    !fields[id].contains('.'),
                    "{} = {}",
                    SIGNALS[id].name,
                    fields[id]
                );
            }
            assert_eq!(fields[GEAR], "3");
            assert_eq!(fields[GEAR_CMD], "-1");
            for (id, field) in fields.iter().enumerate().skip(1) {
                let parsed: f64 = field.parse().expect("number");
                assert_eq!(
                    parsed.to_bits(),
                    expected[id].to_bits(),
                    "{} = {field}",
                    SIGNALS[id].name
                );
            }
        }
        assert!(lines.next().is_none());
    }

    #[test]
    fn float_formatting_is_compact_and_exact() {
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (0.5, "0.5"),
            (2345.5, "2345.5"),
            (1e-7, "1e-7"),
            (1.5e20, "1.5e20"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, s) in cases {
            let mut buf = Vec::new();
            push_float(&mut buf, v).expect("fmt");
            assert_eq!(String::from_utf8(buf).expect("utf8"), s);
        }
        for v in [
            0.1 + 0.2,
            1.0 / 3.0,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e-5 / 7.0,
        ] {
            let mut buf = Vec::new();
            push_float(&mut buf, v).expect("fmt");
            let parsed: f64 = std::str::from_utf8(&buf)
                .expect("utf8")
                .parse()
                .expect("f64");
            assert_eq!(parsed.to_bits(), v.to_bits());
        }
    }

    #[test]
    fn non_integral_code_value_is_not_truncated() {
        let mut buf = Vec::new();
        push_value(&mut buf, 2.5, Format::Integer).expect("fmt");
        push_value(&mut buf, 1e300, Format::Integer).expect("fmt");
        assert_eq!(buf, b"2.51e300");
    }

    #[test]
    fn default_trace_writes_header_only() {
        let dir = TestDir::new("csv-edge");
        let path = dir.path().join("empty.csv");
        write_trace_csv(&Trace::default(), &path).expect("write");
        assert_eq!(
            std::fs::read_to_string(&path)
                .expect("read")
                .lines()
                .count(),
            1
        );
    }

    #[test]
    fn file_names_are_sanitized() {
        assert_eq!(
            trace_file_name("upshift[tft_c=-20,throttle_pct=15]"),
            "upshift[tft_c=-20,throttle_pct=15].csv"
        );
        assert_eq!(trace_file_name("a/b\\c d:é*"), "a_b_c_d___.csv");
        assert_eq!(trace_file_name("1-2+up.v2"), "1-2+up.v2.csv");
        assert_eq!(trace_file_name(""), "_.csv");
        assert_eq!(trace_file_name(".hidden"), "_hidden.csv");
        assert_eq!(trace_file_name(".."), "_..csv");
    }
}
