//! A recorded run: [`recorder`] turns each step into a row of user-unit values; [`Trace`]
//! keeps the rows.
//!
//! A trace: one column per signal of the registry (`signals::SIGNALS`), one row per
//! recorded plant step, values in each signal's user-facing unit.
//!
//! Storage is one column-major buffer with room for `capacity` rows per column, so appending
//! a row is one store per signal (the recorder runs every plant step) and every column is a
//! contiguous slice for the checks. The buffer is zero-allocated: untouched capacity costs
//! no memory until written.

pub mod recorder;

use crate::signals::{SignalId, SIGNAL_COUNT, TIME_S};

/// Columnar trace of a case run.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Time between rows in seconds.
    pub step_s: f64,
    /// Column `c` occupies `data[c * capacity .. c * capacity + len]`.
    data: Vec<f64>,
    capacity: usize,
    len: usize,
}

impl Trace {
    /// An empty trace with room for `capacity` rows (it grows if more are pushed).
    pub fn with_capacity(step_s: f64, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Trace {
            step_s,
            data: vec![0.0; capacity * SIGNAL_COUNT],
            capacity,
            len: 0,
        }
    }

    /// Appends one row; `row[id]` is signal `id`.
    #[inline]
    pub fn push(&mut self, row: &[f64; SIGNAL_COUNT]) {
        if self.len == self.capacity {
            self.grow();
        }
        let (cap, len) = (self.capacity, self.len);
        for (c, v) in row.iter().enumerate() {
            self.data[c * cap + len] = *v;
        }
        self.len += 1;
    }

    fn grow(&mut self) {
        let new_cap = (self.capacity * 2).max(1024);
        let mut data = vec![0.0; new_cap * SIGNAL_COUNT];
        for c in 0..SIGNAL_COUNT {
            data[c * new_cap..c * new_cap + self.len].copy_from_slice(self.column(c));
        }
        self.data = data;
        self.capacity = new_cap;
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn column(&self, id: SignalId) -> &[f64] {
        if self.capacity == 0 {
            return &[];
        }
        let start = id * self.capacity;
        &self.data[start..start + self.len]
    }

    /// Every column, in signal order.
    pub fn columns(&self) -> impl Iterator<Item = &[f64]> + '_ {
        (0..SIGNAL_COUNT).map(move |c| self.column(c))
    }

    pub fn time(&self) -> &[f64] {
        self.column(TIME_S)
    }

    /// Index of the first row at or after `time_s` (len() if none).
    pub fn index_at(&self, time_s: f64) -> usize {
        self.time().partition_point(|&t| t < time_s - 1e-12)
    }
}

impl PartialEq for Trace {
    /// Same step and the same values in every column (bitwise-equal floats compare equal;
    /// unused capacity does not count).
    fn eq(&self, other: &Self) -> bool {
        self.step_s == other.step_s && self.len == other.len && self.columns().eq(other.columns())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_in_columns_out_across_growth() {
        let mut t = Trace::with_capacity(0.001, 2);
        for i in 0..3000 {
            let mut row = [0.0; SIGNAL_COUNT];
            for (c, v) in row.iter_mut().enumerate() {
                *v = (i * 100 + c) as f64;
            }
            t.push(&row);
        }
        assert_eq!(t.len(), 3000);
        assert_eq!(t.column(3)[2999], 299903.0);
        assert_eq!(t.column(SIGNAL_COUNT - 1)[0], (SIGNAL_COUNT - 1) as f64);
        assert_eq!(t.columns().count(), SIGNAL_COUNT);
        assert!(Trace::default().column(4).is_empty());
    }
}
