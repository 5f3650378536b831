//! The tractor's plant: the powertrain of a description ([`crate::powertrain`]) with its
//! elements made physical. Each step: the HCU's valves answer their currents, the four sleeves
//! move under their valves' pressures within what their synchronizers' blocker rings allow,
//! the range dog of the lever engages where its two sides turn together, the engine's RPM
//! control sets its torque, and the elements that carry torque (clutches with pressure,
//! synchronizing cones, engaged teeth, brakes and rolling resistance at the axle) are solved
//! together for stick or slip ([`crate::box_lcp`]) on the powertrain's mass matrix; the
//! vehicle's mass is joined to the axle through the tires' (and half shafts') torsional
//! compliance, so a clutch that locks shakes the tractor at its driveline mode, as a real
//! one does, instead of jumping its speed in one step.
//!
//! Pure and deterministic: the caller passes the step, the currents and the driver's inputs.

use crate::box_lcp::{BoxLcp, BoxState, FactorCache, MAX_N};
use crate::powertrain::{Powertrain, PowertrainError};

use super::clutch::WetClutchParams;
use super::engine::{TractorEngine, TractorEngineParams};
use super::pcv::{Pcv, PcvParams};
use super::sleeve::{Sleeve, SleeveParams};
use super::synchronizer::{SyncParams, SyncState, Synchronizer};

/// The clutches, by their element names: FWD, REV, odd, even.
pub const CLUTCHES: [&str; 4] = ["fwd", "rev", "odd", "even"];
/// The sleeves and their A and B sides (the A side at -10 mm: 1st, 2nd, 5th, 6th).
pub const SLEEVES: [(&str, &str); 4] = [
    ("sync1", "sync3"),
    ("sync2", "sync4"),
    ("sync5", "sync7"),
    ("sync6", "sync8"),
];
/// Most independent speeds a tractor's powertrain may have (the seed's has six).
pub const MAX_DOF: usize = 12;
/// The range dogs, by lever position.
pub const RANGES: [&str; 4] = ["creep", "low", "middle", "high"];

/// The vehicle around the powertrain (seed equations 3-8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractorBody {
    pub mass_kg: f64,
    pub tire_radius_m: f64,
    /// Road load `F0 + F1 u + F2 u^2` (rolling resistance, drivetrain loss, air), N.
    pub f0_n: f64,
    pub f1_n_per_mps: f64,
    pub f2_n_per_mps2: f64,
    /// Torsional stiffness and damping between the axle and the vehicle's mass (tires'
    /// longitudinal compliance and half shafts, at the axle), N m/rad and N m s/rad.
    pub compliance_nm_per_rad: f64,
    pub compliance_nms_per_rad: f64,
}

impl TractorBody {
    /// A 105 kW tractor: 6.5 t with ballast, 520/85R38 (0.87 m), rolling resistance of
    /// about 0.03 on a farm road (1.9 kN), little air drag at 40 km/h.
    pub const TRACTOR: TractorBody = TractorBody {
        mass_kg: 6500.0,
        tire_radius_m: 0.87,
        f0_n: 1900.0,
        f1_n_per_mps: 60.0,
        f2_n_per_mps2: 2.5,
        // About 400 kN/m of longitudinal stiffness for the driven tires at 0.87 m, with the
        // half shafts: a driveline mode of 1-3 Hz from 1st in M to 8th in H.
        compliance_nm_per_rad: 150_000.0,
        compliance_nms_per_rad: 15_000.0,
    };
}

/// Everything the plant is built from besides the powertrain.
#[derive(Debug, Clone)]
pub struct TractorParams {
    pub shuttle_clutch: WetClutchParams,
    pub shift_clutch: WetClutchParams,
    pub clutch_pcv: PcvParams,
    pub sync_pcv: PcvParams,
    pub sleeve: SleeveParams,
    pub sync: SyncParams,
    pub engine: TractorEngineParams,
    pub body: TractorBody,
    /// Slip within which a range dog's teeth go in, rad/s.
    pub dog_engage_band_rad_s: f64,
}

impl TractorParams {
    pub fn tractor() -> Self {
        TractorParams {
            shuttle_clutch: WetClutchParams::SHUTTLE,
            shift_clutch: WetClutchParams::SHIFT,
            clutch_pcv: PcvParams::CLUTCH,
            sync_pcv: PcvParams::SYNCHRONIZER,
            sleeve: SleeveParams::TRACTOR,
            sync: SyncParams::TRACTOR,
            engine: TractorEngineParams::tractor(),
            body: TractorBody::TRACTOR,
            dog_engage_band_rad_s: 1.0,
        }
    }
}

/// One step's inputs: the TCU's currents and the driver's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TractorInputs {
    /// FWD, REV, odd, even clutch valve currents, mA.
    pub clutch_ma: [f64; 4],
    /// Synchronizer valve currents by sleeve, A then B side, mA.
    pub sync_ma: [[f64; 2]; 4],
    /// Range lever: creep, low, middle, high (index into [`RANGES`]), or neutral.
    pub range: Option<usize>,
    /// Engine target speed, rad/s.
    pub engine_target_rad_s: f64,
    /// Service brake torque at the axle, N m.
    pub brake_nm: f64,
    pub grade_frac: f64,
    /// An implement's draft, N.
    pub work_force_n: f64,
    /// The key held in start: the start motor cranks a stopped engine until it fires.
    pub starter: bool,
}

/// What the plant shows after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct TractorSignals {
    pub engine_rad_s: f64,
    pub engine_torque_nm: f64,
    pub vehicle_mps: f64,
    pub accel_mps2: f64,
    pub clutch_kpa: [f64; 4],
    pub sleeve_mm: [f64; 4],
    pub sync_states: [[SyncState; 2]; 4],
    pub range_engaged: Option<usize>,
    /// The engine fuelled and firing (false: stopped, or being cranked).
    pub engine_running: bool,
}

/// A step the plant could not take.
#[derive(Debug, Clone, PartialEq)]
pub enum TractorError {
    Powertrain(PowertrainError),
    /// More elements carry torque at once than the solver takes.
    TooManyEngaged(usize),
    /// More independent speeds than the plant takes.
    TooManySpeeds(usize),
    /// More elements than the plant tells apart (31).
    TooManyElements(usize),
    /// A body turning with two independent speeds (as a gear set's members do): the plant
    /// steps each speed on its own inertia.
    CoupledSpeeds(String),
}

impl std::fmt::Display for TractorError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TractorError::Powertrain(e) => write!(f, "{e}"),
            TractorError::TooManyElements(n) => {
                write!(
                    f,
                    "the powertrain has {n} elements; the tractor plant takes 31"
                )
            }
            TractorError::TooManySpeeds(n) => write!(
                f,
                "the powertrain has {n} independent speeds; the tractor plant takes {MAX_DOF}"
            ),
            TractorError::CoupledSpeeds(body) => write!(
                f,
                "body `{body}` turns with two independent speeds; the tractor plant takes \
                 powertrains of meshes alone (each body on one speed)"
            ),
            TractorError::TooManyEngaged(n) => write!(
                f,
                "{n} elements carry torque at once; the solver takes {MAX_N}"
            ),
        }
    }
}

impl std::error::Error for TractorError {}

/// A constraint of this step: whose slip row (an element's, or the axle's against the
/// ground) and its torque bound.
#[derive(Clone, Copy)]
struct Active {
    element: Option<usize>,
    capacity_nm: f64,
}

/// The tractor's state.
#[derive(Debug, Clone)]
pub struct TractorPlant {
    pt: Powertrain,
    params: TractorParams,
    /// Speeds of the powertrain's coordinates, rad/s.
    speeds: Vec<f64>,
    /// Inverse mass matrix diagonal (the powertrain's; the vehicle's mass is behind the
    /// tires' compliance).
    inv_mass: Vec<f64>,
    clutch_pcvs: [Pcv; 4],
    sync_pcvs: [[Pcv; 2]; 4],
    sleeves: [Sleeve; 4],
    syncs: [[Synchronizer; 2]; 4],
    range_engaged: Option<usize>,
    engine: TractorEngine,
    /// The vehicle's speed as a wheel speed (v / r) and the twist of the compliance, rad/s
    /// and rad.
    vehicle_rad_s: f64,
    twist_rad: f64,
    axle_row: Vec<f64>,
    engine_row: Vec<f64>,
    /// Element indices of the clutches, the sleeves' sides and the range dogs.
    clutch_at: [usize; 4],
    sync_at: [[usize; 2]; 4],
    range_at: [usize; 4],
    /// The solver's problem of the last step, its `W = h A M^-1 A^T` that of the last set
    /// of torque-carrying elements (it changes only when an element starts or stops
    /// carrying torque), keyed by that set and the step; each step sets its right-hand
    /// side and bounds in place.
    w_cache: Option<(u32, f64, Box<BoxLcp>)>,
    /// Which elements stuck and which slipped at their bound in the last step, with that
    /// step's set: the next step's solver starts from it when the set is the same (the
    /// active-set search then usually confirms it in one solve instead of finding it).
    warm: Option<(u32, [BoxState; MAX_N])>,
    /// The solver's factor of that `W`, cleared with it.
    factor: FactorCache,
    /// The mean friction radii of the four clutches, m.
    clutch_radius_m: [f64; 4],
    /// The grade of the last step and its force, N (it changes rarely).
    grade: (f64, f64),
    /// The elements' slip rows, the axle's and the engine's, their nonzero entries alone
    /// (a row has one or two: the step's dot products need no more).
    element_sparse: Vec<SparseRow>,
    axle_sparse: SparseRow,
    engine_sparse: SparseRow,
}

/// A row's nonzero entries, in the row's order.
#[derive(Debug, Clone, Copy)]
struct SparseRow {
    len: usize,
    at: [usize; MAX_DOF],
    c: [f64; MAX_DOF],
}

impl SparseRow {
    fn of(row: &[f64]) -> Self {
        let mut r = SparseRow {
            len: 0,
            at: [0; MAX_DOF],
            c: [0.0; MAX_DOF],
        };
        for (d, &c) in row.iter().enumerate().filter(|(_, &c)| c != 0.0) {
            r.at[r.len] = d;
            r.c[r.len] = c;
            r.len += 1;
        }
        r
    }

    /// The row times `x`, summed in the row's order as the dense sum is: the terms left out
    /// are zeros, which leave a nonzero sum as it is.
    #[inline]
    fn dot(&self, x: &[f64]) -> f64 {
        let mut s = -0.0;
        for k in 0..self.len {
            s += self.c[k] * x[self.at[k]];
        }
        s
    }
}

impl TractorPlant {
    /// The plant at rest with the engine at idle, every valve exhausted and the sleeves in
    /// neutral; the powertrain must have the bodies `engine` and `axle` and the elements the
    /// constants above name.
    pub fn new(pt: Powertrain, params: TractorParams) -> Result<Self, TractorError> {
        let row = |b: &str| {
            pt.body_row(b)
                .ok_or(TractorError::Powertrain(PowertrainError::UnknownBody {
                    at: "the tractor plant".into(),
                    name: b.into(),
                }))
        };
        if pt.dof() > MAX_DOF {
            return Err(TractorError::TooManySpeeds(pt.dof()));
        }
        if pt.elements().len() > 31 {
            return Err(TractorError::TooManyElements(pt.elements().len()));
        }
        if let Some((name, _, _)) = pt
            .bodies()
            .find(|(_, _, row)| row.iter().filter(|&&c| c != 0.0).count() > 1)
        {
            return Err(TractorError::CoupledSpeeds(name.to_string()));
        }
        let (engine_row, axle_row) = (row("engine")?, row("axle")?);
        let index = |name: &str| pt.element_index(name).map_err(TractorError::Powertrain);
        let clutch_at = [
            index(CLUTCHES[0])?,
            index(CLUTCHES[1])?,
            index(CLUTCHES[2])?,
            index(CLUTCHES[3])?,
        ];
        let mut sync_at = [[0; 2]; 4];
        for (k, (a, b)) in SLEEVES.iter().enumerate() {
            sync_at[k] = [index(a)?, index(b)?];
        }
        let range_at = [
            index(RANGES[0])?,
            index(RANGES[1])?,
            index(RANGES[2])?,
            index(RANGES[3])?,
        ];
        let m = pt.mass_matrix();
        let inv_mass = (0..pt.dof()).map(|d| 1.0 / m[(d, d)]).collect();
        let idle = params.engine.idle_rpm * std::f64::consts::PI / 30.0;
        let mut speeds = vec![0.0; pt.dof()];
        let engine_d = engine_row.iter().position(|&c| c != 0.0).expect("a row");
        speeds[engine_d] = idle / engine_row[engine_d];
        let element_sparse = (0..pt.elements().len())
            .map(|i| SparseRow::of(pt.slip_row_at(i)))
            .collect();
        let (axle_sparse, engine_sparse) = (SparseRow::of(&axle_row), SparseRow::of(&engine_row));
        Ok(TractorPlant {
            clutch_pcvs: [Pcv::new(params.clutch_pcv); 4],
            sync_pcvs: [[Pcv::new(params.sync_pcv); 2]; 4],
            sleeves: [Sleeve::new(params.sleeve); 4],
            syncs: [[Synchronizer::new(params.sync); 2]; 4],
            range_engaged: None,
            engine: TractorEngine::new(params.engine.clone()),
            vehicle_rad_s: 0.0,
            twist_rad: 0.0,
            pt,
            speeds,
            inv_mass,
            axle_row,
            engine_row,
            clutch_at,
            sync_at,
            range_at,
            w_cache: None,
            warm: None,
            factor: FactorCache::default(),
            clutch_radius_m: [0, 1, 2, 3].map(|k| {
                if k < 2 {
                    params.shuttle_clutch.mean_radius_m()
                } else {
                    params.shift_clutch.mean_radius_m()
                }
            }),
            grade: (f64::NAN, 0.0),
            element_sparse,
            axle_sparse,
            engine_sparse,
            params,
        })
    }

    /// The plant with its engine stopped at standstill (a start begins with the key).
    pub fn with_engine_stopped(mut self) -> Self {
        let d = self
            .engine_row
            .iter()
            .position(|&c| c != 0.0)
            .expect("a row");
        self.speeds[d] = 0.0;
        self.engine = self.engine.clone().stopped();
        self
    }

    fn dot(row: &[f64], x: &[f64]) -> f64 {
        row.iter().zip(x).map(|(a, b)| a * b).sum()
    }

    /// The powertrain's independent speeds, rad/s (a body's speed is its row of
    /// [`Powertrain::body_row`] times these).
    pub fn speeds_rad_s(&self) -> &[f64] {
        &self.speeds
    }

    /// A body's speed, rad/s.
    pub fn body_rad_s(&self, body: &str) -> Option<f64> {
        Some(Self::dot(&self.pt.body_row(body)?, &self.speeds))
    }

    /// An element's slip, rad/s.
    pub fn slip_rad_s(&self, element: &str) -> Result<f64, PowertrainError> {
        Ok(Self::dot(self.pt.slip_row(element)?, &self.speeds))
    }

    fn slip_at(&self, element: usize) -> f64 {
        self.element_sparse[element].dot(&self.speeds)
    }

    fn sparse(&self, a: &Active) -> &SparseRow {
        match a.element {
            Some(i) => &self.element_sparse[i],
            None => &self.axle_sparse,
        }
    }

    fn row(&self, a: &Active) -> &[f64] {
        match a.element {
            Some(i) => self.pt.slip_row_at(i),
            None => &self.axle_row,
        }
    }

    /// One step of `dt_s`.
    pub fn step(&mut self, inp: &TractorInputs, dt_s: f64) -> Result<TractorSignals, TractorError> {
        let (shuttle, shift) = (self.params.shuttle_clutch, self.params.shift_clutch);
        let (sleeve, body) = (self.params.sleeve, self.params.body);
        // At most every element and the axle; more than the solver takes is an error below.
        let mut active = [Active {
            element: None,
            capacity_nm: 0.0,
        }; 24];
        let mut n_active = 0;
        let mut push = |a: Active| {
            if n_active < active.len() {
                active[n_active] = a;
            }
            n_active += 1;
        };
        // Clutches.
        let mut clutch_kpa = [0.0; 4];
        for (k, kpa) in clutch_kpa.iter_mut().enumerate() {
            *kpa = self.clutch_pcvs[k].step(inp.clutch_ma[k], dt_s);
            let params = if k < 2 { shuttle } else { shift };
            let at = self.clutch_at[k];
            let cap = params.capacity_at_radius_nm(*kpa, self.slip_at(at), self.clutch_radius_m[k]);
            if cap > 0.0 {
                push(Active {
                    element: Some(at),
                    capacity_nm: cap,
                });
            }
        }
        // Sleeves and their synchronizers.
        let travel_m = sleeve.travel_mm * 1e-3;
        let mut sync_states = [[SyncState::Open; 2]; 4];
        for (k, states) in sync_states.iter_mut().enumerate() {
            let p_a = self.sync_pcvs[k][0].step(inp.sync_ma[k][0], dt_s);
            let p_b = self.sync_pcvs[k][1].step(inp.sync_ma[k][1], dt_s);
            let x = self.sleeves[k].position_m();
            let force = self.sleeves[k].force_n(p_a, p_b);
            for (s, sign) in [-1.0, 1.0].into_iter().enumerate() {
                let at = self.sync_at[k][s];
                let slip = self.slip_at(at);
                let state = self.syncs[k][s].update(sign * x, sign * force, slip);
                states[s] = state;
                let cap = match state {
                    SyncState::Open => 0.0,
                    SyncState::Synchronizing { capacity_nm } => capacity_nm,
                    SyncState::Indexing | SyncState::Engaged => f64::INFINITY,
                };
                if cap > 0.0 {
                    push(Active {
                        element: Some(at),
                        capacity_nm: cap,
                    });
                }
            }
            let max = self.syncs[k][1].travel_limit_m(travel_m);
            let min = -self.syncs[k][0].travel_limit_m(travel_m);
            self.sleeves[k].step_under(force, min, max, dt_s);
        }
        // The range dog: the lever's, once its teeth can go in; out when the lever leaves.
        let band = self.params.dog_engage_band_rad_s;
        self.range_engaged = match inp.range {
            Some(r) if self.range_engaged == Some(r) => Some(r),
            Some(r) if r < RANGES.len() && self.slip_at(self.range_at[r]).abs() <= band => Some(r),
            _ => None,
        };
        if let Some(r) = self.range_engaged {
            push(Active {
                element: Some(self.range_at[r]),
                capacity_nm: f64::INFINITY,
            });
        }
        // Road: brakes and rolling resistance hold at standstill (Coulomb at the axle); the
        // rest is a torque.
        let r = body.tire_radius_m;
        let v = self.vehicle_rad_s * r;
        let axle_rad_s = self.axle_sparse.dot(&self.speeds);
        let twist_nm = body.compliance_nm_per_rad * self.twist_rad
            + body.compliance_nms_per_rad * (axle_rad_s - self.vehicle_rad_s);
        push(Active {
            element: None,
            capacity_nm: inp.brake_nm.max(0.0) + body.f0_n * r,
        });
        if inp.grade_frac.to_bits() != self.grade.0.to_bits() {
            self.grade = (
                inp.grade_frac,
                body.mass_kg * 9.81 * inp.grade_frac.atan().sin(),
            );
        }
        let grade_n = self.grade.1;
        // Without a draft, `0 x tanh(v)` is a zero of the sign `signum(v)` gives it.
        let work_n = if inp.work_force_n == 0.0 {
            inp.work_force_n * v.signum()
        } else {
            inp.work_force_n * v.tanh()
        };
        let road_n = body.f1_n_per_mps * v + body.f2_n_per_mps2 * v * v.abs() + grade_n + work_n;
        let engine_rad_s = self.engine_sparse.dot(&self.speeds);
        let engine_torque_nm =
            self.engine
                .step(engine_rad_s, inp.engine_target_rad_s, inp.starter, dt_s);
        // Free speeds under the applied torques.
        let n = self.speeds.len();
        let mut free = [0.0; MAX_DOF];
        free[..n].copy_from_slice(&self.speeds);
        for (d, w) in free[..n].iter_mut().enumerate() {
            let torque = self.engine_row[d] * engine_torque_nm - self.axle_row[d] * twist_nm;
            *w += dt_s * self.inv_mass[d] * torque;
        }
        if n_active > MAX_N {
            return Err(TractorError::TooManyEngaged(n_active));
        }
        let active = &active[..n_active];
        // The set, as a mask of element indices (the axle's Coulomb row the top bit): the
        // order of `active` follows from it, so its `W` can be kept.
        let mask = active
            .iter()
            .fold(0u32, |m, a| m | a.element.map_or(1 << 31, |i| 1 << i));
        let cached = matches!(&self.w_cache, Some((m, h, _)) if *m == mask && *h == dt_s);
        if !cached {
            let mut lcp = Box::new(BoxLcp {
                n: n_active,
                w: [[0.0; MAX_N]; MAX_N],
                q: [0.0; MAX_N],
                lo: [0.0; MAX_N],
                hi: [0.0; MAX_N],
            });
            for (i, a) in active.iter().enumerate() {
                let ra = self.row(a);
                for (j, b) in active.iter().enumerate() {
                    let rb = self.row(b);
                    lcp.w[i][j] = dt_s
                        * (0..n)
                            .map(|d| ra[d] * self.inv_mass[d] * rb[d])
                            .sum::<f64>();
                }
            }
            self.w_cache = Some((mask, dt_s, lcp));
            self.factor.clear();
        }
        let mut cache = self.w_cache.take().expect("just set");
        let lcp = &mut cache.2;
        for (i, a) in active.iter().enumerate() {
            lcp.q[i] = self.sparse(a).dot(&free[..n]);
            let bound = if a.capacity_nm.is_finite() {
                a.capacity_nm
            } else {
                1e9
            };
            lcp.lo[i] = -bound;
            lcp.hi[i] = bound;
        }
        let mut state = match self.warm {
            Some((m, s)) if m == mask => s,
            _ => [BoxState::Inside; MAX_N],
        };
        let mut lambda = [0.0; MAX_N];
        lcp.solve_with(&mut state, &mut lambda, &mut self.factor);
        self.w_cache = Some(cache);
        self.warm = Some((mask, state));
        let mut impulse = [0.0; MAX_DOF];
        for (a, l) in active.iter().zip(lambda.iter()) {
            let row = self.sparse(a);
            for k in 0..row.len {
                impulse[row.at[k]] += row.c[k] * l;
            }
        }
        for (d, w) in self.speeds.iter_mut().enumerate() {
            *w = free[d] + dt_s * self.inv_mass[d] * impulse[d];
        }
        // The vehicle: the twist's torque against the road's, semi-implicit in the twist.
        let vehicle_kgm2 = body.mass_kg * r * r;
        self.vehicle_rad_s += dt_s * (twist_nm - road_n * r) / vehicle_kgm2;
        let axle_after = self.axle_sparse.dot(&self.speeds);
        self.twist_rad += dt_s * (axle_after - self.vehicle_rad_s);
        let v_after = self.vehicle_rad_s * r;

        Ok(TractorSignals {
            engine_rad_s: self.engine_sparse.dot(&self.speeds),
            engine_torque_nm,
            vehicle_mps: v_after,
            accel_mps2: (v_after - v) / dt_s,
            clutch_kpa,
            sleeve_mm: [0, 1, 2, 3].map(|k| self.sleeves[k].position_m() * 1e3),
            sync_states,
            range_engaged: self.range_engaged,
            engine_running: self.engine.running(),
        })
    }
}
