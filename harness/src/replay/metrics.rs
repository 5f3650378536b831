//! How far a model series is from a measured one: RMSE, range-normalised RMSE, largest error
//! (and when), and fit % (100 (1 - |e| / |y - mean y|), the System Identification Toolbox's
//! NRMSE fit: 100 is a perfect match, 0 no better than the mean, negative worse), over all
//! samples or a regime's; and the worst windows.

use serde::Serialize;

/// Errors of one signal over one set of samples, in the signal's user unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignalError {
    pub samples: usize,
    pub rmse: f64,
    /// RMSE over the measured signal's range on the whole recording.
    pub nrmse: f64,
    pub max_abs: f64,
    /// When the largest error occurred, s from the recording's start.
    pub max_at_s: f64,
    pub fit_pct: f64,
}

/// Errors of `model` against `measured` over the samples where `mask` holds (all when
/// `None`); `range` normalises the RMSE; `time_s` dates the largest error. `None` when no
/// sample is selected.
pub fn signal_error(
    model: &[f64],
    measured: &[f64],
    mask: Option<&[bool]>,
    range: f64,
    time_s: &[f64],
) -> Option<SignalError> {
    let n = model.len().min(measured.len());
    let pick = |k: usize| mask.is_none_or(|m| m[k]);
    let idx: Vec<usize> = (0..n).filter(|&k| pick(k)).collect();
    if idx.is_empty() {
        return None;
    }
    let count = idx.len() as f64;
    let mean = idx.iter().map(|&k| measured[k]).sum::<f64>() / count;
    let (mut sse, mut sst, mut max_abs, mut max_k) = (0.0, 0.0, 0.0, idx[0]);
    for &k in &idx {
        let e = model[k] - measured[k];
        sse += e * e;
        sst += (measured[k] - mean).powi(2);
        if e.abs() > max_abs {
            max_abs = e.abs();
            max_k = k;
        }
    }
    let rmse = (sse / count).sqrt();
    let fit_pct = if sst > 0.0 {
        100.0 * (1.0 - (sse / sst).sqrt())
    } else if sse == 0.0 {
        100.0
    } else {
        f64::NEG_INFINITY
    };
    Some(SignalError {
        samples: idx.len(),
        rmse,
        nrmse: if range > 0.0 { rmse / range } else { 0.0 },
        max_abs,
        max_at_s: time_s[max_k] - time_s[0],
        fit_pct: fit_pct.max(-999.0),
    })
}

/// A stretch of the recording, s from its start, and the RMSE in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    pub start_s: f64,
    pub end_s: f64,
    pub rmse: f64,
}

/// The `count` worst non-overlapping windows of `width` samples (stepping a quarter width).
pub fn worst_windows(
    model: &[f64],
    measured: &[f64],
    width: usize,
    count: usize,
    step_s: f64,
) -> Vec<Window> {
    let n = model.len().min(measured.len());
    if n == 0 || width == 0 {
        return Vec::new();
    }
    let width = width.min(n);
    let stride = (width / 4).max(1);
    // Prefix sums of squared errors make every window O(1).
    let mut prefix = vec![0.0; n + 1];
    for k in 0..n {
        let e = model[k] - measured[k];
        prefix[k + 1] = prefix[k] + e * e;
    }
    let mut all: Vec<(usize, f64)> = (0..=n - width)
        .step_by(stride)
        .map(|s| (s, ((prefix[s + width] - prefix[s]) / width as f64).sqrt()))
        .collect();
    all.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut picked: Vec<(usize, f64)> = Vec::new();
    for (s, r) in all {
        if picked.len() == count {
            break;
        }
        if picked
            .iter()
            .all(|(p, _)| s + width <= *p || *p + width <= s)
        {
            picked.push((s, r));
        }
    }
    picked
        .into_iter()
        .map(|(s, rmse)| Window {
            start_s: s as f64 * step_s,
            end_s: (s + width) as f64 * step_s,
            rmse,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_of_a_known_offset() {
        let t: Vec<f64> = (0..4).map(|k| k as f64).collect();
        let y = [0.0, 1.0, 2.0, 3.0];
        let m = [0.0, 1.0, 2.0, 5.0];
        let e = signal_error(&m, &y, None, 3.0, &t).unwrap();
        assert_eq!(e.samples, 4);
        assert!((e.rmse - 1.0).abs() < 1e-12);
        assert!((e.nrmse - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!((e.max_abs, e.max_at_s), (2.0, 3.0));
        // |e| = 2, |y - mean| = sqrt(5): fit = 100 (1 - 2 / sqrt 5).
        assert!((e.fit_pct - 100.0 * (1.0 - 2.0 / 5f64.sqrt())).abs() < 1e-9);
        let only_first = signal_error(&m, &y, Some(&[true, true, false, false]), 3.0, &t).unwrap();
        assert_eq!((only_first.samples, only_first.rmse), (2, 0.0));
        assert!(signal_error(&m, &y, Some(&[false; 4]), 3.0, &t).is_none());
    }

    #[test]
    fn the_worst_window_is_where_the_error_is() {
        let y = vec![0.0; 100];
        let mut m = vec![0.0; 100];
        for v in &mut m[60..70] {
            *v = 1.0;
        }
        m[10] = 0.5;
        let w = worst_windows(&m, &y, 20, 2, 0.01);
        assert_eq!(w.len(), 2);
        assert!(w[0].start_s <= 0.60 && w[0].end_s >= 0.70, "{w:?}");
        assert!(w[1].start_s <= 0.10 && w[1].end_s > 0.10, "{w:?}");
    }
}
