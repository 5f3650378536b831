//! The plant: engine, converter, gear train with its friction elements, hydraulics, axle
//! compliance, tire, body and brakes, advanced by one fixed step at a time.
//!
//! Each step: hydraulics turn solenoid currents into element capacities; engine, converter,
//! spin losses and the axle spring give the free motion of the transmission block; the
//! box-LCP decides together which elements stick and which slip at capacity (any set of
//! applied elements, no notion of "the gear"); then the wheel and body advance with the tire
//! force, road load and brakes (Coulomb, so the car can stand still). Semi-implicit Euler.
//! Pure and deterministic: no I/O, no clocks, no randomness.

use crate::body::Road;
use crate::box_lcp::{BoxLcp, BoxState, Solved, MAX_N};
use crate::brakes::Brakes;
use crate::converter::{Converter, ConverterTorques};
use crate::element::{Element, ELEMENT_COUNT, SOLENOID_COUNT};
use crate::engine::Engine;
use crate::friction::Friction;
use crate::gear_train::{self, Kinematics, DOF, ENGINE, OUTPUT, TURBINE};
use crate::hydraulics::{Channel, ChannelOutput, StepConditions};
use crate::mechanics::Mechanics;
use crate::units::kph_to_mps;
use crate::vehicle::VehicleParams;

/// Bound standing in for "unlimited" capacity (one-way clutch, park pawl), N m.
const RIGID_NM: f64 = 1e9;
/// Speeds beyond this (rad/s, about 24000 rpm) mean the integration has diverged.
const DIVERGED_RAD_S: f64 = 2500.0;

/// Inputs for one plant step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInputs {
    /// Solenoid currents in A, indexed like [`Element::HYDRAULIC`].
    pub solenoid_current_a: [f64; SOLENOID_COUNT],
    pub throttle_frac: f64,
    pub brake_pedal_force_n: f64,
    pub brake_switch: bool,
    /// Shift lever in P: the park pawl engages when slow enough.
    pub park: bool,
    pub grade_frac: f64,
    pub tft_c: f64,
    /// `Some(speed)`: the engine is a speed source at this speed.
    pub engine_speed_rad_s: Option<f64>,
    /// `Some(torque)`: the engine delivers this torque (a torque source, e.g. the ECM's
    /// measured torque in play-back) instead of its map's torque for the throttle.
    pub engine_torque_nm: Option<f64>,
    /// `Some(torque)`: the service brakes are asked for this wheel torque (e.g. a recording's
    /// calculated brake torque) instead of the pedal force's or the switch's.
    pub brake_demand_nm: Option<f64>,
    /// Engine torque reduction a TCM asks the ECM for, N m (0: none; ignored when the
    /// engine's torque is prescribed, which already is what the engine delivered).
    pub engine_torque_reduction_nm: f64,
}

impl Default for PlantInputs {
    fn default() -> Self {
        PlantInputs {
            solenoid_current_a: [0.0; SOLENOID_COUNT],
            throttle_frac: 0.0,
            brake_pedal_force_n: 0.0,
            brake_switch: false,
            park: false,
            grade_frac: 0.0,
            tft_c: 80.0,
            engine_speed_rad_s: None,
            engine_torque_nm: None,
            brake_demand_nm: None,
            engine_torque_reduction_nm: 0.0,
        }
    }
}

/// Initial conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialConditions {
    pub speed_mps: f64,
    /// Gear whose elements start locked (1..=6, -1 reverse); 0 starts in neutral.
    pub gear: i8,
    pub throttle_frac: f64,
}

/// Everything the plant computes, SI, after the latest step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantSignals {
    pub time_s: f64,
    pub engine_rad_s: f64,
    pub turbine_rad_s: f64,
    pub output_rad_s: f64,
    pub wheel_rad_s: f64,
    pub speed_mps: f64,
    pub accel_mps2: f64,
    /// Transmission output shaft torque (axle torque over final drive).
    pub output_torque_nm: f64,
    pub turbine_torque_nm: f64,
    pub engine_torque_nm: f64,
    pub brake_torque_nm: f64,
    pub tire_force_n: f64,
    pub element_slip_rad_s: [f64; ELEMENT_COUNT],
    /// Torque each element transmits (positive resists positive slip).
    pub element_torque_nm: [f64; ELEMENT_COUNT],
    pub element_capacity_nm: [f64; ELEMENT_COUNT],
    pub chamber_kpa: [f64; SOLENOID_COUNT],
    pub net_kpa: [f64; SOLENOID_COUNT],
}

/// The integration went non-finite or out of any physical range.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantDiverged {
    pub time_s: f64,
    pub state: String,
}

impl std::fmt::Display for PlantDiverged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "plant diverged at t = {:.4} s: {}",
            self.time_s, self.state
        )
    }
}

impl std::error::Error for PlantDiverged {}

/// The plant and its state.
#[derive(Debug, Clone)]
pub struct Plant {
    p: VehicleParams,
    dt_s: f64,
    kin: Kinematics,
    torque_source: Mechanics,
    speed_source: Mechanics,
    engine: Engine,
    converter: Converter,
    channels: [Channel; SOLENOID_COUNT],
    friction: [Friction; SOLENOID_COUNT],
    brakes: Brakes,
    tire: crate::tire::Tire,
    // State.
    time_s: f64,
    /// Speeds `[engine, turbine, output, internal]`.
    speeds_rad_s: [f64; DOF],
    wheel_rad_s: f64,
    speed_mps: f64,
    /// Distance driven since the start (where a road section is), m.
    distance_m: f64,
    axle_twist_rad: f64,
    accel_mps2: f64,
    box_state: [BoxState; ELEMENT_COUNT],
    /// Constraint torque of every element from the last solve (its warm start).
    constraint_nm: [f64; ELEMENT_COUNT],
    // Last step's by-products, for outputs.
    capacity_nm: [f64; ELEMENT_COUNT],
    channel_out: [ChannelOutput; SOLENOID_COUNT],
    conv: ConverterTorques,
    axle_torque_nm: f64,
    tire_force_n: f64,
    approximate_solves: u64,
    /// Hydraulic step conditions and the TFT they were computed for.
    conditions: (f64, StepConditions),
    /// Scratch problem for the element solver (reused to avoid re-initialising it each step).
    lcp: BoxLcp,
}

impl Plant {
    /// Builds a plant at rest in `init`'s state; `params` must validate.
    pub fn new(params: VehicleParams, dt_s: f64, init: InitialConditions) -> Result<Self, String> {
        params.validate().map_err(|p| p.join("; "))?;
        let longest = crate::stability::longest_stable_step_s(&params);
        if dt_s > longest {
            return Err(format!(
                "a plant step of {:.3} ms is too long for this vehicle: its axle spring and damper \
                 (driveline.axle_stiffness_nm_per_rad, axle_damping_nms_per_rad against the wheel \
                 and output inertias) are stable up to {:.3} ms",
                dt_s * 1e3,
                longest * 1e3
            ));
        }
        let params = params.with_inertia_scale_applied();
        if !(dt_s > 0.0 && dt_s <= 0.01) {
            return Err(format!(
                "plant step must be within (0, 10 ms], got {dt_s} s"
            ));
        }
        let pt = crate::a6_powertrain::a6_powertrain(&params)?;
        let kin = Kinematics::from_powertrain(&pt)?;
        let mass = pt.mass_matrix();
        let mass = nalgebra::Matrix4::from_fn(|r, c| mass[(r, c)]);
        let mut channels = Vec::with_capacity(SOLENOID_COUNT);
        for e in Element::HYDRAULIC {
            channels.push(
                Channel::new(&params.element(e).channel())
                    .map_err(|m| format!("elements.{}: {m}", e.name()))?,
            );
        }
        let friction = Element::HYDRAULIC.map(|e| Friction::new(params.element(e)));
        let r = params.tire.rolling_radius_m;
        let fd = params.gearbox.final_drive;
        let wheel = init.speed_mps / r;
        let output = wheel * fd;
        let idle = crate::units::rpm_to_rad_s(params.engine.idle_rpm);
        let (turbine, internal) = if init.gear == 0 {
            // Neutral: the turbine spins just below idle, dragged by the converter; the
            // internal speed keeps LR (applied in P and N) unslipped.
            let turbine = 0.95 * idle;
            let lr = kin.row(Element::Lr);
            (
                turbine,
                -(lr[TURBINE] * turbine + lr[OUTPUT] * output) / lr[crate::gear_train::INTERNAL],
            )
        } else {
            gear_train::gear_speeds(&kin, init.gear, output)
                .ok_or_else(|| format!("no such gear {}", init.gear))?
        };
        let engine_speed = turbine.max(idle);
        let mut engine = Engine::new(&params.engine);
        engine.settle(init.throttle_frac, engine_speed);
        let plant = Plant {
            torque_source: Mechanics::new(&kin, &mass, dt_s, false),
            speed_source: Mechanics::new(&kin, &mass, dt_s, true),
            converter: Converter::new(&params.converter),
            engine,
            channels: channels.try_into().expect("six channels"),
            friction,
            brakes: Brakes::default(),
            tire: Default::default(),
            time_s: 0.0,
            speeds_rad_s: [engine_speed, turbine, output, internal],
            wheel_rad_s: wheel,
            speed_mps: init.speed_mps,
            distance_m: 0.0,
            axle_twist_rad: 0.0,
            accel_mps2: 0.0,
            box_state: [BoxState::Inside; ELEMENT_COUNT],
            constraint_nm: [0.0; ELEMENT_COUNT],
            capacity_nm: [0.0; ELEMENT_COUNT],
            channel_out: [ChannelOutput::default(); SOLENOID_COUNT],
            conv: ConverterTorques::default(),
            axle_torque_nm: 0.0,
            tire_force_n: 0.0,
            approximate_solves: 0,
            conditions: (f64::NAN, StepConditions::new(dt_s, 1.0, 1.0, 1.0, 1.0)),
            lcp: BoxLcp {
                n: 0,
                w: [[0.0; MAX_N]; MAX_N],
                q: [0.0; MAX_N],
                lo: [0.0; MAX_N],
                hi: [0.0; MAX_N],
            },
            kin,
            dt_s,
            p: params,
        };
        Ok(plant)
    }

    /// Settles every hydraulic channel at these currents (steady state before time 0).
    pub fn settle_hydraulics(&mut self, current_a: &[f64; SOLENOID_COUNT], tft_c: f64) {
        let gain = self.p.hydraulics.pressure_gain.eval(tft_c);
        for (ch, i) in self.channels.iter_mut().zip(current_a.iter()) {
            ch.settle(i * 1000.0, gain);
        }
    }

    /// Re-synchronises the car to a measured vehicle speed (multiple shooting: a model run
    /// restarted from the measurement): body, wheel and every gearbox speed but the engine's
    /// are scaled by the same factor, so every element keeps its state (a locked element
    /// stays locked, a slipping one slips in proportion). No-op when either speed is below
    /// 0.5 m/s (nothing to scale from). Returns whether it rescaled.
    pub fn resync_vehicle_speed(&mut self, speed_mps: f64) -> bool {
        if self.speed_mps.abs() < 0.5 || speed_mps.abs() < 0.5 {
            return false;
        }
        let f = speed_mps / self.speed_mps;
        self.speed_mps = speed_mps;
        self.wheel_rad_s *= f;
        for v in &mut self.speeds_rad_s[TURBINE..] {
            *v *= f;
        }
        true
    }

    /// Distance driven since the start, m.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Re-synchronises the position along the route to a measured one (multiple shooting).
    pub fn resync_distance(&mut self, distance_m: f64) {
        self.distance_m = distance_m;
    }

    pub fn params(&self) -> &VehicleParams {
        &self.p
    }

    pub fn kinematics(&self) -> &Kinematics {
        &self.kin
    }

    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of steps whose stick/slip solve needed the approximate fallback.
    pub fn approximate_solves(&self) -> u64 {
        self.approximate_solves
    }

    /// Advances one step.
    pub fn step(&mut self, inp: &PlantInputs) -> Result<(), PlantDiverged> {
        let h = self.dt_s;
        // Temperature-dependent hydraulic conditions change only when TFT does.
        if self.conditions.0 != inp.tft_c {
            let hy = &self.p.hydraulics;
            self.conditions = (
                inp.tft_c,
                StepConditions::new(
                    h,
                    hy.valve_time_constant_s.eval(inp.tft_c) * hy.lag_scale,
                    hy.pressure_gain.eval(inp.tft_c),
                    hy.fill_flow_factor.eval(inp.tft_c),
                    hy.fill_reference_kpa,
                ),
            );
        }
        let cond = self.conditions.1;
        for i in 0..SOLENOID_COUNT {
            let ma = inp.solenoid_current_a[i] * 1000.0;
            self.channel_out[i] = self.channels[i].step(ma, &cond);
        }

        let speed_source = inp.engine_speed_rad_s;
        if let Some(w) = speed_source {
            self.speeds_rad_s[ENGINE] = w;
        }
        let engine_nm = self.engine.step(
            inp.throttle_frac,
            self.speeds_rad_s[ENGINE],
            h,
            inp.engine_torque_reduction_nm,
        );
        let engine_nm = match inp.engine_torque_nm {
            Some(t) => self.engine.prescribe(t),
            None => engine_nm,
        };
        self.conv = self
            .converter
            .torques(self.speeds_rad_s[ENGINE], self.speeds_rad_s[TURBINE]);
        let fd = self.p.gearbox.final_drive;
        self.axle_torque_nm = self.p.driveline.axle_torque_nm(
            self.axle_twist_rad,
            self.speeds_rad_s[OUTPUT] / fd - self.wheel_rad_s,
        );

        let mut f = [
            engine_nm - self.conv.impeller_nm,
            self.conv.turbine_nm,
            -self.axle_torque_nm / fd,
            0.0,
        ];
        // Torque-proportional mesh loss at the output (from the axle torque it transmitted
        // last step), against its rotation; none at the default efficiency of 1.
        let eta = self.p.gearbox.mesh_efficiency;
        if eta < 1.0 {
            let w = self.speeds_rad_s[OUTPUT];
            f[OUTPUT] -= (1.0 - eta) * (self.axle_torque_nm / fd).abs() * (w / 2.0).tanh();
        }
        let spin = self.p.gearbox.spin_loss_nms_per_rad;
        for e in [
            Element::Ud,
            Element::Od,
            Element::B26,
            Element::C35r,
            Element::Lr,
        ] {
            let s = self.kin.slip(e, &self.speeds_rad_s);
            let row = self.kin.row(e);
            for k in 0..DOF {
                f[k] -= spin * s * row[k];
            }
        }
        let mech = if speed_source.is_some() {
            &self.speed_source
        } else {
            &self.torque_source
        };
        let mut v = self.speeds_rad_s;
        for (r, vr) in v.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (c, fc) in f.iter().enumerate() {
                acc += mech.minv[r][c] * fc;
            }
            *vr += h * acc;
        }
        self.solve_elements(&mut v, inp);
        if let Some(w) = speed_source {
            v[ENGINE] = w;
        }

        // Wheel and body.
        let (tire, body) = (&self.p.tire, &self.p.body);
        let r = tire.rolling_radius_m;
        let road = Road::from_grade(inp.grade_frac + self.p.road.grade_frac_at(self.distance_m));
        let fz = body.driven_axle_load_n(&road, self.accel_mps2);
        let slip_vel = self.wheel_rad_s * r - self.speed_mps;
        self.tire_force_n = self.tire.force_n(tire, fz, slip_vel, self.speed_mps);
        let jw = tire.driven_wheel_inertia_kgm2;
        let wheel_star = self.wheel_rad_s + h * (self.axle_torque_nm - self.tire_force_n * r) / jw;
        let demand = inp.brake_demand_nm.map_or_else(
            || Brakes::demand_nm(&self.p.brakes, inp.brake_pedal_force_n, inp.brake_switch),
            |t| t.max(0.0),
        );
        let brake_nm = self.brakes.step(&self.p.brakes, demand, h);
        let wheel_new = coulomb(wheel_star, jw / h, brake_nm);
        let m_eff = body.mass_kg + tire.undriven_wheel_inertia_kgm2 / (r * r);
        let v_star = self.speed_mps
            + h * (self.tire_force_n
                - body.smooth_load_n(self.speed_mps)
                - body.grade_force_n(&road))
                / m_eff;
        let v_new = coulomb(v_star, m_eff / h, body.rolling_n(&road));

        self.axle_twist_rad += h * (v[OUTPUT] / fd - wheel_new);
        self.tire.step(tire, wheel_new * r - v_new, v_new, h);
        self.accel_mps2 = (v_new - self.speed_mps) / h;
        self.speeds_rad_s = v;
        self.wheel_rad_s = wheel_new;
        self.speed_mps = v_new;
        self.distance_m += h * v_new;
        self.time_s += h;
        self.check_finite()
    }

    /// Stick/slip of all elements at once; updates `v` with the constraint torques.
    fn solve_elements(&mut self, v: &mut [f64; DOF], inp: &PlantInputs) {
        let mech = if inp.engine_speed_rad_s.is_some() {
            &self.speed_source
        } else {
            &self.torque_source
        };
        let lcp = &mut self.lcp;
        lcp.n = 0;
        let mut map = [0usize; MAX_N];
        let mut state = [BoxState::Inside; MAX_N];
        let mut lambda = [0.0; MAX_N];
        let park_ok =
            inp.park && self.speed_mps.abs() < kph_to_mps(self.p.gearbox.park_engage_below_kph);
        for e in Element::ALL {
            let i = e.index();
            let slip = self.kin.slip(e, &self.speeds_rad_s);
            let (lo, hi) = match e {
                Element::F1 => (-RIGID_NM, 0.0),
                Element::Park if park_ok => (-RIGID_NM, RIGID_NM),
                Element::Park => (0.0, 0.0),
                _ => {
                    let cap = self.friction[i].capacity_nm(self.channel_out[i].net_kpa, slip);
                    (-cap, cap)
                }
            };
            self.capacity_nm[i] = hi.max(-lo);
            if lo == 0.0 && hi == 0.0 && e != Element::F1 {
                self.constraint_nm[i] = 0.0;
                self.box_state[i] = BoxState::Inside;
                continue;
            }
            let k = lcp.n;
            map[k] = i;
            lcp.lo[k] = lo;
            lcp.hi[k] = hi;
            let row = self.kin.row(e);
            lcp.q[k] = row[0] * v[0] + row[1] * v[1] + row[2] * v[2] + row[3] * v[3];
            state[k] = self.box_state[i];
            lambda[k] = self.constraint_nm[i];
            lcp.n += 1;
        }
        for a in 0..lcp.n {
            for b in 0..lcp.n {
                lcp.w[a][b] = mech.w[map[a]][map[b]];
            }
        }
        if lcp.solve(&mut state, &mut lambda) == Solved::Approximate {
            self.approximate_solves += 1;
        }
        for k in 0..lcp.n {
            let i = map[k];
            self.constraint_nm[i] = lambda[k];
            self.box_state[i] = state[k];
            for (d, vd) in v.iter_mut().enumerate() {
                *vd += mech.b[d][i] * lambda[k];
            }
        }
    }

    fn check_finite(&self) -> Result<(), PlantDiverged> {
        let bad = self
            .speeds_rad_s
            .iter()
            .any(|w| !w.is_finite() || w.abs() > DIVERGED_RAD_S)
            || !self.speed_mps.is_finite()
            || self.speed_mps.abs() > 150.0
            || !self.wheel_rad_s.is_finite()
            || !self.axle_twist_rad.is_finite();
        if bad {
            return Err(PlantDiverged {
                time_s: self.time_s,
                state: format!(
                    "engine {:.1} rad/s, turbine {:.1} rad/s, output {:.1} rad/s, internal {:.1} rad/s, \
                     wheel {:.1} rad/s, speed {:.2} m/s, axle twist {:.4} rad",
                    self.speeds_rad_s[0], self.speeds_rad_s[1], self.speeds_rad_s[2], self.speeds_rad_s[3], self.wheel_rad_s, self.speed_mps,
                    self.axle_twist_rad
                ),
            });
        }
        Ok(())
    }

    /// Signals after the latest step.
    pub fn signals(&self) -> PlantSignals {
        let mut slip = [0.0; ELEMENT_COUNT];
        let mut torque = [0.0; ELEMENT_COUNT];
        for e in Element::ALL {
            slip[e.index()] = self.kin.slip(e, &self.speeds_rad_s);
            torque[e.index()] = -self.constraint_nm[e.index()];
        }
        PlantSignals {
            time_s: self.time_s,
            engine_rad_s: self.speeds_rad_s[ENGINE],
            turbine_rad_s: self.speeds_rad_s[TURBINE],
            output_rad_s: self.speeds_rad_s[OUTPUT],
            wheel_rad_s: self.wheel_rad_s,
            speed_mps: self.speed_mps,
            accel_mps2: self.accel_mps2,
            output_torque_nm: self.axle_torque_nm / self.p.gearbox.final_drive,
            turbine_torque_nm: self.conv.turbine_nm,
            engine_torque_nm: self.engine.torque_nm(),
            brake_torque_nm: self.brakes.torque_nm(),
            tire_force_n: self.tire_force_n,
            element_slip_rad_s: slip,
            element_torque_nm: torque,
            element_capacity_nm: self.capacity_nm,
            chamber_kpa: self.channel_out.map(|c| c.chamber_kpa),
            net_kpa: self.channel_out.map(|c| c.net_kpa),
        }
    }

    /// Raw speed state `[engine, turbine, output, internal]`, rad/s.
    pub fn speeds(&self) -> [f64; DOF] {
        self.speeds_rad_s
    }
}

/// One Coulomb friction constraint on a single degree of freedom with "mass" `m_over_h`
/// (inertia / step): the free velocity `v_star` is stopped if the capacity suffices,
/// otherwise reduced by what the capacity can take this step.
#[inline]
fn coulomb(v_star: f64, m_over_h: f64, capacity: f64) -> f64 {
    let needed = -v_star * m_over_h;
    let applied = needed.clamp(-capacity, capacity);
    v_star + applied / m_over_h
}
