//! `shiftbench report RESULTS [--compare BASELINE] -o report.html`: a results store as one
//! static HTML file that opens offline: a summary table with filters, and per case its
//! checks (measured against limit), its shifts' figures and plots of its trace (shaft speeds,
//! vehicle speed, gears, output torque, element pressures and solenoid currents) with every
//! shift and every fault window shaded. Against a baseline store, each case's findings of the
//! comparison are listed and the two releases' speeds and torque overlaid.

pub mod page;
pub mod trace_columns;

use std::fmt::Write;
use std::path::Path;

use crate::compare::{Comparison, Severity};
use crate::report::plot::{render_lines, Lines, Shade};
use crate::store::{CaseRecord, Store};
use page::esc;
use trace_columns::read_columns;

/// The plots of a case: title, y label, the trace columns.
const PLOTS: &[(&str, &str, &[&str])] = &[
    (
        "shaft speeds",
        "rpm",
        &["tiss_rpm", "toss_rpm", "engine_rpm"],
    ),
    ("vehicle speed", "km/h", &["vehicle_speed_kph"]),
    ("gear commanded and attained", "gear", &["gear_cmd", "gear"]),
    ("output torque", "N m", &["output_torque_nm"]),
    (
        "element apply pressures",
        "kPa",
        &[
            "ud_pressure_kpa",
            "od_pressure_kpa",
            "b26_pressure_kpa",
            "c35r_pressure_kpa",
            "lr_pressure_kpa",
        ],
    ),
    (
        "solenoid currents",
        "mA",
        &[
            "ud_current_ma",
            "od_current_ma",
            "b26_current_ma",
            "c35r_current_ma",
            "lr_current_ma",
            "tcc_current_ma",
        ],
    ),
];

/// The signals a comparison overlays, baseline against candidate.
const OVERLAID: &[(&str, &str)] = &[
    ("tiss_rpm", "rpm"),
    ("vehicle_speed_kph", "km/h"),
    ("output_torque_nm", "N m"),
];

const SHIFT_COLOUR: &str = "#c6dbef";
const FAULT_COLOUR: &str = "#fdd0a2";

/// The report of `store`, compared with `baseline` when given.
pub fn render(store: &Store, baseline: Option<(&Store, &Comparison)>) -> Result<String, String> {
    let run = &store.run;
    let mut header = format!(
        "<p>TCM <b>{}</b>, bench {}, host {}, {} to {}: {} cases, <span class=\"pass\">{} passed</span>, \
         <span class=\"fail\">{} failed</span>, <span class=\"error\">{} errors</span>.</p>",
        esc(&run.tcm),
        esc(&run.bench_version),
        esc(&run.host),
        esc(&run.started_utc),
        esc(&run.finished_utc),
        run.cases.len(),
        run.passed,
        run.failed,
        run.errors
    );
    if let Some((b, c)) = baseline {
        let _ = write!(
            header,
            "<p>Compared with <b>{}</b> ({}): {} regressions, {} improvements.</p>",
            esc(&b.run.tcm),
            esc(&b.dir.display().to_string()),
            c.regressions().count(),
            c.findings
                .iter()
                .filter(|f| f.severity == Severity::Improvement)
                .count()
        );
    }
    let mut head = String::from(
        "<th>case</th><th>verdict</th><th>checks passed</th><th>shifts</th><th>simulated s</th>",
    );
    if baseline.is_some() {
        head.push_str("<th>regressions</th>");
    }
    let mut rows = String::new();
    let mut sections = String::new();
    for (entry, record) in run.cases.iter().zip(&store.cases) {
        let regressions = baseline.map(|(_, c)| {
            c.of_case(&record.name)
                .filter(|f| f.severity == Severity::Regression)
                .count()
        });
        let passed = record.checks.iter().filter(|c| c.passed).count();
        let _ = writeln!(
            rows,
            "<tr class=\"row\" data-name=\"{n}\" data-verdict=\"{v}\"><td><a href=\"#case-{id}\">{n}</a></td>\
             <td class=\"{v}\">{v}</td><td>{passed}/{}</td><td>{}</td><td>{:.1}</td>{}</tr>",
            record.checks.len(),
            record.shifts.len(),
            record.sim_duration_s,
            regressions.map_or(String::new(), |r| format!("<td class=\"{}\">{r}</td>", if r > 0 { "regression" } else { "pass" })),
            n = esc(&record.name),
            v = esc(&record.verdict),
            id = anchor(&record.name),
        );
        let trace = entry
            .traces
            .iter()
            .find(|t| t.ends_with(".csv"))
            .map(|t| store.dir.join(t));
        let base = baseline.and_then(|(b, c)| {
            let k = b.cases.iter().position(|x| x.name == record.name)?;
            let t = b.run.cases[k].traces.iter().find(|t| t.ends_with(".csv"))?;
            Some((b.dir.join(t), c))
        });
        sections.push_str(&case_section(record, trace.as_deref(), base)?);
    }
    let title = format!("shiftbench report: {}", run.tcm);
    Ok(page::page(&title, &header, &head, &rows, &sections))
}

fn anchor(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

fn case_section(
    r: &CaseRecord,
    trace: Option<&Path>,
    base: Option<(std::path::PathBuf, &Comparison)>,
) -> Result<String, String> {
    let mut s = format!(
        "<section class=\"case\" id=\"case-{}\" data-name=\"{n}\" data-verdict=\"{v}\"><h2>{n} <span class=\"{v}\">{v}</span></h2>\
         <p>{} against {}, {}; {:.1} s simulated at {} ms.</p>",
        anchor(&r.name),
        esc(&r.file),
        esc(&r.tcm),
        esc(&r.vehicle),
        r.sim_duration_s,
        r.step_s * 1e3,
        n = esc(&r.name),
        v = esc(&r.verdict)
    );
    if let Some(e) = &r.error {
        let _ = write!(s, "<p class=\"error\">{}</p>", esc(e));
    }
    if let Some((_, c)) = &base {
        let findings: Vec<_> = c.of_case(&r.name).collect();
        if !findings.is_empty() {
            s.push_str("<h3>compared with the baseline</h3><ul>");
            for f in findings {
                let class = match f.severity {
                    Severity::Regression => "regression",
                    Severity::Improvement => "improvement",
                    Severity::Note => "note",
                };
                let _ = write!(
                    s,
                    "<li class=\"{class}\">{class}: {}: {}</li>",
                    esc(&f.subject),
                    esc(&f.message)
                );
            }
            s.push_str("</ul>");
        }
    }
    s.push_str("<h3>checks</h3><table><tr><th>check</th><th>kind</th><th>verdict</th><th>measured</th><th>limit</th><th>detail</th></tr>");
    for c in &r.checks {
        let (class, label) = if c.passed {
            ("pass", "pass")
        } else {
            ("fail", "FAIL")
        };
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td class=\"{class}\">{label}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&c.name),
            esc(&c.kind),
            esc(&c.measured),
            esc(&c.limit),
            esc(&c.detail)
        );
    }
    s.push_str("</table>");
    if !r.shifts.is_empty() {
        s.push_str("<h3>shifts</h3><table><tr><th>shift</th><th>command s</th><th>km/h</th><th>pedal %</th>\
                    <th>shift time s</th><th>torque phase s</th><th>inertia phase s</th><th>flare rpm</th>\
                    <th>tie-up N m</th><th>ratio reversal %</th><th>dip N m</th><th>swell N m</th><th>peak jerk m/s^3</th></tr>");
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
        for m in &r.shifts {
            let _ = write!(
                s,
                "<tr><td>{}</td><td>{:.3}</td><td>{:.1}</td><td>{:.0}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td>{:.0}</td><td>{:.0}</td><td>{}</td><td>{:.0}</td><td>{:.0}</td><td>{:.2}</td></tr>",
                esc(&m.shift),
                m.command_s,
                m.vehicle_speed_kph_at_command,
                m.throttle_pct_at_command,
                opt(m.shift_time_s),
                opt(m.torque_phase_s),
                opt(m.inertia_phase_s),
                m.flare_rpm,
                m.tie_up_nm,
                opt(m.ratio_reversal_pct),
                m.output_torque_dip_nm,
                m.output_torque_swell_nm,
                m.peak_jerk_mps3
            );
        }
        s.push_str("</table>");
    }
    let Some(trace) = trace else {
        s.push_str("<p>No CSV trace in the store (run with --trace-format csv or both for plots).</p></section>\n");
        return Ok(s);
    };
    let plotted: Vec<&str> = PLOTS.iter().flat_map(|p| p.2.iter().copied()).collect();
    let (time, cols) = read_columns(trace, &plotted)?;
    let end = time.last().copied().unwrap_or(0.0);
    let labels: Vec<String> = r
        .shifts
        .iter()
        .map(|m| format!("shift {}", m.shift))
        .chain(
            r.faults
                .iter()
                .map(|f| format!("fault: {} {}", f.pin, f.kind)),
        )
        .collect();
    let mut shades = Vec::new();
    for (m, label) in r.shifts.iter().zip(&labels) {
        let to = m.command_s + m.shift_time_s.unwrap_or(0.5);
        shades.push(Shade {
            from: m.command_s,
            to,
            label,
            colour: SHIFT_COLOUR,
        });
    }
    for (f, label) in r.faults.iter().zip(&labels[r.shifts.len()..]) {
        shades.push(Shade {
            from: f.from_s,
            to: f.until_s.unwrap_or(end),
            label,
            colour: FAULT_COLOUR,
        });
    }
    s.push_str("<h3>trace</h3><p>shaded: blue each shift from command to synchronous ratio, orange each fault window (hover for which).</p>");
    let mut k = 0;
    for (title, unit, columns) in PLOTS {
        let series: Vec<(&str, &[f64])> = columns
            .iter()
            .enumerate()
            .filter(|(i, _)| !cols[k + i].is_empty())
            .map(|(i, n)| (*n, cols[k + i].as_slice()))
            .collect();
        k += columns.len();
        if series.is_empty() {
            continue;
        }
        s.push_str(&render_lines(&Lines {
            title,
            x_label: "time (s)",
            y_label: unit,
            x: &time,
            series: &series,
            marked: &[],
            shades: &shades,
        }));
    }
    if let Some((base_trace, _)) = base {
        let names: Vec<&str> = OVERLAID.iter().map(|o| o.0).collect();
        let (bt, bc) = read_columns(&base_trace, &names)?;
        let n = bt.len().min(time.len());
        for (i, (name, unit)) in OVERLAID.iter().enumerate() {
            // The candidate's column, read above with the plots.
            let Some(cc) = plotted.iter().position(|a| a == name).map(|k| &cols[k]) else {
                continue;
            };
            if bc[i].len() < n || cc.len() < n {
                continue;
            }
            s.push_str(&render_lines(&Lines {
                title: &format!("{name}: candidate against baseline"),
                x_label: "time (s)",
                y_label: unit,
                x: &time[..n],
                series: &[("candidate", &cc[..n]), ("baseline", &bc[i][..n])],
                marked: &[],
                shades: &shades,
            }));
        }
    }
    s.push_str("</section>\n");
    Ok(s)
}
