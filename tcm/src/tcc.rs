//! Converter clutch: applied in the upper gears at cruise, ramped on for a soft lock-up,
//! dropped at once for shifts, heavy pedal, braking or low speed.

use crate::calibration::Calibration;

/// Converter clutch state: the ramp position 0 (open) .. 1 (fully applied).
#[derive(Debug, Clone, Default)]
pub struct ConverterClutch {
    ramp: f64,
    settled_s: f64,
}

impl ConverterClutch {
    /// One task; returns the net pressure request, kPa. `gear` is the lower gear of a shift
    /// in progress; `release` forces the clutch open. `request` (play-back of a recorded
    /// converter-clutch state) overrides the schedule: `Some(true)` ramps the clutch on at
    /// once, `Some(false)` opens it.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        cal: &Calibration,
        gear: i8,
        vehicle_speed_kph: f64,
        pedal: f64,
        brake: bool,
        release: bool,
        request: Option<bool>,
    ) -> f64 {
        let wanted = request.unwrap_or(
            gear >= cal.tcc_min_gear
                && vehicle_speed_kph > cal.tcc_min_kph
                && pedal < cal.tcc_max_pedal_frac
                && !brake
                && !release,
        );
        if wanted {
            self.settled_s += cal.period_s;
        } else {
            self.settled_s = 0.0;
            self.ramp = 0.0;
        }
        // Wait a second in gear before locking up (a requested lock-up starts at once).
        if self.settled_s > 1.0 || (wanted && request.is_some()) {
            self.ramp = (self.ramp + cal.period_s / cal.tcc_ramp_s).min(1.0);
        }
        if self.ramp <= 0.0 {
            0.0
        } else {
            20.0 + self.ramp * (cal.full_net_kpa * 0.8 - 20.0)
        }
    }

    /// True once the clutch is commanded fully on.
    pub fn locked(&self) -> bool {
        self.ramp >= 1.0
    }
}
