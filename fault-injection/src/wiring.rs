//! What the TCM's pins read and what the solenoid coils carry with the faults acting at a
//! given time. The circuits:
//!
//! - Speed sensors (open-collector, pulled up in the TCM): cut, grounded or tied to battery
//!   the line has no edges and the TCM reads zero. Two sensor lines shorted together form a
//!   wired AND: the TCM counts edges of both, about the mean of the two speeds, on each.
//! - Fluid temperature (NTC thermistor, pull-up to the 5 V reference): cut or tied to
//!   battery the input sits at the high rail, beyond the sensor's cold end; grounded, at the
//!   low rail, beyond its hot end. The rails are given as temperatures off the sensor's
//!   curve ([`WiringParams::tft_high_rail_c`], [`WiringParams::tft_low_rail_c`]) so that a
//!   bench encoding temperature as ADC counts carries them.
//! - Brake switch (closed to battery, pulled down): cut or grounded it reads open (off),
//!   tied to battery closed (on).
//! - Solenoids (high-side driver, coil to ground, current measured in the coil's return): cut,
//!   no current; the output grounded, the driver's over-current protection switches off and
//!   no current flows in the coil; tied to battery the coil carries battery voltage over its
//!   resistance whatever the TCM commands; two outputs shorted together feed both coils from
//!   whichever driver drives harder, so both carry the larger command.
//!
//! The TCM's current feedback is what its return sense measures: the coil current.

use serde::Serialize;

use crate::fault::{Fault, FaultKind};
use crate::pin::{Pin, PinClass};

/// Solenoid outputs, in the TCM's order (UD, OD, 2-6, 3-5-R, LR, TCC).
pub const SOLENOIDS: usize = 6;

/// Electrical values of the box and the circuits it reaches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WiringParams {
    /// Battery (supply) voltage, V.
    pub battery_v: f64,
    /// Solenoid coil resistance, ohm.
    pub coil_ohm: f64,
    /// Fluid temperature the TCM reads at the input's high rail (cut, or shorted to
    /// battery): colder than the sensor's curve reaches, deg C.
    pub tft_high_rail_c: f64,
    /// ... at the low rail (shorted to ground): hotter than the curve reaches, deg C.
    pub tft_low_rail_c: f64,
}

impl Default for WiringParams {
    fn default() -> Self {
        WiringParams {
            battery_v: 13.5,
            coil_ohm: 5.3,
            tft_high_rail_c: -50.0,
            tft_low_rail_c: 160.0,
        }
    }
}

/// The sensor signals at the bench's side of the box, or as the TCM reads them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorSide {
    pub tiss_rad_s: f64,
    pub toss_rad_s: f64,
    pub tft_c: f64,
    pub brake_switch: bool,
}

/// The solenoid side after the box: what each coil carries (to the plant's hydraulics) and
/// what each driver's current feedback reads (to the TCM).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoilSide {
    pub coil_a: [f64; SOLENOIDS],
    pub sense_a: [f64; SOLENOIDS],
}

/// The box with its faults.
#[derive(Debug, Clone, Default)]
pub struct BreakoutBox {
    faults: Vec<Fault>,
    params: WiringParams,
}

/// The fault that decides a pin when several act on it: a short to battery over a short to
/// ground over a cut over a short to another pin.
fn rank(k: FaultKind) -> u8 {
    match k {
        FaultKind::ShortToBattery => 3,
        FaultKind::ShortToGround => 2,
        FaultKind::Open => 1,
        FaultKind::PinToPin(_) => 0,
    }
}

impl BreakoutBox {
    /// A box with `faults`; an impossible fault is an error naming it.
    pub fn new(faults: Vec<Fault>, params: WiringParams) -> Result<BreakoutBox, String> {
        for (i, f) in faults.iter().enumerate() {
            if let Some(p) = f.problem() {
                return Err(format!("fault {} on `{}`: {p}", i + 1, f.pin.name()));
            }
        }
        Ok(BreakoutBox { faults, params })
    }

    /// Whether any fault is on the box at all.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// The faults whose contact is made at `time_s`.
    pub fn acting(&self, time_s: f64) -> impl Iterator<Item = &Fault> {
        self.faults.iter().filter(move |f| f.acts_at(time_s))
    }

    /// The deciding single-pin fault on `pin` now, and the pins it is shorted to.
    fn on(&self, pin: Pin, time_s: f64) -> (Option<FaultKind>, Vec<Pin>) {
        let mut worst: Option<FaultKind> = None;
        let mut shorted = Vec::new();
        for f in self.acting(time_s) {
            let kind = if f.pin == pin {
                f.kind
            } else if f.kind == FaultKind::PinToPin(pin) {
                FaultKind::PinToPin(f.pin)
            } else {
                continue;
            };
            if let FaultKind::PinToPin(other) = kind {
                shorted.push(other);
            } else if worst.is_none_or(|w| rank(kind) > rank(w)) {
                worst = Some(kind);
            }
        }
        (worst, shorted)
    }

    /// What the TCM's sensor inputs read at `time_s` for the bench's `ideal` signals.
    pub fn sensors(&self, time_s: f64, ideal: SensorSide) -> SensorSide {
        if self.faults.is_empty() {
            return ideal;
        }
        let p = &self.params;
        let speed = |pin: Pin, own: f64, other: f64| match self.on(pin, time_s) {
            (Some(_), _) => 0.0,
            (None, shorted) if !shorted.is_empty() => 0.5 * (own + other),
            _ => own,
        };
        let tft = match self.on(Pin::Tft, time_s).0 {
            Some(FaultKind::Open | FaultKind::ShortToBattery) => p.tft_high_rail_c,
            Some(FaultKind::ShortToGround) => p.tft_low_rail_c,
            _ => ideal.tft_c,
        };
        let brake = match self.on(Pin::BrakeSwitch, time_s).0 {
            Some(FaultKind::Open | FaultKind::ShortToGround) => false,
            Some(FaultKind::ShortToBattery) => true,
            _ => ideal.brake_switch,
        };
        SensorSide {
            tiss_rad_s: speed(Pin::Tiss, ideal.tiss_rad_s, ideal.toss_rad_s),
            toss_rad_s: speed(Pin::Toss, ideal.toss_rad_s, ideal.tiss_rad_s),
            tft_c: tft,
            brake_switch: brake,
        }
    }

    /// What the coils carry and the drivers' feedback reads at `time_s` for the TCM's
    /// `commanded_a` currents.
    pub fn coils(&self, time_s: f64, commanded_a: &[f64; SOLENOIDS]) -> CoilSide {
        if self.faults.is_empty() {
            return CoilSide {
                coil_a: *commanded_a,
                sense_a: *commanded_a,
            };
        }
        let solenoid_pins = Pin::ALL
            .map(|p| p)
            .into_iter()
            .filter(|p| p.class() == PinClass::Solenoid);
        let mut coil = *commanded_a;
        for pin in solenoid_pins {
            let i = pin.solenoid_index().expect("a solenoid pin");
            let (worst, shorted) = self.on(pin, time_s);
            coil[i] = match worst {
                Some(FaultKind::Open | FaultKind::ShortToGround) => 0.0,
                Some(FaultKind::ShortToBattery) => self.params.battery_v / self.params.coil_ohm,
                _ => shorted
                    .iter()
                    .filter_map(|o| o.solenoid_index())
                    .map(|j| commanded_a[j])
                    .fold(commanded_a[i], f64::max),
            };
        }
        CoilSide {
            coil_a: coil,
            sense_a: coil,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fault::Pattern;

    fn with(pin: Pin, kind: FaultKind) -> BreakoutBox {
        BreakoutBox::new(
            vec![Fault {
                pin,
                kind,
                from_s: 1.0,
                until_s: f64::INFINITY,
                pattern: Pattern::Steady,
            }],
            WiringParams::default(),
        )
        .unwrap()
    }

    const IDEAL: SensorSide = SensorSide {
        tiss_rad_s: 200.0,
        toss_rad_s: 100.0,
        tft_c: 80.0,
        brake_switch: false,
    };

    #[test]
    fn speed_sensor_faults() {
        for k in [
            FaultKind::Open,
            FaultKind::ShortToGround,
            FaultKind::ShortToBattery,
        ] {
            let b = with(Pin::Tiss, k);
            assert_eq!(b.sensors(0.5, IDEAL), IDEAL, "not yet");
            let s = b.sensors(1.5, IDEAL);
            assert_eq!((s.tiss_rad_s, s.toss_rad_s), (0.0, 100.0), "{k:?}");
        }
        let s = with(Pin::Toss, FaultKind::PinToPin(Pin::Tiss)).sensors(2.0, IDEAL);
        assert_eq!((s.tiss_rad_s, s.toss_rad_s), (150.0, 150.0));
    }

    #[test]
    fn thermistor_and_switch_faults() {
        let p = WiringParams::default();
        assert_eq!(
            with(Pin::Tft, FaultKind::Open).sensors(2.0, IDEAL).tft_c,
            p.tft_high_rail_c
        );
        assert_eq!(
            with(Pin::Tft, FaultKind::ShortToBattery)
                .sensors(2.0, IDEAL)
                .tft_c,
            p.tft_high_rail_c
        );
        assert_eq!(
            with(Pin::Tft, FaultKind::ShortToGround)
                .sensors(2.0, IDEAL)
                .tft_c,
            p.tft_low_rail_c
        );
        assert!(
            with(Pin::BrakeSwitch, FaultKind::ShortToBattery)
                .sensors(2.0, IDEAL)
                .brake_switch
        );
        let pressed = SensorSide {
            brake_switch: true,
            ..IDEAL
        };
        assert!(
            !with(Pin::BrakeSwitch, FaultKind::Open)
                .sensors(2.0, pressed)
                .brake_switch
        );
    }

    #[test]
    fn solenoid_faults_reach_coil_and_feedback() {
        let cmd = [0.2, 0.0, 0.9, 0.5, 0.0, 0.3];
        let c = with(Pin::SolB26, FaultKind::Open).coils(2.0, &cmd);
        assert_eq!((c.coil_a[2], c.sense_a[2], c.coil_a[0]), (0.0, 0.0, 0.2));
        assert_eq!(
            with(Pin::SolB26, FaultKind::ShortToGround)
                .coils(2.0, &cmd)
                .coil_a[2],
            0.0
        );
        let bat = with(Pin::SolOd, FaultKind::ShortToBattery).coils(2.0, &cmd);
        assert!((bat.coil_a[1] - 13.5 / 5.3).abs() < 1e-12 && bat.sense_a[1] == bat.coil_a[1]);
        let pair = with(Pin::SolUd, FaultKind::PinToPin(Pin::SolC35r)).coils(2.0, &cmd);
        assert_eq!((pair.coil_a[0], pair.coil_a[3]), (0.5, 0.5));
        assert_eq!(
            with(Pin::SolUd, FaultKind::Open).coils(0.5, &cmd).coil_a,
            cmd
        );
    }

    #[test]
    fn the_harder_fault_decides_and_bad_faults_are_refused() {
        let f = |kind| Fault {
            pin: Pin::SolLr,
            kind,
            from_s: 0.0,
            until_s: 10.0,
            pattern: Pattern::Steady,
        };
        let b = BreakoutBox::new(
            vec![f(FaultKind::Open), f(FaultKind::ShortToBattery)],
            WiringParams::default(),
        )
        .unwrap();
        assert!(b.coils(1.0, &[0.0; 6]).coil_a[4] > 2.0);
        let e = BreakoutBox::new(
            vec![f(FaultKind::PinToPin(Pin::Tft))],
            WiringParams::default(),
        )
        .unwrap_err();
        assert!(e.starts_with("fault 1 on `sol_lr`: pin_to_pin"), "{e}");
    }
}
