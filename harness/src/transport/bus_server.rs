//! The userspace CAN bus for machines without kernel CAN: a socketcand rawmode server on TCP
//! that fans every frame a client sends out to every other client on the same bus name,
//! timestamped on reception.
//!
//! It is joinable by any socketcand client (python-can's `socketcand` interface among them):
//! each handshake reply goes out as its own write, and frames are held back for a moment
//! after `< rawmode >` because python-can reads the handshake with single `recv` calls. It
//! binds to loopback unless told otherwise, bounds every element's length, answers garbage
//! with `< error ... >` and stays up when clients vanish. A client that cannot keep up loses
//! frames (it lags its bus's broadcast) rather than slowing the others.
//!
//! Bounded: a bus name lives while a client has it open (a client that opens another bus
//! leaves the first); at most [`BusConfig::max_buses`] names and
//! [`BusConfig::max_clients`] clients at once (one more is answered `< error ... >` and
//! closed); a failed accept (the process out of file descriptors) waits and goes on.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{broadcast, mpsc};

use can_protocol::socketcand::{format, parse, Element, Piece, Splitter};

/// Default socketcand port.
pub const DEFAULT_PORT: u16 = 29536;

/// How the bus behaves.
#[derive(Debug, Clone)]
pub struct BusConfig {
    /// Longest element accepted, bytes.
    pub max_element_len: usize,
    /// Frames wait this long after a client enters rawmode.
    pub hold_after_rawmode: Duration,
    /// Frames buffered per bus for a slow client before it starts losing them.
    pub queue_len: usize,
    /// Bus names open at once.
    pub max_buses: usize,
    /// Clients connected at once.
    pub max_clients: usize,
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            max_element_len: 256,
            hold_after_rawmode: Duration::from_millis(100),
            queue_len: 4096,
            max_buses: 1024,
            max_clients: 1024,
        }
    }
}

/// How long the server waits after a failed accept before it accepts again.
const ACCEPT_RETRY: Duration = Duration::from_millis(50);

/// A frame on a bus, with the client it came from.
#[derive(Debug, Clone)]
struct Posted {
    from: u64,
    text: String,
}

/// One open bus: its broadcast and how many clients have it open.
type OpenBus = (broadcast::Sender<Posted>, usize);

/// The open buses by name, and the clients connected.
#[derive(Clone, Default)]
pub struct BusTable {
    buses: Arc<Mutex<HashMap<String, OpenBus>>>,
    clients: Arc<std::sync::atomic::AtomicUsize>,
}

/// A client's hold on one bus; the name is freed when the last hold goes.
struct Membership {
    table: BusTable,
    name: String,
    tx: broadcast::Sender<Posted>,
}

impl Drop for Membership {
    fn drop(&mut self) {
        let mut buses = self.table.buses.lock().expect("bus table lock");
        if let Some((_, n)) = buses.get_mut(&self.name) {
            *n -= 1;
            if *n == 0 {
                buses.remove(&self.name);
            }
        }
    }
}

/// A client's place among [`BusConfig::max_clients`], given back when it leaves.
struct Seat(Arc<std::sync::atomic::AtomicUsize>);

impl Drop for Seat {
    fn drop(&mut self) {
        self.0.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

impl BusTable {
    /// Bus names open now.
    pub fn bus_count(&self) -> usize {
        self.buses.lock().expect("bus table lock").len()
    }

    /// Clients connected now.
    pub fn client_count(&self) -> usize {
        self.clients.load(std::sync::atomic::Ordering::SeqCst)
    }

    fn seat(&self, max: usize) -> Option<Seat> {
        use std::sync::atomic::Ordering;
        let taken = self.clients.fetch_add(1, Ordering::SeqCst);
        let seat = Seat(self.clients.clone());
        (taken < max).then_some(seat)
    }

    fn join(&self, name: String, cfg: &BusConfig) -> Result<Membership, String> {
        let mut buses = self.buses.lock().expect("bus table lock");
        if !buses.contains_key(&name) && buses.len() >= cfg.max_buses {
            return Err(format!("too many buses open (at most {})", cfg.max_buses));
        }
        let entry = buses
            .entry(name.clone())
            .or_insert_with(|| (broadcast::channel(cfg.queue_len).0, 0));
        entry.1 += 1;
        Ok(Membership {
            table: self.clone(),
            name,
            tx: entry.0.clone(),
        })
    }
}

fn now_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Serves clients on `listener` until the task is dropped.
pub async fn serve(listener: TcpListener, cfg: BusConfig) -> std::io::Result<()> {
    serve_with(listener, cfg, BusTable::default()).await
}

/// [`serve`] with the bus table given (to watch it).
pub async fn serve_with(
    listener: TcpListener,
    cfg: BusConfig,
    table: BusTable,
) -> std::io::Result<()> {
    let mut next_id = 0u64;
    loop {
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            // Out of file descriptors (or a connection reset before it was accepted): the
            // clients already in go on; accept again in a moment.
            Err(_) => {
                tokio::time::sleep(ACCEPT_RETRY).await;
                continue;
            }
        };
        next_id += 1;
        let (id, table, cfg) = (next_id, table.clone(), cfg.clone());
        tokio::spawn(async move {
            let Some(seat) = table.seat(cfg.max_clients) else {
                let mut stream = stream;
                let refusal = format(&Element::Error(format!(
                    "too many clients (at most {})",
                    cfg.max_clients
                )));
                let _ = stream.write_all(refusal.as_bytes()).await;
                return;
            };
            // A client's failure (disconnect, reset) ends only its own task.
            let _ = client(stream, id, table, cfg).await;
            drop(seat);
        });
    }
}

async fn client(
    stream: TcpStream,
    id: u64,
    table: BusTable,
    cfg: BusConfig,
) -> std::io::Result<()> {
    stream.set_nodelay(true)?;
    let (mut rd, wr) = stream.into_split();
    // One writer per client: handshake replies, errors and forwarded frames all queue here.
    let (out, out_rx) = mpsc::channel::<Outgoing>(cfg.queue_len);
    let writer = tokio::spawn(write_loop(wr, out_rx));
    let _ = out.send(Outgoing::Reply(format(&Element::Hi))).await;
    let mut splitter = Splitter::new(cfg.max_element_len);
    let mut buf = vec![0u8; 4096];
    let mut bus: Option<Membership> = None;
    let mut forwarder: Option<tokio::task::JoinHandle<()>> = None;
    let result = loop {
        let n = match rd.read(&mut buf).await {
            Ok(0) => break Ok(()),
            Ok(n) => n,
            Err(e) => break Err(e),
        };
        for piece in splitter.push(&buf[..n]) {
            let reply = match piece {
                Piece::Garbage => Some(Element::Error("malformed or oversized element".into())),
                Piece::Element(text) => match (parse(&text), &bus) {
                    (Ok(Element::Open(name)), _) => {
                        // Leave the bus open so far first (its name may go).
                        bus = None;
                        if let Some(f) = forwarder.take() {
                            f.abort();
                        }
                        match table.join(name, &cfg) {
                            Ok(m) => {
                                bus = Some(m);
                                Some(Element::Ok)
                            }
                            Err(why) => Some(Element::Error(why)),
                        }
                    }
                    (Ok(Element::RawMode), Some(m)) => {
                        if forwarder.is_none() {
                            let rx = m.tx.subscribe();
                            forwarder = Some(tokio::spawn(forward_frames(
                                rx,
                                out.clone(),
                                id,
                                cfg.hold_after_rawmode,
                            )));
                        }
                        Some(Element::Ok)
                    }
                    (Ok(Element::Send(frame)), Some(m)) => {
                        let text = format(&Element::Frame {
                            frame,
                            timestamp_s: now_s(),
                        });
                        // No receivers is fine: the frame goes nowhere.
                        let _ = m.tx.send(Posted { from: id, text });
                        None
                    }
                    (Ok(Element::RawMode | Element::Send(_)), None) => {
                        Some(Element::Error("open a bus first".into()))
                    }
                    (Ok(Element::Echo), _) => Some(Element::Echo),
                    (Ok(_), _) => Some(Element::Error("unknown command".into())),
                    (Err(why), _) => Some(Element::Error(why.0)),
                },
            };
            if let Some(reply) = reply {
                if out.send(Outgoing::Reply(format(&reply))).await.is_err() {
                    break;
                }
            }
        }
    };
    if let Some(f) = forwarder {
        f.abort();
    }
    drop(out);
    let _ = writer.await;
    result
}

/// What a client's writer sends: a reply to one of its commands, or a frame from the bus.
#[derive(Debug)]
enum Outgoing {
    Reply(String),
    Frame(String),
}

/// Writes a client's queue. Replies go out one write each (python-can reads the handshake
/// with single `recv` calls); frames already waiting are coalesced into one write, which
/// saves a system call and a wake-up per frame when a node sends a burst.
async fn write_loop(mut wr: tokio::net::tcp::OwnedWriteHalf, mut rx: mpsc::Receiver<Outgoing>) {
    let mut pending: Option<Outgoing> = None;
    let mut batch = String::new();
    loop {
        let first = match pending.take() {
            Some(o) => o,
            None => match rx.recv().await {
                Some(o) => o,
                None => return,
            },
        };
        batch.clear();
        match first {
            Outgoing::Reply(text) => batch.push_str(&text),
            Outgoing::Frame(text) => {
                batch.push_str(&text);
                while batch.len() < 16 * 1024 {
                    match rx.try_recv() {
                        Ok(Outgoing::Frame(more)) => batch.push_str(&more),
                        Ok(reply) => {
                            pending = Some(reply);
                            break;
                        }
                        Err(_) => break,
                    }
                }
            }
        }
        if wr.write_all(batch.as_bytes()).await.is_err() {
            return;
        }
    }
}

/// Copies the bus's frames (not the client's own) to the client's writer once the
/// post-rawmode hold is over. A full writer queue drops the frame for this client only.
async fn forward_frames(
    mut rx: broadcast::Receiver<Posted>,
    out: mpsc::Sender<Outgoing>,
    id: u64,
    hold: Duration,
) {
    tokio::time::sleep(hold).await;
    loop {
        match rx.recv().await {
            Ok(p) if p.from == id => {}
            Ok(p) => {
                if let Err(mpsc::error::TrySendError::Closed(_)) =
                    out.try_send(Outgoing::Frame(p.text))
                {
                    return;
                }
            }
            Err(broadcast::error::RecvError::Lagged(_)) => {}
            Err(broadcast::error::RecvError::Closed) => return,
        }
    }
}
