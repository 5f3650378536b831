//! The break-out box of the DCT tractor's TCU (issue 11): its pins, the circuit behind each,
//! and what the TCU reads and the valves carry with faults acting. The same fault kinds and
//! contact patterns as the car's box ([`crate::fault`]); the circuits:
//!
//! - Shaft speed sensors (engine, odd and even shafts, range shaft, rear shaft; Hall,
//!   open-collector): cut, grounded or tied to battery, no edges, the TCU reads zero; two
//!   lines shorted together read the mean of the sensors still driving them (wired AND).
//! - Sleeve position and clutch pressure sensors (ratiometric, 0.5-4.5 V over their range,
//!   pulled down in the TCU): cut or grounded the input sits at 0 V, tied to battery at 5 V,
//!   each beyond its end of the range ([`TractorWiringParams`] gives the readings); two
//!   outputs shorted together read the mean of their voltages.
//! - Valves (clutch and synchronizer PCVs, high-side drivers): cut, no current; the output
//!   grounded, the driver's protection switches off; tied to battery, the coil carries
//!   battery voltage over its resistance whatever the TCU commands; outputs shorted together
//!   carry the larger command on both.
//!
//! Pin-to-pin shorts join pins into nets through chains of shorts; a short to battery or
//! ground anywhere on a net reaches every pin on it, a cut wire only its own pin.
//! Pure: the caller passes the time.

use serde::Serialize;

use crate::fault::Pattern;
use crate::pin::PinClass;

macro_rules! tractor_pins {
    ($( $variant:ident = $name:literal, $class:ident ;)*) => {
        /// The tractor TCU's pins the box reaches.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        pub enum TractorPin { $( $variant, )* }

        impl TractorPin {
            /// Every pin, in the box's order.
            pub const ALL: &'static [TractorPin] = &[ $( TractorPin::$variant, )* ];

            /// The name in case files.
            pub fn name(self) -> &'static str {
                match self { $( TractorPin::$variant => $name, )* }
            }

            /// The kind of circuit behind the pin.
            pub fn class(self) -> PinClass {
                match self { $( TractorPin::$variant => PinClass::$class, )* }
            }
        }
    };
}

tractor_pins! {
    EngineSpeed = "engine_speed", Frequency;
    OddShaftSpeed = "odd_shaft_speed", Frequency;
    EvenShaftSpeed = "even_shaft_speed", Frequency;
    RangeShaftSpeed = "range_shaft_speed", Frequency;
    RearShaftSpeed = "rear_shaft_speed", Frequency;
    Sleeve13Position = "sleeve13_position", Analog;
    Sleeve24Position = "sleeve24_position", Analog;
    Sleeve57Position = "sleeve57_position", Analog;
    Sleeve68Position = "sleeve68_position", Analog;
    FwdPressure = "fwd_pressure", Analog;
    RevPressure = "rev_pressure", Analog;
    OddPressure = "odd_pressure", Analog;
    EvenPressure = "even_pressure", Analog;
    FwdValve = "fwd_valve", Solenoid;
    RevValve = "rev_valve", Solenoid;
    OddValve = "odd_valve", Solenoid;
    EvenValve = "even_valve", Solenoid;
    Sync13AValve = "sync13_a_valve", Solenoid;
    Sync13BValve = "sync13_b_valve", Solenoid;
    Sync24AValve = "sync24_a_valve", Solenoid;
    Sync24BValve = "sync24_b_valve", Solenoid;
    Sync57AValve = "sync57_a_valve", Solenoid;
    Sync57BValve = "sync57_b_valve", Solenoid;
    Sync68AValve = "sync68_a_valve", Solenoid;
    Sync68BValve = "sync68_b_valve", Solenoid;
}

/// Where each group starts in [`TractorPin::ALL`]: speeds (5), sleeve positions (4),
/// clutch pressures (4), clutch valves (4), synchronizer valves (8, by sleeve, A then B).
const SPEEDS: usize = 0;
const SLEEVES: usize = 5;
const PRESSURES: usize = 9;
const CLUTCH_VALVES: usize = 13;
const SYNC_VALVES: usize = 17;

impl TractorPin {
    pub fn parse(name: &str) -> Option<TractorPin> {
        TractorPin::ALL.iter().copied().find(|p| p.name() == name)
    }

    fn index(self) -> usize {
        TractorPin::ALL
            .iter()
            .position(|&p| p == self)
            .expect("every pin is in ALL")
    }

    /// Whether the pin's valve is a clutch valve (else a synchronizer valve).
    fn is_clutch_valve(self) -> bool {
        (CLUTCH_VALVES..SYNC_VALVES).contains(&self.index())
    }
}

/// What a fault does to its pin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum TractorFaultKind {
    Open,
    ShortToGround,
    ShortToBattery,
    /// Shorted to another pin of the same kind of circuit.
    PinToPin(TractorPin),
}

impl TractorFaultKind {
    pub fn name(self) -> &'static str {
        match self {
            TractorFaultKind::Open => "open",
            TractorFaultKind::ShortToGround => "short_to_ground",
            TractorFaultKind::ShortToBattery => "short_to_battery",
            TractorFaultKind::PinToPin(_) => "pin_to_pin",
        }
    }

    /// The hardest of several single-pin faults on one pin wins: battery over ground over a
    /// cut.
    fn rank(self) -> u8 {
        match self {
            TractorFaultKind::ShortToBattery => 3,
            TractorFaultKind::ShortToGround => 2,
            TractorFaultKind::Open => 1,
            TractorFaultKind::PinToPin(_) => 0,
        }
    }
}

/// One fault on the tractor's box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractorFault {
    pub pin: TractorPin,
    pub kind: TractorFaultKind,
    pub from_s: f64,
    /// Exclusive; infinite for the rest of the case.
    pub until_s: f64,
    pub pattern: Pattern,
}

impl TractorFault {
    pub fn acts_at(&self, time_s: f64) -> bool {
        self.pattern.made_at(self.from_s, self.until_s, time_s)
    }

    /// What is wrong with this fault as stated, if anything.
    pub fn problem(&self) -> Option<String> {
        if let TractorFaultKind::PinToPin(other) = self.kind {
            if other == self.pin {
                return Some(format!("pin_to_pin: `{}` to itself", other.name()));
            }
            if other.class() != self.pin.class() {
                return Some(format!(
                    "pin_to_pin: `{}` and `{}` are different kinds of circuit ({:?}, {:?}); \
                     the box shorts a sensor to a sensor of its kind or a valve to a valve",
                    self.pin.name(),
                    other.name(),
                    self.pin.class(),
                    other.class()
                ));
            }
        }
        self.pattern.problem(self.from_s, self.until_s)
    }
}

/// Electrical values of the tractor's box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractorWiringParams {
    pub battery_v: f64,
    /// Clutch PCV coil resistance (a 12 V PDR10830-class coil), ohm.
    pub clutch_coil_ohm: f64,
    /// Synchronizer PCV coil resistance (an EHPR-G38A-class 12 V coil), ohm.
    pub sync_coil_ohm: f64,
    /// Sleeve position sensor: its range, mm, over 0.5-4.5 V.
    pub sleeve_range_mm: (f64, f64),
    /// Clutch pressure sensor: its range, kPa, over 0.5-4.5 V.
    pub pressure_range_kpa: (f64, f64),
}

impl Default for TractorWiringParams {
    fn default() -> Self {
        TractorWiringParams {
            battery_v: 13.5,
            clutch_coil_ohm: 8.7,
            sync_coil_ohm: 12.0,
            sleeve_range_mm: (-10.0, 10.0),
            pressure_range_kpa: (0.0, 2000.0),
        }
    }
}

/// A ratiometric sensor's output for `value` over `range` (0.5-4.5 V), and back.
fn volts_of(value: f64, (lo, hi): (f64, f64)) -> f64 {
    0.5 + 4.0 * (value - lo) / (hi - lo)
}

fn value_of(volts: f64, (lo, hi): (f64, f64)) -> f64 {
    lo + (volts - 0.5) / 4.0 * (hi - lo)
}

/// The sensor readings the TCU takes, SI: shaft speeds (engine, odd, even, range, rear),
/// sleeve positions, clutch pressures (FWD, REV, odd, even).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TractorSensors {
    pub speed_rad_s: [f64; 5],
    pub sleeve_mm: [f64; 4],
    pub clutch_kpa: [f64; 4],
}

/// The valve currents, mA: clutches (FWD, REV, odd, even) and synchronizers (by sleeve, A
/// then B side).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TractorValves {
    pub clutch_ma: [f64; 4],
    pub sync_ma: [[f64; 2]; 4],
}

/// The box with its faults.
#[derive(Debug, Clone)]
pub struct TractorBox {
    faults: Vec<TractorFault>,
    params: TractorWiringParams,
}

impl TractorBox {
    /// A box with `faults`; an impossible fault is an error naming it.
    pub fn new(
        faults: Vec<TractorFault>,
        params: TractorWiringParams,
    ) -> Result<TractorBox, String> {
        if let Some((f, p)) = faults.iter().find_map(|f| f.problem().map(|p| (f, p))) {
            return Err(format!("fault on `{}`: {p}", f.pin.name()));
        }
        Ok(TractorBox { faults, params })
    }

    pub fn faults(&self) -> &[TractorFault] {
        &self.faults
    }

    fn own_fault(&self, pin: TractorPin, time_s: f64) -> Option<TractorFaultKind> {
        self.faults
            .iter()
            .filter(|f| f.pin == pin && f.acts_at(time_s))
            .map(|f| f.kind)
            .filter(|k| !matches!(k, TractorFaultKind::PinToPin(_)))
            .max_by_key(|k| k.rank())
    }

    /// The pins shorted together with `pin` now, itself included.
    fn net(&self, pin: TractorPin, time_s: f64) -> Vec<TractorPin> {
        let mut net = vec![pin];
        let mut grew = true;
        while grew {
            grew = false;
            for f in self.faults.iter().filter(|f| f.acts_at(time_s)) {
                if let TractorFaultKind::PinToPin(other) = f.kind {
                    for (a, b) in [(f.pin, other), (other, f.pin)] {
                        if net.contains(&a) && !net.contains(&b) {
                            net.push(b);
                            grew = true;
                        }
                    }
                }
            }
        }
        net
    }

    fn net_short(&self, net: &[TractorPin], time_s: f64) -> Option<TractorFaultKind> {
        net.iter()
            .filter_map(|&p| self.own_fault(p, time_s))
            .filter(|k| {
                matches!(
                    k,
                    TractorFaultKind::ShortToBattery | TractorFaultKind::ShortToGround
                )
            })
            .max_by_key(|k| k.rank())
    }

    /// What the TCU reads at `time_s` for the bench's `ideal` sensors.
    pub fn sensors(&self, time_s: f64, ideal: &TractorSensors) -> TractorSensors {
        if self.faults.is_empty() {
            return *ideal;
        }
        let p = &self.params;
        let all = TractorPin::ALL;
        let mut out = *ideal;
        // The ideal reading of an analog pin as volts, and the range it is read over.
        let analog = |pin: TractorPin| -> (f64, (f64, f64)) {
            let i = pin.index();
            if i < PRESSURES {
                let r = p.sleeve_range_mm;
                (volts_of(ideal.sleeve_mm[i - SLEEVES], r), r)
            } else {
                let r = p.pressure_range_kpa;
                (volts_of(ideal.clutch_kpa[i - PRESSURES], r), r)
            }
        };
        for (k, &pin) in all[SPEEDS..SLEEVES].iter().enumerate() {
            let net = self.net(pin, time_s);
            out.speed_rad_s[k] = if self.net_short(&net, time_s).is_some()
                || self.own_fault(pin, time_s).is_some()
            {
                0.0
            } else {
                let driving: Vec<f64> = net
                    .iter()
                    .filter(|&&q| self.own_fault(q, time_s).is_none())
                    .map(|&q| ideal.speed_rad_s[q.index() - SPEEDS])
                    .collect();
                driving.iter().sum::<f64>() / driving.len().max(1) as f64
            };
        }
        for &pin in &all[SLEEVES..CLUTCH_VALVES] {
            let (_, range) = analog(pin);
            let net = self.net(pin, time_s);
            let volts = match self
                .own_fault(pin, time_s)
                .or_else(|| self.net_short(&net, time_s))
            {
                Some(TractorFaultKind::ShortToBattery) => 5.0,
                Some(_) => 0.0,
                None => {
                    let driving: Vec<f64> = net
                        .iter()
                        .filter(|&&q| self.own_fault(q, time_s).is_none())
                        .map(|&q| analog(q).0)
                        .collect();
                    driving.iter().sum::<f64>() / driving.len().max(1) as f64
                }
            };
            let i = pin.index();
            let value = value_of(volts, range);
            if i < PRESSURES {
                out.sleeve_mm[i - SLEEVES] = value;
            } else {
                out.clutch_kpa[i - PRESSURES] = value;
            }
        }
        out
    }

    /// What the valves carry at `time_s` for the TCU's `commanded` currents.
    pub fn valves(&self, time_s: f64, commanded: &TractorValves) -> TractorValves {
        if self.faults.is_empty() {
            return *commanded;
        }
        let all = TractorPin::ALL;
        let command = |pin: TractorPin| -> f64 {
            let i = pin.index();
            if i < SYNC_VALVES {
                commanded.clutch_ma[i - CLUTCH_VALVES]
            } else {
                let k = i - SYNC_VALVES;
                commanded.sync_ma[k / 2][k % 2]
            }
        };
        let mut out = *commanded;
        for &pin in &all[CLUTCH_VALVES..] {
            let net = self.net(pin, time_s);
            let coil_ohm = if pin.is_clutch_valve() {
                self.params.clutch_coil_ohm
            } else {
                self.params.sync_coil_ohm
            };
            let ma = if self.own_fault(pin, time_s) == Some(TractorFaultKind::Open) {
                0.0
            } else {
                match self.net_short(&net, time_s) {
                    Some(TractorFaultKind::ShortToBattery) => {
                        1000.0 * self.params.battery_v / coil_ohm
                    }
                    Some(_) => 0.0,
                    None => net.iter().map(|&q| command(q)).fold(0.0, f64::max),
                }
            };
            let i = pin.index();
            if i < SYNC_VALVES {
                out.clutch_ma[i - CLUTCH_VALVES] = ma;
            } else {
                let k = i - SYNC_VALVES;
                out.sync_ma[k / 2][k % 2] = ma;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(faults: &[(TractorPin, TractorFaultKind)]) -> TractorBox {
        TractorBox::new(
            faults
                .iter()
                .map(|&(pin, kind)| TractorFault {
                    pin,
                    kind,
                    from_s: 1.0,
                    until_s: f64::INFINITY,
                    pattern: Pattern::Steady,
                })
                .collect(),
            TractorWiringParams::default(),
        )
        .unwrap()
    }

    const IDEAL: TractorSensors = TractorSensors {
        speed_rad_s: [200.0, 150.0, 100.0, 50.0, 20.0],
        sleeve_mm: [-10.0, 0.0, 0.0, 10.0],
        clutch_kpa: [1500.0, 0.0, 1500.0, 0.0],
    };

    #[test]
    fn pins_are_grouped_as_the_box_reads_them() {
        assert_eq!(TractorPin::ALL.len(), 25);
        assert_eq!(TractorPin::ALL[SLEEVES], TractorPin::Sleeve13Position);
        assert_eq!(TractorPin::ALL[PRESSURES], TractorPin::FwdPressure);
        assert_eq!(TractorPin::ALL[CLUTCH_VALVES], TractorPin::FwdValve);
        assert_eq!(TractorPin::ALL[SYNC_VALVES], TractorPin::Sync13AValve);
        assert!(TractorPin::ALL[..SLEEVES]
            .iter()
            .all(|p| p.class() == PinClass::Frequency));
        for p in TractorPin::ALL {
            assert_eq!(TractorPin::parse(p.name()), Some(*p));
        }
    }

    #[test]
    fn a_cut_speed_sensor_reads_zero_and_two_shorted_read_their_mean() {
        let b = with(&[(TractorPin::OddShaftSpeed, TractorFaultKind::Open)]);
        assert_eq!(b.sensors(0.5, &IDEAL), IDEAL, "before the fault");
        let s = b.sensors(1.5, &IDEAL);
        assert_eq!(s.speed_rad_s, [200.0, 0.0, 100.0, 50.0, 20.0]);
        let b = with(&[(
            TractorPin::OddShaftSpeed,
            TractorFaultKind::PinToPin(TractorPin::EvenShaftSpeed),
        )]);
        let s = b.sensors(1.5, &IDEAL);
        assert_eq!(s.speed_rad_s[1], 125.0);
        assert_eq!(s.speed_rad_s[2], 125.0);
    }

    #[test]
    fn analog_sensors_go_to_their_rails() {
        let b = with(&[
            (
                TractorPin::Sleeve24Position,
                TractorFaultKind::ShortToBattery,
            ),
            (TractorPin::OddPressure, TractorFaultKind::Open),
        ]);
        let s = b.sensors(2.0, &IDEAL);
        // 5 V over 0.5-4.5 V for -10..10 mm: 12.5 mm; 0 V over 0-2000 kPa: -250 kPa.
        assert!((s.sleeve_mm[1] - 12.5).abs() < 1e-9, "{:?}", s.sleeve_mm);
        assert!((s.clutch_kpa[2] + 250.0).abs() < 1e-9, "{:?}", s.clutch_kpa);
        assert_eq!(s.sleeve_mm[0], -10.0);
        let b = with(&[(
            TractorPin::FwdPressure,
            TractorFaultKind::PinToPin(TractorPin::RevPressure),
        )]);
        let s = b.sensors(2.0, &IDEAL);
        assert!((s.clutch_kpa[0] - 750.0).abs() < 1e-9);
        assert!((s.clutch_kpa[1] - 750.0).abs() < 1e-9);
    }

    #[test]
    fn valves_cut_grounded_tied_to_battery_and_shorted() {
        let cmd = TractorValves {
            clutch_ma: [1400.0, 0.0, 1400.0, 300.0],
            sync_ma: [[700.0, 0.0], [0.0, 700.0], [700.0, 700.0], [0.0, 0.0]],
        };
        let b = with(&[
            (TractorPin::OddValve, TractorFaultKind::Open),
            (TractorPin::RevValve, TractorFaultKind::ShortToBattery),
            (TractorPin::Sync24BValve, TractorFaultKind::ShortToGround),
            (
                TractorPin::Sync68AValve,
                TractorFaultKind::PinToPin(TractorPin::Sync57AValve),
            ),
        ]);
        let v = b.valves(2.0, &cmd);
        assert_eq!(v.clutch_ma[2], 0.0);
        assert!((v.clutch_ma[1] - 13.5 / 8.7 * 1000.0).abs() < 1e-9);
        assert_eq!(v.clutch_ma[3], 300.0);
        assert_eq!(v.sync_ma[1], [0.0, 0.0]);
        assert_eq!(v.sync_ma[3], [700.0, 0.0]);
        assert_eq!(b.valves(0.0, &cmd), cmd);
    }

    #[test]
    fn impossible_faults_are_refused() {
        let f = |kind| TractorFault {
            pin: TractorPin::OddValve,
            kind,
            from_s: 0.0,
            until_s: f64::INFINITY,
            pattern: Pattern::Steady,
        };
        let e = TractorBox::new(
            vec![f(TractorFaultKind::PinToPin(TractorPin::OddPressure))],
            TractorWiringParams::default(),
        )
        .unwrap_err();
        assert!(e.contains("different kinds of circuit"), "{e}");
        assert!(f(TractorFaultKind::PinToPin(TractorPin::OddValve))
            .problem()
            .is_some());
    }
}
