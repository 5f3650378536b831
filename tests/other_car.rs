//! A second car, simulated from physics by code that shares nothing with the bench's plant:
//! the recordings that diagnose is judged on when it must not find its own structure.
//!
//! Structurally different from `plant/` on purpose:
//! - quasi-static gearbox: no clutches, no hydraulics; a shift moves the ratio linearly from
//!   the old gear's to the new one's over the shift time, and torque flows through a per-gear
//!   mesh efficiency (power in the driving direction times it, backwards divided by it) plus
//!   a drag torque at the input; in N (the coast-down route) it transmits nothing, the turbine
//!   runs free with the engine, and no open clutch drags the output;
//! - a converter of its own: capacity from a K-factor table and a torque-ratio table, a
//!   coast capacity of its own, and no lock-up clutch (this car never locks up) except in
//!   its second build, driven on the driveability route, whose lock-up clutch is
//!   [`lock_up`]'s;
//! - an engine with its own full-load curve, pedal map, motoring drag and idle governor;
//! - no tire slip; a driveline spring between final drive and wheels; rotating inertia of
//!   wheels and driveline folded into the vehicle's equivalent mass;
//! - its own shift schedule (speed lines by pedal, coast downshifts) in a control unit that
//!   knows nothing of the reference TCM;
//! - its own measurement: 48-tooth sensor wheels read by edge counting over 16 ms, ECM
//!   engine speed and torque, wheel-based vehicle speed, a 10 ms logger with jitter.
//!
//! `cases/vehicles/other-car.toml` is the vehicle file a user would write for this
//! car from its nominal data (the hydraulics and shift elements, which the quasi-static car
//! does not have, are the seed's). Its hidden effects act on the simulated car only.

mod lock_up;

use lock_up::{Coupling, LockUp};
use plant::units::{mps_to_kph, rad_s_to_rpm, rpm_to_rad_s};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// What differs between the simulated car and its nominal data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Effect {
    Clean,
    /// Mass times this.
    Mass(f64),
    /// Aerodynamic drag (f2) times this.
    AeroDrag(f64),
    /// Rolling resistance (f0) times this.
    RollingResistance(f64),
    /// Brake torque times this for the same calculated torque.
    BrakeLevel(f64),
    /// The converter's K-factor times this (capacity scales with 1/K^2).
    ConverterK(f64),
    /// The sensor wheels have this many teeth; the logger assumes 48.
    Teeth(u32),
    /// A grade (rise over run) between two distances along the route, m.
    Grade {
        from_m: f64,
        to_m: f64,
        frac: f64,
    },
    /// Driveline spring stiffness and damping times this.
    Compliance(f64),
    /// Two at once: mass times the first, brake torque times the second.
    MassAndBrakes(f64, f64),
    /// Two at once: the converter's K-factor times the first, brake torque times the second.
    ConverterAndBrakes(f64, f64),
    /// The tires' rolling radius times this (new tires of another size).
    RollingRadius(f64),
    /// The engine delivers this times the positive torque its ECM reports (an ECM whose
    /// torque estimate is biased: a worn or a re-tuned engine).
    EcmTorqueBias(f64),
    /// The engine's motoring torque is this times the ECM's model of it (the closed-throttle
    /// torque the ECM reports).
    EngineDrag(f64),
}

/// The car's nominal data (what the vehicle file says).
pub struct Nominal;

impl Nominal {
    pub const MASS_KG: f64 = 1920.0;
    pub const F0_N: f64 = 210.0;
    pub const F1_N_PER_MPS: f64 = 2.2;
    pub const F2_N_PER_MPS2: f64 = 0.45;
    pub const TIRE_RADIUS_M: f64 = 0.335;
    pub const FINAL_DRIVE: f64 = 3.46;
    pub const RATIOS: [f64; 6] = [4.212, 2.637, 1.800, 1.386, 1.000, 0.772];
    pub const ENGINE_INERTIA_KGM2: f64 = 0.22;
    pub const TURBINE_INERTIA_KGM2: f64 = 0.09;
    pub const IDLE_RPM: f64 = 750.0;
    pub const SPRING_NM_PER_RAD: f64 = 14000.0;
    pub const SPRING_DAMPING_NMS_PER_RAD: f64 = 260.0;
}

/// Mesh efficiency per gear (driving direction).
const EFFICIENCY: [f64; 6] = [0.955, 0.962, 0.968, 0.972, 0.985, 0.975];
/// Drag at the gearbox input, N m, plus per rad/s.
const INPUT_DRAG_NM: f64 = 1.8;
const INPUT_DRAG_NMS: f64 = 0.006;
/// Rotating inertia of wheels, brakes and half shafts, kg m^2 (all four wheels).
const WHEELS_KGM2: f64 = 3.6;
/// Gearbox output side inertia (before the spring), kg m^2 at the output shaft.
const OUTPUT_KGM2: f64 = 0.12;

fn table(x: &[f64], y: &[f64], v: f64) -> f64 {
    if v <= x[0] {
        return y[0];
    }
    for i in 1..x.len() {
        if v <= x[i] {
            let f = (v - x[i - 1]) / (x[i] - x[i - 1]);
            return y[i - 1] + f * (y[i] - y[i - 1]);
        }
    }
    y[y.len() - 1]
}

/// Full-load torque, N m, at engine speed in rpm (a 2.5 l turbo four, its own curve).
fn full_load_nm(rpm: f64) -> f64 {
    table(
        &[
            600.0, 1000.0, 1400.0, 1800.0, 3000.0, 4500.0, 5500.0, 6200.0,
        ],
        &[140.0, 210.0, 300.0, 350.0, 350.0, 330.0, 290.0, 240.0],
        rpm,
    )
}

/// Closed-throttle motoring torque, N m (negative).
fn drag_nm(rpm: f64) -> f64 {
    -(10.0 + 0.0062 * rpm + 1.1e-6 * rpm * rpm)
}

/// Pedal fraction to the share of full load (an electronic throttle map of its own).
fn pedal_share(p: f64) -> f64 {
    table(
        &[0.0, 0.05, 0.15, 0.3, 0.5, 0.75, 1.0],
        &[0.0, 0.08, 0.3, 0.55, 0.78, 0.93, 1.0],
        p,
    )
}

/// Converter capacity factor, rpm/sqrt(N m), against speed ratio (drive).
const K_SR: [f64; 7] = [0.0, 0.3, 0.5, 0.7, 0.85, 0.95, 1.0];
const K_DRIVE: [f64; 7] = [132.0, 138.0, 146.0, 165.0, 200.0, 290.0, 420.0];
const TR: [f64; 7] = [2.25, 1.85, 1.55, 1.25, 1.05, 1.0, 1.0];

/// Pump and turbine torque, N m, of the converter at engine `we` and turbine `wt` (rad/s).
fn converter(we: f64, wt: f64, k_scale: f64) -> (f64, f64) {
    let (re, rt) = (rad_s_to_rpm(we), rad_s_to_rpm(wt));
    if we <= 1.0 {
        return (0.0, 0.0);
    }
    if rt <= re {
        let sr = (rt / re).max(0.0);
        let k = table(&K_SR, &K_DRIVE, sr) * k_scale;
        let tp = (re / k).powi(2);
        (tp, tp * table(&K_SR, &TR, sr))
    } else {
        // Coasting: the turbine drives the pump through a capacity of its own.
        let sr = re / rt;
        let k = table(&[0.0, 0.6, 0.9, 1.0], &[170.0, 200.0, 280.0, 480.0], sr) * k_scale;
        let t = -(rt / k).powi(2);
        (t, t)
    }
}

/// The control unit's shift schedule: the gear for a vehicle speed (km/h), pedal and
/// current gear (upshift lines rise with pedal; downshift lines 60 % of them).
fn scheduled_gear(kph: f64, pedal: f64, gear: usize) -> usize {
    let up = |g: usize| -> f64 {
        let light = [18.0, 32.0, 46.0, 60.0, 76.0][g - 1];
        light * (1.0 + 1.5 * pedal.clamp(0.0, 1.0))
    };
    let mut g = gear;
    while g < 6 && kph > up(g) {
        g += 1;
    }
    while g > 1 && kph < 0.6 * up(g - 1) {
        g -= 1;
    }
    g
}

/// The route: (time s, pedal fraction, brake torque N m at the wheels), linearly between.
const ROUTE: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1500.0),
    (1.0, 0.0, 1500.0),
    (1.5, 0.0, 0.0),
    (2.0, 0.35, 0.0),
    (14.0, 0.35, 0.0),
    (15.0, 0.18, 0.0),
    (26.0, 0.18, 0.0),
    (27.0, 0.0, 0.0),
    (37.0, 0.0, 0.0),
    (38.0, 0.0, 1800.0),
    (43.0, 0.0, 1800.0),
    (43.5, 0.0, 0.0),
    (44.0, 0.7, 0.0),
    (52.0, 0.7, 0.0),
    (53.0, 0.22, 0.0),
    (68.0, 0.22, 0.0),
    (69.0, 0.0, 0.0),
    (80.0, 0.0, 0.0),
    (81.0, 0.45, 0.0),
    (90.0, 0.45, 0.0),
    (91.0, 0.0, 0.0),
    (96.0, 0.0, 0.0),
    (96.5, 0.0, 2600.0),
    (108.0, 0.0, 2600.0),
    (108.5, 0.0, 0.0),
    (109.0, 0.25, 0.0),
    (120.0, 0.25, 0.0),
];

/// A road-load drive: a hard acceleration to about 140 km/h, cruising, a long closed-throttle
/// coast-down, a second acceleration and coast, braking to a stop (what an engineer drives to
/// see aerodynamic drag and rolling resistance apart: drag falls away with the speed
/// squared, rolling resistance stays).
const HIGHWAY: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1500.0),
    (1.0, 0.0, 1500.0),
    (1.5, 0.0, 0.0),
    (2.0, 0.6, 0.0),
    (19.0, 0.6, 0.0),
    (20.0, 0.2, 0.0),
    (40.0, 0.2, 0.0),
    (41.0, 0.0, 0.0),
    (72.0, 0.0, 0.0),
    (73.0, 0.35, 0.0),
    (88.0, 0.35, 0.0),
    (89.0, 0.0, 0.0),
    (102.0, 0.0, 0.0),
    (102.5, 0.0, 2600.0),
    (120.0, 0.0, 2600.0),
];

/// A coast-down the way road-load coefficients are measured (SAE J2263 coasts in neutral):
/// a hard acceleration to about 135 km/h, a short cruise, neutral at 25 s and a 70 s coast
/// with nothing but the road and the air slowing the car (to about 60 km/h), braking to a
/// stop in neutral, drive selected standing and a gentle start. [`COASTDOWN_NEUTRAL_S`] is
/// when the selector is in N.
const COASTDOWN: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1500.0),
    (1.0, 0.0, 1500.0),
    (1.5, 0.0, 0.0),
    (2.0, 0.6, 0.0),
    (19.0, 0.6, 0.0),
    (20.0, 0.2, 0.0),
    (24.0, 0.2, 0.0),
    (24.5, 0.0, 0.0),
    (160.0, 0.0, 0.0),
    (160.5, 0.0, 2000.0),
    (166.0, 0.0, 2000.0),
    (166.5, 0.0, 0.0),
    (170.5, 0.0, 0.0),
    (171.0, 0.25, 0.0),
    (180.0, 0.25, 0.0),
];
/// A driveability drive of the build with the lock-up clutch: a launch to 3rd, cruising
/// locked up at about 40 km/h, tip-ins (pedal stepped up in 0.1 s) and tip-outs to a
/// closed throttle with the clutch applied (the engine brakes the car through it, the
/// driveline winds up and rings), a stop, and the same in 2nd at 18-28 km/h.
const DRIVEABILITY: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1500.0),
    (1.0, 0.0, 1500.0),
    (1.5, 0.0, 0.0),
    (2.0, 0.2, 0.0),
    (9.0, 0.2, 0.0),
    (9.1, 0.0, 0.0),
    (13.1, 0.0, 0.0),
    (13.2, 0.28, 0.0),
    (14.4, 0.28, 0.0),
    (14.5, 0.0, 0.0),
    (18.5, 0.0, 0.0),
    (18.6, 0.25, 0.0),
    (19.8, 0.25, 0.0),
    (19.9, 0.05, 0.0),
    (22.9, 0.05, 0.0),
    (23.0, 0.32, 0.0),
    (24.0, 0.32, 0.0),
    (24.1, 0.0, 0.0),
    (29.1, 0.0, 0.0),
    (29.2, 0.3, 0.0),
    (30.4, 0.3, 0.0),
    (30.5, 0.0, 0.0),
    (34.5, 0.0, 0.0),
    (35.0, 0.0, 2200.0),
    (42.0, 0.0, 2200.0),
    (42.5, 0.0, 0.0),
    (43.0, 0.15, 0.0),
    (48.0, 0.15, 0.0),
    (48.1, 0.0, 0.0),
    (51.1, 0.0, 0.0),
    (51.2, 0.25, 0.0),
    (52.2, 0.25, 0.0),
    (52.3, 0.0, 0.0),
    (55.8, 0.0, 0.0),
    (55.9, 0.22, 0.0),
    (56.9, 0.22, 0.0),
    (57.0, 0.03, 0.0),
    (60.0, 0.03, 0.0),
    (60.1, 0.3, 0.0),
    (60.9, 0.3, 0.0),
    (61.0, 0.0, 0.0),
    (65.0, 0.0, 0.0),
    (65.1, 0.25, 0.0),
    (66.1, 0.25, 0.0),
    (66.2, 0.0, 0.0),
    (69.2, 0.0, 0.0),
    (69.7, 0.0, 2000.0),
    (75.0, 0.0, 2000.0),
];

/// When the coast-down's selector is in N (route clock), s.
const COASTDOWN_NEUTRAL_S: (f64, f64) = (24.8, 169.5);

/// Which drive the car does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Route {
    /// Launches, part- and heavy-throttle upshifts, coasting and braking at town and
    /// country speeds (up to about 75 km/h).
    Town,
    /// The road-load drive, up to about 140 km/h.
    Highway,
    /// The coast-down in neutral from about 135 km/h.
    CoastDown,
    /// Tip-ins and tip-outs at 25-45 km/h in the build with the lock-up clutch.
    Driveability,
}

impl Route {
    fn points(self) -> &'static [(f64, f64, f64)] {
        match self {
            Route::Town => ROUTE,
            Route::Highway => HIGHWAY,
            Route::CoastDown => COASTDOWN,
            Route::Driveability => DRIVEABILITY,
        }
    }

    /// Whether the car is the build with the lock-up clutch ([`lock_up`]).
    fn has_lock_up(self) -> bool {
        self == Route::Driveability
    }

    /// When the selector is in N, route clock, s.
    fn neutral_s(self) -> Option<(f64, f64)> {
        (self == Route::CoastDown).then_some(COASTDOWN_NEUTRAL_S)
    }
}

/// One drive of a route by the test driver: the same procedure, never quite the same
/// inputs. Each pedal and brake level of the route is held a few percent off (5 %, one
/// standard deviation, one draw per level so that a held level stays held) and the driver
/// acts up to 0.4 s earlier or later (a smooth warp of the route's clock). Two drives of an
/// unchanged car differ by this, as a car's before and after do.
struct Driver {
    points: Vec<(f64, f64, f64)>,
    neutral_s: Option<(f64, f64)>,
    warp_phase: f64,
}

/// Amplitude of the driver's timing warp, s.
const DRIVER_TIMING_S: f64 = 0.4;
/// Period of the warp, s (its slope stays far from 0: the clock never runs back).
const DRIVER_WARP_PERIOD_S: f64 = 37.0;
/// Relative spread of the driver's pedal and brake levels.
const DRIVER_LEVEL_SPREAD: f64 = 0.05;

impl Driver {
    fn new(route: Route, seed: u64) -> Driver {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0xD21E_0D21);
        let spread = Normal::new(1.0, DRIVER_LEVEL_SPREAD).expect("a normal");
        let nominal = route.points();
        let mut points: Vec<(f64, f64, f64)> = Vec::with_capacity(nominal.len());
        for (i, &(t, pedal, brake)) in nominal.iter().enumerate() {
            let held = i > 0 && nominal[i - 1].1 == pedal && nominal[i - 1].2 == brake;
            let (p, b) = if held {
                let last = points[i - 1];
                (last.1, last.2)
            } else {
                let f: f64 = spread.sample(&mut rng);
                let g: f64 = spread.sample(&mut rng);
                ((pedal * f).clamp(0.0, 1.0), (brake * g).max(0.0))
            };
            points.push((t, p, b));
        }
        Driver {
            points,
            neutral_s: route.neutral_s(),
            warp_phase: rng.random_range(0.0..std::f64::consts::TAU),
        }
    }

    /// The route's clock at time `t` of this drive.
    fn clock(&self, t: f64) -> f64 {
        let w = std::f64::consts::TAU / DRIVER_WARP_PERIOD_S;
        (t + DRIVER_TIMING_S * (w * t + self.warp_phase).sin()).max(0.0)
    }

    /// Pedal fraction and brake torque at time `t`.
    fn at(&self, t: f64) -> (f64, f64) {
        route_at(&self.points, self.clock(t))
    }

    /// Whether the selector is in N at time `t`.
    fn in_neutral(&self, t: f64) -> bool {
        let c = self.clock(t) % self.points[self.points.len() - 1].0;
        self.neutral_s.is_some_and(|(a, b)| (a..b).contains(&c))
    }
}

fn route_at(points: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let t = t % points[points.len() - 1].0;
    let k = points
        .partition_point(|p| p.0 <= t)
        .clamp(1, points.len() - 1);
    let (a, b) = (points[k - 1], points[k]);
    let f = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
    (a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2))
}

/// The true signals every 0.5 ms.
struct Truth {
    dt: f64,
    pedal: Vec<f64>,
    brake_nm: Vec<f64>,
    gear_cmd: Vec<i8>,
    /// The torque the ECM reports (its estimate of the delivered torque).
    engine_nm: Vec<f64>,
    engine_rad_s: Vec<f64>,
    turbine_rad_s: Vec<f64>,
    output_rad_s: Vec<f64>,
    speed_mps: Vec<f64>,
}

fn drive(route: Route, effect: Effect, duration_s: f64, seed: u64) -> Truth {
    let driver = Driver::new(route, seed);
    let dt = 0.0005;
    let n = (duration_s / dt).round() as usize;
    let mass = Nominal::MASS_KG
        * match effect {
            Effect::Mass(f) | Effect::MassAndBrakes(f, _) => f,
            _ => 1.0,
        };
    let f0 = Nominal::F0_N
        * if let Effect::RollingResistance(f) = effect {
            f
        } else {
            1.0
        };
    let f2 = Nominal::F2_N_PER_MPS2
        * if let Effect::AeroDrag(f) = effect {
            f
        } else {
            1.0
        };
    let brake_level = match effect {
        Effect::BrakeLevel(f) | Effect::MassAndBrakes(_, f) | Effect::ConverterAndBrakes(_, f) => f,
        _ => 1.0,
    };
    let k_scale = match effect {
        Effect::ConverterK(f) | Effect::ConverterAndBrakes(f, _) => f,
        _ => 1.0,
    };
    let spring = if let Effect::Compliance(f) = effect {
        f
    } else {
        1.0
    };
    let (k_spring, c_spring) = (
        Nominal::SPRING_NM_PER_RAD * spring,
        Nominal::SPRING_DAMPING_NMS_PER_RAD * spring,
    );
    let (torque_bias, drag_scale) = match effect {
        Effect::EcmTorqueBias(f) => (f, 1.0),
        Effect::EngineDrag(f) => (1.0, f),
        _ => (1.0, 1.0),
    };
    let r = Nominal::TIRE_RADIUS_M
        * if let Effect::RollingRadius(f) = effect {
            f
        } else {
            1.0
        };
    let fd = Nominal::FINAL_DRIVE;
    let m_eq = mass + WHEELS_KGM2 / (r * r);
    let mut t = Truth {
        dt,
        pedal: Vec::with_capacity(n),
        brake_nm: Vec::with_capacity(n),
        gear_cmd: Vec::with_capacity(n),
        engine_nm: Vec::with_capacity(n),
        engine_rad_s: Vec::with_capacity(n),
        turbine_rad_s: Vec::with_capacity(n),
        output_rad_s: Vec::with_capacity(n),
        speed_mps: Vec::with_capacity(n),
    };
    let (mut we, mut wo, mut twist, mut v) = (rpm_to_rad_s(Nominal::IDLE_RPM), 0.0f64, 0.0, 0.0f64);
    let (mut gear, mut target) = (1usize, 1usize);
    let mut shift_left_s = 0.0f64;
    let mut shift_len_s = 1.0f64;
    let mut from_ratio = Nominal::RATIOS[0];
    let mut idle_i = 0.0;
    let mut since_shift_s = 10.0;
    let mut distance_m = 0.0;
    let mut engine_nm_lagged = 0.0;
    // In N the turbine runs free of the output: its own speed.
    let (mut neutral, mut wt_free) = (false, 0.0f64);
    let mut lock_up = LockUp::default();
    for k in 0..n {
        let time = k as f64 * dt;
        let (pedal, brake_cmd) = driver.at(time);
        let selected_n = driver.in_neutral(time);
        if selected_n && !neutral {
            wt_free = wo * Nominal::RATIOS[gear - 1];
            gear = target;
            shift_left_s = 0.0;
        } else if !selected_n && neutral {
            // Drive selected: the unit engages the gear for the speed.
            gear = scheduled_gear(mps_to_kph(v), pedal, 1);
            target = gear;
            since_shift_s = 0.0;
        }
        neutral = selected_n;
        // The control unit decides every 10 ms.
        if !neutral && k % 20 == 0 && shift_left_s <= 0.0 && since_shift_s > 1.0 {
            let kph = mps_to_kph(v);
            let g = scheduled_gear(kph, pedal, gear);
            if g != gear {
                target = if g > gear { gear + 1 } else { gear - 1 };
                from_ratio = Nominal::RATIOS[gear - 1];
                shift_len_s = if target > gear { 0.45 } else { 0.35 };
                shift_left_s = shift_len_s;
                since_shift_s = 0.0;
                lock_up.dump();
            }
        }
        if route.has_lock_up() && k % 20 == 0 {
            lock_up.schedule(
                if neutral { 0 } else { gear },
                shift_left_s > 0.0,
                since_shift_s,
                rad_s_to_rpm(wo * Nominal::RATIOS[gear - 1]),
                pedal,
            );
        }
        since_shift_s += dt;
        let ratio = if shift_left_s > 0.0 {
            shift_left_s -= dt;
            let f = 1.0 - (shift_left_s / shift_len_s).max(0.0);
            if shift_left_s <= 0.0 {
                gear = target;
            }
            from_ratio + f * (Nominal::RATIOS[target - 1] - from_ratio)
        } else {
            Nominal::RATIOS[gear - 1]
        };
        let eff = EFFICIENCY[gear.min(target) - 1];
        let wt = if neutral { wt_free } else { wo * ratio };
        // Engine: pedal share of full load above the drag, an idle governor, a lag.
        let rpm = rad_s_to_rpm(we);
        let drag = drag_scale * drag_nm(rpm);
        let demand = drag + pedal_share(pedal) * (full_load_nm(rpm) - drag);
        let idle_err = Nominal::IDLE_RPM - rpm;
        idle_i = (idle_i + 2.5 * idle_err * dt).clamp(0.0, 40.0);
        let idle = (0.4 * idle_err + idle_i).clamp(0.0, 70.0);
        let wanted = demand + idle;
        engine_nm_lagged += (wanted - engine_nm_lagged) * (dt / 0.05);
        // A locked-up converter turns as one: its fluid transmits nothing.
        let (tp, tt) = if lock_up.locked() {
            (0.0, 0.0)
        } else {
            converter(we, wt, k_scale)
        };
        let input_drag_nm = (INPUT_DRAG_NM + INPUT_DRAG_NMS * wt.abs()) * wt.signum();
        let j_out = if neutral {
            OUTPUT_KGM2
        } else {
            OUTPUT_KGM2 + Nominal::TURBINE_INERTIA_KGM2 * ratio * ratio
        };
        // The spring between final drive and wheels.
        let w_wheel = v / r;
        let twist_rate = wo / fd - w_wheel;
        let t_spring = k_spring * twist + c_spring * twist_rate;
        let t_lock_up = lock_up.torque_nm(
            &Coupling {
                engine_nm: engine_nm_lagged,
                engine_kgm2: Nominal::ENGINE_INERTIA_KGM2,
                output_kgm2: j_out,
                ratio,
                efficiency: eff,
                input_drag_nm,
                spring_at_output_nm: t_spring / fd,
                slip_rad_s: we - wt,
            },
            dt,
        );
        // The gearbox: torque times ratio, less the mesh loss in the direction of power.
        let t_in = tt + t_lock_up - input_drag_nm;
        let t_out = if neutral {
            0.0
        } else if t_in >= 0.0 {
            t_in * ratio * eff
        } else {
            t_in * ratio / eff
        };
        let grade = match effect {
            Effect::Grade { from_m, to_m, frac } => {
                let smooth = |x: f64| 0.5 - 0.5 * (std::f64::consts::PI * x.clamp(0.0, 1.0)).cos();
                frac * smooth((distance_m - from_m) / 50.0).min(smooth((to_m - distance_m) / 50.0))
            }
            _ => 0.0,
        };
        let brake_nm = brake_cmd * brake_level;
        let resist = if v > 0.05 {
            f0 + Nominal::F1_N_PER_MPS * v + f2 * v * v
        } else {
            0.0
        };
        let f_brake = if v > 0.05 { brake_nm / r } else { 0.0 };
        let f_grade = mass * 9.81 * grade;
        // Integrate (semi-implicit): engine, output side (turbine inertia through the ratio),
        // spring, vehicle.
        we += (engine_nm_lagged - tp - t_lock_up) / Nominal::ENGINE_INERTIA_KGM2 * dt;
        we = we.max(rpm_to_rad_s(400.0));
        if neutral {
            wt_free = (wt_free + t_in / Nominal::TURBINE_INERTIA_KGM2 * dt).max(0.0);
        }
        wo += (t_out - t_spring / fd) / j_out * dt;
        let dv = (t_spring / r - resist - f_grade - f_brake) / m_eq * dt;
        // Standing, the brakes (or the road) hold the car: it does not roll backwards.
        v = (v + dv).max(0.0);
        wo = wo.max(0.0);
        if lock_up.locked() {
            we = wo * ratio;
        }
        twist += (wo / fd - v / r) * dt;
        distance_m += v * dt;
        t.pedal.push(pedal);
        t.brake_nm.push(brake_cmd);
        t.gear_cmd.push(if neutral { 0 } else { target as i8 });
        // What the ECM reports: its own estimate, the delivered torque through its bias.
        t.engine_nm.push(if engine_nm_lagged >= 0.0 {
            engine_nm_lagged / torque_bias
        } else {
            engine_nm_lagged / drag_scale
        });
        t.engine_rad_s.push(we);
        t.turbine_rad_s
            .push(if neutral { wt_free } else { wo * ratio });
        t.output_rad_s.push(wo);
        t.speed_mps.push(v);
    }
    t
}

/// Edge times of a wheel with `teeth` on a shaft turning at `w` (rad/s, one per step).
fn edges(w: &[f64], dt: f64, teeth: u32) -> Vec<f64> {
    let pitch = std::f64::consts::TAU / teeth as f64;
    let mut angle = 0.0f64;
    let mut out = Vec::new();
    for (k, &wk) in w.iter().enumerate() {
        let next = angle + wk.abs() * dt;
        let mut m = (angle / pitch).floor() + 1.0;
        while m * pitch <= next {
            out.push((k as f64 + (m * pitch - angle) / (next - angle)) * dt);
            m += 1.0;
        }
        angle = next;
    }
    out
}

/// Speed from the edges counted in the 16 ms before `t`, rpm, for a wheel of `teeth`.
fn counted_rpm(edges: &[f64], t: f64, teeth: u32) -> f64 {
    let hi = edges.partition_point(|&e| e <= t);
    let lo = edges.partition_point(|&e| e <= t - 0.016);
    if hi < lo + 3 {
        return 0.0;
    }
    (hi - lo - 1) as f64 / (teeth as f64 * (edges[hi - 1] - edges[lo])) * 60.0
}

fn at(s: &[f64], dt: f64, t: f64) -> f64 {
    let x = (t / dt).clamp(0.0, (s.len() - 1) as f64);
    let k = x.floor() as usize;
    let f = x - k as f64;
    s[k] + f * (s[(k + 1).min(s.len() - 1)] - s[k])
}

/// A recording of `duration_s` of the route (repeated when longer than 120 s) as CSV text
/// in the bench's schema.
pub fn recording_csv(effect: Effect, duration_s: f64, seed: u64) -> String {
    recording_csv_on(Route::Town, effect, duration_s, seed)
}

/// [`recording_csv_on`] driven on a flat test track whose grade is logged (a `grade_pct`
/// column of zeros): the road is measured, so diagnose does not hypothesise one.
pub fn recording_csv_on_flat_track(
    route: Route,
    effect: Effect,
    duration_s: f64,
    seed: u64,
) -> String {
    assert!(
        !matches!(effect, Effect::Grade { .. }),
        "a flat track has no hill"
    );
    let csv = recording_csv_on(route, effect, duration_s, seed);
    let mut lines = csv.lines();
    let mut out = format!("{},grade_pct\n", lines.next().expect("a header"));
    for line in lines {
        out.push_str(line);
        out.push_str(",0.0\n");
    }
    out
}

/// [`recording_csv`] of `route`.
pub fn recording_csv_on(route: Route, effect: Effect, duration_s: f64, seed: u64) -> String {
    let truth = drive(route, effect, duration_s, seed);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x0C4A_0C4A);
    let teeth = if let Effect::Teeth(n) = effect { n } else { 48 };
    let tiss_edges = edges(&truth.turbine_rad_s, truth.dt, teeth);
    let toss_edges = edges(&truth.output_rad_s, truth.dt, teeth);
    let ecm_noise = Normal::new(0.0, 3.0).expect("a normal");
    let mut csv = String::from(
        "time_s,throttle_pct,gear_cmd,brake_on,engine_torque_nm,engine_rpm,brake_torque_nm,\
         tiss_rpm,toss_rpm,vehicle_speed_kph\n",
    );
    let n = ((duration_s - 0.05) / 0.010).floor() as usize;
    for k in 1..n {
        let t = k as f64 * 0.010 + rng.random_range(-0.0008..0.0008);
        let step = ((t / truth.dt).round() as usize).min(truth.gear_cmd.len() - 1);
        let v = at(&truth.speed_mps, truth.dt, t - 0.004);
        csv.push_str(&format!(
            "{t:.4},{:.1},{},{},{:.1},{:.1},{:.0},{:.2},{:.2},{:.3}\n",
            (100.0 * at(&truth.pedal, truth.dt, t) * 2.0).round() / 2.0,
            truth.gear_cmd[step],
            u8::from(truth.brake_nm[step] > 0.0),
            at(&truth.engine_nm, truth.dt, t) + ecm_noise.sample(&mut rng),
            (rad_s_to_rpm(at(&truth.engine_rad_s, truth.dt, t)) * 2.0).round() / 2.0,
            at(&truth.brake_nm, truth.dt, t),
            counted_rpm(&tiss_edges, t, 48),
            counted_rpm(&toss_edges, t, 48),
            (mps_to_kph(v) / 0.05).round() * 0.05,
        ));
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_route_drives_through_every_gear_and_stops() {
        let t = drive(Route::Town, Effect::Clean, 120.0, 1);
        let top = t.gear_cmd.iter().copied().max().unwrap();
        let peak = t.speed_mps.iter().copied().fold(0.0, f64::max);
        assert!(top >= 5, "top gear {top}");
        assert!(mps_to_kph(peak) > 70.0, "peak {} km/h", mps_to_kph(peak));
        assert!(t.speed_mps.iter().any(|v| (0.0..0.1).contains(v)));
        assert!(t.speed_mps.iter().all(|v| v.is_finite() && *v >= 0.0));
    }

    #[test]
    fn the_highway_drive_cruises_above_120_kph_coasts_down_and_stops() {
        let t = drive(Route::Highway, Effect::Clean, 120.0, 1);
        let kph = |time: f64| mps_to_kph(t.speed_mps[(time / t.dt) as usize]);
        assert!(kph(40.0) > 120.0, "{}", kph(40.0));
        assert!(
            kph(72.0) < 0.75 * kph(41.0),
            "{} -> {}",
            kph(41.0),
            kph(72.0)
        );
        assert!(kph(119.0) < 0.5, "{}", kph(119.0));
    }

    #[test]
    fn the_driveability_drive_locks_up_and_a_softer_driveline_rings_more_at_a_tip_in() {
        let at = |t: &Truth, time: f64| (time / t.dt) as usize;
        // The twist rate of the driveline spring (final drive against wheel), rad/s, RMS
        // over the first tip-in and the 1.5 s after it.
        let ringing = |t: &Truth| {
            let (a, b) = (at(t, 12.5), at(t, 15.0));
            let sum: f64 = (a..b)
                .map(|k| {
                    (t.output_rad_s[k] / Nominal::FINAL_DRIVE
                        - t.speed_mps[k] / Nominal::TIRE_RADIUS_M)
                        .powi(2)
                })
                .sum();
            (sum / (b - a) as f64).sqrt()
        };
        let clean = drive(Route::Driveability, Effect::Clean, 40.0, 1);
        // Locked up in 3rd at about 40 km/h: engine and turbine as one.
        for time in [10.0, 16.0, 22.0] {
            let k = at(&clean, time);
            assert_eq!(clean.gear_cmd[k], 3, "{time} s");
            let slip = rad_s_to_rpm(clean.engine_rad_s[k] - clean.turbine_rad_s[k]);
            assert!(slip.abs() < 1.0, "{time} s: slip {slip} rpm");
        }
        let soft = drive(Route::Driveability, Effect::Compliance(0.5), 40.0, 1);
        let (r_clean, r_soft) = (ringing(&clean), ringing(&soft));
        assert!(r_soft > 1.5 * r_clean, "{r_soft} against {r_clean} rad/s");
    }

    #[test]
    fn the_coast_down_coasts_in_neutral_from_above_130_to_below_35_kph_and_starts_again() {
        let t = drive(Route::CoastDown, Effect::Clean, 180.0, 1);
        let at = |time: f64| (time / t.dt) as usize;
        let kph = |time: f64| mps_to_kph(t.speed_mps[at(time)]);
        assert!(kph(26.0) > 130.0, "{}", kph(26.0));
        assert!(kph(158.0) < 35.0, "{}", kph(158.0));
        assert!(t.gear_cmd[at(30.0)..at(158.0)].iter().all(|&g| g == 0));
        // In N the turbine runs with the idling engine, not with the output.
        let rpm = |w: &[f64], time: f64| rad_s_to_rpm(w[at(time)]);
        assert!((rpm(&t.turbine_rad_s, 100.0) - Nominal::IDLE_RPM).abs() < 50.0);
        assert!(rpm(&t.output_rad_s, 100.0) > 1500.0);
        assert!(
            t.gear_cmd[at(179.0)] >= 1 && kph(179.0) > 10.0,
            "{}",
            kph(179.0)
        );
    }
}
