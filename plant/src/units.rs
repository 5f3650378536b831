//! Unit conversions used at the plant's edges (parameter files, sensor outputs).

/// rad/s per rpm.
pub const RAD_S_PER_RPM: f64 = std::f64::consts::PI / 30.0;
/// Standard gravity in m/s^2 (the seed's brake table uses 9.81).
pub const G_MPS2: f64 = 9.81;

#[inline]
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * RAD_S_PER_RPM
}

#[inline]
pub fn rad_s_to_rpm(rad_s: f64) -> f64 {
    rad_s / RAD_S_PER_RPM
}

#[inline]
pub fn kph_to_mps(kph: f64) -> f64 {
    kph / 3.6
}

#[inline]
pub fn mps_to_kph(mps: f64) -> f64 {
    mps * 3.6
}
