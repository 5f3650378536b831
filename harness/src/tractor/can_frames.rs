//! The tractor TCU's signals as CAN frames, through a tractor signal map
//! ([`super::signal_map`]; the bench's own over the built-in `harness/data/can/tractor.dbc`
//! unless the user names another): the bench's inputs to the TCU (shaft speeds, sleeve
//! positions, clutch pressures, then the message that starts the task, with the driver's
//! inputs in the bench's map) and the TCU's outputs (clutch and synchronizer valve currents,
//! then the message with the task it answers), both ways: the bench's side and the TCU
//! process's. A value beyond its signal's range is sent at the range's end, as a sensor's
//! CAN signal saturates.

use std::collections::HashMap;
use std::sync::Arc;

use can_protocol::database::MessageDef;
use can_protocol::frame::CanFrame;
use contract::tractor::{Shuttle, TcuInputs, TcuOutputs, TractorPhase};

use super::signal_map::{Direction, TractorSignalMap};

/// The tractor TCU's frames as a signal map lays them out.
#[derive(Debug, Clone)]
pub struct TractorDbc {
    map: Arc<TractorSignalMap>,
}

/// The latest frame of each message, by identifier.
pub type LatestFrames = HashMap<u32, CanFrame>;

/// The numbers the bench gives its tasks: 0 first (the TCU's power cycle), then 1..=65535,
/// wrapping to 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TaskNumbers(u16);

impl TaskNumbers {
    /// This task's number; the next call gives the next one's.
    pub fn next_task(&mut self) -> u16 {
        let task = self.0;
        self.0 = self.0.checked_add(1).unwrap_or(1);
        task
    }
}

/// The index a choice's code stands for when it has none (range: none).
const NO_CHOICE: f64 = f64::NAN;

/// A direction's frames for `values` (bench units, in its signals' order; a choice as the
/// index of its name).
fn encode(dir: &Direction, values: &[f64]) -> Result<Vec<CanFrame>, String> {
    dir.messages
        .iter()
        .enumerate()
        .map(|(mi, m)| {
            let signals: Vec<(&str, f64)> = dir
                .routes
                .iter()
                .zip(values)
                .filter(|(r, _)| r.message == mi)
                .map(|(r, &v)| {
                    let raw = if r.codes.is_empty() {
                        v * r.per_bench
                    } else {
                        // A choice past its names (none) is its last code.
                        let k = if v.is_finite() {
                            v as usize
                        } else {
                            usize::MAX
                        };
                        r.codes[k.min(r.codes.len() - 1)]
                    };
                    let v = r.range.map_or(raw, |(lo, hi)| raw.clamp(lo, hi));
                    (r.signal.as_str(), v)
                })
                .collect();
            frame(m, &signals)
        })
        .collect()
}

/// A direction's values (bench units; a choice as its name's index, NaN for a code it
/// lacks) from the latest frames and `last`, the frame of its last message.
fn decode(dir: &Direction, latest: &LatestFrames, last: &CanFrame) -> Result<Vec<f64>, String> {
    let last_index = dir.messages.len() - 1;
    let mut decoded: Vec<Option<HashMap<String, f64>>> = vec![None; dir.messages.len()];
    decoded[last_index] = Some(values(&dir.messages[last_index], last)?);
    for (mi, m) in dir.messages.iter().enumerate().take(last_index) {
        let f = latest
            .get(&m.id)
            .ok_or_else(|| format!("no {} before {}", m.name, dir.messages[last_index].name))?;
        decoded[mi] = Some(values(m, f)?);
    }
    Ok(routed(dir, &decoded))
}

/// The values of the signals `frame` carries (NaN for the others), when it is one of the
/// direction's messages.
fn decode_one(dir: &Direction, frame: &CanFrame) -> Result<Option<Vec<f64>>, String> {
    let Some(mi) = dir.messages.iter().position(|m| m.id == frame.id()) else {
        return Ok(None);
    };
    let mut decoded: Vec<Option<HashMap<String, f64>>> = vec![None; dir.messages.len()];
    decoded[mi] = Some(values(&dir.messages[mi], frame)?);
    Ok(Some(routed(dir, &decoded)))
}

/// Each route's value from its message's decoded signals (NaN where not decoded).
fn routed(dir: &Direction, decoded: &[Option<HashMap<String, f64>>]) -> Vec<f64> {
    dir.routes
        .iter()
        .map(|r| {
            let Some(v) = decoded[r.message]
                .as_ref()
                .map(|d| d.get(&r.signal).copied().unwrap_or(0.0))
            else {
                return f64::NAN;
            };
            if r.codes.is_empty() {
                v / r.per_bench
            } else {
                r.codes
                    .iter()
                    .position(|c| (c - v).abs() < 0.5)
                    .map_or(NO_CHOICE, |k| k as f64)
            }
        })
        .collect()
}

fn frame(m: &MessageDef, values: &[(&str, f64)]) -> Result<CanFrame, String> {
    let data = m.encode(values).map_err(|e| e.to_string())?;
    CanFrame::new(m.id, m.extended, &data).ok_or_else(|| format!("{}: not a frame", m.name))
}

fn values(m: &MessageDef, f: &CanFrame) -> Result<HashMap<String, f64>, String> {
    Ok(m.decode(f.data())
        .map_err(|e| e.to_string())?
        .into_iter()
        .collect())
}

/// A range as its name's index (creep 0 .. high 3, none 4).
fn range_index(r: Option<usize>) -> f64 {
    r.map_or(4.0, |r| r.min(4) as f64)
}

fn range_of(index: usize) -> Option<usize> {
    (index < 4).then_some(index)
}

/// The index of the choice at `at` of `v` (decoded over `dir`), or an error naming `what` it
/// is and the codes the map gives it: a code the map lacks is not read as any choice.
fn choice(dir: &Direction, v: &[f64], at: usize, what: &str) -> Result<usize, String> {
    if v[at].is_finite() {
        return Ok(v[at] as usize);
    }
    let codes: Vec<String> = dir.routes[at].codes.iter().map(|c| c.to_string()).collect();
    Err(format!(
        "{what} is none of the map's codes ({})",
        codes.join(", ")
    ))
}

impl TractorDbc {
    /// The bench's own map over the built-in DBC.
    pub fn built_in() -> TractorDbc {
        TractorDbc {
            map: TractorSignalMap::built_in(),
        }
    }

    /// The frames `map` lays out.
    pub fn new(map: Arc<TractorSignalMap>) -> TractorDbc {
        TractorDbc { map }
    }

    /// The identifier of the message that starts a task (sent last).
    pub fn driver_id(&self) -> u32 {
        self.map.inputs.messages.last().expect("a message").id
    }

    /// The identifier of the TCU's message that ends its answer (sent last of its outputs).
    pub fn status_id(&self) -> u32 {
        self.map.outputs.messages.last().expect("a message").id
    }

    /// The bench's frames for one task: the feedback, then the message with `task`.
    pub fn input_frames(&self, inp: &TcuInputs, task: u16) -> Result<Vec<CanFrame>, String> {
        let mut v = vec![
            inp.engine_rad_s,
            inp.odd_shaft_rad_s,
            inp.even_shaft_rad_s,
            inp.range_shaft_rad_s,
            inp.rear_shaft_rad_s,
        ];
        v.extend(inp.sleeve_mm);
        v.extend(inp.clutch_kpa);
        v.extend([
            inp.upshift as u8 as f64,
            inp.downshift as u8 as f64,
            match inp.shuttle {
                Shuttle::Neutral => 0.0,
                Shuttle::Forward => 1.0,
                Shuttle::Reverse => 2.0,
            },
            range_index(inp.range_lever),
            inp.target_engine_rad_s,
            task as f64,
        ]);
        encode(&self.map.inputs, &v)
    }

    /// The TCU's side: the inputs of the task `driver` starts, from it and the latest
    /// feedback frames; with the task's number.
    pub fn decode_inputs(
        &self,
        latest: &LatestFrames,
        driver: &CanFrame,
    ) -> Result<(TcuInputs, u16), String> {
        let v = decode(&self.map.inputs, latest, driver)?;
        let shuttle = choice(&self.map.inputs, &v, 15, "the bench's shuttle")?;
        let range_lever = choice(&self.map.inputs, &v, 16, "the bench's range lever")?;
        let inputs = TcuInputs {
            engine_rad_s: v[0],
            odd_shaft_rad_s: v[1],
            even_shaft_rad_s: v[2],
            range_shaft_rad_s: v[3],
            rear_shaft_rad_s: v[4],
            sleeve_mm: [v[5], v[6], v[7], v[8]],
            clutch_kpa: [v[9], v[10], v[11], v[12]],
            upshift: v[13] > 0.5,
            downshift: v[14] > 0.5,
            shuttle: match shuttle {
                1 => Shuttle::Forward,
                2 => Shuttle::Reverse,
                _ => Shuttle::Neutral,
            },
            range_lever: range_of(range_lever),
            target_engine_rad_s: v[17],
        };
        Ok((inputs, v[18] as u16))
    }

    /// The TCU's side: the presses (up, down) `frame` carries, and the task's number when
    /// it is the message that starts a task (a free-running TCU latches presses as their
    /// frames arrive, whichever message carries them).
    pub fn decode_presses(&self, frame: &CanFrame) -> Result<(bool, bool, Option<u16>), String> {
        let Some(v) = decode_one(&self.map.inputs, frame)? else {
            return Ok((false, false, None));
        };
        let task = (frame.id() == self.driver_id()).then_some(v[18] as u16);
        Ok((v[13] > 0.5, v[14] > 0.5, task))
    }

    /// The TCU's frames for one task: the valve currents, then the message with `task`.
    pub fn output_frames(&self, out: &TcuOutputs, task: u16) -> Result<Vec<CanFrame>, String> {
        let mut v = out.clutch_ma.to_vec();
        v.extend(out.sync_ma.iter().flatten());
        v.extend([
            out.gear as f64,
            out.target_gear as f64,
            range_index(out.range),
            out.phase.code() as f64,
            out.range_refused as u8 as f64,
            out.preselect_failed as u8 as f64,
            out.engine_target_rad_s,
            task as f64,
        ]);
        encode(&self.map.outputs, &v)
    }

    /// The bench's side: the TCU's outputs from its last message and the latest frames
    /// before it; with the task it answers.
    pub fn decode_outputs(
        &self,
        latest: &LatestFrames,
        status: &CanFrame,
    ) -> Result<(TcuOutputs, u16), String> {
        let v = decode(&self.map.outputs, latest, status)?;
        let range = choice(&self.map.outputs, &v, 14, "the TCU's range command")?;
        let phase = choice(&self.map.outputs, &v, 15, "the TCU's phase")?;
        let phase = TractorPhase::from_code(phase as u8)
            .ok_or_else(|| format!("the TCU's phase code {phase} names no phase"))?;
        let out = TcuOutputs {
            clutch_ma: [v[0], v[1], v[2], v[3]],
            sync_ma: [[v[4], v[5]], [v[6], v[7]], [v[8], v[9]], [v[10], v[11]]],
            gear: v[12] as u8,
            target_gear: v[13] as u8,
            range: range_of(range),
            phase,
            range_refused: v[16] > 0.5,
            preselect_failed: v[17] > 0.5,
            engine_target_rad_s: v[18],
        };
        Ok((out, v[19] as u16))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;

    #[test]
    fn inputs_and_outputs_go_through_the_frames_to_their_resolution() {
        let dbc = TractorDbc::built_in();
        let inp = TcuInputs {
            upshift: true,
            downshift: false,
            range_lever: Some(2),
            shuttle: Shuttle::Reverse,
            target_engine_rad_s: 2000.0 / RPM_PER_RAD_S,
            engine_rad_s: 209.0,
            odd_shaft_rad_s: 150.0,
            even_shaft_rad_s: -3.0,
            range_shaft_rad_s: 80.0,
            rear_shaft_rad_s: -25.0,
            sleeve_mm: [-10.0, 0.004, 9.5, 12.5],
            clutch_kpa: [1500.0, 0.0, -250.0, 4000.0],
        };
        let frames = dbc.input_frames(&inp, 7).unwrap();
        assert_eq!(frames.last().unwrap().id(), dbc.driver_id());
        let latest: LatestFrames = frames.iter().map(|f| (f.id(), *f)).collect();
        let (back, task) = dbc.decode_inputs(&latest, frames.last().unwrap()).unwrap();
        assert_eq!(task, 7);
        assert!(back.upshift && !back.downshift);
        assert_eq!(
            (back.range_lever, back.shuttle),
            (Some(2), Shuttle::Reverse)
        );
        let rpm = |a: f64, b: f64| ((a - b) * RPM_PER_RAD_S).abs();
        assert!(rpm(back.engine_rad_s, inp.engine_rad_s) <= 0.25);
        assert!(rpm(back.rear_shaft_rad_s, inp.rear_shaft_rad_s) <= 0.25);
        assert!((back.sleeve_mm[1] - 0.0).abs() < 0.006);
        assert!((back.clutch_kpa[2] + 250.0).abs() < 0.06);
        // Beyond the signal's range: saturated at its end.
        assert!(
            (back.clutch_kpa[3] - 3276.7).abs() < 0.06,
            "{:?}",
            back.clutch_kpa
        );
        let out = TcuOutputs {
            clutch_ma: [1400.0, 0.0, 11.7, 1388.3],
            sync_ma: [[900.0, 0.0], [0.0, 900.0], [350.0, 350.0], [0.0, 0.0]],
            range: None,
            engine_target_rad_s: 2000.0 / RPM_PER_RAD_S,
            gear: 3,
            target_gear: 4,
            range_refused: false,
            preselect_failed: true,
            phase: TractorPhase::Torque,
        };
        let frames = dbc.output_frames(&out, 65535).unwrap();
        assert_eq!(frames.last().unwrap().id(), dbc.status_id());
        let latest: LatestFrames = frames.iter().map(|f| (f.id(), *f)).collect();
        let (back, task) = dbc.decode_outputs(&latest, frames.last().unwrap()).unwrap();
        assert_eq!(task, 65535);
        assert_eq!(back.sync_ma, out.sync_ma);
        assert!((back.clutch_ma[2] - 11.7).abs() < 0.06);
        assert_eq!((back.gear, back.target_gear, back.range), (3, 4, None));
        assert_eq!(back.phase, TractorPhase::Torque);
        assert!(back.preselect_failed && !back.range_refused);
        assert!((back.engine_target_rad_s - out.engine_target_rad_s).abs() < 1e-9);
    }
}
