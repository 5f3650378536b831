//! `shiftbench uds`: the bench's UDS tester for a person at the bench: read or clear a TCM's
//! DTCs, read data identifiers, or send any request, over ISO-TP on a bus.

use std::process::ExitCode;

use can_protocol::uds::{self, sid, status, Response};
use harness::can_bench::uds_client::{request_once, Addressing};
use harness::transport::BusAddress;

use crate::common::{fail, signal_map, INVALID_INPUT};

/// Talk UDS (ISO 14229-1 over ISO-TP) to a TCM on a bus: read or clear its DTCs, read data
/// identifiers (F187 part number, F189 software version, F18C serial number, ...).
#[derive(clap::Args)]
pub struct Args {
    /// The bus: `socketcand://HOST:PORT/BUS` or `socketcan:IFACE`.
    #[arg(long, value_parser = BusAddress::parse)]
    bus: BusAddress,
    /// Signal map whose `[uds]` table gives the identifiers and timeouts (default: the
    /// bench's own, built in: request 0x7E1, response 0x7E9).
    #[arg(long)]
    signal_map: Option<std::path::PathBuf>,
    /// Send to the functional address (0x7DF by default) instead of the TCM's own.
    #[arg(long)]
    functional: bool,
    /// Print the frames sent and received as candump lines on stderr.
    #[arg(long)]
    frames: bool,
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// The DTCs whose status matches the mask (ReadDTCInformation 0x02).
    ReadDtcs {
        /// Status mask, e.g. 0x08 (confirmed) or 0xFF (any bit); default: the map's
        /// `dtc_status_mask` (0x08, confirmed).
        #[arg(long, value_parser = byte)]
        mask: Option<u8>,
    },
    /// Clear every DTC (ClearDiagnosticInformation FFFFFF).
    ClearDtcs,
    /// Read data identifiers (ReadDataByIdentifier), e.g. `F189` or `F187 F18C`.
    ReadDid {
        #[arg(required = true, value_parser = did)]
        dids: Vec<u16>,
    },
    /// Send a request given as hex bytes (e.g. `1003`, `3E00`) and print the response.
    Raw {
        #[arg(value_parser = hex)]
        request: HexBytes,
    },
}

fn digits(text: &str) -> &str {
    text.strip_prefix("0x")
        .or_else(|| text.strip_prefix("0X"))
        .unwrap_or(text)
}

fn byte(text: &str) -> Result<u8, String> {
    u8::from_str_radix(digits(text), 16)
        .map_err(|_| format!("`{text}`: expected a hex byte (0x08)"))
}

fn did(text: &str) -> Result<u16, String> {
    u16::from_str_radix(digits(text), 16)
        .map_err(|_| format!("`{text}`: expected a data identifier in hex (F189)"))
}

/// Bytes given in hex on the command line.
#[derive(Debug, Clone)]
struct HexBytes(Vec<u8>);

fn hex(text: &str) -> Result<HexBytes, String> {
    let t: String = digits(text)
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    if t.is_empty() || t.len() % 2 != 0 {
        return Err(format!(
            "`{text}`: expected an even number of hex digits (22F189)"
        ));
    }
    (0..t.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&t[i..i + 2], 16))
        .collect::<Result<_, _>>()
        .map(HexBytes)
        .map_err(|_| format!("`{text}`: not hex"))
}

fn hex_text(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02X}")).collect()
}

pub fn main(a: Args) -> ExitCode {
    let map = match signal_map(a.signal_map.as_deref()) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let Some(config) = map.uds.clone() else {
        return fail(
            INVALID_INPUT,
            "the signal map has no [uds] table (request and response identifiers)",
        );
    };
    let request = match &a.what {
        What::ReadDtcs { mask } => vec![
            sid::READ_DTC_INFORMATION,
            0x02,
            mask.unwrap_or(config.dtc_status_mask),
        ],
        What::ClearDtcs => vec![sid::CLEAR_DIAGNOSTIC_INFORMATION, 0xFF, 0xFF, 0xFF],
        What::ReadDid { dids } => std::iter::once(sid::READ_DATA_BY_IDENTIFIER)
            .chain(dids.iter().flat_map(|d| d.to_be_bytes()))
            .collect(),
        What::Raw { request } => request.0.clone(),
    };
    let runtime = match harness::transport::runtime() {
        Ok(r) => r,
        Err(e) => return fail(INVALID_INPUT, format!("cannot start the runtime: {e}")),
    };
    let addressing = if a.functional {
        Addressing::Functional
    } else {
        Addressing::Physical
    };
    let (iface, show) = (a.bus.interface().to_string(), a.frames);
    let start = std::time::Instant::now();
    let mut log = |f: &can_protocol::frame::CanFrame| {
        if show {
            let t = start.elapsed().as_secs_f64();
            eprintln!("{}", can_protocol::candump::format_line(t, &iface, f));
        }
    };
    let answer = runtime.block_on(request_once(
        &a.bus, &config, &request, addressing, &mut log,
    ));
    let bytes = match answer {
        Ok(Some(b)) => b,
        Ok(None) => {
            println!("no response (the request suppressed it)");
            return ExitCode::SUCCESS;
        }
        Err(e) => return fail(1, format!("UDS on {}: {e}", a.bus)),
    };
    match Response::parse(&bytes) {
        Ok(Response::Negative { sid, nrc }) => {
            let name = uds::Nrc::from_byte(nrc).map_or(String::new(), |n| format!(" ({n:?})"));
            fail(
                1,
                format!("the TCM refused service {sid:#04x}: NRC {nrc:#04x}{name}"),
            )
        }
        Ok(Response::Positive { .. }) => {
            print_positive(&a.what, &bytes);
            ExitCode::SUCCESS
        }
        Err(e) => fail(1, format!("the TCM's response {}: {e}", hex_text(&bytes))),
    }
}

fn print_positive(what: &What, bytes: &[u8]) {
    match what {
        What::ReadDtcs { .. } => match uds::read_dtc_list(bytes) {
            Ok((_, dtcs)) if dtcs.is_empty() => println!("no DTC matches the mask"),
            Ok((_, dtcs)) => {
                for (number, st) in dtcs {
                    let code = uds::dtc_code(number);
                    let meaning = contract::dtc::DTCS
                        .iter()
                        .find(|d| d.code == code)
                        .map_or("", |d| d.meaning);
                    println!(
                        "{code} ({number:06X}) status {st:#04x} [{}] {meaning}",
                        status::names(st).join(", ")
                    );
                }
            }
            Err(e) => println!("{} ({e})", hex_text(bytes)),
        },
        What::ClearDtcs => println!("DTCs cleared"),
        What::ReadDid { dids } => print_dids(dids, &bytes[1..]),
        What::Raw { .. } => println!("{}", hex_text(bytes)),
    }
}

/// `F189 = "shiftbench-tcm 0.1.0"` per identifier (text when it is printable, hex otherwise).
/// The response does not say where one value ends: with several identifiers each value is
/// taken up to the next identifier asked for.
fn print_dids(dids: &[u16], mut rest: &[u8]) {
    for (k, did) in dids.iter().enumerate() {
        let Some(after) = rest.strip_prefix(&did.to_be_bytes()) else {
            println!("{}", hex_text(rest));
            return;
        };
        let end = dids.get(k + 1).map_or(after.len(), |next| {
            let next = next.to_be_bytes();
            after
                .windows(2)
                .position(|w| w == next)
                .unwrap_or(after.len())
        });
        let value = &after[..end];
        let printable = !value.is_empty() && value.iter().all(|b| (0x20..0x7F).contains(b));
        if printable {
            println!("{did:04X} = \"{}\"", String::from_utf8_lossy(value));
        } else {
            println!("{did:04X} = {}", hex_text(value));
        }
        rest = &after[end..];
    }
}
