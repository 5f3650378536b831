//! The tractor TCU's signals as CAN frames: the bench's built-in tractor DBC
//! (`harness/data/can/tractor.dbc`), the bench's inputs to the TCU (shaft speeds, sleeve
//! positions, clutch pressures, then the driver's message that starts the task) and the
//! TCU's outputs (clutch and synchronizer valve currents, then its status with the task it
//! answers), both ways: the bench's side and the TCU process's. A value beyond its signal's
//! range is sent at the range's end, as a sensor's CAN signal saturates.

use std::collections::HashMap;

use can_protocol::database::{Database, MessageDef};
use can_protocol::frame::CanFrame;
use contract::tractor::{Shuttle, TcuInputs, TcuOutputs, TractorPhase};

const DBC: &str = include_str!("../../data/can/tractor.dbc");
const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;
/// The range lever's and the range command's code for none.
const NO_RANGE: f64 = 7.0;

/// The tractor DBC's messages.
#[derive(Debug, Clone)]
pub struct TractorDbc {
    driver: MessageDef,
    speeds: MessageDef,
    rear: MessageDef,
    sleeves: MessageDef,
    pressures: MessageDef,
    clutches: MessageDef,
    syncs: MessageDef,
    status: MessageDef,
}

/// The latest frame of each message, by identifier.
pub type LatestFrames = HashMap<u32, CanFrame>;

fn frame(m: &MessageDef, values: &[(&str, f64)]) -> Result<CanFrame, String> {
    let clamped: Vec<(&str, f64)> = values
        .iter()
        .map(|&(name, v)| {
            let s = m.signals.iter().find(|s| s.name == name);
            let v = s.map_or(v, |s| v.clamp(s.min, s.max));
            (name, v)
        })
        .collect();
    let data = m.encode(&clamped).map_err(|e| e.to_string())?;
    CanFrame::new(m.id, m.extended, &data).ok_or_else(|| format!("{}: not a frame", m.name))
}

fn values(m: &MessageDef, f: &CanFrame) -> Result<HashMap<String, f64>, String> {
    Ok(m.decode(f.data())
        .map_err(|e| e.to_string())?
        .into_iter()
        .collect())
}

fn range_code(r: Option<usize>) -> f64 {
    r.map_or(NO_RANGE, |r| r as f64)
}

fn range_of(code: f64) -> Option<usize> {
    (code < 4.0).then_some(code as usize)
}

impl TractorDbc {
    /// The built-in DBC (a constant of the binary, tested to parse).
    pub fn built_in() -> TractorDbc {
        let db = Database::parse(DBC).expect("the built-in tractor DBC parses");
        let m = |name: &str| {
            db.message(name)
                .cloned()
                .unwrap_or_else(|| panic!("the built-in tractor DBC has {name}"))
        };
        TractorDbc {
            driver: m("TRC_Driver"),
            speeds: m("TRC_Speeds"),
            rear: m("TRC_RearSpeed"),
            sleeves: m("TRC_Sleeves"),
            pressures: m("TRC_Pressures"),
            clutches: m("TCU_Clutches"),
            syncs: m("TCU_Synchronizers"),
            status: m("TCU_Status"),
        }
    }

    /// The identifier of the message that starts a task (the driver's, sent last).
    pub fn driver_id(&self) -> u32 {
        self.driver.id
    }

    /// The identifier of the TCU's status (sent last of its outputs).
    pub fn status_id(&self) -> u32 {
        self.status.id
    }

    /// The bench's frames for one task: the feedback, then the driver's message with `task`.
    pub fn input_frames(&self, inp: &TcuInputs, task: u16) -> Result<Vec<CanFrame>, String> {
        let rpm = |w: f64| w * RPM_PER_RAD_S;
        Ok(vec![
            frame(
                &self.speeds,
                &[
                    ("TRC_EngineSpeed", rpm(inp.engine_rad_s)),
                    ("TRC_OddShaftSpeed", rpm(inp.odd_shaft_rad_s)),
                    ("TRC_EvenShaftSpeed", rpm(inp.even_shaft_rad_s)),
                    ("TRC_RangeShaftSpeed", rpm(inp.range_shaft_rad_s)),
                ],
            )?,
            frame(
                &self.rear,
                &[("TRC_RearShaftSpeed", rpm(inp.rear_shaft_rad_s))],
            )?,
            frame(
                &self.sleeves,
                &[
                    ("TRC_Sleeve13", inp.sleeve_mm[0]),
                    ("TRC_Sleeve24", inp.sleeve_mm[1]),
                    ("TRC_Sleeve57", inp.sleeve_mm[2]),
                    ("TRC_Sleeve68", inp.sleeve_mm[3]),
                ],
            )?,
            frame(
                &self.pressures,
                &[
                    ("TRC_FwdPressure", inp.clutch_kpa[0]),
                    ("TRC_RevPressure", inp.clutch_kpa[1]),
                    ("TRC_OddPressure", inp.clutch_kpa[2]),
                    ("TRC_EvenPressure", inp.clutch_kpa[3]),
                ],
            )?,
            frame(
                &self.driver,
                &[
                    ("TRC_ShiftUp", inp.upshift as u8 as f64),
                    ("TRC_ShiftDown", inp.downshift as u8 as f64),
                    (
                        "TRC_Shuttle",
                        match inp.shuttle {
                            Shuttle::Neutral => 0.0,
                            Shuttle::Forward => 1.0,
                            Shuttle::Reverse => 2.0,
                        },
                    ),
                    ("TRC_RangeLever", range_code(inp.range_lever)),
                    ("TRC_TargetEngineSpeed", rpm(inp.target_engine_rad_s)),
                    ("TRC_Task", task as f64),
                ],
            )?,
        ])
    }

    /// The TCU's side: the inputs of the task `driver` starts, from it and the latest
    /// feedback frames; with the task's number.
    pub fn decode_inputs(
        &self,
        latest: &LatestFrames,
        driver: &CanFrame,
    ) -> Result<(TcuInputs, u16), String> {
        let get = |m: &MessageDef| {
            latest
                .get(&m.id)
                .ok_or_else(|| format!("no {} before the task", m.name))
                .and_then(|f| values(m, f))
        };
        let (sp, rear, sl, pr) = (
            get(&self.speeds)?,
            get(&self.rear)?,
            get(&self.sleeves)?,
            get(&self.pressures)?,
        );
        let d = values(&self.driver, driver)?;
        let v = |map: &HashMap<String, f64>, k: &str| map.get(k).copied().unwrap_or(0.0);
        let rad = |rpm: f64| rpm / RPM_PER_RAD_S;
        let inputs = TcuInputs {
            upshift: v(&d, "TRC_ShiftUp") > 0.5,
            downshift: v(&d, "TRC_ShiftDown") > 0.5,
            range_lever: range_of(v(&d, "TRC_RangeLever")),
            shuttle: match v(&d, "TRC_Shuttle") as u8 {
                1 => Shuttle::Forward,
                2 => Shuttle::Reverse,
                _ => Shuttle::Neutral,
            },
            target_engine_rad_s: rad(v(&d, "TRC_TargetEngineSpeed")),
            engine_rad_s: rad(v(&sp, "TRC_EngineSpeed")),
            odd_shaft_rad_s: rad(v(&sp, "TRC_OddShaftSpeed")),
            even_shaft_rad_s: rad(v(&sp, "TRC_EvenShaftSpeed")),
            range_shaft_rad_s: rad(v(&sp, "TRC_RangeShaftSpeed")),
            rear_shaft_rad_s: rad(v(&rear, "TRC_RearShaftSpeed")),
            sleeve_mm: [
                "TRC_Sleeve13",
                "TRC_Sleeve24",
                "TRC_Sleeve57",
                "TRC_Sleeve68",
            ]
            .map(|k| v(&sl, k)),
            clutch_kpa: [
                "TRC_FwdPressure",
                "TRC_RevPressure",
                "TRC_OddPressure",
                "TRC_EvenPressure",
            ]
            .map(|k| v(&pr, k)),
        };
        Ok((inputs, v(&d, "TRC_Task") as u16))
    }

    /// The TCU's frames for one task: the valve currents, then its status answering `task`.
    pub fn output_frames(&self, out: &TcuOutputs, task: u16) -> Result<Vec<CanFrame>, String> {
        let s = &out.sync_ma;
        Ok(vec![
            frame(
                &self.clutches,
                &[
                    ("TCU_FwdCurrent", out.clutch_ma[0]),
                    ("TCU_RevCurrent", out.clutch_ma[1]),
                    ("TCU_OddCurrent", out.clutch_ma[2]),
                    ("TCU_EvenCurrent", out.clutch_ma[3]),
                ],
            )?,
            frame(
                &self.syncs,
                &[
                    ("TCU_Sync13A", s[0][0]),
                    ("TCU_Sync13B", s[0][1]),
                    ("TCU_Sync24A", s[1][0]),
                    ("TCU_Sync24B", s[1][1]),
                    ("TCU_Sync57A", s[2][0]),
                    ("TCU_Sync57B", s[2][1]),
                    ("TCU_Sync68A", s[3][0]),
                    ("TCU_Sync68B", s[3][1]),
                ],
            )?,
            frame(
                &self.status,
                &[
                    ("TCU_Gear", out.gear as f64),
                    ("TCU_TargetGear", out.target_gear as f64),
                    ("TCU_RangeCommand", range_code(out.range)),
                    ("TCU_Phase", out.phase.code() as f64),
                    ("TCU_RangeRefused", out.range_refused as u8 as f64),
                    ("TCU_PreselectFailed", out.preselect_failed as u8 as f64),
                    (
                        "TCU_EngineTargetSpeed",
                        out.engine_target_rad_s * RPM_PER_RAD_S,
                    ),
                    ("TCU_Task", task as f64),
                ],
            )?,
        ])
    }

    /// The bench's side: the TCU's outputs from its status and the latest current frames;
    /// with the task the status answers.
    pub fn decode_outputs(
        &self,
        latest: &LatestFrames,
        status: &CanFrame,
    ) -> Result<(TcuOutputs, u16), String> {
        let get = |m: &MessageDef| {
            latest
                .get(&m.id)
                .ok_or_else(|| format!("no {} before TCU_Status", m.name))
                .and_then(|f| values(m, f))
        };
        let (c, s) = (get(&self.clutches)?, get(&self.syncs)?);
        let st = values(&self.status, status)?;
        let v = |map: &HashMap<String, f64>, k: &str| map.get(k).copied().unwrap_or(0.0);
        let sync = |k: &str| v(&s, k);
        let phase = v(&st, "TCU_Phase") as u8;
        let out = TcuOutputs {
            clutch_ma: [
                "TCU_FwdCurrent",
                "TCU_RevCurrent",
                "TCU_OddCurrent",
                "TCU_EvenCurrent",
            ]
            .map(|k| v(&c, k)),
            sync_ma: [
                [sync("TCU_Sync13A"), sync("TCU_Sync13B")],
                [sync("TCU_Sync24A"), sync("TCU_Sync24B")],
                [sync("TCU_Sync57A"), sync("TCU_Sync57B")],
                [sync("TCU_Sync68A"), sync("TCU_Sync68B")],
            ],
            range: range_of(v(&st, "TCU_RangeCommand")),
            engine_target_rad_s: v(&st, "TCU_EngineTargetSpeed") / RPM_PER_RAD_S,
            gear: v(&st, "TCU_Gear") as u8,
            target_gear: v(&st, "TCU_TargetGear") as u8,
            range_refused: v(&st, "TCU_RangeRefused") > 0.5,
            preselect_failed: v(&st, "TCU_PreselectFailed") > 0.5,
            phase: TractorPhase::from_code(phase)
                .ok_or_else(|| format!("TCU_Phase {phase} is not a phase"))?,
        };
        Ok((out, v(&st, "TCU_Task") as u16))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
