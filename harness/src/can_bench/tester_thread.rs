//! The bench's UDS tester on a connection and a thread of its own, for a link whose bus
//! connection belongs to another thread (the real-time link's receiving thread): a request
//! goes over a channel, the thread runs the exchange ([`super::uds_client`]) with its
//! timeouts, and the answer comes back. The frames it sends and receives reach the link's
//! own connection too, so they are in the link's bus log.
//!
//! For a TCM whose DTCs reach the bench only over UDS it also reads them on its own clock,
//! every poll period (`19 02` with the map's mask, and the limp-home identifier), and keeps
//! the latest reading for the link to put into the outputs ([`TesterThread::latest`]): the
//! paced plant never waits for a poll; after a clear it reads back at once. A poll that fails is kept as the reading's error and
//! fails the case.

use std::sync::{mpsc, Arc, Mutex};

use can_protocol::uds::sid::CLEAR_DIAGNOSTIC_INFORMATION;

use super::uds_client::{Addressing, UdsClient, UdsError};
use super::uds_map::UdsConfig;
use crate::link::{uds_reading, UdsPolling};
use crate::transport::{BusAddress, Transport, TransportError};

/// A request and where its answer goes.
type Job = (Vec<u8>, mpsc::Sender<Result<Option<Vec<u8>>, UdsError>>);

/// The latest DTC reading: the DTC bits and limp home, or why the last poll failed.
type Reading = Option<Result<(u32, bool), String>>;

/// The tester thread's handle; the thread ends when the handle is dropped.
pub struct TesterThread {
    jobs: tokio::sync::mpsc::UnboundedSender<Job>,
    reading: Arc<Mutex<Reading>>,
}

impl TesterThread {
    /// Opens its own connection to `address` and serves requests on it; with `polling`, reads
    /// the DTCs every poll period too.
    pub fn start(
        address: &BusAddress,
        config: UdsConfig,
        polling: Option<UdsPolling>,
    ) -> Result<TesterThread, TransportError> {
        let (jobs, mut queue) = tokio::sync::mpsc::unbounded_channel::<Job>();
        let (opened_tx, opened_rx) = mpsc::channel::<Result<(), TransportError>>();
        let address = address.clone();
        let reading = Arc::new(Mutex::new(None));
        let shared = reading.clone();
        std::thread::spawn(move || {
            let rt = match crate::transport::runtime() {
                Ok(rt) => rt,
                Err(e) => {
                    let why = format!("cannot start the tester's runtime: {e}");
                    return drop(opened_tx.send(Err(TransportError::Open(why))));
                }
            };
            rt.block_on(async move {
                let open = Transport::open(&address, std::time::Duration::from_secs(5)).await;
                let mut bus = match open {
                    Ok(b) => {
                        let _ = opened_tx.send(Ok(()));
                        b
                    }
                    Err(e) => return drop(opened_tx.send(Err(e))),
                };
                let period = polling.map_or(std::time::Duration::from_secs(3600), |p| {
                    std::time::Duration::from_secs_f64(p.period_s)
                });
                let mut ticks = tokio::time::interval(period);
                ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
                loop {
                    tokio::select! {
                        job = queue.recv() => {
                            let Some((request, answer)) = job else { return };
                            let got = UdsClient { bus: &mut bus, config: &config }
                                .exchange(&request, Addressing::Physical, &mut |_| {})
                                .await;
                            let _ = answer.send(got);
                            // After a clear the tester reads back at once, as a workshop
                            // tester does, rather than at the next period.
                            let cleared = request.first() == Some(&CLEAR_DIAGNOSTIC_INFORMATION);
                            if let (true, Some(p)) = (cleared, polling) {
                                let now = poll(&mut UdsClient { bus: &mut bus, config: &config }, &p).await;
                                keep(&shared, now);
                                ticks.reset();
                            }
                        }
                        _ = ticks.tick(), if polling.is_some() => {
                            let p = polling.expect("polling");
                            let now = poll(&mut UdsClient { bus: &mut bus, config: &config }, &p).await;
                            keep(&shared, now);
                        }
                    }
                }
            });
        });
        opened_rx.recv().map_err(|_| TransportError::Closed)??;
        Ok(TesterThread { jobs, reading })
    }

    /// The latest DTC reading of the poll (`None` before the first, or without polling).
    pub fn latest(&self) -> Reading {
        self.reading
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// One request and its response (blocking until it comes or a timeout runs out).
    pub fn exchange(&self, request: &[u8]) -> Result<Option<Vec<u8>>, UdsError> {
        let (tx, rx) = mpsc::channel();
        self.jobs
            .send((request.to_vec(), tx))
            .map_err(|_| UdsError::Bus(TransportError::Closed))?;
        rx.recv()
            .map_err(|_| UdsError::Bus(TransportError::Closed))?
    }
}

/// Stores a poll's reading; an error stays (a later poll that succeeds must not hide it
/// before the link has seen it: it fails the case).
fn keep(shared: &Mutex<Reading>, now: Result<(u32, bool), String>) {
    let mut r = shared.lock().unwrap_or_else(|e| e.into_inner());
    if !matches!(*r, Some(Err(_))) {
        *r = Some(now);
    }
}

/// One poll: the DTCs by status mask and limp home from its identifier, or why not.
async fn poll(client: &mut UdsClient<'_>, p: &UdsPolling) -> Result<(u32, bool), String> {
    let mut ask = async |request: &[u8], service: &str| -> Result<Vec<u8>, String> {
        let got = client
            .exchange(request, Addressing::Physical, &mut |_| {})
            .await
            .map_err(|e| format!("UDS {service}: {e}"))?;
        uds_reading::positive(request, got.as_deref())
            .map(<[u8]>::to_vec)
            .map_err(|e| format!("UDS {service}: {e}"))
    };
    let reading = p.reading();
    let mut answers = Vec::new();
    for (service, request) in reading.requests() {
        answers.push(ask(&request, service).await?);
    }
    reading.decode(&answers)
}
