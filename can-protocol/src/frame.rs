//! A classic CAN frame (up to 8 data bytes), standard or extended identifier, data or remote.

/// Largest standard identifier (11 bits).
pub const MAX_STANDARD_ID: u32 = 0x7FF;
/// Largest extended identifier (29 bits).
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;

/// One CAN 2.0 frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: u32,
    extended: bool,
    remote: bool,
    len: u8,
    data: [u8; 8],
}

impl CanFrame {
    /// A data frame; `None` if the identifier does not fit its format or `data` is over 8
    /// bytes.
    pub fn new(id: u32, extended: bool, data: &[u8]) -> Option<Self> {
        let max = if extended {
            MAX_EXTENDED_ID
        } else {
            MAX_STANDARD_ID
        };
        if id > max || data.len() > 8 {
            return None;
        }
        let mut buf = [0u8; 8];
        buf[..data.len()].copy_from_slice(data);
        Some(CanFrame {
            id,
            extended,
            remote: false,
            len: data.len() as u8,
            data: buf,
        })
    }

    /// A remote (RTR) frame requesting `len` bytes.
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

    /// Data length code (for a remote frame: the requested length).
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
}
