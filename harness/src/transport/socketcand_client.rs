//! A socketcand rawmode client (`socketcand://HOST:PORT/BUS`): reaches a bench PC running
//! socketcand, or the bench's own userspace bus. Handshake, then frames both ways.

use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::net::TcpStream;

use super::TransportError;
use can_protocol::frame::CanFrame;
use can_protocol::socketcand::{format, parse, Element, Piece, Splitter};

/// A parsed `socketcand://HOST:PORT/BUS` address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Url {
    pub host: String,
    pub port: u16,
    pub bus: String,
}

impl Url {
    pub fn parse(text: &str) -> Result<Url, TransportError> {
        let bad = || TransportError::Address(format!("`{text}` is not socketcand://HOST:PORT/BUS"));
        let rest = text.strip_prefix("socketcand://").ok_or_else(bad)?;
        let (hostport, bus) = rest.split_once('/').ok_or_else(bad)?;
        let (host, port) = hostport.rsplit_once(':').ok_or_else(bad)?;
        let port = port.parse().map_err(|_| bad())?;
        if host.is_empty() || bus.is_empty() || bus.contains(char::is_whitespace) {
            return Err(bad());
        }
        Ok(Url {
            host: host.into(),
            port,
            bus: bus.into(),
        })
    }
}

impl std::fmt::Display for Url {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "socketcand://{}:{}/{}", self.host, self.port, self.bus)
    }
}

/// The receiving half.
pub struct Receiver {
    rd: OwnedReadHalf,
    splitter: Splitter,
    queue: std::collections::VecDeque<Element>,
}

/// The sending half.
pub struct Sender {
    wr: OwnedWriteHalf,
}

/// Connects, opens the bus and enters rawmode within `timeout`.
pub async fn connect(url: &Url, timeout: Duration) -> Result<(Sender, Receiver), TransportError> {
    let work = async {
        let stream = TcpStream::connect((url.host.as_str(), url.port))
            .await
            .map_err(|e| TransportError::Open(format!("{url}: cannot connect: {e}")))?;
        stream
            .set_nodelay(true)
            .map_err(|e| TransportError::Open(format!("{url}: {e}")))?;
        let (rd, wr) = stream.into_split();
        let (mut tx, mut rx) = (
            Sender { wr },
            Receiver {
                rd,
                splitter: Splitter::new(4096),
                queue: Default::default(),
            },
        );
        expect(&mut rx, Element::Hi, url).await?;
        tx.raw(&format(&Element::Open(url.bus.clone()))).await?;
        expect(&mut rx, Element::Ok, url).await?;
        tx.raw(&format(&Element::RawMode)).await?;
        expect(&mut rx, Element::Ok, url).await?;
        Ok::<_, TransportError>((tx, rx))
    };
    tokio::time::timeout(timeout, work)
        .await
        .map_err(|_| TransportError::Handshake(format!("{url}: no handshake within {timeout:?}")))?
}

async fn expect(rx: &mut Receiver, want: Element, url: &Url) -> Result<(), TransportError> {
    match rx.element().await? {
        e if e == want => Ok(()),
        other => Err(TransportError::Handshake(format!(
            "{url}: expected {} in the handshake, got {}",
            format(&want),
            format(&other)
        ))),
    }
}

impl Sender {
    async fn raw(&mut self, text: &str) -> Result<(), TransportError> {
        self.wr
            .write_all(text.as_bytes())
            .await
            .map_err(|e| TransportError::Io(format!("bus write failed: {e}")))
    }

    pub async fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        self.raw(&format(&Element::Send(*frame))).await
    }

    /// Sends several frames in one write.
    pub async fn send_all(&mut self, frames: &[CanFrame]) -> Result<(), TransportError> {
        let text: String = frames.iter().map(|f| format(&Element::Send(*f))).collect();
        self.raw(&text).await
    }
}

impl Receiver {
    /// The next protocol element (frames, errors, echoes).
    pub async fn element(&mut self) -> Result<Element, TransportError> {
        let mut buf = [0u8; 8192];
        loop {
            if let Some(e) = self.queue.pop_front() {
                return Ok(e);
            }
            let n = self
                .rd
                .read(&mut buf)
                .await
                .map_err(|e| TransportError::Io(format!("bus read failed: {e}")))?;
            if n == 0 {
                return Err(TransportError::Closed);
            }
            for piece in self.splitter.push(&buf[..n]) {
                if let Piece::Element(text) = piece {
                    // Unknown elements from a server are skipped rather than fatal.
                    if let Ok(e) = parse(&text) {
                        self.queue.push_back(e);
                    }
                }
            }
        }
    }

    /// The next frame (other elements are skipped); an error frame is a bus error.
    pub async fn frame(&mut self) -> Result<(CanFrame, f64), TransportError> {
        loop {
            match self.element().await? {
                Element::Frame { frame, timestamp_s } => return Ok((frame, timestamp_s)),
                Element::ErrorFrame { class, .. } => return Err(error_frame(class)),
                _ => {}
            }
        }
    }
}

/// The bus error an error frame of `class` reports.
fn error_frame(class: u32) -> TransportError {
    TransportError::BusError(format!(
        "the CAN controller reported an error frame (class {class:#05x}: {})",
        can_protocol::socketcand::error_class_names(class).join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn an_error_frame_from_socketcand_is_a_bus_error() {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        // A socketcand that goes through the handshake, then reports a bus-off.
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let port = listener.local_addr().unwrap().port();
        tokio::spawn(async move {
            let (mut s, _) = listener.accept().await.unwrap();
            let mut buf = [0u8; 256];
            s.write_all(b"< hi >").await.unwrap();
            for _ in 0..2 {
                let _ = s.read(&mut buf).await.unwrap();
                s.write_all(b"< ok >").await.unwrap();
            }
            s.write_all(b"< frame 123 1.000000 0102 >< error 040 2.000000 >")
                .await
                .unwrap();
            let _ = s.read(&mut buf).await;
        });
        let url = Url::parse(&format!("socketcand://127.0.0.1:{port}/can0")).unwrap();
        let (_tx, mut rx) = connect(&url, Duration::from_secs(5)).await.unwrap();
        assert_eq!(rx.frame().await.unwrap().0.id(), 0x123);
        match rx.frame().await {
            Err(TransportError::BusError(why)) => assert!(why.contains("bus-off"), "{why}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn urls_parse_and_print() {
        let u = Url::parse("socketcand://127.0.0.1:29536/vcan0").unwrap();
        assert_eq!(
            u,
            Url {
                host: "127.0.0.1".into(),
                port: 29536,
                bus: "vcan0".into()
            }
        );
        assert_eq!(u.to_string(), "socketcand://127.0.0.1:29536/vcan0");
        for bad in [
            "socketcand://host/vcan0",
            "tcp://h:1/b",
            "socketcand://h:x/b",
            "socketcand://h:1/",
        ] {
            assert!(Url::parse(bad).is_err(), "{bad}");
        }
    }
}
