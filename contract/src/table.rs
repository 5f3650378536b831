//! The piecewise-linear lookup every curve of the bench uses (the plant's tables, the TCM's
//! calibration curves, a signal map's sensor curve): linear between breakpoints, the end
//! values held outside them (no extrapolation).

/// The value at `x` of the curve through `(xs[i], ys[i])`; `xs` strictly increasing, as long
/// as `ys`, at least one point.
#[inline]
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    // Curves are short (<= ~20 points): a linear scan beats a binary search.
    let mut i = 1;
    while xs[i] < x {
        i += 1;
    }
    let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + t * (ys[i] - ys[i - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_between_points_and_holds_the_ends() {
        let (xs, ys) = ([0.0, 1.0, 3.0], [10.0, 20.0, 0.0]);
        assert_eq!(interpolate(&xs, &ys, -5.0), 10.0);
        assert_eq!(interpolate(&xs, &ys, 0.5), 15.0);
        assert_eq!(interpolate(&xs, &ys, 1.0), 20.0);
        assert_eq!(interpolate(&xs, &ys, 2.0), 10.0);
        assert_eq!(interpolate(&xs, &ys, 9.0), 0.0);
        assert_eq!(interpolate(&[2.0], &[7.0], 5.0), 7.0);
    }
}
