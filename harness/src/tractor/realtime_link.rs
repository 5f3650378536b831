//! A tractor TCU on a bus in real time: the TCU runs on its own clock (`shiftbench tcm
//! --tractor --free-running`, or a real module), the bench sends its feedback and the
//! driver's message every task without waiting, and the plant uses whatever commands have
//! arrived last. A thread of its own receives frames as they come and keeps the TCU's
//! latest complete commands (each status with the current frames before it; a status
//! without them is skipped); the plant
//! takes new commands the step they arrive ([`TractorLink::poll`]). The wall clock is the
//! harness's: the tractor's loop paces the plant (`crate::closed_loop::pacing`).
//!
//! The first task (number 0) is the power cycle, as in lockstep: it waits for a status
//! that answers it, so the case starts from the TCU's first commands on the case's own
//! inputs. After it nothing waits; silence longer than [`RESPONSE_TIMEOUT`] fails the
//! case with "TCM not responding on <bus>".

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use can_protocol::frame::CanFrame;
use contract::tractor::{TcuInputs, TcuOutputs};
use tokio::sync::mpsc;

use super::can_frames::{LatestFrames, TaskNumbers, TractorDbc};
use super::link::TractorLink;
use super::signal_map::TractorSignalMap;
use crate::link::LinkError;
use crate::transport::{BusAddress, Transport, TransportError};

/// How long a free-running TCU may be silent before the case fails (fifty of its tasks).
pub const RESPONSE_TIMEOUT: Duration = Duration::from_millis(500);

/// What the receiving thread shares with the bench.
#[derive(Default)]
struct Shared {
    latest: LatestFrames,
    /// The TCU's last complete commands and the task number they answer.
    outputs: Option<(TcuOutputs, u16)>,
    last_output: Option<Instant>,
    /// Statuses received so far (tells the bench whether anything is new).
    received: u64,
    error: Option<LinkError>,
}

fn lock(shared: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    // A panic on the receiving thread must not hide behind a poisoned lock.
    shared.lock().unwrap_or_else(|p| p.into_inner())
}

/// The bench's side of a real-time conversation with a tractor TCU.
pub struct TractorRealTimeLink {
    shared: Arc<Mutex<Shared>>,
    out: mpsc::UnboundedSender<Vec<CanFrame>>,
    address: String,
    dbc: TractorDbc,
    task: TaskNumbers,
    /// `Shared::received` when the bench last took the commands.
    taken: u64,
}

impl TractorRealTimeLink {
    /// Opens the bus on a thread of its own; the TCU's frames are laid out as `map` says.
    pub fn connect(
        address: &BusAddress,
        map: Arc<TractorSignalMap>,
    ) -> Result<TractorRealTimeLink, LinkError> {
        let dbc = TractorDbc::new(map);
        let shared = Arc::new(Mutex::new(Shared::default()));
        let (out, out_rx) = mpsc::unbounded_channel::<Vec<CanFrame>>();
        {
            let (shared, dbc) = (shared.clone(), dbc.clone());
            crate::transport::serve_on_own_thread(address, move |bus| {
                pump(bus, dbc, shared, out_rx)
            })
            .map_err(LinkError::Bus)?;
        }
        Ok(TractorRealTimeLink {
            shared,
            out,
            address: address.to_string(),
            dbc,
            task: TaskNumbers::default(),
            taken: 0,
        })
    }

    fn not_responding(&self) -> LinkError {
        LinkError::NotResponding {
            bus: self.address.clone(),
        }
    }

    fn send(&self, frames: Vec<CanFrame>) -> Result<(), LinkError> {
        self.out.send(frames).map_err(|_| {
            LinkError::Bus(TransportError::Io(format!(
                "the bus link to {} is closed",
                self.address
            )))
        })
    }

    /// The power cycle: waits for the first status that answers task 0.
    fn power_cycle(&mut self) -> Result<TcuOutputs, LinkError> {
        let deadline = Instant::now() + RESPONSE_TIMEOUT;
        loop {
            {
                let s = lock(&self.shared);
                if let Some(e) = &s.error {
                    return Err(e.clone());
                }
                if let Some((o, 0)) = s.outputs {
                    self.taken = s.received;
                    return Ok(o);
                }
            }
            if Instant::now() > deadline {
                return Err(self.not_responding());
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
}

/// The link's thread: sends what the bench queues, keeps what arrives.
async fn pump(
    mut bus: Transport,
    dbc: TractorDbc,
    shared: Arc<Mutex<Shared>>,
    mut out_rx: mpsc::UnboundedReceiver<Vec<CanFrame>>,
) {
    let fail = |e: LinkError| {
        lock(&shared).error.get_or_insert(e);
    };
    loop {
        tokio::select! {
            queued = out_rx.recv() => {
                let Some(frames) = queued else { return };
                if let Err(e) = bus.send_all(&frames).await {
                    return fail(LinkError::Bus(e));
                }
            }
            got = bus.frame() => {
                let f = match got {
                    Ok(f) => f,
                    Err(e) => return fail(LinkError::Bus(e)),
                };
                let mut s = lock(&shared);
                if f.id() != dbc.status_id() {
                    s.latest.insert(f.id(), f);
                    continue;
                }
                // A status without its current frames (the link joined between a task's frames,
                // or one was lost) is skipped: only silence fails the case.
                if let Ok(answer) = dbc.decode_outputs(&s.latest, &f) {
                    s.outputs = Some(answer);
                    s.last_output = Some(Instant::now());
                    s.received += 1;
                }
                // The currents of one task are used with its status once.
                s.latest.clear();
            }
        }
    }
}

impl TractorLink for TractorRealTimeLink {
    fn task(&mut self, inputs: &TcuInputs) -> Result<TcuOutputs, LinkError> {
        let task = self.task.next_task();
        let frames = self
            .dbc
            .input_frames(inputs, task)
            .map_err(LinkError::Protocol)?;
        {
            let mut s = lock(&self.shared);
            // The receiving thread's own error says more than a closed channel would.
            if let Some(e) = &s.error {
                return Err(e.clone());
            }
            if task == 0 {
                // Commands from before this power cycle are not this case's.
                s.outputs = None;
                s.last_output = None;
            }
        }
        self.send(frames)?;
        if task == 0 {
            return self.power_cycle();
        }
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        match (s.outputs, s.last_output) {
            (Some((o, _)), Some(at)) if at.elapsed() <= RESPONSE_TIMEOUT => {
                self.taken = s.received;
                Ok(o)
            }
            _ => Err(self.not_responding()),
        }
    }

    fn paced(&self) -> bool {
        true
    }

    fn poll(&mut self) -> Result<Option<TcuOutputs>, LinkError> {
        let s = lock(&self.shared);
        if let Some(e) = &s.error {
            return Err(e.clone());
        }
        if s.received == self.taken {
            return Ok(None);
        }
        self.taken = s.received;
        Ok(s.outputs.map(|(o, _)| o))
    }
}
