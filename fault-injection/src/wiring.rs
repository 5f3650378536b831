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
//! Pin-to-pin shorts join pins into nets (through chains of shorts): a short to battery or
//! ground anywhere on a net reaches every pin on it; a cut wire takes only its own pin off.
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
            tft_high_rail_c: contract::tft::HIGH_RAIL_C,
            tft_low_rail_c: contract::tft::LOW_RAIL_C,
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

    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// The faults whose contact is made at `time_s`.
    pub fn acting(&self, time_s: f64) -> impl Iterator<Item = &Fault> {
        self.faults.iter().filter(move |f| f.acts_at(time_s))
    }

    /// The deciding single-pin fault on `pin` now (pin-to-pin shorts aside).
    fn own_fault(&self, pin: Pin, time_s: f64) -> Option<FaultKind> {
        self.acting(time_s)
            .filter(|f| f.pin == pin && !matches!(f.kind, FaultKind::PinToPin(_)))
            .map(|f| f.kind)
            .max_by_key(|&k| rank(k))
    }

    /// The pins shorted together with `pin` now (itself included): the net the acting
    /// pin-to-pin faults join it to, through any chain of them.
    fn net(&self, pin: Pin, time_s: f64) -> Vec<Pin> {
        let mut net = vec![pin];
        let mut grew = true;
        while grew {
            grew = false;
            for f in self.acting(time_s) {
                if let FaultKind::PinToPin(other) = f.kind {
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

    /// The net's hardest short (to battery over to ground), which every pin on it sees.
    fn net_short(&self, net: &[Pin], time_s: f64) -> Option<FaultKind> {
        net.iter()
            .filter_map(|&p| self.own_fault(p, time_s))
            .filter(|k| matches!(k, FaultKind::ShortToBattery | FaultKind::ShortToGround))
            .max_by_key(|&k| rank(k))
    }

    /// What the TCM's sensor inputs read at `time_s` for the bench's `ideal` signals.
    pub fn sensors(&self, time_s: f64, ideal: SensorSide) -> SensorSide {
        if self.faults.is_empty() {
            return ideal;
        }
        let p = &self.params;
        let ideal_speed = |pin: Pin| match pin {
            Pin::Tiss => ideal.tiss_rad_s,
            _ => ideal.toss_rad_s,
        };
        // A speed line shorted anywhere on its net, or cut itself, has no edges; lines shorted
        // together read the mean of the sensors still driving them (wired AND).
        let speed = |pin: Pin| {
            let net = self.net(pin, time_s);
            if self.net_short(&net, time_s).is_some() || self.own_fault(pin, time_s).is_some() {
                return 0.0;
            }
            let driving: Vec<f64> = net
                .iter()
                .filter(|&&q| self.own_fault(q, time_s).is_none())
                .map(|&q| ideal_speed(q))
                .collect();
            driving.iter().sum::<f64>() / driving.len().max(1) as f64
        };
        let tft = match self.own_fault(Pin::Tft, time_s) {
            Some(FaultKind::Open | FaultKind::ShortToBattery) => p.tft_high_rail_c,
            Some(FaultKind::ShortToGround) => p.tft_low_rail_c,
            _ => ideal.tft_c,
        };
        let brake = match self.own_fault(Pin::BrakeSwitch, time_s) {
            Some(FaultKind::Open | FaultKind::ShortToGround) => false,
            Some(FaultKind::ShortToBattery) => true,
            _ => ideal.brake_switch,
        };
        SensorSide {
            tiss_rad_s: speed(Pin::Tiss),
            toss_rad_s: speed(Pin::Toss),
            tft_c: tft,
            brake_switch: brake,
        }
    }

    /// What the coils carry and the drivers' feedback reads at `time_s` for the TCM's
    /// `commanded_a` currents. Outputs shorted together share one node: a short to battery
    /// or ground anywhere on it reaches every coil on it; otherwise the node follows the
    /// hardest-driving driver. A cut wire takes only its own coil off the node.
    pub fn coils(&self, time_s: f64, commanded_a: &[f64; SOLENOIDS]) -> CoilSide {
        if self.faults.is_empty() {
            return CoilSide {
                coil_a: *commanded_a,
                sense_a: *commanded_a,
            };
        }
        let mut coil = *commanded_a;
        for pin in Pin::ALL
            .into_iter()
            .filter(|p| p.class() == PinClass::Solenoid)
        {
            let i = pin.solenoid_index().expect("a solenoid pin");
            let net = self.net(pin, time_s);
            coil[i] = if self.own_fault(pin, time_s) == Some(FaultKind::Open) {
                0.0
            } else {
                match self.net_short(&net, time_s) {
                    Some(FaultKind::ShortToBattery) => self.params.battery_v / self.params.coil_ohm,
                    Some(_) => 0.0,
                    None => net
                        .iter()
                        .filter_map(|q| q.solenoid_index())
                        .map(|j| commanded_a[j])
                        .fold(0.0, f64::max),
                }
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
    fn a_short_on_a_net_reaches_every_pin_shorted_to_it() {
        let f = |pin, kind| Fault {
            pin,
            kind,
            from_s: 0.0,
            until_s: 10.0,
            pattern: Pattern::Steady,
        };
        let p = WiringParams::default();
        let sensors = BreakoutBox::new(
            vec![
                f(Pin::Tiss, FaultKind::PinToPin(Pin::Toss)),
                f(Pin::Tiss, FaultKind::ShortToGround),
            ],
            p,
        )
        .unwrap()
        .sensors(1.0, IDEAL);
        assert_eq!((sensors.tiss_rad_s, sensors.toss_rad_s), (0.0, 0.0));
        let cut = BreakoutBox::new(
            vec![
                f(Pin::Tiss, FaultKind::PinToPin(Pin::Toss)),
                f(Pin::Tiss, FaultKind::Open),
            ],
            p,
        )
        .unwrap()
        .sensors(1.0, IDEAL);
        assert_eq!(
            (cut.tiss_rad_s, cut.toss_rad_s),
            (0.0, 100.0),
            "only TOSS drives"
        );
        let cmd = [0.1, 0.2, 0.3, 0.9, 0.0, 0.0];
        // A chain UD - OD - 3-5-R with OD shorted to battery: all three at battery current.
        let chain = BreakoutBox::new(
            vec![
                f(Pin::SolUd, FaultKind::PinToPin(Pin::SolOd)),
                f(Pin::SolOd, FaultKind::PinToPin(Pin::SolC35r)),
                f(Pin::SolOd, FaultKind::ShortToBattery),
            ],
            p,
        )
        .unwrap()
        .coils(1.0, &cmd);
        let bat = p.battery_v / p.coil_ohm;
        assert_eq!(
            (chain.coil_a[0], chain.coil_a[1], chain.coil_a[3]),
            (bat, bat, bat)
        );
        assert_eq!(chain.coil_a[2], 0.3, "2-6 is not on the net");
        // The chain without the short: every coil on it at the hardest command.
        let plain = BreakoutBox::new(
            vec![
                f(Pin::SolUd, FaultKind::PinToPin(Pin::SolOd)),
                f(Pin::SolC35r, FaultKind::PinToPin(Pin::SolOd)),
            ],
            p,
        )
        .unwrap()
        .coils(1.0, &cmd);
        assert_eq!(
            (plain.coil_a[0], plain.coil_a[1], plain.coil_a[3]),
            (0.9, 0.9, 0.9)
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
