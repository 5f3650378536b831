//! The second car's converter lock-up clutch (the build with the lock-up option, driven on
//! the driveability route): a friction clutch between engine and turbine, its own schedule
//! and its own stick-slip, written for this car and nothing like the plant's clutch model.
//!
//! Schedule (the control unit's, every 10 ms): applied in 2nd to 6th outside a shift, from
//! 1 s after the last one, with the turbine above 1100 rpm and the pedal below 50 %;
//! released again below 950 rpm or above 60 % pedal, and dumped at once when a shift is
//! commanded. Capacity rises at 1500 N m/s to 450 N m when applied and falls at 4000 N m/s
//! when released. While it sticks, engine and turbine turn as one and the clutch carries
//! what keeps them together; it slips when that exceeds its capacity.

/// Turbine speed above which the clutch is applied, rpm.
const APPLY_ABOVE_RPM: f64 = 1100.0;
/// Turbine speed below which an applied clutch is released, rpm.
const RELEASE_BELOW_RPM: f64 = 950.0;
/// Pedal share below which it is applied.
const APPLY_BELOW_PEDAL: f64 = 0.5;
/// Pedal share above which an applied clutch is released.
const RELEASE_ABOVE_PEDAL: f64 = 0.6;
/// Time after a shift before the clutch is applied, s.
const AFTER_SHIFT_S: f64 = 1.0;
/// Full capacity, N m.
const CAPACITY_NM: f64 = 450.0;
/// Capacity rate when applied, N m/s.
const APPLY_RATE_NM_S: f64 = 1500.0;
/// Capacity rate when released, N m/s.
const RELEASE_RATE_NM_S: f64 = 4000.0;
/// Slip below which a slipping clutch with capacity grips, rad/s.
const GRIP_SLIP_RAD_S: f64 = 0.3;

/// The lock-up clutch's state.
#[derive(Debug, Default, Clone, Copy)]
pub struct LockUp {
    commanded: bool,
    capacity_nm: f64,
    locked: bool,
}

/// What the clutch sees when it decides what torque it carries, SI units.
pub struct Coupling {
    /// Engine torque (delivered), N m.
    pub engine_nm: f64,
    /// Engine inertia, kg m^2.
    pub engine_kgm2: f64,
    /// Output-side inertia at the output shaft (turbine through the ratio included), kg m^2.
    pub output_kgm2: f64,
    /// Gearbox ratio.
    pub ratio: f64,
    /// Mesh efficiency of the gear in the driving direction.
    pub efficiency: f64,
    /// Drag at the gearbox input, N m (signed with the turbine's rotation).
    pub input_drag_nm: f64,
    /// What the driveline spring takes at the output shaft, N m.
    pub spring_at_output_nm: f64,
    /// Engine minus turbine speed, rad/s.
    pub slip_rad_s: f64,
}

impl LockUp {
    /// The control unit's decision (every 10 ms): `gear` engaged and not shifting for
    /// `since_shift_s`, turbine at `turbine_rpm`, pedal share `pedal`.
    pub fn schedule(
        &mut self,
        gear: usize,
        shifting: bool,
        since_shift_s: f64,
        turbine_rpm: f64,
        pedal: f64,
    ) {
        let (rpm, pedal_limit) = if self.commanded {
            (RELEASE_BELOW_RPM, RELEASE_ABOVE_PEDAL)
        } else {
            (APPLY_ABOVE_RPM, APPLY_BELOW_PEDAL)
        };
        self.commanded = gear >= 2
            && !shifting
            && since_shift_s > AFTER_SHIFT_S
            && turbine_rpm > rpm
            && pedal < pedal_limit;
    }

    /// A shift is commanded: the clutch is dumped.
    pub fn dump(&mut self) {
        *self = LockUp::default();
    }

    /// Whether engine and turbine turn as one.
    pub fn locked(&self) -> bool {
        self.locked
    }

    /// Advances the capacity by `dt` and returns the torque the clutch carries from the
    /// engine to the turbine, N m.
    pub fn torque_nm(&mut self, c: &Coupling, dt: f64) -> f64 {
        self.capacity_nm = if self.commanded {
            (self.capacity_nm + APPLY_RATE_NM_S * dt).min(CAPACITY_NM)
        } else {
            (self.capacity_nm - RELEASE_RATE_NM_S * dt).max(0.0)
        };
        if self.capacity_nm <= 0.0 {
            self.locked = false;
            return 0.0;
        }
        if !self.locked && c.slip_rad_s.abs() < GRIP_SLIP_RAD_S {
            self.locked = true;
        }
        if self.locked {
            let held = Self::holding_nm(c);
            if held.abs() <= self.capacity_nm {
                return held;
            }
            self.locked = false;
            return self.capacity_nm * held.signum();
        }
        self.capacity_nm * c.slip_rad_s.signum()
    }

    /// The torque that gives engine and turbine the same acceleration (the engine's
    /// through the ratio equal to the output's), with the mesh loss in the direction the
    /// power flows.
    fn holding_nm(c: &Coupling) -> f64 {
        let a = c.output_kgm2 / (c.engine_kgm2 * c.ratio);
        let solve = |e: f64| {
            (a * c.engine_nm + c.input_drag_nm * c.ratio * e + c.spring_at_output_nm)
                / (c.ratio * e + a)
        };
        let driving = solve(c.efficiency);
        if driving - c.input_drag_nm >= 0.0 {
            driving
        } else {
            solve(1.0 / c.efficiency)
        }
    }
}
