//! A CAN frame: classic CAN 2.0 (up to 8 data bytes, data or remote) or CAN FD (up to 64
//! data bytes in the lengths FD allows, with its bit-rate-switch flag), standard or extended
//! identifier.

/// Largest standard identifier (11 bits).
pub const MAX_STANDARD_ID: u32 = 0x7FF;
/// Largest extended identifier (29 bits).
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;
/// The most data a CAN FD frame carries.
pub const MAX_FD_LEN: usize = 64;
/// The data lengths a CAN FD frame can have above 8 bytes (DLC 9..=15).
pub const FD_LENGTHS: [usize; 7] = [12, 16, 20, 24, 32, 48, 64];

/// Whether `len` is a length a CAN FD frame can carry.
pub fn is_fd_len(len: usize) -> bool {
    len <= 8 || FD_LENGTHS.contains(&len)
}

/// One CAN frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: u32,
    extended: bool,
    remote: bool,
    fd: bool,
    /// CAN FD's bit rate switch (the data phase at the faster rate).
    brs: bool,
    len: u8,
    data: [u8; MAX_FD_LEN],
}

fn id_fits(id: u32, extended: bool) -> bool {
    id <= if extended {
        MAX_EXTENDED_ID
    } else {
        MAX_STANDARD_ID
    }
}

impl CanFrame {
    /// A classic data frame; `None` if the identifier does not fit its format or `data` is
    /// over 8 bytes.
    pub fn new(id: u32, extended: bool, data: &[u8]) -> Option<Self> {
        if data.len() > 8 {
            return None;
        }
        Self::build(id, extended, data, false, false)
    }

    /// A CAN FD data frame; `None` if the identifier does not fit or `data` is not a length
    /// FD carries (0..=8, 12, 16, 20, 24, 32, 48, 64).
    pub fn fd(id: u32, extended: bool, data: &[u8], bit_rate_switch: bool) -> Option<Self> {
        if !is_fd_len(data.len()) {
            return None;
        }
        Self::build(id, extended, data, true, bit_rate_switch)
    }

    /// The frame a DBC message of `data.len()` bytes goes in: classic up to 8 bytes, CAN FD
    /// (with bit rate switch) above.
    pub fn for_message(id: u32, extended: bool, data: &[u8]) -> Option<Self> {
        if data.len() <= 8 {
            Self::new(id, extended, data)
        } else {
            Self::fd(id, extended, data, true)
        }
    }

    fn build(id: u32, extended: bool, data: &[u8], fd: bool, brs: bool) -> Option<Self> {
        if !id_fits(id, extended) {
            return None;
        }
        let mut buf = [0u8; MAX_FD_LEN];
        buf[..data.len()].copy_from_slice(data);
        Some(CanFrame {
            id,
            extended,
            remote: false,
            fd,
            brs,
            len: data.len() as u8,
            data: buf,
        })
    }

    /// A remote (RTR) frame requesting `len` bytes (classic CAN only).
    pub fn remote(id: u32, extended: bool, len: u8) -> Option<Self> {
        let mut f = CanFrame::new(id, extended, &[])?;
        if len > 8 {
            return None;
        }
        f.remote = true;
        f.len = len;
        Some(f)
    }

    pub fn id(&self) -> u32 {
        self.id
    }

    pub fn is_extended(&self) -> bool {
        self.extended
    }

    pub fn is_remote(&self) -> bool {
        self.remote
    }

    /// Whether it is a CAN FD frame.
    pub fn is_fd(&self) -> bool {
        self.fd
    }

    /// A CAN FD frame's bit rate switch.
    pub fn bit_rate_switch(&self) -> bool {
        self.brs
    }

    /// The number of data bytes (for a remote frame: the requested length).
    pub fn dlc(&self) -> u8 {
        self.len
    }

    /// The data bytes (empty for a remote frame).
    pub fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..self.len as usize]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_and_lengths_are_bounded() {
        assert!(CanFrame::new(0x7FF, false, &[1, 2]).is_some());
        assert!(CanFrame::new(0x800, false, &[]).is_none());
        assert!(CanFrame::new(0x800, true, &[]).is_some());
        assert!(CanFrame::new(0x2000_0000, true, &[]).is_none());
        assert!(CanFrame::new(1, false, &[0; 9]).is_none());
        let r = CanFrame::remote(0x123, false, 4).unwrap();
        assert!(r.is_remote() && r.dlc() == 4 && r.data().is_empty());
    }

    #[test]
    fn fd_frames_take_the_lengths_fd_allows() {
        let f = CanFrame::fd(0x123, false, &[7; 64], true).unwrap();
        assert!(f.is_fd() && f.bit_rate_switch() && f.data().len() == 64);
        assert!(CanFrame::fd(0x123, false, &[0; 13], false).is_none());
        assert!(CanFrame::fd(0x123, false, &[0; 65], false).is_none());
        assert!(!CanFrame::for_message(1, false, &[0; 8]).unwrap().is_fd());
        assert!(CanFrame::for_message(1, false, &[0; 12]).unwrap().is_fd());
        assert_ne!(
            CanFrame::fd(1, false, &[1], false),
            CanFrame::new(1, false, &[1]),
            "an FD frame is not the classic frame with its bytes"
        );
    }
}
