//! Checks a calibrator uses, on each shift's figures ([`super::shift_metrics`]): where a
//! shift happens (the vehicle speed at its command, a shift line), whether the ratio moves
//! steadily from the old to the new one in the inertia phase, and how far the output torque
//! swells above and dips below its steady levels during the shift.

use crate::case::model::ShiftSel;
use crate::checks::shift_metrics::ShiftMetrics;
use crate::checks::shifts::covered;
use crate::checks::Outcome;

fn which(m: &ShiftMetrics) -> String {
    format!(
        "shift {} #{} at {:.3} s",
        m.shift, m.occurrence, m.command_s
    )
}

/// The vehicle speed at the command within the band, km/h.
pub fn shift_speed(
    metrics: &[ShiftMetrics],
    sel: &ShiftSel,
    min_mps: Option<f64>,
    max_mps: Option<f64>,
) -> Outcome {
    let (lo, hi) = (min_mps.map(|v| v * 3.6), max_mps.map(|v| v * 3.6));
    let limit = match (lo, hi) {
        (Some(a), Some(b)) => format!("[{a:.1}, {b:.1}] km/h"),
        (Some(a), None) => format!(">= {a:.1} km/h"),
        (None, Some(b)) => format!("<= {b:.1} km/h"),
        (None, None) => "any".into(),
    };
    let m = match covered(metrics, Some(sel), |e| (e.from, e.to)) {
        Ok(l) => l[0],
        Err(e) => return Outcome::missing(limit, e),
    };
    let v = m.vehicle_speed_kph_at_command;
    let ok = lo.is_none_or(|a| v >= a) && hi.is_none_or(|b| v <= b);
    let detail = if ok {
        String::new()
    } else {
        format!(
            "shift line: {} commanded at {v:.1} km/h and {:.0} % pedal, outside {limit}",
            which(m),
            m.throttle_pct_at_command
        )
    };
    Outcome::new(ok, format!("{v:.1} km/h"), limit, detail).with_value(v, "km/h")
}

/// The largest step back of the ratio in the inertia phase, % of the ratio step.
pub fn ratio_progress(metrics: &[ShiftMetrics], sel: Option<&ShiftSel>, max_frac: f64) -> Outcome {
    let limit = format!("<= {:.1} % of the ratio step", max_frac * 100.0);
    let list = match covered(metrics, sel, |e| (e.from, e.to)) {
        Ok(l) => l,
        Err(e) => return Outcome::missing(limit, e),
    };
    let measured: Vec<(&ShiftMetrics, f64)> = list
        .iter()
        .filter_map(|m| m.ratio_reversal_pct.map(|r| (*m, r)))
        .collect();
    let Some(&(worst, r)) = measured.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
        return Outcome::missing(limit, "no shift with an inertia phase and sync to judge");
    };
    let ok = r <= max_frac * 100.0;
    let detail = if ok {
        String::new()
    } else {
        format!(
            "ratio reversal: in {} the ratio went back {r:.1} % of the step toward the old gear in the inertia phase (the on-coming lost capacity at the handover)",
            which(worst)
        )
    };
    Outcome::new(ok, format!("{r:.1} %"), limit, detail).with_value(r, "%")
}

/// Output-torque swell above the higher steady level and dip below the lower, % of it.
pub fn torque_excursion(
    metrics: &[ShiftMetrics],
    sel: Option<&ShiftSel>,
    max_swell: Option<f64>,
    max_dip: Option<f64>,
) -> Outcome {
    let parts: Vec<String> = [("swell", max_swell), ("dip", max_dip)]
        .iter()
        .filter_map(|(n, v)| v.map(|v| format!("{n} <= {:.0} %", v * 100.0)))
        .collect();
    let limit = parts.join(", ");
    let list = match covered(metrics, sel, |e| (e.from, e.to)) {
        Ok(l) => l,
        Err(e) => return Outcome::missing(limit, e),
    };
    let share = |part: f64, level: f64| {
        if level.abs() > 1.0 {
            100.0 * part / level.abs()
        } else {
            0.0
        }
    };
    let (mut swell, mut dip) = ((0.0_f64, None), (0.0_f64, None));
    for m in &list {
        let high = m.output_torque_before_nm.max(m.output_torque_after_nm);
        let low = m.output_torque_before_nm.min(m.output_torque_after_nm);
        let s = share(m.output_torque_swell_nm, high);
        let d = share(m.output_torque_dip_nm, low);
        if swell.1.is_none() || s > swell.0 {
            swell = (s, Some(*m));
        }
        if dip.1.is_none() || d > dip.0 {
            dip = (d, Some(*m));
        }
    }
    let mut problems = Vec::new();
    if let (Some(limit), Some(m)) = (max_swell, swell.1) {
        if swell.0 > limit * 100.0 {
            problems.push(format!(
                "torque swell: output torque rose {:.0} % above its steady level in {} (no torque reduction in the inertia phase?)",
                swell.0,
                which(m)
            ));
        }
    }
    if let (Some(limit), Some(m)) = (max_dip, dip.1) {
        if dip.0 > limit * 100.0 {
            problems.push(format!(
                "torque dip: output torque fell {:.0} % below its steady level in {}",
                dip.0,
                which(m)
            ));
        }
    }
    let value = if max_swell.is_some() { swell.0 } else { dip.0 };
    Outcome::new(
        problems.is_empty(),
        format!("swell {:.0} %, dip {:.0} %", swell.0, dip.0),
        limit,
        problems.join("; "),
    )
    .with_value(value, "%")
}
