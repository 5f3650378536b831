//! A gear set by its apply chart ([`GearSetDesc`]): the slip row of every element of the chart
//! from the gears' ratios alone, the way the notes derive the A6's (a linear function of the
//! input, output and internal speeds has 2 unknowns per element once its input coefficient
//! is 1, the reference and the gauge fix 3 of them, and the chart's gears the rest).
//!
//! With the reference engaged the internal speed is 0, so the element `k` that makes a gear
//! of ratio `R_k` with the reference has the row `w_in - R_k w_out + c_k u`. A gear `g` of
//! two other elements, one (`k`) with a known `c_k`, fixes the internal speed at that gear,
//! `u_g = (R_k - R_g) / c_k` per unit output speed, and with it the other's
//! `c_j = (R_j - R_g) / u_g`. The gears are swept in the chart's order until nothing more
//! follows; every gear is then checked to lock exactly its two elements.

use super::description::GearSetDesc;
use super::kinematics::PowertrainError;

/// What an element of the chart is known to be so far.
#[derive(Debug, Clone, Copy, Default)]
struct Coefficients {
    /// The ratio of the gear it makes with the reference.
    ratio: Option<f64>,
    /// Its coefficient on the internal speed.
    internal: Option<f64>,
}

/// The slip rows of the chart's elements (in `elements`' order) over the powertrain's
/// coordinates: `input` and `output` the rows of the set's input and output bodies,
/// `internal` the index of the set's internal speed.
pub(super) fn chart_rows(
    set: &GearSetDesc,
    elements: &[String],
    input: &[f64],
    output: &[f64],
    internal: usize,
) -> Result<Vec<Vec<f64>>, PowertrainError> {
    let err = |message: String| PowertrainError::GearSet {
        set: set.name.clone(),
        message,
    };
    let at = |name: &str| {
        elements
            .iter()
            .position(|e| e == name)
            .expect("the chart's elements are collected from its gears")
    };
    let reference = elements
        .iter()
        .position(|e| *e == set.reference)
        .ok_or_else(|| err(format!("the reference `{}` makes no gear", set.reference)))?;
    let gauge = elements
        .iter()
        .position(|e| *e == set.gauge)
        .ok_or_else(|| err(format!("the gauge `{}` makes no gear", set.gauge)))?;
    if gauge == reference {
        return Err(err(format!(
            "the gauge `{}` is the reference; name another element",
            set.gauge
        )));
    }
    let mut known = vec![Coefficients::default(); elements.len()];
    for gear in &set.gears {
        if !(gear.ratio.is_finite() && gear.ratio != 0.0) {
            return Err(err(format!(
                "gear `{}`: {} is not a ratio other than 0",
                gear.name, gear.ratio
            )));
        }
        let (a, b) = (at(&gear.engaged[0]), at(&gear.engaged[1]));
        if a == b {
            return Err(err(format!(
                "gear `{}` names `{}` twice",
                gear.name, gear.engaged[0]
            )));
        }
        let other = match (a == reference, b == reference) {
            (true, _) => b,
            (_, true) => a,
            _ => continue,
        };
        if known[other].ratio.is_some() {
            return Err(err(format!(
                "gear `{}`: `{}` makes a second gear with the reference `{}`",
                gear.name, elements[other], set.reference
            )));
        }
        known[other].ratio = Some(gear.ratio);
    }
    for (k, c) in known.iter().enumerate() {
        if k != reference && c.ratio.is_none() {
            return Err(err(format!(
                "`{}` makes no gear with the reference `{}`, so its ratio is not known",
                elements[k], set.reference
            )));
        }
    }
    known[gauge].internal = Some(1.0);
    loop {
        let mut progress = false;
        for gear in &set.gears {
            let (a, b) = (at(&gear.engaged[0]), at(&gear.engaged[1]));
            if a == reference || b == reference {
                continue;
            }
            let (from, to) = match (known[a].internal, known[b].internal) {
                (Some(_), None) => (a, b),
                (None, Some(_)) => (b, a),
                _ => continue,
            };
            let (rk, ck) = (known[from].ratio.expect("checked"), known[from].internal);
            let u = (rk - gear.ratio) / ck.expect("matched");
            let c = (known[to].ratio.expect("checked") - gear.ratio) / u;
            if !(c.is_finite() && c != 0.0) {
                return Err(err(format!(
                    "gear `{}` ({} + {}) at ratio {} leaves `{}` no finite slip: a gear of the \
                     chart has the ratio of another",
                    gear.name, gear.engaged[0], gear.engaged[1], gear.ratio, elements[to]
                )));
            }
            known[to].internal = Some(c);
            progress = true;
        }
        if !progress {
            break;
        }
    }
    let mut rows = Vec::with_capacity(elements.len());
    for (k, c) in known.iter().enumerate() {
        let row: Vec<f64> = if k == reference {
            (0..input.len())
                .map(|d| 0.0 - if d == internal { 1.0 } else { 0.0 })
                .collect()
        } else {
            let (r, ci) = (c.ratio.expect("checked"), c.internal);
            let ci = ci.ok_or_else(|| {
                err(format!(
                    "no gear ties `{}`'s internal coefficient to the gauge `{}`'s: make a gear \
                     of it with an element whose coefficient is known",
                    elements[k], set.gauge
                ))
            })?;
            (0..input.len())
                .map(|d| {
                    let u = if d == internal { 1.0 } else { 0.0 };
                    input[d] - r * output[d] + ci * u
                })
                .collect()
        };
        if !row.iter().all(|v| v.is_finite()) {
            return Err(err(format!(
                "the chart gives `{}` no finite slip (two gears of one ratio?)",
                elements[k]
            )));
        }
        rows.push(row);
    }
    check_gears(set, elements, &rows, input, output, internal).map_err(err)?;
    Ok(rows)
}

/// Every gear locks its two elements and no other: at the speeds its two slips allow (a unit
/// output speed), theirs are 0 and every other element's is not.
fn check_gears(
    set: &GearSetDesc,
    elements: &[String],
    rows: &[Vec<f64>],
    input: &[f64],
    output: &[f64],
    internal: usize,
) -> Result<(), String> {
    let dot = |r: &[f64], x: &[f64]| r.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    for gear in &set.gears {
        let engaged: Vec<usize> = gear
            .engaged
            .iter()
            .map(|n| elements.iter().position(|e| e == n).expect("collected"))
            .collect();
        // The speeds with the output at 1 and the input at the gear's ratio; the internal
        // speed from the first engaged element's row (its coefficient on u is not 0: the
        // reference's is -1, every other's was derived from a gear).
        let mut x = vec![0.0; input.len()];
        let (d_in, c_in) = single(input);
        let (d_out, c_out) = single(output);
        x[d_in] = gear.ratio / c_in;
        x[d_out] = 1.0 / c_out;
        let first = &rows[engaged[0]];
        x[internal] = -dot(first, &x) / first[internal];
        for (k, row) in rows.iter().enumerate() {
            let slip = dot(row, &x);
            let scale = gear.ratio.abs().max(1.0);
            if engaged.contains(&k) && slip.abs() > 1e-9 * scale {
                return Err(format!(
                    "gear `{}` ({} + {}) at ratio {}: the other gears leave `{}` slipping \
                     ({slip:.4} per unit output speed); the chart's ratios disagree",
                    gear.name, gear.engaged[0], gear.engaged[1], gear.ratio, elements[k]
                ));
            }
            if !engaged.contains(&k) && slip.abs() <= 1e-9 * scale {
                return Err(format!(
                    "gear `{}` ({} + {}) locks `{}` too: two gears of the chart coincide",
                    gear.name, gear.engaged[0], gear.engaged[1], elements[k]
                ));
            }
        }
    }
    Ok(())
}

/// The coordinate a body's row turns with and its coefficient (the set's input and output
/// turn with one coordinate each: [`super::Powertrain::build`] checks it).
fn single(row: &[f64]) -> (usize, f64) {
    let d = row
        .iter()
        .position(|&c| c != 0.0)
        .expect("a body's row is not 0");
    (d, row[d])
}
