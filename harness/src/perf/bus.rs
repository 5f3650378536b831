//! The bus figures of `shiftbench perf --bus`: lockstep real-time factor of one maneuver
//! against the reference TCM behind the userspace bus, and the bus's throughput with four
//! clients on it.
//!
//! The bus and the TCM run on their own threads with their own single-threaded runtimes and
//! talk over loopback TCP exactly as separate processes do (`shiftbench bus`,
//! `shiftbench tcm`); only the process boundary is saved.

use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use tcm::Variant;

use crate::can_bench::signal_map::SignalMap;
use crate::case::model::Case;
use crate::run::case_run::simulate;
use crate::run::tcm_spec::TcmSpec;
use crate::transport::bus_server::{serve, BusConfig};
use crate::transport::socketcand_client::{connect, Url};
use crate::transport::BusAddress;
use crate::transport::CanFrame;
use plant::VehicleParams;

/// Measured bus figures.
#[derive(Debug, Clone)]
pub struct BusBenchReport {
    pub sim_s: f64,
    pub lockstep_best: Duration,
    pub lockstep_median: Duration,
    pub frames: usize,
    pub listeners: usize,
    pub throughput_wall: Duration,
}

impl BusBenchReport {
    /// Human-readable lines.
    pub fn render(&self) -> String {
        let rtf = |d: Duration| self.sim_s / d.as_secs_f64();
        format!(
            "lockstep over the userspace bus (TCM on its own runtime, loopback TCP)\n\
             \x20 best   {:>8.1} ms   {:>7.1}x real time\n\
             \x20 median {:>8.1} ms   {:>7.1}x real time\n\
             bus throughput: {} frames from 1 sender to {} listeners in {:.1} ms: {:.0} frames/s delivered per listener\n",
            self.lockstep_best.as_secs_f64() * 1000.0,
            rtf(self.lockstep_best),
            self.lockstep_median.as_secs_f64() * 1000.0,
            rtf(self.lockstep_median),
            self.frames,
            self.listeners,
            self.throughput_wall.as_secs_f64() * 1000.0,
            self.frames as f64 / self.throughput_wall.as_secs_f64(),
        )
    }
}

/// Starts a bus on a loopback port of its own; returns its address.
pub(crate) fn start_bus() -> Result<std::net::SocketAddr, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    thread::spawn(move || {
        let rt = match crate::transport::runtime() {
            Ok(rt) => rt,
            Err(e) => return tx.send(Err(e.to_string())).unwrap_or(()),
        };
        rt.block_on(async {
            match tokio::net::TcpListener::bind("127.0.0.1:0").await {
                Ok(l) => {
                    let _ = tx.send(l.local_addr().map_err(|e| e.to_string()));
                    // Queue deep enough that the throughput burst is not shed.
                    let cfg = BusConfig {
                        queue_len: 1 << 17,
                        ..BusConfig::default()
                    };
                    let _ = serve(l, cfg).await;
                }
                Err(e) => {
                    let _ = tx.send(Err(e.to_string()));
                }
            }
        });
    });
    rx.recv()
        .map_err(|_| "the bus thread died".to_string())?
        .map_err(|e| format!("cannot start the bus: {e}"))
}

/// Runs both measurements.
pub fn run(
    case: &Case,
    vehicle: &VehicleParams,
    map: Arc<SignalMap>,
    repeat: usize,
) -> Result<BusBenchReport, String> {
    let addr = start_bus()?;
    let url = Url::parse(&format!("socketcand://{addr}/bench")).map_err(|e| e.to_string())?;
    crate::can_bench::tcm_process::spawn(
        BusAddress::Socketcand(url.clone()),
        map.clone(),
        Variant::Reference,
        crate::can_bench::tcm_process::Clocking::Lockstep,
    );
    // The TCM joins the bus and its post-rawmode hold passes before the first reset.
    thread::sleep(Duration::from_millis(400));
    let spec = TcmSpec::bus(BusAddress::Socketcand(url.clone()), map);
    let mut times = Vec::new();
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        let (_, error) = simulate(case, vehicle, &spec);
        if let Some(e) = error {
            return Err(format!("lockstep run: {e}"));
        }
        times.push(t0.elapsed());
    }
    times.sort();
    let (frames, listeners) = (100_000, 3);
    let throughput_wall =
        throughput(&url, frames, listeners).map_err(|e| format!("bus throughput: {e}"))?;
    Ok(BusBenchReport {
        sim_s: case.duration_s,
        lockstep_best: times[0],
        lockstep_median: times[times.len() / 2],
        frames,
        listeners,
        throughput_wall,
    })
}

/// One sender posts `frames` frames on a bus of its own; the time until every listener has
/// received the last one.
fn throughput(url: &Url, frames: usize, listeners: usize) -> Result<Duration, String> {
    let url = Url {
        bus: "throughput".into(),
        ..url.clone()
    };
    let rt = crate::transport::runtime().map_err(|e| e.to_string())?;
    rt.block_on(async {
        // Listeners keep their sending halves: dropping one shuts the connection's write
        // side and the bus hangs up on them.
        let (mut keep, mut rxs) = (Vec::new(), Vec::new());
        for _ in 0..listeners {
            let (tx, rx) = connect(&url, Duration::from_secs(5))
                .await
                .map_err(|e| e.to_string())?;
            keep.push(tx);
            rxs.push(rx);
        }
        let (mut tx, _) = connect(&url, Duration::from_secs(5))
            .await
            .map_err(|e| e.to_string())?;
        tokio::time::sleep(Duration::from_millis(300)).await;
        let t0 = Instant::now();
        let mut readers = Vec::new();
        for mut rx in rxs {
            readers.push(tokio::spawn(async move {
                let mut seen = 0usize;
                while seen < frames {
                    let (f, _) = rx.frame().await.map_err(|e| e.to_string())?;
                    seen += 1;
                    if f.id() == 0x7ff {
                        break;
                    }
                }
                Ok::<usize, String>(seen)
            }));
        }
        let payload = CanFrame::new(0x123, false, &[1, 2, 3, 4, 5, 6, 7, 8]).ok_or("frame")?;
        let last = CanFrame::new(0x7ff, false, &[0]).ok_or("frame")?;
        let burst = vec![payload; 100];
        for _ in 0..(frames / 100 - 1) {
            tx.send_all(&burst).await.map_err(|e| e.to_string())?;
        }
        tx.send_all(&burst[..99]).await.map_err(|e| e.to_string())?;
        tx.send(&last).await.map_err(|e| e.to_string())?;
        for r in readers {
            let seen = tokio::time::timeout(Duration::from_secs(30), r)
                .await
                .map_err(|_| "a listener stalled".to_string())?
                .map_err(|e| e.to_string())??;
            if seen != frames {
                return Err(format!("a listener got {seen} of {frames} frames"));
            }
        }
        let wall = t0.elapsed();
        drop(keep);
        Ok(wall)
    })
}
