//! A TCM reached over a bus in real time: the TCM runs on its own clock (`shiftbench tcm
//! --free-running`, or a real module), the bench sends the input messages every task period
//! without waiting, and the plant uses whatever outputs have arrived last. A thread of its
//! own receives frames as they come, checks counters and CRCs, and keeps the latest of each
//! message; the plant takes new outputs the step they arrive (`poll`). The wall clock is the
//! harness's: the closed loop paces the plant (see `crate::closed_loop::pacing`). Silence longer than the response timeout fails the case with "TCM not
//! responding on <bus>".
//!
//! The bus log is stamped with wall-clock seconds since the link opened, so unlike lockstep
//! it differs from run to run.
//!
//! A TCM whose DTCs reach the bench only over UDS is read by the tester thread on its own
//! clock ([`TesterThread`]); the outputs carry its latest reading.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use can_protocol::frame::CanFrame;
use contract::io::{Lever, TcmInputs, TcmOutputs};
use tokio::sync::mpsc;

use super::lockstep::RESPONSE_TIMEOUT;
use super::session::BusSession;
use super::signal_map::SignalMap;
use super::tester_thread::TesterThread;
use crate::link::{LinkError, TcmLink};
use crate::transport::{BusAddress, Transport, TransportError};

/// What the receiving thread shares with the bench.
struct Shared {
    session: BusSession,
    last_output: Option<Instant>,
    /// Output frames received so far (tells the bench whether anything is new).
    received: u64,
    error: Option<LinkError>,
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
    address: BusAddress,
    initial: TcmOutputs,
    period_s: f64,
    /// `Shared::received` when the bench last took the outputs.
    taken: u64,
    /// Tasks so far (which input messages are due).
    tasks: u64,
    /// The bench's UDS tester on a connection of its own, when the map has a `[uds]` table.
    tester: Option<TesterThread>,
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
    ) -> Result<Self, LinkError> {
        let shared = Arc::new(Mutex::new(Shared {
            session: BusSession::new(address, map),
            last_output: None,
            received: 0,
            error: None,
            reset_at: None,
            checking: false,
        }));
        let (out, out_rx) = mpsc::unbounded_channel::<Vec<CanFrame>>();
        {
            let shared = shared.clone();
            crate::transport::serve_on_own_thread(address, move |bus| pump(bus, shared, out_rx))
                .map_err(LinkError::Bus)?;
        }
        let mut link = RealTimeLink {
            shared,
            out,
            address: address.clone(),
            initial: TcmOutputs::default(),
            period_s,
            taken: 0,
            tasks: 0,
            tester: None,
        };
        if lock(&link.shared).session.has_reset() {
            let reset = lock(&link.shared).session.reset_frame(lever, gear)?;
            link.send(vec![reset])?;
        } else {
            // A TCM without the bench's reset (a real module) is taken as it is: its outputs
            // once they have settled.
            lock(&link.shared).reset_at = Some(Instant::now());
        }
        let deadline = Instant::now() + RESPONSE_TIMEOUT;
        loop {
            {
                let mut s = lock(&link.shared);
                if let Some(e) = &s.error {
                    return Err(e.clone());
                }
                let settled = s.reset_at.is_some_and(|t| t.elapsed() >= SETTLE);
                if settled && s.last_output.is_some() {
                    if let Ok(o) = s.session.outputs() {
                        link.initial = o;
                        // From the counters seen last on, every frame must count on by one.
                        s.checking = true;
                        break;
                    }
                }
            }
            if Instant::now() > deadline {
                return Err(lock(&link.shared).session.not_responding());
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let (uds, polling) = {
            let s = lock(&link.shared);
            (s.session.uds().cloned(), s.session.uds_polling())
        };
        if let Some(config) = uds {
            let tester = TesterThread::start(address, config, polling).map_err(LinkError::Bus)?;
            link.tester = Some(tester);
        }
        Ok(link)
    }

    /// `outputs` with the tester's latest DTC reading when the DTCs come over UDS (nothing
    /// before its first poll), or the poll's error.
    fn with_reading(&self, mut outputs: TcmOutputs) -> Result<TcmOutputs, LinkError> {
        let s = lock(&self.shared);
        let (Some(p), Some(tester)) = (s.session.uds_polling(), &self.tester) else {
            return Ok(outputs);
        };
        match tester.latest() {
            None => {}
            Some(Ok((bits, limp))) => {
                outputs.dtc_bits = bits;
                if p.limp_home_did.is_some() {
                    outputs.limp_home = limp;
                }
            }
            Some(Err(e)) => return Err(s.session.uds_error(e)),
        }
        Ok(outputs)
    }

    fn send(&self, frames: Vec<CanFrame>) -> Result<(), LinkError> {
        self.out.send(frames).map_err(|_| {
            LinkError::Bus(TransportError::Io(format!(
                "the bus link to {} is closed",
                self.address
            )))
        })
    }
}

/// The link's thread: sends what the bench queues, receives and checks what arrives; the log
/// is stamped with wall-clock seconds since the bus opened.
async fn pump(
    mut bus: Transport,
    shared: Arc<Mutex<Shared>>,
    mut out_rx: mpsc::UnboundedReceiver<Vec<CanFrame>>,
) {
    let start = Instant::now();
    let fail = |e: LinkError| {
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
                    s.session.log(t, &frames);
                    if frames.iter().any(|f| s.session.is_reset(f)) {
                        s.session.forget();
                        s.last_output = None;
                        s.checking = false;
                        s.reset_at = Some(Instant::now());
                    }
                }
                if let Err(e) = bus.send_all(&frames).await {
                    return fail(LinkError::Bus(e));
                }
            }
            got = bus.frame() => {
                let frame = match got {
                    Ok(f) => f,
                    Err(e) => return fail(LinkError::Bus(e)),
                };
                let t = start.elapsed().as_secs_f64();
                let mut s = lock(&shared);
                let checking = s.checking;
                match s.session.receive(t, frame, checking) {
                    Ok(Some(_)) => {
                        s.last_output = Some(Instant::now());
                        s.received += 1;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        s.error.get_or_insert(e);
                    }
                }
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

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, LinkError> {
        let frames = lock(&self.shared)
            .session
            .input_frames(inputs, self.tasks, self.period_s)?;
        self.tasks += 1;
        self.send(frames)?;
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        if s.last_output.is_none_or(|t| t.elapsed() > RESPONSE_TIMEOUT) {
            return Err(s.session.not_responding());
        }
        self.taken = s.received;
        let outputs = s.session.outputs()?;
        drop(s);
        self.with_reading(outputs)
    }

    fn poll(&mut self) -> Result<Option<TcmOutputs>, LinkError> {
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        if s.received == self.taken {
            return Ok(None);
        }
        self.taken = s.received;
        let outputs = s.session.outputs()?;
        drop(s);
        self.with_reading(outputs).map(Some)
    }

    fn take_bus_log(&mut self) -> Vec<String> {
        lock(&self.shared).session.take_log()
    }

    fn paced(&self) -> bool {
        true
    }

    fn reports_diagnostics(&self) -> bool {
        // DTCs that come only over UDS reach it by the tester thread's poll.
        lock(&self.shared).session.reports_diagnostics()
    }

    fn speaks_uds(&self) -> bool {
        self.tester.is_some()
    }

    fn uds(&mut self, request: &[u8]) -> Result<Option<Vec<u8>>, LinkError> {
        let Some(tester) = &self.tester else {
            return Err(crate::link::no_uds());
        };
        tester
            .exchange(request)
            .map_err(|e| lock(&self.shared).session.uds_error(e))
    }

    fn tft_range_c(&self) -> (f64, f64) {
        lock(&self.shared).session.tft_range_c()
    }
}
