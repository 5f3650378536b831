//! Piecewise-linear lookup tables over one variable, clamped at both ends.

use serde::Deserialize;

/// A table of `(x, y)` breakpoints with strictly increasing `x`. Outside the range the end
/// values hold (no extrapolation).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawTable")]
pub struct Table1 {
    x: Vec<f64>,
    y: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl TryFrom<RawTable> for Table1 {
    type Error = String;
    fn try_from(raw: RawTable) -> Result<Self, String> {
        Table1::new(raw.x, raw.y)
    }
}

impl Table1 {
    /// Builds a table; `x` must be strictly increasing, finite, and as long as `y` (>= 1).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, String> {
        if x.is_empty() || x.len() != y.len() {
            return Err(format!(
                "table needs equal, non-zero numbers of x and y values (got {} and {})",
                x.len(),
                y.len()
            ));
        }
        if x.iter().chain(y.iter()).any(|v| !v.is_finite()) {
            return Err("table values must be finite".into());
        }
        if x.windows(2).any(|w| w[1] <= w[0]) {
            return Err("table x values must be strictly increasing".into());
        }
        Ok(Table1 { x, y })
    }

    /// Interpolated value at `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        contract::table::interpolate(&self.x, &self.y, x)
    }

    pub fn xs(&self) -> &[f64] {
        &self.x
    }

    pub fn ys(&self) -> &[f64] {
        &self.y
    }

    /// A new table with every y mapped through `f`.
    pub fn map_y(&self, f: impl Fn(f64) -> f64) -> Table1 {
        Table1 {
            x: self.x.clone(),
            y: self.y.iter().map(|&y| f(y)).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let t = Table1::new(vec![0.0, 1.0, 3.0], vec![10.0, 20.0, 0.0]).unwrap();
        assert_eq!(t.eval(-1.0), 10.0);
        assert_eq!(t.eval(0.5), 15.0);
        assert_eq!(t.eval(2.0), 10.0);
        assert_eq!(t.eval(5.0), 0.0);
        assert_eq!(t.eval(1.0), 20.0);
    }

    #[test]
    fn rejects_bad_tables() {
        assert!(Table1::new(vec![], vec![]).is_err());
        assert!(Table1::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Table1::new(vec![0.0, 1.0], vec![1.0]).is_err());
        assert!(Table1::new(vec![0.0, f64::NAN], vec![1.0, 2.0]).is_err());
    }
}
