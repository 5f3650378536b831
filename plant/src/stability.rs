//! The longest plant step a vehicle is stable at. The axle spring and damper between the
//! transmission output and the driven wheels are integrated semi-implicitly (the speeds from
//! the spring's torque, then the twist from the new speeds); for a spring `k` and damper `c`
//! between inertias whose inverses sum to `g`, that scheme is stable exactly when
//! `h^2 g k + 2 h g c < 4`. The smallest output-side inertia is the output's alone (in
//! neutral and while a shift has both elements slipping), which bounds the step for every
//! state of the gearbox. The friction elements, converter and hydraulics are solved
//! implicitly or with exact exponentials and do not bound it.

use crate::VehicleParams;

/// Share of the stability bound a step may use (away from the edge, where the shuffle is
/// barely damped by the numerics).
pub const MARGIN: f64 = 0.8;

/// The longest step, s, at which the plant of `v` is stable with [`MARGIN`].
pub fn longest_stable_step_s(v: &VehicleParams) -> f64 {
    let fd = v.gearbox.final_drive;
    let s = v.driveline.inertia_scale;
    let j_wheel = v.tire.driven_wheel_inertia_kgm2 * s;
    let j_output = v.gearbox.output_inertia_kgm2 * s * fd * fd;
    let g = 1.0 / j_wheel + 1.0 / j_output;
    let (k, c) = (
        v.driveline.axle_stiffness_nm_per_rad,
        v.driveline.axle_damping_nms_per_rad,
    );
    // Largest root of g k h^2 + 2 g c h - 4 = 0.
    let (a, b) = (g * k, 2.0 * g * c);
    let h = if a > 0.0 {
        (-b + (b * b + 16.0 * a).sqrt()) / (2.0 * a)
    } else if b > 0.0 {
        4.0 / b
    } else {
        f64::INFINITY
    };
    MARGIN * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_is_the_root_of_the_stability_condition() {
        let mut v: VehicleParams =
            toml::from_str(include_str!("../../cases/vehicles/seed-6at.toml"))
                .expect("the seed vehicle parses");
        let h = longest_stable_step_s(&v) / MARGIN;
        let g = 1.0 / v.tire.driven_wheel_inertia_kgm2
            + 1.0 / (v.gearbox.output_inertia_kgm2 * v.gearbox.final_drive.powi(2));
        let (k, c) = (
            v.driveline.axle_stiffness_nm_per_rad,
            v.driveline.axle_damping_nms_per_rad,
        );
        assert!((h * h * g * k + 2.0 * h * g * c - 4.0).abs() < 1e-9);
        // The seed car: a few ms, above the 2 ms the suite is verified at.
        assert!(longest_stable_step_s(&v) > 0.002, "{h}");
        // Ten times the damping: under 1 ms.
        v.driveline.axle_damping_nms_per_rad *= 10.0;
        assert!(longest_stable_step_s(&v) < 0.001);
    }
}
