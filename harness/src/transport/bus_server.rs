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
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            max_element_len: 256,
            hold_after_rawmode: Duration::from_millis(100),
            queue_len: 4096,
        }
    }
}

/// A frame on a bus, with the client it came from.
#[derive(Debug, Clone)]
struct Posted {
    from: u64,
    text: String,
}

type Buses = Arc<Mutex<HashMap<String, broadcast::Sender<Posted>>>>;

fn now_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Serves clients on `listener` until the task is dropped.
pub async fn serve(listener: TcpListener, cfg: BusConfig) -> std::io::Result<()> {
    let buses: Buses = Arc::new(Mutex::new(HashMap::new()));
    let mut next_id = 0u64;
    loop {
        let (stream, _) = listener.accept().await?;
        next_id += 1;
        let (id, buses, cfg) = (next_id, buses.clone(), cfg.clone());
        tokio::spawn(async move {
            // A client's failure (disconnect, reset) ends only its own task.
            let _ = client(stream, id, buses, cfg).await;
        });
    }
}

async fn client(stream: TcpStream, id: u64, buses: Buses, cfg: BusConfig) -> std::io::Result<()> {
    stream.set_nodelay(true)?;
    let (mut rd, wr) = stream.into_split();
    // One writer per client: handshake replies, errors and forwarded frames all queue here.
    let (out, out_rx) = mpsc::channel::<Outgoing>(cfg.queue_len);
    let writer = tokio::spawn(write_loop(wr, out_rx));
    let _ = out.send(Outgoing::Reply(format(&Element::Hi))).await;
    let mut splitter = Splitter::new(cfg.max_element_len);
    let mut buf = vec![0u8; 4096];
    let mut bus: Option<broadcast::Sender<Posted>> = None;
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
                        let tx = buses
                            .lock()
                            .expect("bus table lock")
                            .entry(name)
                            .or_insert_with(|| broadcast::channel(cfg.queue_len).0)
                            .clone();
                        bus = Some(tx);
                        Some(Element::Ok)
                    }
                    (Ok(Element::RawMode), Some(tx)) => {
                        if forwarder.is_none() {
                            let rx = tx.subscribe();
                            forwarder = Some(tokio::spawn(forward_frames(
                                rx,
                                out.clone(),
                                id,
                                cfg.hold_after_rawmode,
                            )));
                        }
                        Some(Element::Ok)
                    }
                    (Ok(Element::Send(frame)), Some(tx)) => {
                        let text = format(&Element::Frame {
                            frame,
                            timestamp_s: now_s(),
                        });
                        // No receivers is fine: the frame goes nowhere.
                        let _ = tx.send(Posted { from: id, text });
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
