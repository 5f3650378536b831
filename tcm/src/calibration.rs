//! The reference TCM's calibration: every tunable of schedule, shift control, converter
//! clutch and the hydraulic models the TCM uses to turn a pressure request into a current.
//! Values are the calibration of the bundled seed vehicle; units in the names.

use crate::io::{Solenoid, SOLENOID_COUNT};

/// A piecewise-linear curve over one variable, clamped at the ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub x: &'static [f64],
    pub y: &'static [f64],
}

impl Curve {
    pub fn eval(&self, x: f64) -> f64 {
        contract::table::interpolate(self.x, self.y, x)
    }
}

/// Shift lines: vehicle speed in km/h over pedal fraction at [0, 0.25, 0.5, 0.75, 1.0].
pub const PEDAL_AXIS: &[f64] = &[0.0, 0.25, 0.5, 0.75, 1.0];

/// The full calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// Task period, s.
    pub period_s: f64,
    /// Tire rolling radius and final drive, to turn output speed into vehicle speed.
    pub rolling_radius_m: f64,
    pub final_drive: f64,
    /// Gear ratios 1st..6th and the reverse ratio's magnitude.
    pub ratios: [f64; 6],
    pub reverse_ratio: f64,
    /// Upshift n -> n+1 lines, index n-1 (km/h over pedal).
    pub upshift_kph: [&'static [f64]; 5],
    /// Downshift n+1 -> n lines, index n-1.
    pub downshift_kph: [&'static [f64]; 5],
    /// Every upshift line's speed times this (1: the lines as written).
    pub upshift_line_scale: f64,
    /// Gears a kickdown goes below the lowest the lines allow, ignoring the engine-speed
    /// limit (0; a wrong calibration goes on to a gear too low).
    pub kickdown_extra_gears: i8,
    /// Pedal above which a downshift is a kickdown and may skip gears.
    pub kickdown_pedal_frac: f64,
    /// Highest turbine speed a downshift may produce (engine protection), rad/s.
    pub max_turbine_after_downshift_rad_s: f64,
    /// In the L range, downshift only when the turbine would turn no faster than this, rad/s.
    pub low_range_max_turbine_rad_s: f64,
    /// Hold time after a shift before the next may start, s.
    pub shift_interval_s: f64,
    /// Turbine torque above which an upshift is power-on, N m.
    pub power_on_torque_nm: f64,
    /// Pedal above which a downshift is power-on (kickdown style).
    pub power_on_downshift_pedal_frac: f64,

    // Hydraulic model of the TCM (nominal): P_control = Gain (P_net + P_offset).
    pub clutch_gain: [f64; SOLENOID_COUNT],
    pub preload_kpa: [f64; SOLENOID_COUNT],
    /// Nominal control pressure at 50 mA and 850 mA (the solenoid's linear range).
    pub control_at_50ma_kpa: [f64; SOLENOID_COUNT],
    pub control_at_850ma_kpa: [f64; SOLENOID_COUNT],
    /// Element torque per kPa of net pressure (slipping friction), N m / kPa.
    pub torque_per_kpa: [f64; SOLENOID_COUNT],
    /// Highest net pressure the TCM commands for a held element, kPa.
    pub full_net_kpa: f64,

    /// Prefill: full pressure for this long (over TFT deg C), s.
    pub prefill_s: Curve,
    /// Hold at stroke pressure for this long (over TFT), s.
    pub fill_hold_s: Curve,
    /// Net pressure above preload during the fill hold, kPa.
    pub fill_hold_net_kpa: f64,
    /// Net pressure of a stroked element waiting at its kiss point (a power-on downshift's
    /// on-coming during the inertia phase), kPa: keeps the piston stroked with next to no
    /// capacity.
    pub kiss_net_kpa: f64,
    /// After a tip-out (pedal released to below 5 % from above 10 %), upshifts wait this
    /// long so that the engine has stopped driving the turbine, s.
    pub tip_out_delay_s: f64,
    /// Torque phase ramp duration, s.
    pub torque_phase_s: f64,
    /// Off-going element pressure during fill, relative to its holding need.
    pub offgoing_margin: f64,
    /// Inertia phase target durations, s; power-on upshifts per shift (1-2 .. 5-6; the
    /// larger ratio steps get more time).
    pub inertia_upshift_s: [f64; 5],
    pub inertia_power_off_upshift_s: f64,
    pub inertia_downshift_s: f64,
    pub inertia_kickdown_s: f64,
    /// Longest inertia phase a power-on downshift is given, s.
    pub inertia_kickdown_max_s: f64,
    /// Inertia phase lengthening when the converter clutch is locked at the shift.
    pub inertia_locked_tcc_factor: f64,
    /// Longest inertia phase before the TCM forces the end, s.
    pub inertia_timeout_s: f64,
    /// End phase ramp to full pressure, s.
    pub end_phase_s: f64,
    /// Highest turbine speed a limp-home downshift may land at, rad/s: the walk to the limp
    /// gear waits in a gear it can hold until the car is slow enough for the next.
    pub limp_max_turbine_rad_s: f64,
    /// Turbine-side inertia for the inertia-phase feedforward, kg m^2.
    pub input_inertia_kgm2: f64,
    /// Largest share of the turbine torque a power-on upshift asks the ECM to take off in
    /// its inertia phase (torque intervention; 0: none). The request is the inertia torque
    /// the ratio-progress profile releases, so the output torque does not swell.
    pub torque_reduction_max_frac: f64,
    /// Closed-loop time constants of the inertia-phase speed control, s.
    pub speed_loop_tau_s: f64,
    pub speed_loop_integral_s: f64,
    /// Sync band: |TISS - ratio_new TOSS| below this is synchronous, rad/s.
    pub sync_band_rad_s: f64,
    /// Shift-begin band: turbine away from the old ratio line by this much (rad/s), or by
    /// this fraction of the line's speed if larger (driveline shuffle moves the ratio too).
    pub begin_band_rad_s: f64,
    pub begin_band_frac: f64,

    /// Converter characteristic for the turbine torque estimate: torque ratio and capacity
    /// factor (rpm / sqrt(N m)) over speed ratio, coast capacity over impeller/turbine ratio,
    /// and the speed ratio above which capacity tapers to zero at coupling.
    pub converter_torque_ratio: Curve,
    pub converter_k_factor: Curve,
    pub converter_coast_k_factor: Curve,
    pub converter_taper_from: f64,
    /// Engine and impeller inertia, added to the inertia-phase feedforward when the converter
    /// clutch is locked, kg m^2.
    pub engine_inertia_kgm2: f64,
    /// Converter clutch: apply in gears >= this, above this speed, below this pedal.
    pub tcc_min_gear: i8,
    pub tcc_min_kph: f64,
    pub tcc_max_pedal_frac: f64,
    /// Converter clutch apply ramp, s.
    pub tcc_ramp_s: f64,

    /// Garage shift engagement ramp duration and target net pressure, s and kPa.
    pub garage_ramp_s: f64,
    pub garage_ramp_net_kpa: f64,
}

impl Calibration {
    /// This calibration with the driveline data of the vehicle it is flashed for (ratios,
    /// final drive, tire radius); shift lines and pressures stay as calibrated.
    pub fn for_vehicle(
        mut self,
        ratios: [f64; 6],
        reverse_ratio: f64,
        final_drive: f64,
        rolling_radius_m: f64,
    ) -> Self {
        self.ratios = ratios;
        self.reverse_ratio = reverse_ratio;
        self.final_drive = final_drive;
        self.rolling_radius_m = rolling_radius_m;
        self
    }

    /// Ratio of a gear: 1..=6 forward, -1 reverse (negative), 0 for neutral.
    pub fn ratio(&self, gear: i8) -> f64 {
        match gear {
            1..=6 => self.ratios[gear as usize - 1],
            -1 => -self.reverse_ratio,
            _ => 0.0,
        }
    }
}

impl Default for Calibration {
    fn default() -> Self {
        // Element capacities of the seed vehicle at dynamic friction (mu_d * surfaces *
        // mean radius * area): what a calibrator measures on the rig.
        let geometry = [14.635, 7.720, 6.176, 15.360, 10.036, 3.851];
        let mu = [0.11, 0.11, 0.11, 0.11, 0.11, 0.12];
        let mut torque_per_kpa = [0.0; SOLENOID_COUNT];
        for i in 0..SOLENOID_COUNT {
            torque_per_kpa[i] = geometry[i] * mu[i];
        }
        let mut at_50 = [0.0; SOLENOID_COUNT];
        let mut at_850 = [0.0; SOLENOID_COUNT];
        for s in Solenoid::ALL {
            let (lo, hi) = if s.normally_high() {
                (500.0, 10.0)
            } else {
                (10.0, 500.0)
            };
            at_50[s.index()] = lo;
            at_850[s.index()] = hi;
        }
        Calibration {
            period_s: contract::timing::TASK_PERIOD_S,
            rolling_radius_m: 0.340,
            final_drive: 3.195,
            ratios: crate::gears::RATIOS,
            reverse_ratio: crate::gears::REVERSE_RATIO,
            upshift_kph: [
                &[12.0, 18.0, 30.0, 42.0, 52.0],
                &[25.0, 33.0, 52.0, 70.0, 85.0],
                &[38.0, 48.0, 75.0, 100.0, 125.0],
                &[50.0, 62.0, 95.0, 125.0, 155.0],
                &[62.0, 76.0, 115.0, 150.0, 185.0],
            ],
            downshift_kph: [
                &[8.0, 10.0, 15.0, 25.0, 40.0],
                &[18.0, 22.0, 35.0, 50.0, 70.0],
                &[30.0, 36.0, 55.0, 75.0, 100.0],
                &[40.0, 48.0, 70.0, 95.0, 125.0],
                &[52.0, 60.0, 90.0, 120.0, 150.0],
            ],
            upshift_line_scale: 1.0,
            kickdown_extra_gears: 0,
            kickdown_pedal_frac: 0.9,
            max_turbine_after_downshift_rad_s: 600.0,
            low_range_max_turbine_rad_s: 366.5, // 3500 rpm
            shift_interval_s: 0.3,
            power_on_torque_nm: 20.0,
            power_on_downshift_pedal_frac: 0.2,
            clutch_gain: [0.38, 0.38, 0.38, 0.38, 0.38, 0.5],
            preload_kpa: [90.0, 90.0, 90.0, 90.0, 90.0, 50.0],
            control_at_50ma_kpa: at_50,
            control_at_850ma_kpa: at_850,
            torque_per_kpa,
            full_net_kpa: 1150.0,
            prefill_s: Curve {
                x: &[-40.0, -20.0, 0.0, 20.0, 40.0, 80.0, 120.0],
                y: &[0.275, 0.138, 0.092, 0.069, 0.061, 0.055, 0.052],
            },
            fill_hold_s: Curve {
                x: &[-40.0, -20.0, 0.0, 20.0, 40.0, 80.0, 120.0],
                y: &[0.40, 0.22, 0.15, 0.11, 0.10, 0.09, 0.085],
            },
            fill_hold_net_kpa: 40.0,
            kiss_net_kpa: 5.0,
            tip_out_delay_s: 0.3,
            torque_phase_s: 0.12,
            offgoing_margin: 1.3,
            inertia_upshift_s: [0.60, 0.45, 0.40, 0.40, 0.40],
            inertia_power_off_upshift_s: 0.50,
            inertia_downshift_s: 0.45,
            inertia_kickdown_s: 0.35,
            inertia_kickdown_max_s: 1.2,
            inertia_locked_tcc_factor: 1.8,
            inertia_timeout_s: 1.5,
            end_phase_s: 0.15,
            limp_max_turbine_rad_s: 471.2, // 4500 rpm
            input_inertia_kgm2: 0.39,
            torque_reduction_max_frac: 0.5,
            speed_loop_tau_s: 0.06,
            speed_loop_integral_s: 0.15,
            sync_band_rad_s: 2.5,
            begin_band_rad_s: 3.5,
            begin_band_frac: 0.015,
            converter_torque_ratio: Curve {
                x: &[0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0],
                y: &[2.00, 1.77, 1.55, 1.32, 1.10, 1.00, 1.00],
            },
            converter_k_factor: Curve {
                x: &[0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0],
                y: &[144.0, 149.0, 157.0, 172.0, 197.0, 227.0, 305.0],
            },
            converter_coast_k_factor: Curve {
                x: &[0.0, 0.5, 0.8, 0.9, 1.0],
                y: &[190.0, 210.0, 250.0, 300.0, 400.0],
            },
            converter_taper_from: 0.93,
            engine_inertia_kgm2: 1.07,
            tcc_min_gear: 4,
            tcc_min_kph: 60.0,
            tcc_max_pedal_frac: 0.5,
            tcc_ramp_s: 0.8,
            garage_ramp_s: 0.5,
            garage_ramp_net_kpa: 350.0,
        }
    }
}
