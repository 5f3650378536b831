//! Kernel CAN through SocketCAN (`socketcan:can0`, `socketcan:vcan0`): frame conversion
//! between the bench's [`CanFrame`] and the socketcan crate's (classic and CAN FD), and an
//! async CAN FD socket (it carries classic frames too; an FD frame on an interface whose MTU
//! is classic fails to send with the kernel's reason). Machines
//! without kernel CAN (no vcan module, `AF_CAN` unsupported) fail to open with a clear
//! reason, which tests report as a skip. Linux only (the module is not built elsewhere;
//! [`super::Transport`] then says SocketCAN needs Linux).

use super::TransportError;
use can_protocol::frame::CanFrame;
use socketcan::{CanAnyFrame, EmbeddedFrame, ExtendedId, Id, StandardId};

/// The socketcan crate's frame for a bench frame.
pub fn to_socketcan(frame: &CanFrame) -> CanAnyFrame {
    let id: Id = if frame.is_extended() {
        ExtendedId::new(frame.id())
            .expect("a CanFrame's extended id fits 29 bits")
            .into()
    } else {
        StandardId::new(frame.id() as u16)
            .expect("a CanFrame's standard id fits 11 bits")
            .into()
    };
    if frame.is_fd() {
        let mut fd = socketcan::CanFdFrame::new(id, frame.data())
            .expect("a CanFrame's FD length is one FD carries");
        fd.set_brs(frame.bit_rate_switch());
        return CanAnyFrame::Fd(fd);
    }
    let made = if frame.is_remote() {
        socketcan::CanFrame::new_remote(id, frame.dlc() as usize)
    } else {
        socketcan::CanFrame::new(id, frame.data())
    };
    CanAnyFrame::from(made.expect("a classic CanFrame has at most 8 bytes"))
}

/// A bench frame from a socketcan frame; an error frame is the bus error it reports.
pub fn from_socketcan(frame: &CanAnyFrame) -> Result<CanFrame, TransportError> {
    let split = |id: Id| match id {
        Id::Standard(s) => (u32::from(s.as_raw()), false),
        Id::Extended(e) => (e.as_raw(), true),
    };
    let made = match frame {
        CanAnyFrame::Error(e) => {
            return Err(TransportError::BusError(format!(
                "the CAN controller reported an error frame ({})",
                e.into_error()
            )))
        }
        CanAnyFrame::Normal(f) => {
            let (id, extended) = split(f.id());
            CanFrame::new(id, extended, f.data())
        }
        CanAnyFrame::Remote(f) => {
            let (id, extended) = split(f.id());
            CanFrame::remote(id, extended, f.dlc() as u8)
        }
        CanAnyFrame::Fd(f) => {
            let (id, extended) = split(f.id());
            CanFrame::fd(id, extended, f.data(), f.is_brs())
        }
    };
    Ok(made.expect("a socketcan frame fits a bench frame"))
}

/// An open SocketCAN interface.
pub struct SocketCanLink {
    socket: socketcan::tokio::CanFdSocket,
    interface: String,
}

impl SocketCanLink {
    /// Opens `interface` (`can0`, `vcan0`). The error says why, including "the kernel has no
    /// CAN" when `AF_CAN` is missing.
    pub fn open(interface: &str) -> Result<Self, TransportError> {
        if let Err(e) = kernel_can_probe() {
            return Err(TransportError::Open(describe_open_error(interface, &e)));
        }
        socketcan::tokio::CanFdSocket::open(interface)
            .map(|socket| SocketCanLink {
                socket,
                interface: interface.to_string(),
            })
            .map_err(|e| TransportError::Open(describe_open_error(interface, &e)))
    }

    pub fn interface(&self) -> &str {
        &self.interface
    }

    pub async fn send(&self, frame: &CanFrame) -> Result<(), TransportError> {
        self.socket
            .write_frame(&to_socketcan(frame))
            .await
            .map_err(|e| {
                TransportError::Io(format!("socketcan:{}: send failed: {e}", self.interface))
            })
    }

    /// The next data or remote frame; an error frame is a bus error naming the interface.
    pub async fn recv(&self) -> Result<CanFrame, TransportError> {
        let f = self.socket.read_frame().await.map_err(|e| {
            TransportError::Io(format!("socketcan:{}: receive failed: {e}", self.interface))
        })?;
        from_socketcan(&f).map_err(|e| match e {
            TransportError::BusError(why) => {
                TransportError::BusError(format!("socketcan:{}: {why}", self.interface))
            }
            other => other,
        })
    }
}

/// Linux's `AF_CAN` address family and its raw protocol.
const AF_CAN: i32 = 29;
const CAN_RAW: i32 = 1;

/// Whether the kernel has CAN at all: a raw `AF_CAN` socket can be created (it fails with
/// EAFNOSUPPORT on kernels built without CAN).
pub fn kernel_can_probe() -> std::io::Result<()> {
    socket2::Socket::new(
        socket2::Domain::from(AF_CAN),
        socket2::Type::RAW,
        Some(socket2::Protocol::from(CAN_RAW)),
    )
    .map(drop)
}

/// Why opening failed, in the words a bench engineer needs.
pub fn describe_open_error(interface: &str, e: &std::io::Error) -> String {
    match e.raw_os_error() {
        Some(97) => format!("socketcan:{interface}: kernel has no CAN (EAFNOSUPPORT)"),
        Some(19) => format!("socketcan:{interface}: no such CAN interface (ENODEV); is the kernel's CAN/vcan support loaded and the interface up?"),
        _ => format!("socketcan:{interface}: cannot open: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_convert_both_ways() {
        let frames = [
            CanFrame::new(0x123, false, &[1, 2, 3]).unwrap(),
            CanFrame::new(0x7FF, false, &[]).unwrap(),
            CanFrame::new(0x18DA_F110, true, &[0xFF; 8]).unwrap(),
            CanFrame::remote(0x0C8, false, 8).unwrap(),
            CanFrame::remote(0x1ABC_DEF0, true, 0).unwrap(),
            CanFrame::fd(0x123, false, &[0xA5; 64], true).unwrap(),
            CanFrame::fd(0x18DA_F110, true, &[1, 2, 3], false).unwrap(),
        ];
        for f in frames {
            let sc = to_socketcan(&f);
            assert_eq!(from_socketcan(&sc), Ok(f), "{f:?}");
        }
    }

    #[test]
    fn an_error_frame_is_a_bus_error_naming_what_the_controller_reported() {
        // CAN_ERR_BUSOFF (0x40): the controller went bus-off.
        let busoff = socketcan::CanErrorFrame::new_error(0x40, &[]).unwrap();
        match from_socketcan(&CanAnyFrame::Error(busoff)) {
            Err(TransportError::BusError(why)) => assert!(why.contains("bus off"), "{why}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_probe_agrees_with_opening() {
        // Whatever this kernel has: if AF_CAN is missing, opening says so.
        if let Err(e) = kernel_can_probe() {
            let err = SocketCanLink::open("vcan0")
                .err()
                .expect("cannot open without AF_CAN");
            assert_eq!(err, TransportError::Open(describe_open_error("vcan0", &e)));
        }
    }

    #[test]
    fn open_errors_name_the_reason() {
        let nocan = std::io::Error::from_raw_os_error(97);
        assert_eq!(
            describe_open_error("vcan0", &nocan),
            "socketcan:vcan0: kernel has no CAN (EAFNOSUPPORT)"
        );
        let nodev = std::io::Error::from_raw_os_error(19);
        assert!(describe_open_error("can0", &nodev).contains("ENODEV"));
    }
}
