//! A tractor run's trace: one column per [`super::signals`] signal, one row per plant
//! step, in user units; and its files, CSV (a header of the signals' names, codes written as
//! whole numbers) and MDF 4, each written to a temporary file and renamed.

use std::io::Write;
use std::path::Path;

use super::signals::{is_code, TractorSignalId, TIME_S, TRACTOR_SIGNALS, TRACTOR_SIGNAL_COUNT};
use crate::report::write_atomic_with;

/// One row of the trace.
pub type TractorRow = [f64; TRACTOR_SIGNAL_COUNT];

/// The columns of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TractorTrace {
    columns: Vec<Vec<f64>>,
}

impl TractorTrace {
    /// An empty trace with room for `rows`.
    pub fn with_capacity(rows: usize) -> TractorTrace {
        TractorTrace {
            columns: (0..TRACTOR_SIGNAL_COUNT)
                .map(|_| Vec::with_capacity(rows))
                .collect(),
        }
    }

    pub fn push(&mut self, row: &TractorRow) {
        if self.columns.is_empty() {
            *self = TractorTrace::with_capacity(1024);
        }
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn column(&self, id: TractorSignalId) -> &[f64] {
        self.columns.get(id).map_or(&[], Vec::as_slice)
    }

    pub fn time(&self) -> &[f64] {
        self.column(TIME_S)
    }

    /// The first row at or after `time_s` (`len()` if none).
    pub fn index_at(&self, time_s: f64) -> usize {
        self.time().partition_point(|&t| t < time_s - 1e-12)
    }

    /// Writes the trace as ASAM MDF 4 to `path`: `time_s` the master channel, every other
    /// column a channel named as in the CSV.
    pub fn write_mf4(&self, path: &Path) -> std::io::Result<()> {
        let names: Vec<&str> = TRACTOR_SIGNALS.iter().map(|s| s.name).collect();
        let columns: Vec<&[f64]> = (0..TRACTOR_SIGNAL_COUNT).map(|c| self.column(c)).collect();
        crate::report::write_columns_mdf(path, &names, &columns)
    }

    /// Writes the trace as CSV to `path` (a temporary file renamed into place).
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        write_atomic_with(path, |w| {
            let names: Vec<&str> = TRACTOR_SIGNALS.iter().map(|s| s.name).collect();
            writeln!(w, "{}", names.join(","))?;
            let mut line = String::with_capacity(TRACTOR_SIGNAL_COUNT * 10);
            for r in 0..self.len() {
                line.clear();
                for (c, col) in self.columns.iter().enumerate() {
                    if c > 0 {
                        line.push(',');
                    }
                    let v = col[r];
                    use std::fmt::Write as _;
                    let _ = if c == TIME_S {
                        write!(line, "{v:.4}")
                    } else if is_code(c) {
                        write!(line, "{}", v.round() as i64)
                    } else {
                        write!(line, "{v:.3}")
                    };
                }
                writeln!(w, "{line}")?;
            }
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tractor::signals::{ENGINE_RPM, GEAR};

    #[test]
    fn rows_in_columns_out_and_a_csv_with_a_header() {
        let mut t = TractorTrace::default();
        for k in 0..3 {
            let mut row = [0.0; TRACTOR_SIGNAL_COUNT];
            row[TIME_S] = k as f64 * 0.001;
            row[GEAR] = 2.0;
            row[ENGINE_RPM] = 1000.0 + k as f64 / 3.0;
            t.push(&row);
        }
        assert_eq!(t.len(), 3);
        assert_eq!(t.index_at(0.001), 1);
        let dir = crate::report::test_support::TestDir::new("tractor-trace");
        let path = dir.path().join("t.csv");
        t.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[0].starts_with("time_s,shuttle,"));
        let fields: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(fields.len(), TRACTOR_SIGNAL_COUNT);
        assert_eq!(fields[TIME_S], "0.0010");
        assert_eq!(fields[GEAR], "2");
        assert_eq!(fields[ENGINE_RPM], "1000.333");
        // As MDF 4: every column a channel of the names the CSV has.
        let mf4 = dir.path().join("t.mf4");
        t.write_mf4(&mf4).unwrap();
        let bytes = std::fs::read(&mf4).unwrap();
        let mdf = mf4_rs::api::mdf::MDF::from_bytes(bytes).unwrap();
        let names: Vec<String> = mdf
            .channel_groups()
            .iter()
            .flat_map(|g| g.channels())
            .filter_map(|c| c.name().ok().flatten())
            .collect();
        assert_eq!(names.len(), TRACTOR_SIGNAL_COUNT);
        assert_eq!(names[0], "time_s");
        assert!(names.iter().any(|n| n == "engine_rpm"));
    }
}
