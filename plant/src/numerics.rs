//! Floating-point hygiene for states that decay towards zero.
//!
//! A first-order lag driven to zero (a released channel's control pressure, a filter at
//! rest) shrinks geometrically and, left alone, sinks into subnormal numbers, where every
//! operation costs tens of times more on x86 and the slowdown grows with the length of the
//! run. Flushing a result below the smallest normal number to zero keeps such states normal;
//! it changes nothing above 2.2e-308.

/// `x`, or zero when `x` is subnormal.
#[inline]
pub fn flush_subnormal(x: f64) -> f64 {
    if x.abs() < f64::MIN_POSITIVE {
        0.0
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_subnormals_are_flushed() {
        assert_eq!(flush_subnormal(f64::MIN_POSITIVE / 2.0), 0.0);
        assert_eq!(flush_subnormal(-5e-324), 0.0);
        assert_eq!(flush_subnormal(f64::MIN_POSITIVE), f64::MIN_POSITIVE);
        assert_eq!(flush_subnormal(-1e-300), -1e-300);
        assert_eq!(flush_subnormal(0.0), 0.0);
    }

    #[test]
    fn a_lag_released_to_zero_stays_normal() {
        let mut x = 500.0_f64;
        for _ in 0..200_000 {
            x = flush_subnormal(x + 0.05 * (0.0 - x));
            assert!(x == 0.0 || x.is_normal(), "{x:e}");
        }
        assert_eq!(x, 0.0);
    }
}
