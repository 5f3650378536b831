//! A recorded run: one column per signal of the registry (`signals::SIGNALS`), one row per
//! recorded plant step, values in each signal's user-facing unit.

use crate::signals::{SignalId, SIGNAL_COUNT, TIME_S};

/// Columnar trace of a case run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time between rows in seconds.
    pub step_s: f64,
    /// `columns[id]` holds signal `id`; all columns have the same length.
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    /// An empty trace with room for `capacity` rows.
    pub fn with_capacity(step_s: f64, capacity: usize) -> Self {
        Trace {
            step_s,
            columns: (0..SIGNAL_COUNT)
                .map(|_| Vec::with_capacity(capacity))
                .collect(),
        }
    }

    /// Appends one row; `row[id]` is signal `id`.
    pub fn push(&mut self, row: &[f64; SIGNAL_COUNT]) {
        for (col, v) in self.columns.iter_mut().zip(row.iter()) {
            col.push(*v);
        }
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn column(&self, id: SignalId) -> &[f64] {
        &self.columns[id]
    }

    pub fn time(&self) -> &[f64] {
        &self.columns[TIME_S]
    }

    /// Index of the first row at or after `time_s` (len() if none).
    pub fn index_at(&self, time_s: f64) -> usize {
        self.time().partition_point(|&t| t < time_s - 1e-12)
    }
}
