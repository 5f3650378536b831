//! The bench I/O over frames, both ways, as the signal map lays it out: the bench encodes the
//! TCM's inputs and the lockstep SYNC and decodes the TCM's outputs; a TCM behind the bus does
//! the mirror image. Protected messages get their rolling counter and CRC on the way out; the
//! receiving link checks them with `can_protocol::e2e::Protection` as frames arrive.

use std::collections::{HashMap, HashSet};

use contract::io::{Lever, ShiftPhase, TcmInputs, TcmOutputs, SOLENOID_COUNT};

use can_protocol::database::{DbcError, MessageDef, Mux};
use can_protocol::e2e::E2eError;
use can_protocol::frame::CanFrame;

use super::signal_map::{SignalMap, Target};

/// Why bench I/O could not be put into frames or read out of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    #[error(transparent)]
    Dbc(#[from] DbcError),
    #[error("{0}: frame out of range")]
    OutOfRange(String),
    #[error("no {0} frame received")]
    Missing(String),
    #[error("{message}: {got} bytes, expected {expected}")]
    Short {
        message: String,
        got: usize,
        expected: usize,
    },
    /// A protected message whose counter or CRC is wrong.
    #[error("{message} from the TCM: {error}")]
    E2e { message: String, error: E2eError },
    #[error("the signal map has no [reset] message")]
    NoReset,
    #[error(
        "the signal map has no [sync] message: lockstep needs the bench's SYNC (a TCM that runs \
         free on its own messages is run with --realtime)"
    )]
    NoSync,
}

impl From<FrameError> for crate::link::LinkError {
    fn from(e: FrameError) -> Self {
        crate::link::LinkError::Protocol(e.to_string())
    }
}

/// The latest frame of every identifier seen.
pub type Latest = HashMap<(u32, bool), CanFrame>;

/// Encodes whole messages with rolling counters.
#[derive(Debug, Default)]
pub struct Encoder {
    counters: HashMap<String, u8>,
}

impl Encoder {
    /// Encodes `msg` with the given values; signals not given are zero, counter and CRC are
    /// filled in for protected messages.
    fn frame(
        &mut self,
        map: &SignalMap,
        msg: &MessageDef,
        given: &[(&str, f64)],
    ) -> Result<CanFrame, FrameError> {
        let values: Vec<(&str, f64)> = msg
            .signals
            .iter()
            .filter(|s| s.mux == Mux::Plain)
            .map(|s| {
                let v = given
                    .iter()
                    .find(|(n, _)| *n == s.name)
                    .map_or(0.0, |(_, v)| *v);
                (s.name.as_str(), v)
            })
            .collect();
        let mut data = msg.encode(&values)?;
        if let Some(p) = map.protection(msg) {
            let c = self.counters.entry(msg.name.clone()).or_insert(0);
            p.protect(&mut data, *c);
            *c = ((u16::from(*c) + 1) % p.counter_modulus()) as u8;
        }
        CanFrame::for_message(msg.id, msg.extended, &data)
            .ok_or_else(|| FrameError::OutOfRange(msg.name.clone()))
    }

    /// Frames for every message holding the targets, one per message.
    fn frames(
        &mut self,
        map: &SignalMap,
        values: &[(&Target, f64)],
    ) -> Result<Vec<CanFrame>, FrameError> {
        self.frames_due(map, values, &|_| true)
    }

    /// [`Self::frames`] for the messages `due` says are due (a message not sent does not
    /// count its rolling counter on).
    fn frames_due(
        &mut self,
        map: &SignalMap,
        values: &[(&Target, f64)],
        due: &dyn Fn(&MessageDef) -> bool,
    ) -> Result<Vec<CanFrame>, FrameError> {
        let mut names: Vec<&str> = values
            .iter()
            .map(|(t, _)| t.message.as_str())
            .filter(|name| due(map.db.message(name).expect("validated")))
            .collect();
        names.sort_unstable();
        names.dedup();
        let mut out = Vec::new();
        for name in names {
            let given: Vec<(&str, f64)> = values
                .iter()
                .filter(|(t, _)| t.message == name)
                .map(|(t, v)| (t.signal.as_str(), t.unit.to_dbc(*v)))
                .collect();
            out.push(self.frame(map, map.db.message(name).expect("validated"), &given)?);
        }
        Ok(out)
    }

    /// The bench's frames for the TCM's inputs, every message.
    pub fn inputs(
        &mut self,
        map: &SignalMap,
        inp: &TcmInputs,
    ) -> Result<Vec<CanFrame>, FrameError> {
        self.inputs_due(map, inp, &|_| true)
    }

    /// The bench's frames for the TCM's inputs of the messages `due` says are due (each at
    /// its DBC cycle time, [`due_at_task`]).
    pub fn inputs_due(
        &mut self,
        map: &SignalMap,
        inp: &TcmInputs,
        due: &dyn Fn(&MessageDef) -> bool,
    ) -> Result<Vec<CanFrame>, FrameError> {
        let i = &map.inputs;
        let lever = i.lever_codes[lever_index(inp.lever)];
        let tft_counts = i.tft_sensor.counts_for(inp.tft_c).round();
        let mut values = vec![
            (&i.tiss, inp.tiss_rad_s),
            (&i.toss, inp.toss_rad_s),
            (&i.engine_speed, inp.engine_rad_s.max(0.0)),
            (&i.engine_torque, inp.engine_torque_nm),
            (&i.throttle, inp.throttle_frac),
            (&i.brake_switch, f64::from(u8::from(inp.brake_switch))),
            (&i.lever, lever),
            (&i.tft, tft_counts),
        ];
        if let Some(sense) = &i.solenoid_sense {
            values.extend(sense.iter().zip(inp.solenoid_sense_a));
        }
        self.frames_due(map, &values, due)
    }

    /// The lockstep SYNC frame for step `step`.
    pub fn sync(&mut self, map: &SignalMap, step: u64) -> Result<CanFrame, FrameError> {
        let wrapped = (step % 65536) as f64;
        let sync = map.sync.as_ref().ok_or(FrameError::NoSync)?;
        Ok(self.frames(map, &[(sync, wrapped)])?.remove(0))
    }

    /// The bench's reset frame: the reference TCM restarts in `lever` and `gear`.
    pub fn reset(
        &mut self,
        map: &SignalMap,
        lever: Lever,
        gear: i8,
    ) -> Result<CanFrame, FrameError> {
        let (l, g) = map.reset.as_ref().ok_or(FrameError::NoReset)?;
        let code = map.inputs.lever_codes[lever_index(lever)];
        Ok(self
            .frames(map, &[(l, code), (g, f64::from(gear))])?
            .remove(0))
    }

    /// A TCM's frames for its outputs.
    pub fn outputs(
        &mut self,
        map: &SignalMap,
        out: &TcmOutputs,
    ) -> Result<Vec<CanFrame>, FrameError> {
        let o = &map.outputs;
        let mut values: Vec<(&Target, f64)> = o
            .currents
            .iter()
            .zip(out.solenoid_current_a.iter())
            .map(|(t, a)| (t, *a))
            .collect();
        values.extend([
            (&o.gear_cmd, f64::from(out.gear_cmd)),
            (&o.gear, f64::from(out.gear)),
            (&o.phase, out.phase as u8 as f64),
            (&o.shift_begin, f64::from(u8::from(out.shift_begin))),
            (&o.syr, f64::from(u8::from(out.syr))),
            (&o.shift_finish, f64::from(u8::from(out.shift_finish))),
        ]);
        if let Some(t) = &o.dtc_bits {
            values.push((t, f64::from(out.dtc_bits)));
        }
        if let Some(t) = &o.limp_home {
            values.push((t, f64::from(u8::from(out.limp_home))));
        }
        if let Some(t) = &o.engine_torque_reduction {
            values.push((t, out.engine_torque_reduction_nm));
        }
        self.frames(map, &values)
    }
}

/// Whether `msg` is due at task `task` (0 the first) of a TCM running every `period_s`: a
/// message with a DBC cycle time goes every cycle (rounded to whole tasks, at least one), one
/// without goes every task. Task 0 sends every message.
pub fn due_at_task(msg: &MessageDef, task: u64, period_s: f64) -> bool {
    match msg.cycle_ms {
        Some(ms) if ms > 0 => {
            let every = (ms as f64 / 1000.0 / period_s).round().max(1.0) as u64;
            task % every == 0
        }
        _ => true,
    }
}

fn lever_index(l: Lever) -> usize {
    match l {
        Lever::Park => 0,
        Lever::Reverse => 1,
        Lever::Neutral => 2,
        Lever::Drive => 3,
        Lever::Low => 4,
    }
}

/// A target's value in SI from the latest frames.
fn value(map: &SignalMap, latest: &Latest, t: &Target) -> Result<f64, FrameError> {
    let msg = map.message(t);
    let frame = latest
        .get(&(msg.id, msg.extended))
        .ok_or_else(|| FrameError::Missing(msg.name.clone()))?;
    let sig = msg
        .signals
        .iter()
        .find(|s| s.name == t.signal)
        .expect("validated");
    if frame.data().len() < msg.len {
        return Err(FrameError::Short {
            message: msg.name.clone(),
            got: frame.data().len(),
            expected: msg.len,
        });
    }
    Ok(t.unit.to_si(sig.layout.decode(frame.data())))
}

/// The TCM's outputs from the latest TCM frames (the bench side).
/// The messages that carry the TCM's outputs, as (id, extended).
pub fn output_messages(map: &SignalMap) -> HashSet<(u32, bool)> {
    map.outputs
        .currents
        .iter()
        .chain([&map.outputs.gear_cmd, &map.outputs.gear, &map.outputs.phase])
        .chain(map.outputs.dtc_bits.iter())
        .chain(map.outputs.limp_home.iter())
        .chain(map.outputs.engine_torque_reduction.iter())
        .map(|t| {
            let m = map.message(t);
            (m.id, m.extended)
        })
        .collect()
}

/// Checks the rolling counter and CRC of a frame from the TCM against its message's last
/// counter (`None`: any counter starts the count). Returns the counter to remember, or `None`
/// for a message without protection.
pub fn check_from_tcm(
    map: &SignalMap,
    frame: &CanFrame,
    prev: Option<u8>,
) -> Result<Option<u8>, FrameError> {
    let Some(msg) = map.db.message_by_id(frame.id(), frame.is_extended()) else {
        return Ok(None);
    };
    let Some(p) = map.protection(msg) else {
        return Ok(None);
    };
    p.check(frame.data(), prev)
        .map(Some)
        .map_err(|error| FrameError::E2e {
            message: msg.name.clone(),
            error,
        })
}

pub fn decode_outputs(map: &SignalMap, latest: &Latest) -> Result<TcmOutputs, FrameError> {
    let o = &map.outputs;
    let mut current = [0.0; SOLENOID_COUNT];
    for (c, t) in current.iter_mut().zip(&o.currents) {
        *c = value(map, latest, t)?;
    }
    let flag = |t: &Target| -> Result<bool, FrameError> { Ok(value(map, latest, t)? >= 0.5) };
    let phase = match value(map, latest, &o.phase)?.round() as i64 {
        1 => ShiftPhase::Fill,
        2 => ShiftPhase::Torque,
        3 => ShiftPhase::Inertia,
        4 => ShiftPhase::End,
        _ => ShiftPhase::None,
    };
    Ok(TcmOutputs {
        solenoid_current_a: current,
        gear_cmd: value(map, latest, &o.gear_cmd)?.round() as i8,
        gear: value(map, latest, &o.gear)?.round() as i8,
        phase,
        shift_begin: flag(&o.shift_begin)?,
        syr: flag(&o.syr)?,
        shift_finish: flag(&o.shift_finish)?,
        dtc_bits: match &o.dtc_bits {
            Some(t) => value(map, latest, t)?.round() as u32,
            None => 0,
        },
        limp_home: match &o.limp_home {
            Some(t) => flag(t)?,
            None => false,
        },
        engine_torque_reduction_nm: match &o.engine_torque_reduction {
            Some(t) => value(map, latest, t)?.max(0.0),
            None => 0.0,
        },
    })
}

fn lever_from_code(map: &SignalMap, code: f64) -> Lever {
    match map
        .inputs
        .lever_codes
        .iter()
        .position(|c| (c - code).abs() < 0.5)
    {
        Some(0) => Lever::Park,
        Some(1) => Lever::Reverse,
        Some(3) => Lever::Drive,
        Some(4) => Lever::Low,
        _ => Lever::Neutral,
    }
}

/// The lever and gear of a reset frame, if `frame` is the map's reset message.
pub fn decode_reset(map: &SignalMap, frame: &CanFrame) -> Option<(Lever, i8)> {
    let (l, g) = map.reset.as_ref()?;
    let msg = map.message(l);
    if (frame.id(), frame.is_extended()) != (msg.id, msg.extended) || frame.data().len() < msg.len {
        return None;
    }
    let get = |t: &Target| {
        msg.signals
            .iter()
            .find(|s| s.name == t.signal)
            .map(|s| s.layout.decode(frame.data()))
    };
    Some((lever_from_code(map, get(l)?), get(g)?.round() as i8))
}

/// Whether `frame` is the map's SYNC message, and its step.
pub fn decode_sync(map: &SignalMap, frame: &CanFrame) -> Option<u64> {
    let sync = map.sync.as_ref()?;
    let msg = map.message(sync);
    if (frame.id(), frame.is_extended()) != (msg.id, msg.extended) || frame.data().len() < msg.len {
        return None;
    }
    let sig = msg.signals.iter().find(|s| s.name == sync.signal)?;
    Some(sig.layout.decode(frame.data()) as u64)
}

/// The TCM's inputs from the latest bench frames (the TCM side).
pub fn decode_inputs(map: &SignalMap, latest: &Latest) -> Result<TcmInputs, FrameError> {
    let i = &map.inputs;
    let lever = lever_from_code(map, value(map, latest, &i.lever)?);
    Ok(TcmInputs {
        tiss_rad_s: value(map, latest, &i.tiss)?,
        toss_rad_s: value(map, latest, &i.toss)?,
        throttle_frac: value(map, latest, &i.throttle)?,
        brake_switch: value(map, latest, &i.brake_switch)? >= 0.5,
        lever,
        tft_c: i.tft_sensor.temp_for(value(map, latest, &i.tft)?),
        engine_rad_s: value(map, latest, &i.engine_speed)?,
        engine_torque_nm: value(map, latest, &i.engine_torque)?,
        // Without feedback on the bus the solenoid monitors have nothing to compare (NaN
        // never compares as a fault).
        solenoid_sense_a: match &i.solenoid_sense {
            Some(sense) => {
                let mut a = [0.0; SOLENOID_COUNT];
                for (v, t) in a.iter_mut().zip(sense) {
                    *v = value(map, latest, t)?;
                }
                a
            }
            None => [f64::NAN; SOLENOID_COUNT],
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> SignalMap {
        super::super::defaults::signal_map()
    }

    fn latest(frames: Vec<CanFrame>) -> Latest {
        frames
            .into_iter()
            .map(|f| ((f.id(), f.is_extended()), f))
            .collect()
    }

    #[test]
    fn inputs_survive_the_trip_within_the_signals_resolution() {
        let map = map();
        let inp = TcmInputs {
            tiss_rad_s: 251.3,
            toss_rad_s: -12.1,
            throttle_frac: 0.3,
            brake_switch: true,
            lever: Lever::Low,
            tft_c: 83.2,
            engine_rad_s: 260.0,
            engine_torque_nm: -41.7,
            solenoid_sense_a: [0.0, 0.8504, 2.547, 0.1, 0.0, 0.333],
        };
        let mut enc = Encoder::default();
        let frames = enc.inputs(&map, &inp).unwrap();
        assert_eq!(frames.len(), 5, "five input messages");
        let back = decode_inputs(&map, &latest(frames)).unwrap();
        let rpm = std::f64::consts::PI / 30.0;
        assert!((back.tiss_rad_s - inp.tiss_rad_s).abs() <= 0.25 * rpm);
        assert!((back.toss_rad_s - inp.toss_rad_s).abs() <= 0.25 * rpm);
        assert!((back.engine_rad_s - inp.engine_rad_s).abs() <= 0.125 * rpm);
        assert!((back.engine_torque_nm - inp.engine_torque_nm).abs() <= 0.05 + 1e-9);
        assert!((back.throttle_frac - inp.throttle_frac).abs() <= 0.002);
        assert!((back.tft_c - inp.tft_c).abs() < 0.1, "{}", back.tft_c);
        assert_eq!((back.brake_switch, back.lever), (true, Lever::Low));
        for (a, b) in back.solenoid_sense_a.iter().zip(inp.solenoid_sense_a) {
            assert!((a - b).abs() <= 0.0005 + 1e-12, "{a} vs {b}");
        }
        // The fluid temperature input's rails (a cut or grounded thermistor) survive too.
        for rail in [-50.0, 160.0] {
            let frames = enc.inputs(&map, &TcmInputs { tft_c: rail, ..inp }).unwrap();
            let back = decode_inputs(&map, &latest(frames)).unwrap();
            assert!((back.tft_c - rail).abs() < 0.5, "{rail} -> {}", back.tft_c);
        }
    }

    #[test]
    fn outputs_survive_the_trip_and_counters_roll() {
        let map = map();
        let out = TcmOutputs {
            solenoid_current_a: [0.097, 0.85, 0.0, 0.12025, 0.05, 0.4],
            gear_cmd: -1,
            gear: 0,
            phase: ShiftPhase::Inertia,
            shift_begin: true,
            syr: false,
            shift_finish: true,
            dtc_bits: 0b1_0000_0000_0010_0001,
            limp_home: true,
            engine_torque_reduction_nm: 187.3,
        };
        let mut enc = Encoder::default();
        let first = enc.outputs(&map, &out).unwrap();
        let back = decode_outputs(&map, &latest(first.clone())).unwrap();
        for (a, b) in back
            .solenoid_current_a
            .iter()
            .zip(out.solenoid_current_a.iter())
        {
            assert!((a - b).abs() <= 0.000125 + 1e-12, "{a} vs {b}");
        }
        assert_eq!(
            (back.gear_cmd, back.gear, back.phase),
            (-1, 0, ShiftPhase::Inertia)
        );
        assert_eq!(
            (back.shift_begin, back.syr, back.shift_finish),
            (true, false, true)
        );
        assert_eq!((back.dtc_bits, back.limp_home), (out.dtc_bits, true));
        // The torque intervention at the signal's 0.25 N m resolution.
        assert!(
            (back.engine_torque_reduction_nm - 187.3).abs() <= 0.125 + 1e-9,
            "{}",
            back.engine_torque_reduction_nm
        );
        // Each protected message's counter advances and its CRC checks out.
        let second = enc.outputs(&map, &out).unwrap();
        for (a, b) in first.iter().zip(second.iter()) {
            let msg = map.db.message_by_id(a.id(), a.is_extended()).unwrap();
            let p = map.protection(msg).unwrap();
            let c = p.check(a.data(), None).unwrap();
            assert_eq!(p.check(b.data(), Some(c)), Ok((c + 1) & 0x0F));
        }
    }

    #[test]
    fn a_missing_message_is_an_error_naming_it() {
        let map = map();
        let err = decode_outputs(&map, &Latest::new()).unwrap_err();
        assert_eq!(err, FrameError::Missing("TCM_SolenoidsA".into()));
        let mut enc = Encoder::default();
        let sync = enc.sync(&map, 70_000).unwrap();
        assert_eq!(sync.id(), 16);
        assert_eq!(
            u16::from_le_bytes([sync.data()[0], sync.data()[1]]),
            (70_000 % 65536) as u16
        );
    }
}
