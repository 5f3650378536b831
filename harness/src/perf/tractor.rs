//! The tractor figure of `shiftbench perf tractor`: the tractor plant ([`plant::dct`]) stepping
//! the seed's 45 s drive at 1 ms on one core, under a scripted sequence of valve currents
//! written out here (not a TCU: no feedback, fixed times): engine 900 rpm, 2000 rpm from 2 s;
//! 1st pre-selected and the odd clutch on; range M; FWD ramped on from 10 s; then from 12.5 s
//! every 2.3 s the next main gear pre-selected on the idle shaft and, 0.8 s later, the
//! clutches crossed over in 0.4 s: 1->8 and back to 1 by 45 s, as the seed's figure 26.

use std::f64::consts::PI;
use std::path::Path;
use std::time::{Duration, Instant};

use plant::dct::{TractorInputs, TractorParams, TractorPlant, SLEEVES};

const DT_S: f64 = 0.001;
const DURATION_S: f64 = 45.0;
const CLUTCH_FULL_MA: f64 = 1400.0;
const SYNC_ON_MA: f64 = 900.0;
const FIRST_SHIFT_S: f64 = 12.5;
const SHIFT_EVERY_S: f64 = 2.3;

/// Measured tractor figures.
#[derive(Debug, Clone)]
pub struct TractorBench {
    pub best: Duration,
    pub median: Duration,
    /// The gear the script reached last and the vehicle's speed then.
    pub final_kph: f64,
    pub top_kph: f64,
}

impl TractorBench {
    pub fn render(&self) -> String {
        format!(
            "tractor plant, the seed's {DURATION_S:.0} s drive at {:.0} ms under scripted currents (1->8->1 in range M): best {:.1} ms ({:.0}x real time), median {:.1} ms; top speed {:.1} km/h\n",
            DT_S * 1e3,
            self.best.as_secs_f64() * 1e3,
            DURATION_S / self.best.as_secs_f64(),
            self.median.as_secs_f64() * 1e3,
            self.top_kph,
        )
    }
}

/// The main gear the script is in (or heading for) at `t`: 1 until the first shift, then up
/// to 8 and back down to 1, and the time since that gear's shift began.
fn scripted_gear(t: f64) -> (u8, Option<(u8, f64)>) {
    if t < FIRST_SHIFT_S {
        return (1, None);
    }
    let k = ((t - FIRST_SHIFT_S) / SHIFT_EVERY_S) as usize;
    let gear_after = |k: usize| -> u8 {
        let k = k.min(13);
        if k < 7 {
            k as u8 + 2
        } else {
            (14 - k) as u8
        }
    };
    let to = gear_after(k);
    let from = if k == 0 { 1 } else { gear_after(k - 1) };
    let since = t - FIRST_SHIFT_S - k as f64 * SHIFT_EVERY_S;
    (from, Some((to, since)))
}

/// The sleeve and side (0: A, 1: B) that select a main gear, from the plant's sleeves.
fn sleeve_of(gear: u8) -> (usize, usize) {
    let name = format!("sync{gear}");
    SLEEVES
        .iter()
        .enumerate()
        .find_map(|(k, (a, b))| {
            (*a == name)
                .then_some((k, 0))
                .or((*b == name).then_some((k, 1)))
        })
        .expect("every main gear has a sleeve side")
}

/// The script's inputs at `t`.
pub fn scripted_inputs(t: f64) -> TractorInputs {
    let mut inp = TractorInputs {
        engine_target_rad_s: if t < 2.0 { 900.0 } else { 2000.0 } * PI / 30.0,
        range: Some(2),
        ..TractorInputs::default()
    };
    inp.clutch_ma[0] = CLUTCH_FULL_MA * ((t - 10.0) / 0.8).clamp(0.0, 1.0);
    let (from, next) = scripted_gear(t);
    // Every sleeve in neutral (both valves) but the engaged gear's and the next one's.
    inp.sync_ma = [[SYNC_ON_MA, SYNC_ON_MA]; 4];
    let mut select = |gear: u8| {
        let (s, side) = sleeve_of(gear);
        inp.sync_ma[s] = [0.0; 2];
        inp.sync_ma[s][side] = SYNC_ON_MA;
    };
    select(from);
    let odd = |g: u8| g % 2 == 1;
    let (on_odd, x) = match next {
        None => (odd(from), 0.0),
        Some((to, since)) => {
            select(to);
            (odd(from), ((since - 0.8) / 0.4).clamp(0.0, 1.0))
        }
    };
    let (from_k, to_k) = if on_odd { (2, 3) } else { (3, 2) };
    inp.clutch_ma[from_k] = CLUTCH_FULL_MA * (1.0 - x);
    inp.clutch_ma[to_k] = CLUTCH_FULL_MA * x;
    inp
}

/// Times `repeat` runs of the scripted drive on the powertrain of `description`.
pub fn run(description: &Path, repeat: usize) -> Result<TractorBench, String> {
    let pt = crate::vehicle_file::load_powertrain(description).map_err(|e| e.to_string())?;
    let steps = (DURATION_S / DT_S).round() as usize;
    let inputs: Vec<TractorInputs> = (0..steps)
        .map(|k| scripted_inputs(k as f64 * DT_S))
        .collect();
    let mut times = Vec::new();
    let (mut final_kph, mut top_kph) = (0.0, 0.0_f64);
    for _ in 0..repeat.max(1) {
        let mut p =
            TractorPlant::new(pt.clone(), TractorParams::tractor()).map_err(|e| e.to_string())?;
        let t0 = Instant::now();
        for inp in &inputs {
            let s = p.step(inp, DT_S).map_err(|e| e.to_string())?;
            top_kph = top_kph.max(s.vehicle_mps * 3.6);
            final_kph = s.vehicle_mps * 3.6;
        }
        times.push(t0.elapsed());
    }
    times.sort();
    Ok(TractorBench {
        best: times[0],
        median: times[times.len() / 2],
        final_kph,
        top_kph,
    })
}

/// The closed-loop tractor figure: a tractor case (the seed's drive by default) with the
/// reference tractor TCU, the break-out box, the recorder and the checks, as `shiftbench
/// run` runs it (no trace file written).
#[derive(Debug, Clone)]
pub struct TractorCaseBench {
    pub case: String,
    pub sim_s: f64,
    pub best: Duration,
    pub median: Duration,
    pub passed: bool,
}

impl TractorCaseBench {
    pub fn render(&self) -> String {
        format!(
            "tractor case {} closed-loop ({:.0} s: plant, reference tractor TCU, break-out box, recorder, checks; {}): best {:.1} ms ({:.0}x real time), median {:.1} ms\n",
            self.case,
            self.sim_s,
            if self.passed { "passes" } else { "FAILS" },
            self.best.as_secs_f64() * 1e3,
            self.sim_s / self.best.as_secs_f64(),
            self.median.as_secs_f64() * 1e3,
        )
    }
}

/// The tractor case in `path` and its powertrain.
pub fn load_case(
    path: &Path,
) -> Result<(crate::tractor::TractorCase, plant::powertrain::Powertrain), String> {
    let mut suite =
        crate::run::suite::load_full_suite(&[path.to_path_buf()]).map_err(|e| e.to_string())?;
    let case = suite
        .tractor
        .pop()
        .ok_or_else(|| format!("{}: not a tractor case", path.display()))?;
    let pt = suite
        .powertrains
        .remove(&case.powertrain)
        .expect("a tractor case's powertrain is loaded with it");
    Ok((case, pt))
}

/// Times `repeat` closed-loop runs of the tractor case in `path`.
pub fn run_case(path: &Path, repeat: usize) -> Result<TractorCaseBench, String> {
    let (case, pt) = load_case(path)?;
    let pt = &pt;
    let mut times = Vec::new();
    let mut passed = true;
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        let run = crate::tractor::run_against_reference(
            &case,
            pt,
            tcm::tractor::TractorVariant::Reference,
            "reference",
        );
        times.push(t0.elapsed());
        passed &= run.result.verdict() == crate::result::Verdict::Pass;
    }
    times.sort();
    Ok(TractorCaseBench {
        case: case.name,
        sim_s: case.duration_s,
        best: times[0],
        median: times[times.len() / 2],
        passed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_goes_up_to_eighth_and_back_to_first() {
        let gears: Vec<u8> = (0..450)
            .map(|k| {
                let (from, next) = scripted_gear(k as f64 * 0.1);
                next.map_or(from, |(to, _)| to)
            })
            .collect();
        assert_eq!(*gears.iter().max().unwrap(), 8);
        assert_eq!(gears[449], 1);
        assert!(gears.windows(2).all(|w| w[0].abs_diff(w[1]) <= 1));
    }

    #[test]
    fn the_scripted_drive_reaches_eighths_speed_in_range_m() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../cases/vehicles/dct-tractor-powertrain.toml");
        let b = run(&path, 1).unwrap();
        // 8th in M at 2000 rpm: 11.7 km/h (the script's fixed crossovers jolt the tractor, and
        // its speed swings a few percent about that at the driveline's mode).
        assert!(b.top_kph > 11.0 && b.top_kph < 13.0, "{}", b.top_kph);
        // Back in 1st at the end: 1st in M at 2000 rpm is 3.5 km/h.
        assert!(b.final_kph > 2.5 && b.final_kph < 4.5, "{}", b.final_kph);
    }
}
