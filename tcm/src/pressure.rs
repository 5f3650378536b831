//! Pressure request to solenoid current, through the TCM's nominal hydraulic model:
//! `P_control = Gain (P_net + P_offset)` (the inverse of the seed's equation 3) and the
//! solenoid's linear 50-850 mA range.

use crate::calibration::Calibration;
use crate::io::Solenoid;

/// Current that exhausts the element (no pressure).
pub fn exhaust_current_a(s: Solenoid) -> f64 {
    if s.normally_high() {
        0.85
    } else {
        0.0
    }
}

/// Current that gives `net_kpa` of net apply pressure (clamped to the solenoid's range).
/// A request of zero or less exhausts.
pub fn current_for_net_kpa(cal: &Calibration, s: Solenoid, net_kpa: f64) -> f64 {
    if net_kpa <= 0.0 {
        return exhaust_current_a(s);
    }
    let i = s.index();
    let control = cal.clutch_gain[i] * (net_kpa + cal.preload_kpa[i]);
    let (p50, p850) = (cal.control_at_50ma_kpa[i], cal.control_at_850ma_kpa[i]);
    let ma = 50.0 + (control - p50) / (p850 - p50) * 800.0;
    ma.clamp(50.0, 850.0) / 1000.0
}

/// Net pressure needed for `torque_nm` on element `s` (slipping friction), kPa.
pub fn net_kpa_for_torque(cal: &Calibration, s: Solenoid, torque_nm: f64) -> f64 {
    torque_nm.max(0.0) / cal.torque_per_kpa[s.index()]
}

/// Net pressure during the fill hold: enough flow to finish stroking the piston; once
/// stroked the element carries a little torque at it (the drag of a lightly applied pack).
pub fn stroke_net_kpa(cal: &Calibration) -> f64 {
    cal.fill_hold_net_kpa
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normally_high_and_low_solenoids_invert() {
        let cal = Calibration::default();
        // Full apply: UD (normally high) near 50 mA, 2-6 (normally low) near 850 mA.
        let ud = current_for_net_kpa(&cal, Solenoid::Ud, cal.full_net_kpa);
        let b26 = current_for_net_kpa(&cal, Solenoid::B26, cal.full_net_kpa);
        assert!(ud < 0.15 && b26 > 0.75, "{ud} {b26}");
        assert_eq!(current_for_net_kpa(&cal, Solenoid::Ud, 0.0), 0.85);
        assert_eq!(current_for_net_kpa(&cal, Solenoid::Lr, -5.0), 0.0);
    }
}
