//! Shift schedule: the gear the driver's pedal and the vehicle speed ask for. Upshift and
//! downshift lines over pedal with hysteresis between them, kickdown (several gears down at
//! once, limited by engine speed), coast downshifts at closed pedal (braking from 6th walks
//! down through the gears), and the low range holding 1st.

use crate::calibration::{Calibration, Curve, PEDAL_AXIS};
use crate::gears;

/// Speed of a shift line at this pedal, km/h.
fn line_kph(line: &'static [f64], pedal: f64) -> f64 {
    Curve {
        x: PEDAL_AXIS,
        y: line,
    }
    .eval(pedal)
}

/// Speed of the upshift line out of `gear` at this pedal, km/h (the calibration's scale on
/// every upshift line applied).
fn upshift_line_kph(cal: &Calibration, gear: i8, pedal: f64) -> f64 {
    line_kph(cal.upshift_kph[gear as usize - 1], pedal) * cal.upshift_line_scale
}

/// Vehicle speed from output shaft speed, km/h.
pub fn vehicle_kph(cal: &Calibration, toss_rad_s: f64) -> f64 {
    toss_rad_s / cal.final_drive * cal.rolling_radius_m * 3.6
}

/// Desired forward gear from the current one. `low` steps down toward 1st and holds it, one
/// gear at a time as the turbine speed after each downshift allows.
pub fn desired_gear(cal: &Calibration, current: i8, pedal: f64, toss_rad_s: f64, low: bool) -> i8 {
    let kph = vehicle_kph(cal, toss_rad_s);
    let turbine_ok = |g: i8| cal.ratio(g) * toss_rad_s <= cal.max_turbine_after_downshift_rad_s;
    if low {
        // One gear at a time, each once the turbine speed it would give is comfortable
        // for engine braking.
        let next = current - 1;
        if current > 1 && cal.ratio(next) * toss_rad_s <= cal.low_range_max_turbine_rad_s {
            return next;
        }
        return current;
    }
    // Upshift one gear at a time when above the line.
    if current < 6 && kph > upshift_line_kph(cal, current, pedal) {
        return current + 1;
    }
    // Downshift: as many gears as the lines ask for on a kickdown, otherwise one.
    let mut g = current;
    while g > 1 && kph < line_kph(cal.downshift_kph[g as usize - 2], pedal) && turbine_ok(g - 1) {
        g -= 1;
        if pedal < cal.kickdown_pedal_frac {
            break;
        }
    }
    if g < current && pedal >= cal.kickdown_pedal_frac {
        g = (g - cal.kickdown_extra_gears).max(1);
    }
    g
}

/// The gear to start a shift to on the way to `desired`: the farthest single-swap gear.
pub fn next_step(current: i8, desired: i8, low: bool) -> i8 {
    if desired == current {
        return current;
    }
    let dir = if desired > current { 1 } else { -1 };
    let mut best = current + dir;
    let mut g = current + dir;
    while g != desired {
        g += dir;
        if gears::swap(current, g, low).is_some() {
            best = g;
        }
    }
    best
}

/// The gear to engage when D is selected at this output speed (garage or moving).
pub fn gear_for_speed(cal: &Calibration, toss_rad_s: f64, pedal: f64) -> i8 {
    let kph = vehicle_kph(cal, toss_rad_s);
    let mut g = 1;
    while g < 6 && kph > upshift_line_kph(cal, g, pedal) {
        g += 1;
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toss_for_kph(cal: &Calibration, kph: f64) -> f64 {
        kph / 3.6 / cal.rolling_radius_m * cal.final_drive
    }

    #[test]
    fn lines_have_hysteresis() {
        let cal = Calibration::default();
        let at = |kph| toss_for_kph(&cal, kph);
        assert_eq!(desired_gear(&cal, 3, 0.25, at(49.0), false), 4);
        assert_eq!(desired_gear(&cal, 4, 0.25, at(45.0), false), 4);
        assert_eq!(desired_gear(&cal, 4, 0.25, at(35.0), false), 3);
    }

    #[test]
    fn kickdown_skips_and_coast_walks_down() {
        let cal = Calibration::default();
        let at = |kph| toss_for_kph(&cal, kph);
        assert_eq!(desired_gear(&cal, 6, 1.0, at(80.0), false), 3);
        assert_eq!(next_step(6, 3, false), 4);
        assert_eq!(next_step(4, 3, false), 3);
        assert_eq!(desired_gear(&cal, 6, 0.0, at(45.0), false), 5);
        assert_eq!(desired_gear(&cal, 6, 0.0, at(5.0), false), 5);
    }
}
