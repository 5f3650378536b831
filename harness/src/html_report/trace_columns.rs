//! The columns of a trace CSV a report plots, read by name (only those; a suite's traces are
//! hundreds of megabytes and a report needs a fifth of their columns).

use std::path::Path;

/// `time_s` and the named columns of the trace CSV at `path` (a column the trace lacks is
/// empty). Errors name the file and line.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<(Vec<f64>, Vec<Vec<f64>>), String> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| format!("{file}: empty trace"))?
        .split(',')
        .collect();
    let at = |n: &str| header.iter().position(|h| *h == n);
    let time_at = at("time_s").ok_or_else(|| format!("{file}:1: no time_s column"))?;
    let wanted: Vec<Option<usize>> = names.iter().map(|n| at(n)).collect();
    let last = wanted
        .iter()
        .flatten()
        .copied()
        .chain([time_at])
        .max()
        .unwrap_or(0);
    let mut time = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (row, line) in lines.enumerate() {
        let fields: Vec<&str> = line.splitn(last + 2, ',').collect();
        let num = |k: usize| -> Result<f64, String> {
            fields
                .get(k)
                .and_then(|f| f.parse::<f64>().ok())
                .ok_or_else(|| format!("{file}:{}: not a number in column {}", row + 2, header[k]))
        };
        time.push(num(time_at)?);
        for (c, w) in wanted.iter().enumerate() {
            if let Some(k) = w {
                columns[c].push(num(*k)?);
            }
        }
    }
    Ok((time, columns))
}
