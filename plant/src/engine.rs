//! Engine: torque from throttle and speed (full-load curve, closed-throttle drag), a
//! first-order torque build-up, idle speed control, a rev limiter and the ECM's torque
//! intervention (a reduction a TCM asks for, taken off at once by spark, down to the drag).
//! The engine can also be driven as a speed source (the seeds fed measured engine speed into
//! the model); then this module only reports the torque it would have made.

use serde::Deserialize;

use crate::table::Table1;
use crate::units::rpm_to_rad_s;

/// Engine parameters (vehicle file `[engine]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    /// Engine, flywheel and converter impeller inertia, lumped (seed post-estimation 1.07).
    pub inertia_kgm2: f64,
    /// Idle speed target.
    pub idle_rpm: f64,
    /// Wide-open-throttle torque: x engine speed in rpm, y torque in N m.
    pub full_load: Table1,
    /// Closed-throttle (motoring) torque, negative: x rpm, y N m.
    pub drag: Table1,
    /// Pedal progression: x pedal fraction 0..1, y fraction of the way from drag to full load.
    pub pedal_map: Table1,
    /// Time constant of the torque build-up (manifold filling), s.
    pub torque_lag_s: f64,
    /// Idle controller proportional gain, N m per rpm of speed error.
    pub idle_kp_nm_per_rpm: f64,
    /// Idle controller integral gain, N m per rpm and second.
    pub idle_ki_nm_per_rpm_s: f64,
    /// Largest torque the idle controller may add, N m.
    pub idle_max_nm: f64,
    /// Fuel cut above this speed.
    pub limiter_rpm: f64,
    /// Multiplier on the drag curve: the engine's true motoring torque over the file's (a
    /// model extension `shiftbench diagnose` fits, `engine_drag`). Optional, default 1.
    #[serde(default = "one")]
    pub drag_scale: f64,
    /// Multiplier on the torque above zero: what the engine delivers over what its map (or
    /// the ECM's torque signal, when play-back prescribes it) says; an ECM torque estimate
    /// with a bias (`ecm_torque_bias`). Optional, default 1.
    #[serde(default = "one")]
    pub torque_scale: f64,
}

fn one() -> f64 {
    1.0
}

/// Engine state: delivered torque and the idle controller's integrator.
#[derive(Debug, Clone)]
pub struct Engine {
    idle_rad_s: f64,
    limiter_rad_s: f64,
    /// Tables with x converted to rad/s.
    full_load: Table1,
    drag: Table1,
    pedal_map: Table1,
    lag_s: f64,
    kp_nm_per_rad_s: f64,
    ki_nm_per_rad: f64,
    idle_max_nm: f64,
    drag_scale: f64,
    torque_scale: f64,
    /// Torque of the air path (the lagged build-up), N m.
    air_path_nm: f64,
    /// Torque delivered in the last step (the air path's less an intervention), N m.
    delivered_nm: f64,
    idle_integral_nm: f64,
    /// Lag factor cached for the step size last used: (dt, 1 - exp(-dt / lag)).
    lag_factor: (f64, f64),
}

impl Engine {
    pub fn new(p: &EngineParams) -> Self {
        let to_rad = |t: &Table1, scale: f64| {
            Table1::new(
                t.xs().iter().map(|&x| rpm_to_rad_s(x)).collect(),
                t.ys().iter().map(|&y| y * scale).collect(),
            )
            .expect("scaling x and y keeps a valid table valid")
        };
        Engine {
            idle_rad_s: rpm_to_rad_s(p.idle_rpm),
            limiter_rad_s: rpm_to_rad_s(p.limiter_rpm),
            full_load: to_rad(&p.full_load, p.torque_scale),
            drag: to_rad(&p.drag, p.drag_scale),
            pedal_map: p.pedal_map.clone(),
            lag_s: p.torque_lag_s,
            kp_nm_per_rad_s: p.idle_kp_nm_per_rpm / rpm_to_rad_s(1.0),
            ki_nm_per_rad: p.idle_ki_nm_per_rpm_s / rpm_to_rad_s(1.0),
            idle_max_nm: p.idle_max_nm,
            drag_scale: p.drag_scale,
            torque_scale: p.torque_scale,
            air_path_nm: 0.0,
            delivered_nm: 0.0,
            idle_integral_nm: 0.0,
            lag_factor: (0.0, 0.0),
        }
    }

    /// Sets the delivered torque to its steady value at this operating point (initial state).
    pub fn settle(&mut self, throttle_frac: f64, speed_rad_s: f64) {
        self.air_path_nm = self.demand_nm(throttle_frac, speed_rad_s);
        self.delivered_nm = self.air_path_nm;
    }

    /// Torque the driver's pedal asks for at this speed (before lag, without idle control).
    fn demand_nm(&self, throttle_frac: f64, speed_rad_s: f64) -> f64 {
        let drag = self.drag.eval(speed_rad_s);
        if speed_rad_s >= self.limiter_rad_s {
            return drag;
        }
        let full = self.full_load.eval(speed_rad_s);
        drag + self.pedal_map.eval(throttle_frac.clamp(0.0, 1.0)) * (full - drag)
    }

    /// Advances by `dt_s` and returns the torque on the crankshaft for this step, less
    /// `reduction_nm` (a TCM's torque intervention: spark retard acts within the step and
    /// leaves the air path's build-up as it is) but never below the motoring torque.
    pub fn step(
        &mut self,
        throttle_frac: f64,
        speed_rad_s: f64,
        dt_s: f64,
        reduction_nm: f64,
    ) -> f64 {
        // Idle speed control: PI on the speed deficit, integrator clamped (anti-windup).
        let error = self.idle_rad_s - speed_rad_s;
        self.idle_integral_nm = (self.idle_integral_nm + self.ki_nm_per_rad * error * dt_s)
            .clamp(0.0, self.idle_max_nm);
        let idle_nm =
            (self.kp_nm_per_rad_s * error + self.idle_integral_nm).clamp(0.0, self.idle_max_nm);
        let target = if speed_rad_s >= self.limiter_rad_s {
            self.drag.eval(speed_rad_s)
        } else {
            self.demand_nm(throttle_frac, speed_rad_s) + idle_nm
        };
        if self.lag_factor.0 != dt_s {
            self.lag_factor = (dt_s, 1.0 - (-dt_s / self.lag_s).exp());
        }
        self.air_path_nm += self.lag_factor.1 * (target - self.air_path_nm);
        self.delivered_nm = if reduction_nm > 0.0 {
            (self.air_path_nm - reduction_nm).max(self.drag.eval(speed_rad_s).min(self.air_path_nm))
        } else {
            self.air_path_nm
        };
        self.delivered_nm
    }

    /// Overrides the delivered torque for this step with what the ECM reports (a torque
    /// source), through the drag and torque scales (an ECM that misreports), and returns the
    /// torque delivered; the map's lag starts from it when the override ends.
    pub fn prescribe(&mut self, reported_nm: f64) -> f64 {
        let scale = if reported_nm >= 0.0 {
            self.torque_scale
        } else {
            self.drag_scale
        };
        self.air_path_nm = reported_nm * scale;
        self.delivered_nm = self.air_path_nm;
        self.air_path_nm
    }

    /// Torque delivered in the last step (what the ECM reports on CAN).
    pub fn torque_nm(&self) -> f64 {
        self.delivered_nm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed_engine() -> Engine {
        let v: crate::VehicleParams =
            toml::from_str(include_str!("../../cases/vehicles/seed-6at.toml")).unwrap();
        Engine::new(&v.engine)
    }

    #[test]
    fn an_intervention_takes_its_torque_off_at_once_down_to_the_drag_and_leaves_the_air_path() {
        let speed = rpm_to_rad_s(3000.0);
        let dt = 0.001;
        let mut e = seed_engine();
        e.settle(0.6, speed);
        let full = e.step(0.6, speed, dt, 0.0);
        // 80 N m off within the step.
        let reduced = e.step(0.6, speed, dt, 80.0);
        assert!((full - reduced - 80.0).abs() < 1e-6, "{full} -> {reduced}");
        assert_eq!(e.torque_nm(), reduced, "the ECM reports what it delivers");
        // More than the engine makes: down to the motoring torque, not below.
        let drag = e.drag.eval(speed);
        assert_eq!(e.step(0.6, speed, dt, 1e4), drag);
        // Released, the air path's torque is back at once (spark, not the manifold).
        assert!((e.step(0.6, speed, dt, 0.0) - full).abs() < 1e-6);
    }
}
