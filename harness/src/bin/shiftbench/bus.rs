//! `shiftbench bus`: the userspace CAN bus, for machines without kernel CAN.

use std::process::ExitCode;

use harness::transport::bus_server::serve;

use crate::common::{fail, INVALID_INPUT};

/// Run the userspace CAN bus: a socketcand rawmode server that fans every frame out to every
/// other client (for machines without kernel CAN).
#[derive(clap::Args)]
pub struct Args {
    /// Address to listen on (loopback unless told otherwise).
    #[arg(long, default_value = "127.0.0.1:29536")]
    listen: std::net::SocketAddr,
}

pub fn main(a: Args) -> ExitCode {
    let runtime = match harness::transport::runtime() {
        Ok(r) => r,
        Err(e) => return fail(INVALID_INPUT, format!("cannot start the runtime: {e}")),
    };
    let served = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind(a.listen).await?;
        // The bound address (with the real port when 0 was asked for), for scripts.
        eprintln!(
            "shiftbench bus: socketcand rawmode on {}",
            listener.local_addr()?
        );
        serve(listener, Default::default()).await
    });
    match served {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(INVALID_INPUT, format!("bus on {}: {e}", a.listen)),
    }
}
