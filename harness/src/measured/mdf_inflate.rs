//! Compressed MDF4 data (`##DZ` blocks, MDF 4.1: deflate, or a byte transposition and
//! deflate), which calibration tools and asammdf (`compression=1` or `2`) write and the MDF
//! reader does not read: every `##DZ` block reachable from the header is inflated into the
//! block it was compressed from (`##DT`, `##SD`, ...), appended to the file's bytes, and
//! every link to the compressed block is pointed at the inflated one. Nothing else moves,
//! so offsets in data lists stay valid (they count uncompressed bytes).
//!
//! Block layout (ASAM MDF 4.1): `id[4]`, 4 reserved bytes, `length: u64`, `link_count: u64`,
//! the links (`u64` file offsets, 0 for none), then the data. A DZ block's data:
//! `org_block_type[2]`, `zip_type: u8` (0 deflate, 1 transposition + deflate), a reserved
//! byte, `zip_parameter: u32` (the transposition's record length), `org_data_length: u64`,
//! `data_length: u64`, then the zlib stream.

use std::collections::{HashMap, HashSet};
use std::io::Read;

const HEADER_LEN: usize = 24;
/// Where the header block (`##HD`) starts, after the 64-byte identification block.
const HD_OFFSET: u64 = 64;

/// Largest data block a compressed block may inflate to, bytes (a recording of hours at
/// 10 ms is tens of MB).
pub const MAX_INFLATED_BYTES: usize = 1 << 30;

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    let b = bytes.get(at..at + 8)?;
    Some(u64::from_le_bytes(b.try_into().ok()?))
}

/// A block's id and links, if a block header starts at `addr`.
fn block_at(bytes: &[u8], addr: u64) -> Result<([u8; 4], Vec<u64>), String> {
    let a = usize::try_from(addr).map_err(|_| format!("link {addr:#x} out of range"))?;
    let id: [u8; 4] = bytes
        .get(a..a + 4)
        .and_then(|b| b.try_into().ok())
        .ok_or_else(|| format!("link {addr:#x} points past the end of the file"))?;
    if &id[..2] != b"##" {
        return Err(format!("no block at {addr:#x} (a link points into data)"));
    }
    let count = u64_at(bytes, a + 16).ok_or_else(|| format!("block at {addr:#x} truncated"))?;
    // Checked: a hostile count must not wrap around to a small end (fuzzing found one that
    // asked for an allocation of 2^64 links).
    let count = usize::try_from(count)
        .ok()
        .filter(|&c| {
            c.checked_mul(8)
                .and_then(|n| n.checked_add(a + HEADER_LEN))
                .is_some_and(|end| end <= bytes.len())
        })
        .ok_or_else(|| format!("block at {addr:#x}: link count {count} runs past the file"))?;
    let links = (0..count)
        .map(|i| u64_at(bytes, a + HEADER_LEN + 8 * i).expect("checked above"))
        .collect();
    Ok((id, links))
}

/// Undoes the DZ transposition: the first `rows * columns` bytes were stored column by
/// column; the rest as they were.
fn untranspose(data: &[u8], columns: usize) -> Vec<u8> {
    if columns <= 1 {
        return data.to_vec();
    }
    let rows = data.len() / columns;
    let mut out = vec![0u8; data.len()];
    for c in 0..columns {
        for r in 0..rows {
            out[r * columns + c] = data[c * rows + r];
        }
    }
    out[rows * columns..].copy_from_slice(&data[rows * columns..]);
    out
}

/// The block a DZ block at `addr` was compressed from, header and data.
fn inflate_block(bytes: &[u8], addr: u64) -> Result<Vec<u8>, String> {
    let a = addr as usize;
    let d = a + HEADER_LEN; // no links
    let field = |off: usize, len: usize| {
        bytes
            .get(d + off..d + off + len)
            .ok_or_else(|| format!("DZ block at {addr:#x} truncated"))
    };
    let org_type = field(0, 2)?;
    let zip_type = field(2, 1)?[0];
    let zip_parameter = u32::from_le_bytes(field(4, 4)?.try_into().expect("4 bytes")) as usize;
    let org_len = u64::from_le_bytes(field(8, 8)?.try_into().expect("8 bytes")) as usize;
    let data_len = u64::from_le_bytes(field(16, 8)?.try_into().expect("8 bytes")) as usize;
    let stream = field(24, data_len)?;
    if org_len > MAX_INFLATED_BYTES {
        return Err(format!(
            "DZ block at {addr:#x}: inflates to {org_len} bytes, at most {MAX_INFLATED_BYTES}"
        ));
    }
    // The header's length is the limit (a stream that inflates further is an error, not a
    // bomb), and no more than the stream could hold is reserved up front.
    let mut raw = Vec::with_capacity(org_len.min(stream.len().saturating_mul(16)));
    flate2::read::ZlibDecoder::new(stream)
        .take(org_len as u64 + 1)
        .read_to_end(&mut raw)
        .map_err(|e| format!("DZ block at {addr:#x}: cannot inflate: {e}"))?;
    if raw.len() != org_len {
        return Err(format!(
            "DZ block at {addr:#x}: inflated to {} bytes, its header says {org_len}",
            raw.len()
        ));
    }
    let data = match zip_type {
        0 => raw,
        1 => untranspose(&raw, zip_parameter),
        other => {
            return Err(format!(
                "DZ block at {addr:#x}: unknown zip type {other} (0 deflate, 1 transposition + deflate)"
            ))
        }
    };
    let mut block = Vec::with_capacity(HEADER_LEN + data.len());
    block.extend_from_slice(b"##");
    block.extend_from_slice(org_type);
    block.extend_from_slice(&[0; 4]);
    block.extend_from_slice(&((HEADER_LEN + data.len()) as u64).to_le_bytes());
    block.extend_from_slice(&0u64.to_le_bytes());
    block.extend_from_slice(&data);
    Ok(block)
}

/// The file's bytes with every compressed data block inflated; the bytes unchanged when
/// there is none.
pub fn inflate(mut bytes: Vec<u8>) -> Result<Vec<u8>, String> {
    if !bytes.windows(4).any(|w| w == b"##DZ") {
        return Ok(bytes);
    }
    // Every block reachable from the header, and which link slots point at DZ blocks.
    let mut seen = HashSet::new();
    let mut todo = vec![HD_OFFSET];
    let mut dz_links: Vec<(usize, u64)> = Vec::new();
    while let Some(addr) = todo.pop() {
        if !seen.insert(addr) {
            continue;
        }
        let (_, links) = block_at(&bytes, addr)?;
        for (i, &l) in links.iter().enumerate() {
            if l == 0 {
                continue;
            }
            let (id, _) = block_at(&bytes, l)?;
            let slot = addr as usize + HEADER_LEN + 8 * i;
            if &id == b"##DZ" {
                dz_links.push((slot, l));
            } else {
                todo.push(l);
            }
        }
    }
    let mut inflated: HashMap<u64, u64> = HashMap::new();
    for (slot, dz) in dz_links {
        let new_addr = match inflated.get(&dz) {
            Some(&a) => a,
            None => {
                let block = inflate_block(&bytes, dz)?;
                bytes.resize(bytes.len().next_multiple_of(8), 0);
                let a = bytes.len() as u64;
                bytes.extend_from_slice(&block);
                inflated.insert(dz, a);
                a
            }
        };
        bytes[slot..slot + 8].copy_from_slice(&new_addr.to_le_bytes());
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn transposition_is_undone_with_the_tail_kept() {
        // Three records of 2 bytes (a1 a2, b1 b2, c1 c2) stored by column, then a tail.
        let stored = [1, 3, 5, 2, 4, 6, 9];
        assert_eq!(untranspose(&stored, 2), vec![1, 2, 3, 4, 5, 6, 9]);
        assert_eq!(untranspose(&stored, 1), stored.to_vec());
    }

    #[test]
    fn hostile_link_counts_and_lengths_are_errors_not_aborts() {
        // Found by tests/tests/fuzz.rs: a link count whose end wrapped around asked for an
        // allocation of 2^64 links (capacity overflow, a panic in the reader).
        let mut f = vec![0u8; 64];
        f[..8].copy_from_slice(b"MDF     ");
        f.extend(header(b"##HD", 32, &[]));
        f.extend(b"##DZ".iter().chain([0u8; 20].iter()));
        f[64 + 16..64 + 24].copy_from_slice(&(u64::MAX / 4).to_le_bytes());
        let e = inflate(f).unwrap_err();
        assert!(e.contains("link count"), "{e}");
        // A DZ block that says it inflates to an exabyte.
        let mut f = file_with_dz(&[1, 2, 3, 4, 5, 6, 7, 8]);
        let org_len_at = 64 + 32 + HEADER_LEN + 8;
        f[org_len_at..org_len_at + 8].copy_from_slice(&(1u64 << 60).to_le_bytes());
        let e = inflate(f).unwrap_err();
        assert!(e.contains("at most"), "{e}");
    }

    fn header(id: &[u8; 4], length: u64, links: &[u64]) -> Vec<u8> {
        let mut b = id.to_vec();
        b.extend_from_slice(&[0; 4]);
        b.extend_from_slice(&length.to_le_bytes());
        b.extend_from_slice(&(links.len() as u64).to_le_bytes());
        for l in links {
            b.extend_from_slice(&l.to_le_bytes());
        }
        b
    }

    /// A file of an identification block, a header linking to a DZ block holding `payload`
    /// transposed in records of 4 bytes.
    fn file_with_dz(payload: &[u8]) -> Vec<u8> {
        let rows = payload.len() / 4;
        let mut stored = vec![0u8; payload.len()];
        for r in 0..rows {
            for c in 0..4 {
                stored[c * rows + r] = payload[r * 4 + c];
            }
        }
        stored[rows * 4..].copy_from_slice(&payload[rows * 4..]);
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&stored).unwrap();
        let zipped = z.finish().unwrap();
        let mut f = vec![0u8; 64];
        f[..8].copy_from_slice(b"MDF     ");
        let dz_addr = 64 + 32;
        f.extend(header(b"##HD", 32, &[dz_addr]));
        let mut dz = header(b"##DZ", (HEADER_LEN + 24 + zipped.len()) as u64, &[]);
        dz.extend_from_slice(b"DT");
        dz.push(1);
        dz.push(0);
        dz.extend_from_slice(&4u32.to_le_bytes());
        dz.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        dz.extend_from_slice(&(zipped.len() as u64).to_le_bytes());
        dz.extend_from_slice(&zipped);
        f.extend(dz);
        f
    }

    #[test]
    fn a_dz_block_is_inflated_and_its_link_moved() {
        let payload: Vec<u8> = (0..103u8).collect();
        let out = inflate(file_with_dz(&payload)).unwrap();
        let link = u64_at(&out, 64 + HEADER_LEN).unwrap() as usize;
        assert_eq!(link % 8, 0);
        assert_eq!(&out[link..link + 4], b"##DT");
        assert_eq!(
            u64_at(&out, link + 8).unwrap() as usize,
            HEADER_LEN + payload.len()
        );
        assert_eq!(&out[link + HEADER_LEN..], &payload[..]);
    }

    #[test]
    fn damaged_compressed_data_is_a_located_error() {
        let mut f = file_with_dz(&[7u8; 64]);
        let n = f.len();
        f[n - 4..].copy_from_slice(&[0xff; 4]);
        let e = inflate(f).unwrap_err();
        assert!(e.starts_with("DZ block at 0x60"), "{e}");
        let mut f = file_with_dz(&[7u8; 64]);
        f[64 + HEADER_LEN..64 + HEADER_LEN + 8].copy_from_slice(&9999u64.to_le_bytes());
        assert!(inflate(f).unwrap_err().contains("past the end"));
    }
}
