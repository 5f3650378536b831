//! Synthetic "measured" recordings for the measured-data tests: the plant driven closed loop
//! by the reference TCM along a scripted route, with an effect hidden in the car that the
//! model under test is not told about, then measured the way a car's logger measures:
//! speed sensors timing tooth edges over a window, quantisation, noise, a 10 ms raster with
//! a little time jitter. The hidden effects are deliberately not in the form a diagnosis
//! would fit (a smooth hill over part of the route by distance, not a section with linear ramps; a longer fill
//! whose length the fluid temperature changes, not a constant delay).

use plant::table::Table1;
use plant::units::{mps_to_kph, rad_s_to_rpm};
use plant::{InitialConditions, Plant, PlantInputs, VehicleParams};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use tcm::{Lever, Tcm, TcmInputs, Variant};

use harness::link::reference_calibration;

/// What is different about the car that was "measured".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hidden {
    /// Nothing: the model is right.
    Clean,
    /// A hill of `grade_frac` between two route positions, m, reached and left smoothly
    /// (half-cosine transitions over 60 m, inside the positions).
    GradeOnRoute {
        from_m: f64,
        to_m: f64,
        grade_frac: f64,
    },
    /// The car is `factor` times as heavy as the model.
    Mass { factor: f64 },
    /// Aerodynamic drag (F2) is `factor` times the model's.
    AeroDrag { factor: f64 },
    /// The brakes deliver `factor` times the calculated brake torque that is recorded.
    BrakeLevel { factor: f64 },
    /// One element applies late (its valve and piston answer an apply with a dead time of
    /// `delay_s` at 80 °C, `per_c_s` longer for every degree colder, so the delay shrinks as
    /// the route warms up); releases are not delayed.
    LateValve {
        element: &'static str,
        delay_s: f64,
        per_c_s: f64,
    },
    /// A softer, less damped driveline: a shuffle after tip-ins and shifts.
    Shuffle {
        stiffness_factor: f64,
        damping_factor: f64,
    },
    /// The converter's capacity factor K is `low_sr_factor` times the model's at stall, the
    /// difference shrinking to 40 % of that at speed ratio 0.9 and above (a converter of
    /// another design, not a scaled one).
    ConverterK { low_sr_factor: f64 },
    /// The valves answer slower: their time constant is `cold_factor` times the model's at
    /// -20 °C and below, `warm_factor` times at 80 °C and above, in between linearly.
    SlowValves { cold_factor: f64, warm_factor: f64 },
    /// The tires' slip stiffness is `factor` times the model's (worn or other tires).
    TireSlip { factor: f64 },
    /// The speed sensors' wheels have `true_teeth` while the TCM's calibration and the logger
    /// assume 40: both read the speeds off by `true_teeth / 40`.
    ToothCount { true_teeth: u32 },
    /// The gear train loses `1 - efficiency` of the torque it transmits (the model: none).
    MeshLoss { efficiency: f64 },
    /// Two effects at once: the car `mass_factor` times as heavy and its brakes delivering
    /// `brake_factor` times the calculated torque.
    MassAndBrakes { mass_factor: f64, brake_factor: f64 },
}

/// The car that was measured: the model's vehicle with the hidden effect.
pub fn measured_vehicle(model: &VehicleParams, hidden: Hidden) -> VehicleParams {
    let mut v = model.clone();
    match hidden {
        Hidden::Mass { factor } => v.body.mass_kg *= factor,
        Hidden::MassAndBrakes { mass_factor, .. } => v.body.mass_kg *= mass_factor,
        Hidden::MeshLoss { efficiency } => v.gearbox.mesh_efficiency = efficiency,
        Hidden::AeroDrag { factor } => v.body.f2_n_per_mps2 *= factor,
        Hidden::TireSlip { factor } => v.tire.slip_stiffness_per_load *= factor,
        Hidden::ConverterK { low_sr_factor } => {
            let k = &v.converter.k_factor;
            let ys = k
                .xs()
                .iter()
                .zip(k.ys())
                .map(|(&sr, &y)| {
                    y * (1.0 + (low_sr_factor - 1.0) * (1.0 - 0.6 * (sr / 0.9).min(1.0)))
                })
                .collect();
            v.converter.k_factor = Table1::new(k.xs().to_vec(), ys).expect("a valid table");
        }
        Hidden::SlowValves {
            cold_factor,
            warm_factor,
        } => {
            let tau = &v.hydraulics.valve_time_constant_s;
            let ys = tau
                .xs()
                .iter()
                .zip(tau.ys())
                .map(|(&t, &y)| {
                    let f = ((t + 20.0) / 100.0).clamp(0.0, 1.0);
                    y * (cold_factor + f * (warm_factor - cold_factor))
                })
                .collect();
            v.hydraulics.valve_time_constant_s =
                Table1::new(tau.xs().to_vec(), ys).expect("a valid table");
        }
        Hidden::Shuffle {
            stiffness_factor,
            damping_factor,
        } => {
            v.driveline.axle_stiffness_nm_per_rad *= stiffness_factor;
            v.driveline.axle_damping_nms_per_rad *= damping_factor;
        }
        _ => {}
    }
    v
}

/// Pedal and calculated brake torque along the route, piecewise linear in time:
/// `(t_s, throttle_frac, brake_nm)`.
pub const ROUTE: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1500.0),
    (1.0, 0.0, 1500.0),
    (1.3, 0.0, 0.0),
    (1.8, 0.35, 0.0),
    (25.0, 0.35, 0.0),
    (25.3, 0.0, 0.0),
    (35.0, 0.0, 0.0),
    (35.2, 0.22, 0.0),
    (50.0, 0.22, 0.0),
    (50.3, 0.0, 0.0),
    (51.0, 0.0, 0.0),
    (51.5, 0.0, 900.0),
    (64.0, 0.0, 900.0),
    (64.5, 0.0, 0.0),
    (65.0, 0.6, 0.0),
    (80.0, 0.6, 0.0),
    (80.3, 0.0, 0.0),
    (90.0, 0.0, 0.0),
    (90.5, 0.0, 2200.0),
    (106.0, 0.0, 2200.0),
    (106.5, 0.0, 0.0),
    (107.0, 0.15, 0.0),
    (120.0, 0.15, 0.0),
];

fn route_at(t: f64) -> (f64, f64) {
    let k = ROUTE
        .partition_point(|p| p.0 <= t)
        .clamp(1, ROUTE.len() - 1);
    let (a, b) = (ROUTE[k - 1], ROUTE[k]);
    let f = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
    (a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2))
}

fn grade_at(hidden: Hidden, distance_m: f64) -> f64 {
    match hidden {
        Hidden::GradeOnRoute {
            from_m,
            to_m,
            grade_frac,
        } => {
            let ramp = 60.0;
            let smooth = |x: f64| 0.5 - 0.5 * (std::f64::consts::PI * x.clamp(0.0, 1.0)).cos();
            let up = smooth((distance_m - from_m) / ramp);
            let down = smooth((to_m - distance_m) / ramp);
            grade_frac * up.min(down)
        }
        _ => 0.0,
    }
}

/// The true signals at the plant's 1 ms step.
struct Truth {
    dt: f64,
    throttle: Vec<f64>,
    gear_cmd: Vec<i8>,
    brake_nm: Vec<f64>,
    engine_nm: Vec<f64>,
    engine_rad_s: Vec<f64>,
    turbine_rad_s: Vec<f64>,
    output_rad_s: Vec<f64>,
    speed_mps: Vec<f64>,
    tft_c: Vec<f64>,
}

/// Runs the measured car along the route.
fn drive(model: &VehicleParams, hidden: Hidden, duration_s: f64) -> Truth {
    let car = measured_vehicle(model, hidden);
    let dt = 0.001;
    let n = (duration_s / dt).round() as usize;
    let ic = InitialConditions {
        speed_mps: 0.0,
        gear: 1,
        throttle_frac: 0.0,
    };
    let mut plant = Plant::new(car, dt, ic).expect("the measured car builds");
    // The TCM is flashed for the model's car: it knows nothing of the hidden effect.
    let mut tcm = Tcm::new(
        reference_calibration(model),
        Variant::Reference,
        Lever::Drive,
        1,
    );
    let tft = |t: f64| 45.0 + 40.0 * (t / duration_s); // warming up along the route
    plant.settle_hydraulics(&tcm.outputs_now().solenoid_current_a, tft(0.0));
    let brake_factor = match hidden {
        Hidden::BrakeLevel { factor } => factor,
        Hidden::MassAndBrakes { brake_factor, .. } => brake_factor,
        _ => 1.0,
    };
    let mut truth = Truth {
        dt,
        throttle: Vec::with_capacity(n),
        gear_cmd: Vec::with_capacity(n),
        brake_nm: Vec::with_capacity(n),
        engine_nm: Vec::with_capacity(n),
        engine_rad_s: Vec::with_capacity(n),
        turbine_rad_s: Vec::with_capacity(n),
        output_rad_s: Vec::with_capacity(n),
        speed_mps: Vec::with_capacity(n),
        tft_c: Vec::with_capacity(n),
    };
    let mut out = *tcm.outputs_now();
    // The late valve: the currents commanded so far, one per step, for the dead time.
    let late = match hidden {
        Hidden::LateValve {
            element,
            delay_s,
            per_c_s,
        } => Some((element_index(element), delay_s, per_c_s)),
        _ => None,
    };
    let mut commanded: Vec<f64> = Vec::with_capacity(if late.is_some() { n } else { 0 });
    // A tone wheel that is not the one the calibration assumes: whatever reads the speed
    // sensors (the TCM as well as the logger) reads them off by the same factor.
    let sensor_scale = match hidden {
        Hidden::ToothCount { true_teeth } => f64::from(true_teeth) / 40.0,
        _ => 1.0,
    };
    let mut distance_m = 0.0;
    let mut s = plant.signals();
    for k in 0..n {
        let t = k as f64 * dt;
        let (throttle, brake_nm) = route_at(t);
        if k % 10 == 0 {
            out = tcm.step(&TcmInputs {
                tiss_rad_s: s.turbine_rad_s * sensor_scale,
                toss_rad_s: s.output_rad_s * sensor_scale,
                throttle_frac: throttle,
                brake_switch: brake_nm > 0.0,
                lever: Lever::Drive,
                tft_c: tft(t),
                engine_rad_s: s.engine_rad_s,
                engine_torque_nm: s.engine_torque_nm,
                // The coils carry what was commanded (the late valve is hydraulic).
                solenoid_sense_a: out.solenoid_current_a,
            });
        }
        let mut current_a = out.solenoid_current_a;
        if let Some((i, delay_s, per_c_s)) = late {
            commanded.push(current_a[i]);
            let d = delay_s + per_c_s * (80.0 - tft(t)).max(0.0);
            let back = (d / dt).round() as usize;
            let then = commanded[k.saturating_sub(back)];
            // Only the apply is late (the piston fills late); a release is not held up.
            // Normally-low solenoids (2-6, LR) apply with rising current, normally-high ones
            // (UD, OD, 3-5-R) with falling current.
            current_a[i] = if matches!(i, 2 | 4) {
                current_a[i].min(then)
            } else {
                current_a[i].max(then)
            };
        }
        plant
            .step(&PlantInputs {
                solenoid_current_a: current_a,
                throttle_frac: throttle,
                brake_switch: brake_nm > 0.0,
                grade_frac: grade_at(hidden, distance_m),
                tft_c: tft(t),
                brake_demand_nm: Some(brake_nm * brake_factor),
                ..PlantInputs::default()
            })
            .expect("the measured car does not diverge");
        s = plant.signals();
        distance_m += s.speed_mps * dt;
        truth.throttle.push(throttle);
        truth.gear_cmd.push(out.gear_cmd);
        truth.brake_nm.push(brake_nm);
        truth.engine_nm.push(s.engine_torque_nm);
        truth.engine_rad_s.push(s.engine_rad_s);
        truth.turbine_rad_s.push(s.turbine_rad_s);
        truth.output_rad_s.push(s.output_rad_s);
        truth.speed_mps.push(s.speed_mps);
        truth.tft_c.push(tft(t));
    }
    truth
}

fn element_index(name: &str) -> usize {
    ["ud", "od", "b26", "c35r", "lr"]
        .iter()
        .position(|e| *e == name)
        .unwrap_or_else(|| panic!("unknown element {name}"))
}

/// Edge times of a toothed wheel with `teeth` on a shaft turning at `w` (rad/s per step).
fn edges(w: &[f64], dt: f64, teeth: u32) -> Vec<f64> {
    let pitch = std::f64::consts::TAU / teeth as f64;
    let mut angle = 0.0f64;
    let mut out = Vec::new();
    for (k, &wk) in w.iter().enumerate() {
        let step = wk.abs() * dt;
        let next = angle + step;
        let mut m = (angle / pitch).floor() + 1.0;
        while m * pitch <= next {
            out.push(k as f64 * dt + (m * pitch - angle) / step * dt);
            m += 1.0;
        }
        angle = next;
    }
    out
}

/// Speed a sensor reports at `t` from the edges in the window before it, rpm: edge count over
/// the time they span, as a TCM's speed input does; zero below its lowest readable speed.
fn sensed_rpm(edges: &[f64], t: f64, window_s: f64, assumed_teeth: u32) -> f64 {
    let hi = edges.partition_point(|&e| e <= t);
    let lo = edges.partition_point(|&e| e <= t - window_s);
    if hi < lo + 2 {
        return 0.0;
    }
    let span = edges[hi - 1] - edges[lo];
    (hi - lo - 1) as f64 / (assumed_teeth as f64 * span) * 60.0
}

fn interp(s: &[f64], dt: f64, t: f64) -> f64 {
    let x = (t / dt).clamp(0.0, (s.len() - 1) as f64);
    let k = x.floor() as usize;
    let f = x - k as f64;
    if k + 1 < s.len() {
        s[k] + f * (s[k + 1] - s[k])
    } else {
        s[k]
    }
}

fn quantise(v: f64, q: f64) -> f64 {
    (v / q).round() * q
}

/// A recording of the route (`duration_s` long) as CSV text in the bench's schema.
pub fn recording_csv(model: &VehicleParams, hidden: Hidden, duration_s: f64, seed: u64) -> String {
    let truth = drive(model, hidden, duration_s);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let true_teeth = match hidden {
        Hidden::ToothCount { true_teeth } => true_teeth,
        _ => 40,
    };
    let tiss_edges = edges(&truth.turbine_rad_s, truth.dt, true_teeth);
    let toss_edges = edges(&truth.output_rad_s, truth.dt, true_teeth);
    let torque_noise = Normal::new(0.0, 1.5).expect("a valid normal");
    let rpm_noise = Normal::new(0.0, 2.0).expect("a valid normal");
    let mut csv = String::from(
        "time_s,throttle_pct,gear_cmd,brake_on,engine_torque_nm,engine_rpm,brake_torque_nm,\
         tiss_rpm,toss_rpm,vehicle_speed_kph,tft_c\n",
    );
    let raster = 0.010;
    let n = ((duration_s - 0.05) / raster).floor() as usize;
    for k in 1..n {
        let t = k as f64 * raster + rng.random_range(-0.0005..0.0005);
        let step = ((t / truth.dt).round() as usize).min(truth.gear_cmd.len() - 1);
        let at = |s: &[f64]| interp(s, truth.dt, t);
        let throttle = quantise(100.0 * at(&truth.throttle), 0.4);
        let brake = quantise(at(&truth.brake_nm), 1.0);
        let engine_nm = quantise(at(&truth.engine_nm) + torque_noise.sample(&mut rng), 0.5);
        let engine_rpm = quantise(
            rad_s_to_rpm(at(&truth.engine_rad_s)) + rpm_noise.sample(&mut rng),
            0.25,
        );
        let tiss = sensed_rpm(&tiss_edges, t, 0.020, 40);
        let toss = sensed_rpm(&toss_edges, t, 0.020, 40);
        // Wheel-speed based, averaged over 20 ms, CAN resolution 1/64 km/h.
        let v = (0..20)
            .map(|j| interp(&truth.speed_mps, truth.dt, t - j as f64 * 0.001))
            .sum::<f64>()
            / 20.0;
        let kph = quantise(mps_to_kph(v), 1.0 / 64.0);
        csv.push_str(&format!(
            "{t:.4},{throttle:.1},{},{},{engine_nm:.1},{engine_rpm:.2},{brake:.0},{tiss:.2},{toss:.2},{kph:.4},{:.0}\n",
            truth.gear_cmd[step],
            u8::from(truth.brake_nm[step] > 0.0),
            at(&truth.tft_c).round()
        ));
    }
    csv
}
