//! The tractor's engine (seed figures 13-17): a torque-speed map scaled by the throttle, the
//! governor line (the map falling to zero between rated speed and high idle), a throttle
//! actuator of first order, and the RPM control that sets the throttle: a PI speed control to
//! the driver's target speed, never below idle (the idle control); and the start motor (seed
//! figure 14): its torque inversely proportional to speed (a constant power, capped at its
//! stall torque), engaged while the key is held in start until the engine fires. A stopped
//! engine gives no combustion torque; it fires once cranked to its firing speed, and a
//! running one pulled below its stall speed dies.

use serde::Deserialize;

use crate::table::Table1;

/// Engine parameters.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractorEngineParams {
    /// Full-throttle torque over speed, N m over rpm; ends at high idle with 0 (the governor
    /// line).
    pub full_load_nm: Table1,
    /// Friction torque `a + b w`, N m and N m s/rad.
    pub friction_nm: f64,
    pub friction_nms_per_rad: f64,
    /// Throttle actuator time constant, s.
    pub throttle_time_constant_s: f64,
    /// Speed control gains: throttle per rad/s of error, and the integral time, s.
    pub speed_gain_per_rad_s: f64,
    pub speed_integral_s: f64,
    /// Idle speed the idle control holds the engine above, rpm.
    pub idle_rpm: f64,
    /// The start motor's power at the crankshaft, W, and its torque at standstill (its
    /// cap), N m: torque `min(stall, power / w)`.
    pub starter_power_w: f64,
    pub starter_stall_nm: f64,
    /// The speed at which a cranked engine fires, and below which a running one dies, rpm.
    pub firing_rpm: f64,
    pub stall_rpm: f64,
}

impl TractorEngineParams {
    /// A 105 kW tractor diesel: 456 N m at its rated 2200 rpm (105 kW), 600 N m peak at
    /// 1400-1600 rpm (a torque rise of 32 %, usual for the class), high idle 2400 rpm, idle
    /// 900 rpm (the seed's); speed control gains for a 1 s response with the drive
    /// engaged.
    pub fn tractor() -> Self {
        TractorEngineParams {
            full_load_nm: Table1::new(
                vec![
                    0.0, 800.0, 1000.0, 1400.0, 1600.0, 1800.0, 2000.0, 2200.0, 2400.0,
                ],
                vec![300.0, 420.0, 520.0, 600.0, 600.0, 560.0, 500.0, 456.0, 0.0],
            )
            .expect("a valid table"),
            friction_nm: 20.0,
            friction_nms_per_rad: 0.08,
            throttle_time_constant_s: 0.08,
            speed_gain_per_rad_s: 0.08,
            speed_integral_s: 0.4,
            idle_rpm: 900.0,
            // A 4 kW starter of a 6-cylinder tractor diesel through a ring gear of about
            // 1:12: some 400 N m at the crank at standstill; the engine fires at a
            // cranking speed of 300 rpm and dies below 250.
            starter_power_w: 4000.0,
            starter_stall_nm: 400.0,
            firing_rpm: 300.0,
            stall_rpm: 250.0,
        }
    }

    /// The start motor's torque at `speed_rad_s`, N m.
    pub fn starter_nm(&self, speed_rad_s: f64) -> f64 {
        let w = speed_rad_s.max(0.0);
        if w * self.starter_stall_nm < self.starter_power_w {
            self.starter_stall_nm
        } else {
            self.starter_power_w / w
        }
    }
}

/// The engine's control and actuator state.
#[derive(Debug, Clone)]
pub struct TractorEngine {
    params: TractorEngineParams,
    throttle_frac: f64,
    integral: f64,
    /// The step of the last call and the actuator's lag factor for it.
    step_s: f64,
    alpha: f64,
    running: bool,
}

impl TractorEngine {
    pub fn new(params: TractorEngineParams) -> Self {
        TractorEngine {
            params,
            throttle_frac: 0.0,
            integral: 0.0,
            step_s: f64::NAN,
            alpha: 0.0,
            running: true,
        }
    }

    /// The engine stopped (no fuel until it is cranked to its firing speed).
    pub fn stopped(mut self) -> Self {
        self.running = false;
        self
    }

    pub fn running(&self) -> bool {
        self.running
    }

    pub fn throttle_frac(&self) -> f64 {
        self.throttle_frac
    }

    /// One step at `speed_rad_s` toward `target_rad_s`, the key held in start or not: the
    /// torque the engine (and its start motor) delivers to its crankshaft, friction
    /// deducted, N m.
    pub fn step(&mut self, speed_rad_s: f64, target_rad_s: f64, start: bool, dt_s: f64) -> f64 {
        let p = &self.params;
        let rpm_per_rad_s = 30.0 / std::f64::consts::PI;
        let rpm = speed_rad_s * rpm_per_rad_s;
        if self.running && rpm < p.stall_rpm {
            self.running = false;
        } else if !self.running && start && rpm >= p.firing_rpm {
            self.running = true;
        }
        // Coulomb friction smoothed through standstill (a stopped engine has none).
        let friction = p.friction_nm * speed_rad_s.tanh() + p.friction_nms_per_rad * speed_rad_s;
        if !self.running {
            // No fuel: the speed control and the throttle start over when it fires.
            self.integral = 0.0;
            self.throttle_frac = 0.0;
            let starter = if start {
                p.starter_nm(speed_rad_s)
            } else {
                0.0
            };
            return starter - friction;
        }
        let idle_rad_s = p.idle_rpm / rpm_per_rad_s;
        let target = target_rad_s.max(idle_rad_s);
        let error = target - speed_rad_s;
        let demand = p.speed_gain_per_rad_s * (error + self.integral / p.speed_integral_s);
        let command = demand.clamp(0.0, 1.0);
        // Integrate only while the command is not pinned against a stop it is pushed into.
        if command == demand || (demand > 1.0) != (error > 0.0) {
            self.integral += error * dt_s;
        }
        if dt_s != self.step_s {
            self.step_s = dt_s;
            self.alpha = 1.0 - (-dt_s / p.throttle_time_constant_s).exp();
        }
        self.throttle_frac += self.alpha * (command - self.throttle_frac);
        let full = p.full_load_nm.eval(rpm.max(0.0)).max(0.0);
        self.throttle_frac * full - friction
    }
}
