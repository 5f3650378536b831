//! A recorded [`Trace`] as an ASAM MDF 4 file (`.mf4`): one channel group, `time_s` as its
//! time master channel, every other signal of [`SIGNALS`] as a 64-bit float channel named as
//! in the CSV (the name carries the unit). asammdf, CANape and the bench's own MDF4 reader
//! open it. Written through a temporary file and renamed, like every report.

use std::io::{self, BufWriter};
use std::path::Path;

use mf4_rs::blocks::common::DataType;
use mf4_rs::writer::MdfWriter;

use super::atomic::write_atomic_with;
use crate::signals::{SIGNALS, TIME_S};
use crate::trace::Trace;

/// The channel group's name.
const GROUP_NAME: &str = "shiftbench trace";

/// Writes `trace` to `path` as MDF 4.
pub fn write_trace_mdf(trace: &Trace, path: &Path) -> io::Result<()> {
    // Time first (the master), then every other signal in registry order.
    let order: Vec<usize> = std::iter::once(TIME_S)
        .chain((0..SIGNALS.len()).filter(|&i| i != TIME_S))
        .collect();
    let names: Vec<&str> = order.iter().map(|&id| SIGNALS[id].name).collect();
    let columns: Vec<&[f64]> = order.iter().map(|&id| trace.column(id)).collect();
    write_columns_mdf(path, &names, &columns)
}

/// Writes named columns of one length to `path` as MDF 4: the first is the time master, the
/// rest 64-bit float channels (the tractor's trace is written through this too).
pub fn write_columns_mdf(path: &Path, names: &[&str], columns: &[&[f64]]) -> io::Result<()> {
    write_atomic_with(path, |w| {
        // The writer owns its sink; it gets its own handle on the temporary file, which the
        // atomic write then syncs and renames.
        let file = w.get_ref().try_clone()?;
        write_mdf(names, columns, BufWriter::with_capacity(1 << 20, file)).map_err(io::Error::other)
    })
}

fn write_mdf(
    names: &[&str],
    columns: &[&[f64]],
    sink: BufWriter<std::fs::File>,
) -> Result<(), mf4_rs::error::MdfError> {
    let mut writer = MdfWriter::new_from_writer(sink);
    writer.init_mdf_file()?;
    let cg = writer.add_channel_group(None, |_| {})?;
    writer.set_channel_group_name(&cg, GROUP_NAME)?;
    let mut prev: Option<String> = None;
    for (k, name) in names.iter().enumerate() {
        let cn = writer.add_channel(&cg, prev.as_deref(), |ch| {
            ch.data_type = DataType::FloatLE;
            ch.bit_count = 64;
            ch.name = Some(name.to_string());
        })?;
        if k == 0 {
            writer.set_time_channel(&cn)?;
        }
        prev = Some(cn);
    }
    writer.start_data_block_for_cg(&cg, 0)?;
    if columns.first().is_some_and(|c| !c.is_empty()) {
        writer.write_columns_f64(&cg, columns)?;
    }
    writer.finish_data_block(&cg)?;
    writer.finalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::channel_map::ChannelMap;
    use crate::measured::mdf_reader::read_mf4;
    use crate::report::test_support::TestDir;
    use crate::signals::{SIGNAL_COUNT, TISS_RPM};

    #[test]
    fn the_bench_reads_back_what_it_wrote() {
        let mut trace = Trace::with_capacity(0.001, 100);
        for k in 0..100 {
            let mut row = [0.0; SIGNAL_COUNT];
            row[TIME_S] = k as f64 * 0.001;
            row[TISS_RPM] = 1000.0 + k as f64;
            trace.push(&row);
        }
        let dir = TestDir::new("mdf-trace");
        let path = dir.path().join("t.mf4");
        write_trace_mdf(&trace, &path).unwrap();
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "no temporary file left: {names:?}");
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..3], b"MDF");
        // A trace has the recording schema's columns: the bench replays it as a recording.
        let rec = read_mf4(&path, &ChannelMap::default()).unwrap();
        assert_eq!(rec.len(), 100);
        let rpm = rec.tiss_rad_s[42] * 30.0 / std::f64::consts::PI;
        assert!((rpm - 1042.0).abs() < 1e-9, "{rpm}");
    }
}
