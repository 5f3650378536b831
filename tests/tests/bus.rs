//! The userspace bus (socketcand rawmode over TCP on loopback): handshake, fan-out to every
//! other client, robustness against garbage, oversized elements, vanishing clients and a
//! flood of frames.

use std::time::Duration;

use harness::transport::bus_server::{serve, serve_with, BusConfig, BusTable};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::time::timeout;

async fn start() -> std::net::SocketAddr {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let cfg = BusConfig {
        hold_after_rawmode: Duration::from_millis(20),
        ..BusConfig::default()
    };
    tokio::spawn(serve(listener, cfg));
    addr
}

/// A server with `cfg` whose bus table the test watches.
async fn start_watched(cfg: BusConfig) -> (std::net::SocketAddr, BusTable) {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let table = BusTable::default();
    tokio::spawn(serve_with(listener, cfg, table.clone()));
    (addr, table)
}

/// Waits up to 2 s for `cond`.
async fn eventually(cond: impl Fn() -> bool) -> bool {
    for _ in 0..200 {
        if cond() {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    cond()
}

/// A test client that reads `< ... >` elements one by one.
struct Client {
    s: TcpStream,
    pending: String,
}

impl Client {
    async fn connect(addr: std::net::SocketAddr) -> Client {
        let s = TcpStream::connect(addr).await.unwrap();
        let mut c = Client {
            s,
            pending: String::new(),
        };
        assert_eq!(c.next().await, "< hi >");
        c
    }

    async fn joined(addr: std::net::SocketAddr, bus: &str) -> Client {
        let mut c = Client::connect(addr).await;
        c.send(&format!("< open {bus} >")).await;
        assert_eq!(c.next().await, "< ok >");
        c.send("< rawmode >").await;
        assert_eq!(c.next().await, "< ok >");
        tokio::time::sleep(Duration::from_millis(40)).await;
        c
    }

    async fn send(&mut self, text: &str) {
        self.s.write_all(text.as_bytes()).await.unwrap();
    }

    /// The next element, or a panic after 2 s.
    async fn next(&mut self) -> String {
        loop {
            if let Some(start) = self.pending.find('<') {
                if let Some(end) = self.pending[start..].find('>') {
                    let el = self.pending[start..start + end + 1].to_string();
                    self.pending.drain(..start + end + 1);
                    return el;
                }
            }
            let mut buf = [0u8; 4096];
            let n = timeout(Duration::from_secs(2), self.s.read(&mut buf))
                .await
                .expect("an element in time")
                .unwrap();
            assert!(n > 0, "server closed the connection");
            self.pending.push_str(&String::from_utf8_lossy(&buf[..n]));
        }
    }

    /// True if nothing arrives within `ms`.
    async fn quiet_for(&mut self, ms: u64) -> bool {
        if self.pending.contains('<') {
            return false;
        }
        let mut buf = [0u8; 64];
        timeout(Duration::from_millis(ms), self.s.read(&mut buf))
            .await
            .is_err()
    }
}

fn frame_parts(el: &str) -> (String, String) {
    let w: Vec<&str> = el
        .trim_matches(|c| c == '<' || c == '>')
        .split_whitespace()
        .collect();
    assert_eq!(w[0], "frame", "{el}");
    (w[1].to_string(), w.get(3).unwrap_or(&"").to_string())
}

#[tokio::test]
async fn frames_fan_out_to_every_other_client_on_the_bus() {
    let addr = start().await;
    let mut a = Client::joined(addr, "vcan0").await;
    let mut b = Client::joined(addr, "vcan0").await;
    let mut c = Client::joined(addr, "vcan0").await;
    let mut other = Client::joined(addr, "vcan1").await;
    a.send("< send 123 3 1 a ff >").await;
    for x in [&mut b, &mut c] {
        assert_eq!(
            frame_parts(&x.next().await),
            ("123".into(), "010AFF".into())
        );
    }
    assert!(
        a.quiet_for(100).await,
        "a sender does not receive its own frame"
    );
    assert!(other.quiet_for(100).await, "another bus does not see it");
    b.send("< echo >").await;
    assert_eq!(b.next().await, "< echo >");
}

#[tokio::test]
async fn garbage_and_oversized_elements_get_an_error_and_nobody_else_notices() {
    let addr = start().await;
    let mut a = Client::joined(addr, "vcan0").await;
    let mut b = Client::joined(addr, "vcan0").await;
    a.send("< launch missiles >").await;
    assert_eq!(a.next().await, "< error unknown command >");
    a.send("hello").await;
    assert!(a.next().await.starts_with("< error malformed"));
    let huge = format!("< send {} >", "A".repeat(10_000));
    a.send(&huge).await;
    assert!(a.next().await.starts_with("< error malformed"));
    a.send("< send 123 2 01 >").await;
    assert!(a.next().await.starts_with("< error DLC 2"));
    // Still a working client, and b saw none of it.
    a.send("< send 7FF 0 >").await;
    assert_eq!(frame_parts(&b.next().await), ("7FF".into(), "".into()));
}

#[tokio::test]
async fn clients_that_vanish_do_not_disturb_the_bus() {
    let addr = start().await;
    let mut a = Client::joined(addr, "vcan0").await;
    let mut b = Client::joined(addr, "vcan0").await;
    for _ in 0..5 {
        let mut gone = Client::joined(addr, "vcan0").await;
        gone.send("< send 100 1 0").await; // half an element, then the connection drops
        drop(gone);
    }
    a.send("< send 200 1 42 >").await;
    assert_eq!(frame_parts(&b.next().await), ("200".into(), "42".into()));
    let mut late = Client::joined(addr, "vcan0").await;
    b.send("< send 201 1 43 >").await;
    assert_eq!(frame_parts(&late.next().await), ("201".into(), "43".into()));
    assert_eq!(frame_parts(&a.next().await), ("201".into(), "43".into()));
}

#[tokio::test]
async fn a_flood_of_frames_arrives_complete_and_in_order() {
    let addr = start().await;
    let mut a = Client::joined(addr, "vcan0").await;
    let mut b = Client::joined(addr, "vcan0").await;
    let n = 2000u32;
    let mut text = String::new();
    for i in 0..n {
        text.push_str(&format!("< send 10 2 {:02X} {:02X} >", i >> 8, i & 0xFF));
    }
    a.send(&text).await;
    for i in 0..n {
        let (_, data) = frame_parts(&b.next().await);
        assert_eq!(data, format!("{:02X}{:02X}", i >> 8, i & 0xFF), "frame {i}");
    }
}

#[tokio::test]
async fn a_bus_name_is_freed_when_its_last_client_leaves_it() {
    // 20,000 opens from one client once took the server from 13 MB to 4.5 GB, held after
    // the client left.
    let (addr, table) = start_watched(BusConfig::default()).await;
    let mut a = Client::connect(addr).await;
    for i in 0..3000 {
        a.send(&format!("< open bus{i} >")).await;
        assert_eq!(a.next().await, "< ok >");
    }
    assert_eq!(
        table.bus_count(),
        1,
        "a client holds the one bus it opened last"
    );
    let b = Client::joined(addr, "shared").await;
    let mut c = Client::joined(addr, "shared").await;
    assert_eq!(table.bus_count(), 2);
    drop(a);
    assert!(eventually(|| table.bus_count() == 1).await);
    drop(b);
    // `c` still has it: the bus stays, and works.
    tokio::time::sleep(Duration::from_millis(50)).await;
    assert_eq!(table.bus_count(), 1);
    c.send("< echo >").await;
    assert_eq!(c.next().await, "< echo >");
    drop(c);
    assert!(eventually(|| table.bus_count() == 0 && table.client_count() == 0).await);
}

#[tokio::test]
async fn one_bus_or_client_too_many_is_refused_and_the_rest_go_on() {
    let cfg = BusConfig {
        max_buses: 2,
        max_clients: 3,
        hold_after_rawmode: Duration::from_millis(20),
        ..BusConfig::default()
    };
    let (addr, table) = start_watched(cfg).await;
    let mut a = Client::joined(addr, "one").await;
    let mut b = Client::joined(addr, "two").await;
    let mut c = Client::connect(addr).await;
    c.send("< open three >").await;
    assert_eq!(c.next().await, "< error too many buses open (at most 2) >");
    // A fourth client is told and closed.
    let mut d = TcpStream::connect(addr).await.unwrap();
    let mut text = String::new();
    timeout(Duration::from_secs(2), d.read_to_string(&mut text))
        .await
        .expect("the refusal in time")
        .unwrap();
    assert_eq!(text, "< error too many clients (at most 3) >");
    // The three connected still work; when one leaves, a new one gets in.
    a.send("< echo >").await;
    assert_eq!(a.next().await, "< echo >");
    drop(c);
    assert!(eventually(|| table.client_count() == 2).await);
    let mut e = Client::connect(addr).await;
    e.send("< open two >").await;
    assert_eq!(e.next().await, "< ok >");
    b.send("< echo >").await;
    assert_eq!(b.next().await, "< echo >");
}
