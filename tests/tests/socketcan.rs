//! Kernel CAN round trip over `vcan0`: two sockets, a frame sent on one arrives on the other.
//! On a machine whose kernel has no CAN (these CI machines: no vcan module, AF_CAN
//! unsupported) the test is reported as skipped with the reason the open failed, never
//! passed.

use harness::can::frame::CanFrame;
use harness::can::socketcan_link::SocketCanLink;
use libtest_mimic::{Arguments, Failed, Trial};

fn round_trip() -> Result<(), Failed> {
    let rt = tokio::runtime::Runtime::new().map_err(|e| e.to_string())?;
    rt.block_on(async {
        let a = SocketCanLink::open("vcan0")?;
        let b = SocketCanLink::open("vcan0")?;
        let frame = CanFrame::new(0x123, false, &[1, 2, 3]).ok_or("frame")?;
        a.send(&frame).await?;
        let got = tokio::time::timeout(std::time::Duration::from_secs(2), b.recv())
            .await
            .map_err(|_| "no frame on vcan0 within 2 s")??;
        if got != frame {
            return Err(format!("sent {frame:?}, received {got:?}").into());
        }
        Ok(())
    })
}

fn main() {
    let args = Arguments::from_args();
    let mut trial = Trial::test("vcan0_round_trip", round_trip);
    // Probe inside a runtime (the async socket registers with it).
    let probe = tokio::runtime::Runtime::new()
        .map_err(|e| e.to_string())
        .and_then(|rt| rt.block_on(async { SocketCanLink::open("vcan0").map(|_| ()) }));
    if let Err(reason) = probe {
        println!("skipped: {reason}");
        trial = trial.with_ignored_flag(true);
    }
    libtest_mimic::run(&args, vec![trial]).exit();
}
