//! What is left of the model's error on held-out windows, and whether it is only the
//! measurement: the noise test that decides `no_deficiency`, and the signature of a
//! deficiency (where it lives, which way it points, which physical terms act there) that an
//! `unexplained` verdict hands to the engineer.
//!
//! The noise test. Each compared signal's noise level `sigma` is estimated from the data
//! alone: the robust spread of the recording's second differences at the residual spacing
//! (white noise on a locally linear signal; quantisation sets a floor). The model's held-out
//! error is consistent with the measurement when, for every signal, its RMS is at most
//! [`Z_MAX`] noise levels and the RMS of its 8 s window means (a bias that persists over a
//! window, which noise averages away) is at most [`BIAS_MAX`] noise levels.
//!
//! The signature. Every held-out residual sample is placed in the operating region the
//! recording was in (pedal, braking, converter state, gear, speed band, shift phase); a
//! region that holds much more of a signal's squared error than of its samples, or of the
//! error's growth (where the error is made, which may not be where it is largest: a speed
//! lost in every shift is carried into the steady driving after it), is where the deficiency
//! lives. For each such region: the shares of the error and of its growth, the mean error
//! (model above or below the car), how fast the error grows there (the model accelerating or
//! decelerating harder or softer than the car), and the physical terms of the model that act
//! in that region.

use plant::units::mps_to_kph;
use serde::Serialize;

use super::candidates::region_terms;
use crate::estimation::problem::{ComparedSample, Problem, SIGNALS};
use crate::replay::converter_state::recorded_lock;
use crate::replay::regimes::{Regime, Regimes};

/// Held-out RMS error, in noise levels, up to which a signal counts as measured noise.
pub const Z_MAX: f64 = 2.0;
/// RMS of the window means of the error, in noise levels, up to which it counts as noise.
pub const BIAS_MAX: f64 = 1.0;
/// A region is named when it holds at least this share of a signal's squared error ...
const MIN_ERROR_SHARE: f64 = 0.2;
/// ... and at least this many times its share of the samples.
const MIN_CONCENTRATION: f64 = 1.5;
/// Regions named per signal, at most.
const MAX_REGIONS: usize = 4;

/// The noise test of one signal.
#[derive(Debug, Clone, Serialize)]
pub struct SignalNoise {
    pub signal: String,
    /// Noise level estimated from the recording (or, against a baseline, what the
    /// calibrated model misses on the baseline drive, when that is more), user units.
    pub sigma: f64,
    /// Held-out RMS error, user units.
    pub held_out_rmse: f64,
    /// `held_out_rmse / sigma`.
    pub z: f64,
    /// RMS of the 8 s windows' mean error, in noise levels.
    pub window_bias: f64,
    /// Both within their limits.
    pub consistent: bool,
}

/// One operating region where a signal's error lives.
#[derive(Debug, Clone, Serialize)]
pub struct Region {
    pub signal: String,
    /// `pedal`, `braking`, `converter`, `gear`, `speed_band` or `phase`.
    pub dimension: &'static str,
    /// The bin: `closed`, `part`, `heavy`; `on`, `off`; `open_low_sr`, `open_high_sr`,
    /// `locked`, `turbine_overrunning`; `1`..`6`; `0-20`, `20-50`, `50-80`, `80-120`,
    /// `120+` (km/h); `upshift`, `downshift`, `steady` (within [`crate::replay::regimes::SHIFT_WINDOW_S`] of a
    /// recorded gear change or not).
    pub bin: String,
    /// Share of the signal's held-out samples in the region.
    pub sample_share: f64,
    /// Share of the signal's held-out squared error in the region.
    pub error_share: f64,
    /// Share of the error's growth made in the region: the net change of the error over
    /// the region's samples, against the sum of those magnitudes over the dimension's bins.
    pub growth_share: f64,
    /// Mean error (model minus measured), user units.
    pub mean_error: f64,
    /// How fast the error grows in the region (user units per second): for vehicle speed,
    /// the model's acceleration minus the car's, in km/h per s.
    pub error_rate_per_s: f64,
    /// The error in words (`model slower than the car, decelerating harder`).
    pub sign: String,
    /// The model's physical terms that act in this region.
    pub terms: Vec<&'static str>,
}

/// What is left of the model's error, and where.
#[derive(Debug, Clone, Serialize)]
pub struct Residual {
    /// Which model the figures are of: `nominal` or `extended`.
    pub model: &'static str,
    /// Every signal within the noise limits.
    pub consistent_with_noise: bool,
    pub noise: Vec<SignalNoise>,
    /// The regions holding the error, most first (empty when consistent with noise).
    pub signature: Vec<Region>,
}

/// The operating region of sample `k` along each dimension.
fn regions(
    p: &Problem,
    locked: &[bool],
    phase: &[&'static str],
    k: usize,
) -> [(&'static str, String); 6] {
    let r = &p.rec;
    let pedal = r.throttle_frac[k];
    let brake = r.brake_on[k] || r.brake_torque_nm[k] > 10.0;
    let (e, t) = (r.engine_rad_s[k], r.tiss_rad_s[k]);
    let converter = if locked.get(k).copied().unwrap_or(false) {
        "locked"
    } else if e <= 0.0 {
        "open_low_sr"
    } else if t / e > 1.02 {
        "turbine_overrunning"
    } else if t / e < 0.8 {
        "open_low_sr"
    } else {
        "open_high_sr"
    };
    let v = mps_to_kph(r.speed_mps[k]);
    let band = match v {
        v if v < 20.0 => "0-20",
        v if v < 50.0 => "20-50",
        v if v < 80.0 => "50-80",
        v if v < 120.0 => "80-120",
        _ => "120+",
    };
    [
        (
            "pedal",
            if pedal < 0.03 {
                "closed"
            } else if pedal < 0.4 {
                "part"
            } else {
                "heavy"
            }
            .to_string(),
        ),
        ("braking", if brake { "on" } else { "off" }.to_string()),
        ("converter", converter.to_string()),
        ("gear", r.gear_cmd[k].to_string()),
        ("speed_band", band.to_string()),
        (
            "phase",
            phase.get(k).copied().unwrap_or("steady").to_string(),
        ),
    ]
}

/// Per sample of the problem's recording: `upshift` or `downshift` within
/// [`crate::replay::regimes::SHIFT_WINDOW_S`] after the recorded command changed to a higher or lower forward gear
/// (the replay's regime masks, the same phases `--baseline` leaves out), else `steady`.
fn shift_phases(p: &Problem) -> Vec<&'static str> {
    let regimes = Regimes::find(&p.rec, p.step_s);
    let (up, down) = (
        regimes.mask(Regime::Upshift),
        regimes.mask(Regime::Downshift),
    );
    (0..p.rec.len())
        .map(|k| {
            if up[k] {
                "upshift"
            } else if down[k] {
                "downshift"
            } else {
                "steady"
            }
        })
        .collect()
}

/// Words for an error of mean `mean` growing at `rate` in signal `j`, where the car's own
/// acceleration there is `car_accel` (same units per s).
fn sign_words(j: usize, mean: f64, rate: f64, car_accel: f64) -> String {
    let (faster, slower) = if j == 2 {
        ("model faster than the car", "model slower than the car")
    } else {
        ("model above the sensor", "model below the sensor")
    };
    let level = if mean >= 0.0 { faster } else { slower };
    let trend = if rate.abs() < 1e-9 {
        String::new()
    } else if car_accel < 0.0 {
        if rate < 0.0 {
            ", decelerating harder".into()
        } else {
            ", decelerating softer".into()
        }
    } else if rate < 0.0 {
        ", accelerating less".into()
    } else {
        ", accelerating more".into()
    };
    format!("{level}{trend}")
}

/// The noise test and signature of the held-out samples `samples` of problem `p`; `floor`
/// (a baseline's calibrated held-out RMSE per signal, user units) raises each signal's noise
/// level to what the calibrated model already misses on the baseline drive.
pub fn analyse(
    p: &Problem,
    samples: &[ComparedSample],
    model: &'static str,
    floor: Option<[f64; 3]>,
) -> Residual {
    let n_windows = p.windows.len();
    let noise: Vec<SignalNoise> = (0..3)
        .map(|j| {
            let sigma = floor.map_or(p.sigma[j], |f| f[j].max(p.sigma[j]));
            let (mut sse, mut n) = (0.0, 0usize);
            let mut per_window = vec![(0.0, 0usize); n_windows];
            for s in samples.iter().filter(|s| s.usable[j]) {
                let e = s.model[j] - s.measured[j];
                sse += e * e;
                n += 1;
                per_window[s.window].0 += e;
                per_window[s.window].1 += 1;
            }
            let rmse = (sse / n.max(1) as f64).sqrt();
            let means: Vec<f64> = per_window
                .iter()
                .filter(|(_, n)| *n >= 10)
                .map(|(sum, n)| sum / *n as f64 / sigma)
                .collect();
            let window_bias =
                (means.iter().map(|m| m * m).sum::<f64>() / means.len().max(1) as f64).sqrt();
            let z = rmse / sigma;
            SignalNoise {
                signal: SIGNALS[j].to_string(),
                sigma,
                held_out_rmse: rmse,
                z,
                window_bias,
                consistent: z <= Z_MAX && window_bias <= BIAS_MAX,
            }
        })
        .collect();
    let consistent = noise.iter().all(|n| n.consistent);
    let signature = if consistent {
        Vec::new()
    } else {
        signature(p, samples, &noise)
    };
    Residual {
        model,
        consistent_with_noise: consistent,
        noise,
        signature,
    }
}

/// Per region: samples, squared error, error sum, error-rate sum and count, the car's
/// acceleration sum.
#[derive(Default, Clone)]
struct Bin {
    n: usize,
    sse: f64,
    sum: f64,
    rate_sum: f64,
    /// Net change of the error between neighbouring samples both in the region.
    growth: f64,
    rate_n: usize,
    accel_sum: f64,
}

fn signature(p: &Problem, samples: &[ComparedSample], noise: &[SignalNoise]) -> Vec<Region> {
    let locked = recorded_lock(&p.rec);
    let phase = shift_phases(p);
    let mut out = Vec::new();
    for j in (0..3).filter(|&j| !noise[j].consistent) {
        let mut bins: std::collections::BTreeMap<(&'static str, String), Bin> = Default::default();
        let (mut n_all, mut sse_all) = (0usize, 0.0);
        let mut prev: Option<&ComparedSample> = None;
        for s in samples {
            if !s.usable[j] {
                prev = None;
                continue;
            }
            let e = s.model[j] - s.measured[j];
            // Error growth and the car's own acceleration, between neighbouring samples of a
            // window.
            let step = prev.filter(|q| q.window == s.window).map(|q| {
                let dt = (s.k - q.k) as f64 * p.step_s;
                let growth = e - (q.model[j] - q.measured[j]);
                let accel = (s.measured[j] - q.measured[j]) / dt;
                (growth / dt, accel, growth)
            });
            prev = Some(s);
            n_all += 1;
            sse_all += e * e;
            for key in regions(p, &locked, &phase, s.k) {
                let b = bins.entry(key).or_default();
                b.n += 1;
                b.sse += e * e;
                b.sum += e;
                if let Some((rate, accel, growth)) = step {
                    b.rate_sum += rate;
                    b.growth += growth;
                    b.accel_sum += accel;
                    b.rate_n += 1;
                }
            }
        }
        if n_all == 0 || sse_all <= 0.0 {
            continue;
        }
        // Per dimension, the sum of its bins' net error growth magnitudes.
        let mut growth_all: std::collections::BTreeMap<&'static str, f64> = Default::default();
        for ((dimension, _), b) in &bins {
            *growth_all.entry(dimension).or_default() += b.growth.abs();
        }
        let mut found: Vec<Region> = bins
            .into_iter()
            .filter_map(|((dimension, bin), b)| {
                let sample_share = b.n as f64 / n_all as f64;
                let error_share = b.sse / sse_all;
                let growth_share = b.growth.abs() / growth_all[dimension].max(1e-300);
                let share_named = |share: f64| {
                    share >= MIN_ERROR_SHARE && share >= MIN_CONCENTRATION * sample_share
                };
                let concentrated = share_named(error_share) || share_named(growth_share);
                concentrated.then(|| {
                    let mean = b.sum / b.n as f64;
                    let rate = b.rate_sum / b.rate_n.max(1) as f64;
                    let accel = b.accel_sum / b.rate_n.max(1) as f64;
                    Region {
                        signal: SIGNALS[j].to_string(),
                        dimension,
                        terms: region_terms(dimension, &bin),
                        bin,
                        sample_share,
                        error_share,
                        growth_share,
                        mean_error: mean,
                        error_rate_per_s: rate,
                        sign: sign_words(j, mean, rate, accel),
                    }
                })
            })
            .collect();
        found.sort_by(|a, b| {
            let key = |r: &Region| r.error_share.max(r.growth_share);
            key(b).total_cmp(&key(a))
        });
        found.truncate(MAX_REGIONS);
        out.extend(found);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_say_which_way_the_model_is_off() {
        assert_eq!(
            sign_words(2, -1.0, -0.5, -2.0),
            "model slower than the car, decelerating harder"
        );
        assert_eq!(
            sign_words(2, 1.0, 0.2, 1.0),
            "model faster than the car, accelerating more"
        );
        assert_eq!(
            sign_words(0, -3.0, 0.1, -1.0),
            "model below the sensor, decelerating softer"
        );
    }
}
