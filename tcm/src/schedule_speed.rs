//! The output speed the shift schedule reads: TOSS through two first-order lags of
//! [`STAGE_TIME_CONSTANT_S`] each. Driveline shuffle (the half shafts ringing against the car
//! at 3-8 Hz after a tip-in or a shift) swings TOSS by several percent around the car's
//! speed; read raw, a swing across a shift line commands a shift the car's speed does not
//! ask for. The two lags take two thirds and more off 4 Hz and above (at the 10 ms task)
//! and delay a steady acceleration by about 110 ms (two stages of 55 ms at the 10 ms task:
//! under 1 km/h at 2 m/s^2). Only the shift lines read it: diagnostics, the reverse
//! inhibit, the converter-clutch schedule, the gear engaged from neutral and the shift
//! control keep the raw speed.

/// Each stage's time constant, s.
pub const STAGE_TIME_CONSTANT_S: f64 = 0.06;

/// The filter's state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ScheduleSpeed {
    stages: Option<[f64; 2]>,
}

impl ScheduleSpeed {
    /// Takes one task's TOSS (rad/s) over `dt_s` and returns the filtered speed; the first
    /// sample sets the state (no run-up from zero).
    pub fn update(&mut self, toss_rad_s: f64, dt_s: f64) -> f64 {
        let a = 1.0 - (-dt_s / STAGE_TIME_CONSTANT_S).exp();
        let [mut s1, mut s2] = self.stages.unwrap_or([toss_rad_s; 2]);
        s1 += a * (toss_rad_s - s1);
        s2 += a * (s1 - s2);
        self.stages = Some([s1, s2]);
        s2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shuffle_is_taken_off_and_a_steady_speed_passes() {
        let dt = 0.01;
        let mut f = ScheduleSpeed::default();
        assert_eq!(f.update(100.0, dt), 100.0);
        // 5 Hz at +-10 rad/s around 100: what is left after it settles.
        let mut swing = 0.0f64;
        for k in 1..300 {
            let t = k as f64 * dt;
            let v = f.update(100.0 + 10.0 * (std::f64::consts::TAU * 5.0 * t).sin(), dt);
            if t > 1.0 {
                swing = swing.max((v - 100.0).abs());
            }
        }
        assert!(swing < 2.5, "{swing}");
        // A ramp comes through about 110 ms late (each discrete stage lags dt (1 - a) / a).
        let mut f = ScheduleSpeed::default();
        let mut v = 0.0;
        for k in 0..200 {
            v = f.update(k as f64 * dt * 10.0, dt);
        }
        let lag_s = (199.0 * dt * 10.0 - v) / 10.0;
        let a = 1.0 - (-dt / STAGE_TIME_CONSTANT_S).exp();
        let expected_s = 2.0 * dt * (1.0 - a) / a;
        assert!(
            (lag_s - expected_s).abs() < 0.002,
            "{lag_s} against {expected_s}"
        );
        assert!((0.10..0.12).contains(&lag_s), "{lag_s}");
    }
}
