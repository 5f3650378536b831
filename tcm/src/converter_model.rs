//! The TCM's turbine torque estimate. With the converter open it uses the converter's
//! characteristic (capacity factor K and torque ratio over speed ratio, as measured on a
//! converter dynamometer) with the measured engine and turbine speeds - which, unlike the
//! ECM's torque signal, includes the torque the engine's inertia pushes through the fluid
//! after a tip-out. With the converter clutch locked, turbine torque is engine torque.

use crate::calibration::{Calibration, Curve};

/// rpm per rad/s.
pub(crate) const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;

fn taper(cal: &Calibration, ratio: f64) -> f64 {
    if ratio <= cal.converter_taper_from {
        1.0
    } else {
        ((1.0 - ratio) / (1.0 - cal.converter_taper_from)).max(0.0)
    }
}

fn squared_over(speed_rad_s: f64, k: &Curve, ratio: f64) -> f64 {
    (speed_rad_s * RPM_PER_RAD_S / k.eval(ratio)).powi(2)
}

/// Estimated turbine torque, N m.
pub fn turbine_torque_nm(
    cal: &Calibration,
    engine_rad_s: f64,
    tiss_rad_s: f64,
    engine_torque_nm: f64,
    tcc_locked: bool,
) -> f64 {
    if tcc_locked {
        return engine_torque_nm;
    }
    let pump = engine_rad_s.max(0.0);
    if pump >= tiss_rad_s {
        if pump <= 1.0 {
            return 0.0;
        }
        let sr = (tiss_rad_s / pump).clamp(0.0, 1.0);
        cal.converter_torque_ratio.eval(sr)
            * squared_over(pump, &cal.converter_k_factor, sr)
            * taper(cal, sr)
    } else {
        let sr = (pump / tiss_rad_s).clamp(0.0, 1.0);
        -squared_over(tiss_rad_s, &cal.converter_coast_k_factor, sr) * taper(cal, sr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stall_drive_and_coast() {
        let cal = Calibration::default();
        let rad = |rpm: f64| rpm / RPM_PER_RAD_S;
        // Stall at 2000 rpm: (2000/144)^2 * 2.0.
        let stall = turbine_torque_nm(&cal, rad(2000.0), 0.0, 0.0, false);
        assert!((stall - 2.0 * (2000.0_f64 / 144.0).powi(2)).abs() < 1e-9);
        assert!(turbine_torque_nm(&cal, rad(1500.0), rad(1800.0), 0.0, false) < 0.0);
        assert_eq!(
            turbine_torque_nm(&cal, rad(1500.0), rad(1500.0), 123.0, true),
            123.0
        );
    }
}
