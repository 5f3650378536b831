//! The bench's UDS tester on a connection and a thread of its own, for a link whose bus
//! connection belongs to another thread (the real-time link's receiving thread): a request
//! goes over a channel, the thread runs the exchange ([`super::uds_client`]) with its
//! timeouts, and the answer comes back. The frames it sends and receives reach the link's
//! own connection too, so they are in the link's bus log.

use std::sync::mpsc;

use super::uds_client::{Addressing, UdsClient, UdsError};
use super::uds_map::UdsConfig;
use crate::transport::{BusAddress, Transport, TransportError};

/// A request and where its answer goes.
type Job = (Vec<u8>, mpsc::Sender<Result<Option<Vec<u8>>, UdsError>>);

/// The tester thread's handle; the thread ends when the handle is dropped.
pub struct TesterThread {
    jobs: tokio::sync::mpsc::UnboundedSender<Job>,
}

impl TesterThread {
    /// Opens its own connection to `address` and serves requests on it.
    pub fn start(address: &BusAddress, config: UdsConfig) -> Result<TesterThread, TransportError> {
        let (jobs, mut queue) = tokio::sync::mpsc::unbounded_channel::<Job>();
        let (opened_tx, opened_rx) = mpsc::channel::<Result<(), TransportError>>();
        let address = address.clone();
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
                while let Some((request, answer)) = queue.recv().await {
                    let got = UdsClient {
                        bus: &mut bus,
                        config: &config,
                    }
                    .exchange(&request, Addressing::Physical, &mut |_| {})
                    .await;
                    let _ = answer.send(got);
                }
            });
        });
        opened_rx.recv().map_err(|_| TransportError::Closed)??;
        Ok(TesterThread { jobs })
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
