//! Puts a recording on the bench's fixed step: continuous signals are interpolated linearly,
//! the gear command and the brake switch hold their last recorded value (they are events, not
//! samples of a smooth signal). The result starts at the recording's first sample.

use super::Recording;

/// Where `t` falls between samples: index of the sample at or before it and the fraction
/// toward the next.
fn locate(time_s: &[f64], t: f64, from: usize) -> (usize, f64) {
    let mut i = from;
    while i + 1 < time_s.len() && time_s[i + 1] <= t {
        i += 1;
    }
    if i + 1 >= time_s.len() {
        return (time_s.len() - 1, 0.0);
    }
    let span = time_s[i + 1] - time_s[i];
    (i, ((t - time_s[i]) / span).clamp(0.0, 1.0))
}

fn lerp(s: &[f64], i: usize, f: f64) -> f64 {
    if f == 0.0 || i + 1 >= s.len() {
        s[i]
    } else {
        s[i] + f * (s[i + 1] - s[i])
    }
}

/// The recording resampled at `step_s` from its first sample to its last.
pub fn resample(rec: &Recording, step_s: f64) -> Recording {
    let t0 = rec.time_s[0];
    let n = (rec.duration_s() / step_s).floor() as usize + 1;
    let mut at = Vec::with_capacity(n);
    let mut i = 0;
    for k in 0..n {
        let t = t0 + k as f64 * step_s;
        let (j, f) = locate(&rec.time_s, t, i);
        i = j;
        at.push((j, f));
    }
    let cont = |s: &[f64]| at.iter().map(|&(j, f)| lerp(s, j, f)).collect::<Vec<f64>>();
    let opt = |s: &Option<Vec<f64>>| s.as_ref().map(|s| cont(s));
    Recording {
        source: rec.source.clone(),
        time_s: (0..n).map(|k| t0 + k as f64 * step_s).collect(),
        throttle_frac: cont(&rec.throttle_frac),
        gear_cmd: at.iter().map(|&(j, _)| rec.gear_cmd[j]).collect(),
        brake_on: at.iter().map(|&(j, _)| rec.brake_on[j]).collect(),
        engine_torque_nm: cont(&rec.engine_torque_nm),
        engine_rad_s: cont(&rec.engine_rad_s),
        brake_torque_nm: cont(&rec.brake_torque_nm),
        tiss_rad_s: cont(&rec.tiss_rad_s),
        toss_rad_s: cont(&rec.toss_rad_s),
        speed_mps: cont(&rec.speed_mps),
        tft_c: opt(&rec.tft_c),
        grade_frac: opt(&rec.grade_frac),
        current_a: std::array::from_fn(|k| opt(&rec.current_a[k])),
        pressure_kpa: std::array::from_fn(|k| opt(&rec.pressure_kpa[k])),
    }
}

#[cfg(test)]
mod tests {
    use super::super::csv_reader::parse_csv;
    use super::*;

    #[test]
    fn five_ms_data_on_a_one_ms_step() {
        let text = "time_s,throttle_pct,gear_cmd,brake_on,engine_torque_nm,engine_rpm,\
                    brake_torque_nm,tiss_rpm,toss_rpm,vehicle_speed_kph\n\
                    0.000,0,1,0,100,1000,0,1000,300,10\n\
                    0.005,50,2,1,200,1500,0,1000,300,20\n";
        let rec = parse_csv("d.csv", text).unwrap();
        let r = resample(&rec, 0.001);
        assert_eq!(r.len(), 6);
        assert!((r.time_s[5] - 0.005).abs() < 1e-12);
        assert!(
            (r.throttle_frac[2] - 0.2).abs() < 1e-12,
            "{:?}",
            r.throttle_frac
        );
        assert!((r.engine_torque_nm[4] - 180.0).abs() < 1e-9);
        // Events hold until the next recorded sample.
        assert_eq!(r.gear_cmd, [1, 1, 1, 1, 1, 2]);
        assert!(!r.brake_on[4]);
        assert!(r.brake_on[5]);
    }
}
