//! A TCM reached over a bus, in lockstep: each TCM period the bench sends the input messages
//! and a SYNC frame, and waits until the TCM has answered with every output message before
//! the plant goes on. Deterministic whatever the bus latency. A TCM that does not answer
//! within the timeout fails the case with "TCM not responding on <bus>".
//!
//! Every frame sent and received is logged as a candump line stamped with the simulated time
//! of the task it belongs to (not the wall clock), so the log of a case is as repeatable as
//! its trace.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Duration;

use tcm::{Lever, TcmInputs, TcmOutputs};

use super::bench_frames::{check_from_tcm, decode_outputs, output_messages, Encoder, Latest};
use super::candump::format_line;
use super::frame::CanFrame;
use super::signal_map::SignalMap;
use super::transport::{BusAddress, Transport};
use crate::tcm_link::TcmLink;

/// How long the bench waits for the TCM's answer to one SYNC.
pub const RESPONSE_TIMEOUT: Duration = Duration::from_millis(500);

/// The lockstep link.
pub struct BusLink {
    rt: tokio::runtime::Runtime,
    bus: Transport,
    map: Arc<SignalMap>,
    enc: Encoder,
    address: BusAddress,
    step: u64,
    initial: TcmOutputs,
    latest: Latest,
    counters: std::collections::HashMap<(u32, bool), u8>,
    outputs: HashSet<(u32, bool)>,
    period_s: f64,
    log: Vec<String>,
}

impl BusLink {
    /// Connects, resets the TCM to `lever` and `gear`, and reads its power-up outputs.
    pub fn connect(
        address: &BusAddress,
        map: Arc<SignalMap>,
        lever: Lever,
        gear: i8,
        period_s: f64,
    ) -> Result<Self, String> {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| format!("cannot start the bus runtime: {e}"))?;
        let bus = rt.block_on(Transport::open(address, Duration::from_secs(5)))?;
        let outputs = output_messages(&map);
        let mut link = BusLink {
            rt,
            bus,
            map,
            enc: Encoder::default(),
            address: address.clone(),
            step: 0,
            initial: TcmOutputs::default(),
            latest: Latest::new(),
            counters: Default::default(),
            outputs,
            period_s,
            log: Vec::new(),
        };
        let reset = link.enc.reset(&link.map, lever, gear)?;
        link.record(&[reset]);
        link.rt.block_on(link.bus.send_all(&[reset]))?;
        link.initial = link.await_outputs()?;
        Ok(link)
    }

    /// Simulated time of the current task, s.
    fn task_time_s(&self) -> f64 {
        self.step.saturating_sub(1) as f64 * self.period_s
    }

    fn record(&mut self, frames: &[CanFrame]) {
        let t = self.task_time_s();
        for f in frames {
            self.log.push(format_line(t, self.address.interface(), f));
        }
    }

    /// Reads frames until every output message has arrived once, then decodes.
    fn await_outputs(&mut self) -> Result<TcmOutputs, String> {
        let mut pending = self.outputs.clone();
        let t = self.task_time_s();
        let (bus, map, counters, latest, log) = (
            &mut self.bus,
            &self.map,
            &mut self.counters,
            &mut self.latest,
            &mut self.log,
        );
        let (address, outputs) = (&self.address, &self.outputs);
        self.rt.block_on(async {
            let deadline = tokio::time::Instant::now() + RESPONSE_TIMEOUT;
            while !pending.is_empty() {
                let frame = tokio::time::timeout_at(deadline, bus.frame())
                    .await
                    .map_err(|_| format!("TCM not responding on {address}"))??;
                log.push(format_line(t, address.interface(), &frame));
                let key = (frame.id(), frame.is_extended());
                if !outputs.contains(&key) {
                    continue;
                }
                pending.remove(&key);
                if let Some(c) = check_from_tcm(map, &frame, counters.get(&key).copied())? {
                    counters.insert(key, c);
                }
                latest.insert(key, frame);
            }
            Ok::<_, String>(())
        })?;
        decode_outputs(&self.map, &self.latest)
    }
}

impl TcmLink for BusLink {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        self.initial
    }

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, String> {
        self.step += 1;
        let mut frames = self.enc.inputs(&self.map, inputs)?;
        frames.push(self.enc.sync(&self.map, self.step)?);
        self.record(&frames);
        self.rt.block_on(self.bus.send_all(&frames))?;
        self.await_outputs()
    }

    fn take_bus_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    fn reports_diagnostics(&self) -> bool {
        self.map.outputs.dtc_bits.is_some() && self.map.outputs.limp_home.is_some()
    }

    fn tft_range_c(&self) -> (f64, f64) {
        self.map.inputs.tft_sensor.range_c()
    }
}
