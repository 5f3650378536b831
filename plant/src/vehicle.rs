//! The vehicle file: every plant parameter, SI units with the unit in each name (tables say
//! their axes in their docs). Parsed by the harness with serde; validated here.

use serde::Deserialize;

use crate::body::BodyParams;
use crate::brakes::BrakeParams;
use crate::converter::ConverterParams;
use crate::driveline::DrivelineParams;
use crate::element::Element;
use crate::engine::EngineParams;
use crate::extensions::{RoadParams, SensorParams};
use crate::friction::ElementParams;
use crate::gear_train::{check_ratios, GearboxParams};
use crate::hydraulics::HydraulicsParams;
use crate::tire::TireParams;

/// The six solenoid-driven elements (vehicle file `[elements.ud]` ... `[elements.tcc]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSet {
    pub ud: ElementParams,
    pub od: ElementParams,
    pub b26: ElementParams,
    pub c35r: ElementParams,
    pub lr: ElementParams,
    pub tcc: ElementParams,
}

/// All plant parameters of one vehicle.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub engine: EngineParams,
    pub converter: ConverterParams,
    pub gearbox: GearboxParams,
    pub elements: ElementSet,
    pub hydraulics: HydraulicsParams,
    pub driveline: DrivelineParams,
    pub body: BodyParams,
    pub tire: TireParams,
    pub brakes: BrakeParams,
    /// Optional model extensions (see `extensions`).
    #[serde(default)]
    pub road: RoadParams,
    #[serde(default)]
    pub sensors: SensorParams,
}

impl VehicleParams {
    /// Parameters of a solenoid-driven element.
    pub fn element(&self, e: Element) -> &ElementParams {
        let s = &self.elements;
        match e {
            Element::Ud => &s.ud,
            Element::Od => &s.od,
            Element::B26 => &s.b26,
            Element::C35r => &s.c35r,
            Element::Lr => &s.lr,
            Element::Tcc => &s.tcc,
            Element::F1 | Element::Park => panic!("{e:?} has no hydraulic parameters"),
        }
    }

    /// These parameters with `[driveline] inertia_scale` multiplied into the inertias it
    /// scales (and then 1): the inertias the plant integrates.
    pub fn with_inertia_scale_applied(mut self) -> VehicleParams {
        let s = self.driveline.inertia_scale;
        self.converter.turbine_inertia_kgm2 *= s;
        let g = &mut self.gearbox;
        for j in [
            &mut g.output_inertia_kgm2,
            &mut g.internal_inertia_kgm2,
            &mut g.b26_drum_inertia_kgm2,
            &mut g.lr_drum_inertia_kgm2,
        ] {
            *j *= s;
        }
        self.tire.driven_wheel_inertia_kgm2 *= s;
        self.tire.undriven_wheel_inertia_kgm2 *= s;
        self.driveline.inertia_scale = 1.0;
        self
    }

    /// Checks every value the equations need to be physical. Every problem is reported, each
    /// message starting with the dotted key path it is about (`body.mass_kg ...`).
    pub fn validate(&self) -> Result<(), Vec<String>> {
        let mut problems = Vec::new();
        let positive = [
            ("engine.inertia_kgm2", self.engine.inertia_kgm2),
            ("engine.idle_rpm", self.engine.idle_rpm),
            ("engine.torque_lag_s", self.engine.torque_lag_s),
            ("engine.limiter_rpm", self.engine.limiter_rpm),
            (
                "converter.turbine_inertia_kgm2",
                self.converter.turbine_inertia_kgm2,
            ),
            ("gearbox.final_drive", self.gearbox.final_drive),
            (
                "gearbox.output_inertia_kgm2",
                self.gearbox.output_inertia_kgm2,
            ),
            (
                "gearbox.internal_inertia_kgm2",
                self.gearbox.internal_inertia_kgm2,
            ),
            (
                "driveline.axle_stiffness_nm_per_rad",
                self.driveline.axle_stiffness_nm_per_rad,
            ),
            ("body.mass_kg", self.body.mass_kg),
            ("body.wheelbase_m", self.body.wheelbase_m),
            ("tire.rolling_radius_m", self.tire.rolling_radius_m),
            (
                "tire.driven_wheel_inertia_kgm2",
                self.tire.driven_wheel_inertia_kgm2,
            ),
            (
                "tire.rated_vertical_load_n",
                self.tire.rated_vertical_load_n,
            ),
            (
                "tire.peak_force_at_rated_n",
                self.tire.peak_force_at_rated_n,
            ),
            (
                "tire.slip_stiffness_per_load",
                self.tire.slip_stiffness_per_load,
            ),
            ("tire.shape_factor", self.tire.shape_factor),
            ("tire.relaxation_length_m", self.tire.relaxation_length_m),
            ("tire.low_speed_mps", self.tire.low_speed_mps),
            ("brakes.time_constant_s", self.brakes.time_constant_s),
            ("brakes.torque_scale", self.brakes.torque_scale),
            ("sensors.speed_scale", self.sensors.speed_scale),
            ("converter.capacity_scale", self.converter.capacity_scale),
            (
                "converter.coast_capacity_scale",
                self.converter.coast_capacity_scale,
            ),
            ("engine.drag_scale", self.engine.drag_scale),
            ("engine.torque_scale", self.engine.torque_scale),
            ("driveline.inertia_scale", self.driveline.inertia_scale),
            ("hydraulics.lag_scale", self.hydraulics.lag_scale),
            ("brakes.master_cylinder_mm", self.brakes.master_cylinder_mm),
            ("brakes.rolling_radius_mm", self.brakes.rolling_radius_mm),
            (
                "hydraulics.fill_reference_kpa",
                self.hydraulics.fill_reference_kpa,
            ),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                problems.push(format!("{key} must be a positive number, got {v}"));
            }
        }
        let non_negative = [
            (
                "gearbox.b26_drum_inertia_kgm2",
                self.gearbox.b26_drum_inertia_kgm2,
            ),
            (
                "gearbox.lr_drum_inertia_kgm2",
                self.gearbox.lr_drum_inertia_kgm2,
            ),
            (
                "gearbox.spin_loss_nms_per_rad",
                self.gearbox.spin_loss_nms_per_rad,
            ),
            (
                "driveline.axle_damping_nms_per_rad",
                self.driveline.axle_damping_nms_per_rad,
            ),
            ("body.f0_n", self.body.f0_n),
            ("body.f1_n_per_mps", self.body.f1_n_per_mps),
            ("body.f2_n_per_mps2", self.body.f2_n_per_mps2),
            ("body.cg_height_m", self.body.cg_height_m),
            (
                "tire.undriven_wheel_inertia_kgm2",
                self.tire.undriven_wheel_inertia_kgm2,
            ),
            (
                "tire.low_speed_damping_ns_per_m",
                self.tire.low_speed_damping_ns_per_m,
            ),
            ("brakes.switch_torque_nm", self.brakes.switch_torque_nm),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                problems.push(format!("{key} must be zero or positive, got {v}"));
            }
        }
        // Ranges where the plant's equations hold and its numbers stay finite (a 1e-300 mm
        // master cylinder divided the pedal force by zero; a negative idle torque limit
        // made the idle controller's clamp panic).
        let ranges = [
            ("engine.idle_max_nm", self.engine.idle_max_nm, 0.0, 2000.0),
            (
                "engine.idle_kp_nm_per_rpm",
                self.engine.idle_kp_nm_per_rpm,
                0.0,
                100.0,
            ),
            (
                "engine.idle_ki_nm_per_rpm_s",
                self.engine.idle_ki_nm_per_rpm_s,
                0.0,
                1000.0,
            ),
            ("engine.inertia_kgm2", self.engine.inertia_kgm2, 1e-3, 100.0),
            ("engine.idle_rpm", self.engine.idle_rpm, 100.0, 5000.0),
            (
                "engine.limiter_rpm",
                self.engine.limiter_rpm,
                500.0,
                30000.0,
            ),
            ("engine.torque_lag_s", self.engine.torque_lag_s, 1e-4, 10.0),
            ("engine.drag_scale", self.engine.drag_scale, 0.0, 100.0),
            ("engine.torque_scale", self.engine.torque_scale, 1e-3, 100.0),
            (
                "converter.turbine_inertia_kgm2",
                self.converter.turbine_inertia_kgm2,
                1e-4,
                100.0,
            ),
            ("gearbox.final_drive", self.gearbox.final_drive, 0.1, 50.0),
            (
                "gearbox.output_inertia_kgm2",
                self.gearbox.output_inertia_kgm2,
                1e-4,
                100.0,
            ),
            (
                "gearbox.internal_inertia_kgm2",
                self.gearbox.internal_inertia_kgm2,
                1e-4,
                100.0,
            ),
            (
                "driveline.inertia_scale",
                self.driveline.inertia_scale,
                0.01,
                100.0,
            ),
            ("body.mass_kg", self.body.mass_kg, 10.0, 1e6),
            ("body.wheelbase_m", self.body.wheelbase_m, 0.1, 100.0),
            (
                "tire.rolling_radius_m",
                self.tire.rolling_radius_m,
                0.01,
                10.0,
            ),
            (
                "tire.driven_wheel_inertia_kgm2",
                self.tire.driven_wheel_inertia_kgm2,
                1e-3,
                1e4,
            ),
            (
                "tire.rated_vertical_load_n",
                self.tire.rated_vertical_load_n,
                1.0,
                1e7,
            ),
            (
                "tire.relaxation_length_m",
                self.tire.relaxation_length_m,
                1e-3,
                100.0,
            ),
            ("tire.low_speed_mps", self.tire.low_speed_mps, 1e-3, 100.0),
            ("brakes.pedal_ratio", self.brakes.pedal_ratio, 0.1, 100.0),
            (
                "brakes.master_cylinder_mm",
                self.brakes.master_cylinder_mm,
                1.0,
                1000.0,
            ),
            (
                "brakes.front_cylinder_mm",
                self.brakes.front_cylinder_mm,
                0.0,
                1000.0,
            ),
            (
                "brakes.rear_cylinder_mm",
                self.brakes.rear_cylinder_mm,
                0.0,
                1000.0,
            ),
            (
                "brakes.front_effective_radius_mm",
                self.brakes.front_effective_radius_mm,
                0.0,
                5000.0,
            ),
            (
                "brakes.rear_effective_radius_mm",
                self.brakes.rear_effective_radius_mm,
                0.0,
                5000.0,
            ),
            (
                "brakes.rolling_radius_mm",
                self.brakes.rolling_radius_mm,
                10.0,
                10000.0,
            ),
            (
                "brakes.time_constant_s",
                self.brakes.time_constant_s,
                1e-4,
                10.0,
            ),
            (
                "brakes.torque_scale",
                self.brakes.torque_scale,
                1e-3,
                1000.0,
            ),
            (
                "sensors.speed_scale",
                self.sensors.speed_scale,
                1e-3,
                1000.0,
            ),
            (
                "converter.capacity_scale",
                self.converter.capacity_scale,
                1e-3,
                1000.0,
            ),
            (
                "converter.coast_capacity_scale",
                self.converter.coast_capacity_scale,
                1e-3,
                1000.0,
            ),
            (
                "hydraulics.lag_scale",
                self.hydraulics.lag_scale,
                1e-3,
                1000.0,
            ),
        ];
        for (key, v, lo, hi) in ranges {
            // One message per key: a value already reported (not positive) is not also
            // out of range.
            let reported = problems.iter().any(|p| p.starts_with(&format!("{key} ")));
            if !reported && v.is_finite() && !(lo..=hi).contains(&v) {
                problems.push(format!("{key} must be within {lo}..={hi}, got {v:?}"));
            }
        }
        if self.engine.limiter_rpm <= self.engine.idle_rpm {
            problems.push(format!(
                "engine.limiter_rpm must be above engine.idle_rpm ({}), got {}",
                self.engine.idle_rpm, self.engine.limiter_rpm
            ));
        }
        let road = [
            ("road.grade_pct", self.road.grade_pct),
            ("road.section_grade_pct", self.road.section_grade_pct),
            ("road.section_start_m", self.road.section_start_m),
            ("road.section_end_m", self.road.section_end_m),
        ];
        for (key, v) in road {
            if !(v.is_finite() && v.abs() <= 100.0 || key.ends_with("_m") && v.is_finite()) {
                problems.push(format!(
                    "{key} must be a finite number (a grade within +-100 %), got {v}"
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.body.driven_axle_load_frac) {
            problems.push("body.driven_axle_load_frac must be within 0..=1".into());
        }
        if !(self.gearbox.mesh_efficiency.is_finite()
            && (0.5..=1.0).contains(&self.gearbox.mesh_efficiency))
        {
            problems.push(format!(
                "gearbox.mesh_efficiency must be within 0.5..=1, got {}",
                self.gearbox.mesh_efficiency
            ));
        }
        if !(0.0..1.0).contains(&self.converter.coupling_taper_from) {
            problems.push("converter.coupling_taper_from must be within 0..1".into());
        }
        if let Err(e) = check_ratios(&self.gearbox.ratios, self.gearbox.reverse_ratio) {
            problems.push(format!("gearbox.ratios: {e}"));
        }
        // Table values the equations divide by or scale with.
        let positive_tables = [
            ("converter.k_factor", &self.converter.k_factor),
            ("converter.coast_k_factor", &self.converter.coast_k_factor),
            ("converter.torque_ratio", &self.converter.torque_ratio),
            (
                "hydraulics.valve_time_constant_s",
                &self.hydraulics.valve_time_constant_s,
            ),
            ("hydraulics.pressure_gain", &self.hydraulics.pressure_gain),
            (
                "hydraulics.fill_flow_factor",
                &self.hydraulics.fill_flow_factor,
            ),
        ];
        for (key, table) in positive_tables {
            if let Some(y) = table.ys().iter().find(|y| y.is_nan() || **y <= 0.0) {
                problems.push(format!("{key} values must all be positive, found {y}"));
            }
        }
        if let Some(y) = self
            .engine
            .pedal_map
            .ys()
            .iter()
            .find(|y| !(0.0..=1.0).contains(*y))
        {
            problems.push(format!(
                "engine.pedal_map values must lie within 0..=1, found {y}"
            ));
        }
        if let Some(y) = self
            .engine
            .full_load
            .ys()
            .iter()
            .find(|y| y.is_nan() || **y < 0.0)
        {
            problems.push(format!(
                "engine.full_load torques must not be negative, found {y}"
            ));
        }
        for e in Element::HYDRAULIC {
            problems.extend(self.element(e).validate(e.name()));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }
}
