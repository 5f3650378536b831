//! How frames reach a bus, with no knowledge of what they mean: over socketcand (the
//! userspace bus `shiftbench bus`, or a socketcand daemon in front of real hardware) or
//! straight on a kernel SocketCAN interface (Linux). The bench's links and the TCM process
//! are written against [`Transport`] and do not care which.
//!
//! - [`socketcand_client`]: the socketcand rawmode client.
//! - [`socketcan`]: kernel CAN (Linux only).
//! - [`bus_server`]: the userspace bus, `shiftbench bus`.
//! - [`runtime`]: the one way the harness starts an async runtime.

pub mod bus_server;
#[cfg(target_os = "linux")]
pub mod socketcan;
pub mod socketcand_client;

use std::time::Duration;

pub use can_protocol::frame::CanFrame;
#[cfg(target_os = "linux")]
use socketcan::SocketCanLink;
use socketcand_client::{connect, Receiver, Sender, Url};

/// Why a bus could not be reached or stopped carrying frames.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TransportError {
    /// The address is not one the bench can reach.
    #[error("{0}")]
    Address(String),
    /// The connection or the interface could not be opened.
    #[error("{0}")]
    Open(String),
    /// The socketcand handshake failed or did not finish in time.
    #[error("{0}")]
    Handshake(String),
    /// Reading or writing failed.
    #[error("{0}")]
    Io(String),
    /// The other end closed the connection.
    #[error("the bus closed the connection")]
    Closed,
    /// The CAN controller reported an error frame (bus-off, a protocol violation, no
    /// acknowledge, ...): the bench's bus is not fit for a test.
    #[error("{0}")]
    BusError(String),
}

/// A single-threaded tokio runtime with timers and sockets: every bus task of the harness
/// (links, the TCM process, the bus server) runs on one of these, so a frame's hop stays on
/// one thread (no cross-thread wake-ups, which is what lockstep latency is made of).
pub fn runtime() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
}

/// Opens the bus at `address` on a thread of its own, with a runtime of its own, and there
/// runs `serve` on it until `serve` ends; returns once the bus is open, or why it could not
/// be (the real-time links' receiving threads).
pub fn serve_on_own_thread<F, Fut>(address: &BusAddress, serve: F) -> Result<(), TransportError>
where
    F: FnOnce(Transport) -> Fut + Send + 'static,
    Fut: std::future::Future<Output = ()>,
{
    let (opened_tx, opened_rx) = std::sync::mpsc::channel::<Result<(), TransportError>>();
    let address = address.clone();
    std::thread::spawn(move || {
        let rt = match runtime() {
            Ok(rt) => rt,
            Err(e) => {
                let why = format!("cannot start the bus runtime: {e}");
                return drop(opened_tx.send(Err(TransportError::Open(why))));
            }
        };
        rt.block_on(async move {
            match Transport::open(&address, std::time::Duration::from_secs(5)).await {
                Ok(bus) => {
                    let _ = opened_tx.send(Ok(()));
                    serve(bus).await;
                }
                Err(e) => drop(opened_tx.send(Err(e))),
            }
        });
    });
    opened_rx.recv().map_err(|_| TransportError::Closed)?
}

/// SocketCAN where the operating system has none: it cannot be opened, so it is never built.
#[cfg(not(target_os = "linux"))]
pub enum SocketCanLink {}

#[cfg(not(target_os = "linux"))]
impl SocketCanLink {
    fn open(interface: &str) -> Result<Self, TransportError> {
        Err(TransportError::Open(format!(
            "socketcan:{interface}: SocketCAN exists only on Linux; reach the bus through \
             socketcand (socketcand://HOST:PORT/BUS) instead"
        )))
    }

    async fn send(&self, _frame: &CanFrame) -> Result<(), TransportError> {
        match *self {}
    }

    async fn recv(&self) -> Result<CanFrame, TransportError> {
        match *self {}
    }
}

/// A bus address as written after `--tcm bus:` or `--bus`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BusAddress {
    /// `socketcand://HOST:PORT/BUS`.
    Socketcand(Url),
    /// `socketcan:IFACE` (`can0`, `vcan0`).
    SocketCan { interface: String },
}

impl BusAddress {
    /// Parses `socketcand://HOST:PORT/BUS` or `socketcan:IFACE`.
    pub fn parse(text: &str) -> Result<BusAddress, TransportError> {
        Self::parse_text(text).map_err(TransportError::Address)
    }

    fn parse_text(text: &str) -> Result<BusAddress, String> {
        if let Some(iface) = text.strip_prefix("socketcan:") {
            let valid = !iface.is_empty()
                && iface.len() < 16
                && iface
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
            if !valid {
                return Err(format!(
                    "`{text}`: expected `socketcan:IFACE` with an interface name of 1 to 15 \
                     letters, digits, `_`, `-` or `.` (like `can0`)"
                ));
            }
            return Ok(BusAddress::SocketCan {
                interface: iface.to_string(),
            });
        }
        if text.starts_with("socketcand://") {
            return Url::parse(text)
                .map(BusAddress::Socketcand)
                .map_err(|e| e.to_string());
        }
        Err(format!(
            "`{text}`: expected a bus as `socketcand://HOST:PORT/BUS` or `socketcan:IFACE`"
        ))
    }

    /// The bus's name in candump logs (`vcan0`, the socketcand bus name).
    pub fn interface(&self) -> &str {
        match self {
            BusAddress::Socketcand(url) => &url.bus,
            BusAddress::SocketCan { interface } => interface,
        }
    }
}

impl std::fmt::Display for BusAddress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BusAddress::Socketcand(url) => write!(f, "{url}"),
            BusAddress::SocketCan { interface } => write!(f, "socketcan:{interface}"),
        }
    }
}

/// An open connection to a bus.
pub enum Transport {
    Socketcand(Sender, Receiver),
    SocketCan(SocketCanLink),
}

impl Transport {
    /// Connects (socketcand: handshake within `timeout`) or opens the interface. Must run
    /// inside a tokio runtime.
    pub async fn open(bus: &BusAddress, timeout: Duration) -> Result<Transport, TransportError> {
        match bus {
            BusAddress::Socketcand(url) => {
                let (tx, rx) = connect(url, timeout).await?;
                Ok(Transport::Socketcand(tx, rx))
            }
            BusAddress::SocketCan { interface } => {
                SocketCanLink::open(interface).map(Transport::SocketCan)
            }
        }
    }

    /// Sends frames in order (one write where the transport allows it).
    pub async fn send_all(&mut self, frames: &[CanFrame]) -> Result<(), TransportError> {
        match self {
            Transport::Socketcand(tx, _) => tx.send_all(frames).await,
            Transport::SocketCan(link) => {
                for f in frames {
                    link.send(f).await?;
                }
                Ok(())
            }
        }
    }

    /// The next frame from another node.
    pub async fn frame(&mut self) -> Result<CanFrame, TransportError> {
        match self {
            Transport::Socketcand(_, rx) => rx.frame().await.map(|(f, _)| f),
            Transport::SocketCan(link) => link.recv().await,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_parse_and_print() {
        for text in ["socketcand://127.0.0.1:29536/vcan0", "socketcan:can0"] {
            assert_eq!(BusAddress::parse(text).unwrap().to_string(), text);
        }
        assert_eq!(
            BusAddress::parse("socketcan:vcan0").unwrap().interface(),
            "vcan0"
        );
        assert_eq!(
            BusAddress::parse("socketcand://h:1/bench")
                .unwrap()
                .interface(),
            "bench"
        );
    }

    #[test]
    fn bad_addresses_say_what_was_expected() {
        for text in [
            "socketcan:",
            "socketcan:a very long interface name",
            "socketcan:can/0",
        ] {
            let e = BusAddress::parse(text).unwrap_err().to_string();
            assert!(e.contains("socketcan:IFACE"), "{e}");
        }
        let e = BusAddress::parse("tcp://h:1").unwrap_err().to_string();
        assert!(e.contains("socketcand://HOST:PORT/BUS"), "{e}");
    }
}
