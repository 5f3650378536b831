//! A TCM reached over a bus in real time: the TCM runs on its own clock (`shiftbench tcm
//! --free-running`, or a real module), the bench sends the input messages every task period
//! without waiting, and the plant uses whatever outputs have arrived last. A thread of its
//! own receives frames as they come, checks counters and CRCs, and keeps the latest of each
//! message; the plant takes new outputs the step they arrive (`poll`). The wall clock is the harness's: the runner paces the plant (see
//! `crate::pacing`). Silence longer than the response timeout fails the case with "TCM not
//! responding on <bus>".
//!
//! The bus log is stamped with wall-clock seconds since the link opened, so unlike lockstep
//! it differs from run to run.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tcm::{Lever, TcmInputs, TcmOutputs};
use tokio::sync::mpsc;

use super::bench_frames::{
    check_from_tcm, decode_outputs, decode_reset, output_messages, Encoder, Latest,
};
use super::bus_link::RESPONSE_TIMEOUT;
use super::candump::format_line;
use super::frame::CanFrame;
use super::signal_map::SignalMap;
use super::transport::{BusAddress, Transport};
use crate::tcm_link::TcmLink;

/// What the receiving thread shares with the bench.
struct Shared {
    latest: Latest,
    counters: HashMap<(u32, bool), u8>,
    last_output: Option<Instant>,
    /// Output frames received so far (tells the bench whether anything is new).
    received: u64,
    error: Option<String>,
    log: Vec<String>,
    /// When the reset went out.
    reset_at: Option<Instant>,
    /// Whether rolling counters are checked. Not while the link settles after its reset: the
    /// reset restarts the TCM's counters, and frames sent before it may still be on the way.
    checking: bool,
}

/// How long after its reset the link takes the TCM's outputs as its power-up outputs: frames
/// the TCM sent before the reset have arrived by then.
const SETTLE: Duration = Duration::from_millis(50);

/// The real-time link.
pub struct RealTimeLink {
    shared: Arc<Mutex<Shared>>,
    out: mpsc::UnboundedSender<Vec<CanFrame>>,
    map: Arc<SignalMap>,
    enc: Encoder,
    address: BusAddress,
    initial: TcmOutputs,
    period_s: f64,
    /// `Shared::received` when the bench last took the outputs.
    taken: u64,
}

fn lock(shared: &Mutex<Shared>) -> std::sync::MutexGuard<'_, Shared> {
    // A panic on the receiving thread must not hide behind a poisoned lock.
    shared.lock().unwrap_or_else(|p| p.into_inner())
}

impl RealTimeLink {
    /// Opens the bus on a thread of its own, resets the TCM to `lever` and `gear`, and waits
    /// for its first complete set of outputs.
    pub fn connect(
        address: &BusAddress,
        map: Arc<SignalMap>,
        lever: Lever,
        gear: i8,
        period_s: f64,
    ) -> Result<Self, String> {
        let outputs = output_messages(&map);
        let shared = Arc::new(Mutex::new(Shared {
            latest: Latest::new(),
            counters: HashMap::new(),
            last_output: None,
            received: 0,
            error: None,
            log: Vec::new(),
            reset_at: None,
            checking: false,
        }));
        let (out, out_rx) = mpsc::unbounded_channel::<Vec<CanFrame>>();
        let (opened_tx, opened_rx) = std::sync::mpsc::channel::<Result<(), String>>();
        {
            let (address, map, shared) = (address.clone(), map.clone(), shared.clone());
            std::thread::spawn(move || {
                let rt = match tokio::runtime::Builder::new_current_thread()
                    .enable_all()
                    .build()
                {
                    Ok(rt) => rt,
                    Err(e) => return drop(opened_tx.send(Err(e.to_string()))),
                };
                rt.block_on(pump(address, map, shared, outputs, out_rx, opened_tx));
            });
        }
        opened_rx
            .recv()
            .map_err(|_| "the bus thread died".to_string())??;
        let mut link = RealTimeLink {
            shared,
            out,
            map,
            enc: Encoder::default(),
            address: address.clone(),
            initial: TcmOutputs::default(),
            period_s,
            taken: 0,
        };
        let reset = link.enc.reset(&link.map, lever, gear)?;
        link.send(vec![reset])?;
        let deadline = Instant::now() + RESPONSE_TIMEOUT;
        loop {
            {
                let mut s = lock(&link.shared);
                if let Some(e) = &s.error {
                    return Err(e.clone());
                }
                let settled = s.reset_at.is_some_and(|t| t.elapsed() >= SETTLE);
                if settled && s.last_output.is_some() {
                    if let Ok(o) = decode_outputs(&link.map, &s.latest) {
                        link.initial = o;
                        // From the counters seen last on, every frame must count on by one.
                        s.checking = true;
                        break;
                    }
                }
            }
            if Instant::now() > deadline {
                return Err(format!("TCM not responding on {}", link.address));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        Ok(link)
    }

    fn send(&self, frames: Vec<CanFrame>) -> Result<(), String> {
        self.out
            .send(frames)
            .map_err(|_| format!("the bus link to {} is closed", self.address))
    }
}

/// The link's thread: sends what the bench queues, receives and checks what arrives.
async fn pump(
    address: BusAddress,
    map: Arc<SignalMap>,
    shared: Arc<Mutex<Shared>>,
    outputs: HashSet<(u32, bool)>,
    mut out_rx: mpsc::UnboundedReceiver<Vec<CanFrame>>,
    opened: std::sync::mpsc::Sender<Result<(), String>>,
) {
    let mut bus = match Transport::open(&address, Duration::from_secs(5)).await {
        Ok(b) => {
            let _ = opened.send(Ok(()));
            b
        }
        Err(e) => {
            let _ = opened.send(Err(e));
            return;
        }
    };
    let start = Instant::now();
    let iface = address.interface().to_string();
    let fail = |e: String| {
        let mut s = lock(&shared);
        s.error.get_or_insert(e);
    };
    loop {
        tokio::select! {
            queued = out_rx.recv() => {
                let Some(frames) = queued else { return };
                let t = start.elapsed().as_secs_f64();
                {
                    let mut s = lock(&shared);
                    s.log.extend(frames.iter().map(|f| format_line(t, &iface, f)));
                    if frames.iter().any(|f| decode_reset(&map, f).is_some()) {
                        s.latest.clear();
                        s.counters.clear();
                        s.last_output = None;
                        s.checking = false;
                        s.reset_at = Some(Instant::now());
                    }
                }
                if let Err(e) = bus.send_all(&frames).await {
                    return fail(e);
                }
            }
            got = bus.frame() => {
                let frame = match got {
                    Ok(f) => f,
                    Err(e) => return fail(e),
                };
                let t = start.elapsed().as_secs_f64();
                let key = (frame.id(), frame.is_extended());
                let mut s = lock(&shared);
                s.log.push(format_line(t, &iface, &frame));
                if !outputs.contains(&key) {
                    continue;
                }
                let prev = s.counters.get(&key).copied().filter(|_| s.checking);
                match check_from_tcm(&map, &frame, prev) {
                    Ok(Some(c)) => {
                        s.counters.insert(key, c);
                    }
                    Ok(None) => {}
                    Err(e) => {
                        s.error.get_or_insert(e);
                        continue;
                    }
                }
                s.latest.insert(key, frame);
                s.last_output = Some(Instant::now());
                s.received += 1;
            }
        }
    }
}

impl TcmLink for RealTimeLink {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        self.initial
    }

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, String> {
        let frames = self.enc.inputs(&self.map, inputs)?;
        self.send(frames)?;
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        if s.last_output.is_none_or(|t| t.elapsed() > RESPONSE_TIMEOUT) {
            return Err(format!("TCM not responding on {}", self.address));
        }
        self.taken = s.received;
        decode_outputs(&self.map, &s.latest)
    }

    fn poll(&mut self) -> Result<Option<TcmOutputs>, String> {
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        if s.received == self.taken {
            return Ok(None);
        }
        self.taken = s.received;
        decode_outputs(&self.map, &s.latest).map(Some)
    }

    fn take_bus_log(&mut self) -> Vec<String> {
        std::mem::take(&mut lock(&self.shared).log)
    }

    fn paced(&self) -> bool {
        true
    }

    fn reports_diagnostics(&self) -> bool {
        self.map.outputs.dtc_bits.is_some() && self.map.outputs.limp_home.is_some()
    }

    fn tft_range_c(&self) -> (f64, f64) {
        self.map.inputs.tft_sensor.range_c()
    }
}
