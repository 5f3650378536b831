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
        let scheduled = gear >= cal.tcc_min_gear
            && vehicle_speed_kph > cal.tcc_min_kph
            && pedal < cal.tcc_max_pedal_frac
            && !brake
            && !release;
        // The schedule keeps its own clock under a request: handed back, it locks up when it
        // would have (a request that opened the clutch does not restart its wait).
        if scheduled {
            self.settled_s += cal.period_s;
        } else {
            self.settled_s = 0.0;
        }
        let wanted = request.unwrap_or(scheduled);
        if !wanted {
            self.ramp = 0.0;
        }
        // Wait a second in gear before locking up (a requested lock-up starts at once).
        if wanted && (self.settled_s > 1.0 || request.is_some()) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One task at cruise in 5th (the schedule wants the clutch).
    fn cruise(c: &mut ConverterClutch, cal: &Calibration, request: Option<bool>) -> f64 {
        c.step(cal, 5, 90.0, 0.1, false, false, request)
    }

    #[test]
    fn a_request_to_open_holds_it_open_and_the_schedule_keeps_its_clock() {
        let cal = Calibration::default();
        let mut c = ConverterClutch::default();
        // 1.5 s at cruise with the recording asking for open: open.
        for _ in 0..(1.5 / cal.period_s) as usize {
            assert_eq!(cruise(&mut c, &cal, Some(false)), 0.0);
        }
        // Handed back: the schedule has waited its second already and ramps at once.
        assert!(cruise(&mut c, &cal, None) > 0.0);
        // A clutch the schedule has only just come to want waits first.
        let mut fresh = ConverterClutch::default();
        assert_eq!(cruise(&mut fresh, &cal, None), 0.0);
    }
}
