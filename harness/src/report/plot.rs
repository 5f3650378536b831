//! Overlay plots of model against measurement as standalone SVG: two series over time, the
//! worst windows shaded, axes with round-number ticks. Long series are reduced to the minimum
//! and maximum of each pixel column, so a 120 s recording at 1 ms stays a small file and
//! keeps its peaks.

use std::fmt::Write;

const W: f64 = 900.0;
const H: f64 = 320.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 44.0;

/// One plot's content.
pub struct Overlay<'a> {
    pub title: &'a str,
    /// Y axis label with unit, e.g. `TISS (rpm)`.
    pub y_label: &'a str,
    pub time_s: &'a [f64],
    pub measured: &'a [f64],
    pub model: &'a [f64],
    /// Stretches to shade, s.
    pub marked: &'a [(f64, f64)],
}

/// A round step for about `target` ticks over `span`.
fn tick_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(1e-9);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Min-max reduction to at most `columns` buckets: the points of a polyline.
fn reduce(t: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    if n <= 2 * columns {
        return (0..n).map(|k| (t[k], y[k])).collect();
    }
    let per = n.div_ceil(columns);
    let mut out = Vec::with_capacity(2 * columns);
    for chunk in (0..n).collect::<Vec<_>>().chunks(per) {
        let (mut lo, mut hi) = (chunk[0], chunk[0]);
        for &k in chunk {
            if y[k] < y[lo] {
                lo = k;
            }
            if y[k] > y[hi] {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Renders the model-against-measurement plot.
pub fn render(p: &Overlay) -> String {
    render_lines(&Lines {
        title: p.title,
        x_label: "time (s)",
        y_label: p.y_label,
        x: p.time_s,
        series: &[("measured", p.measured), ("model", p.model)],
        marked: p.marked,
        shades: &[],
    })
}

/// Any number of series over a common x axis.
pub struct Lines<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x: &'a [f64],
    /// Label and values, one value per x.
    pub series: &'a [(&'a str, &'a [f64])],
    pub marked: &'a [(f64, f64)],
    /// Labelled stretches in colours of their own (shift phases, fault windows).
    pub shades: &'a [Shade<'a>],
}

/// A labelled stretch of the x axis, shaded in `colour` (its label shows on hover).
pub struct Shade<'a> {
    pub from: f64,
    pub to: f64,
    pub label: &'a str,
    pub colour: &'a str,
}

const PALETTE: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

/// Renders series over x.
pub fn render_lines(p: &Lines) -> String {
    let t0 = p.x.first().copied().unwrap_or(0.0);
    let t1 = p.x.last().copied().unwrap_or(1.0).max(t0 + 1e-6);
    let finite = |v: &&f64| v.is_finite();
    let all = p.series.iter().flat_map(|(_, s)| s.iter()).filter(finite);
    let (mut y0, mut y1) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
        (a.min(v), b.max(v))
    });
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    if y1 - y0 < 1e-9 {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let x = |t: f64| LEFT + (t - t0) / (t1 - t0) * pw;
    let y = |v: f64| TOP + (y1 - v) / (y1 - y0) * ph;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="22" font-size="15" font-weight="bold">{}</text>"#,
        escape(p.title)
    );
    for &(a, b) in p.marked {
        let (xa, xb) = (x(a.max(t0)), x(b.min(t1)));
        if xb > xa {
            let _ = writeln!(
                s,
                r##"<rect x="{xa:.1}" y="{TOP}" width="{:.1}" height="{ph}" fill="#f4c7c3" opacity="0.6"><title>worst window {a:.2}-{b:.2} s</title></rect>"##,
                xb - xa
            );
        }
    }
    for sh in p.shades {
        let (xa, xb) = (x(sh.from.max(t0)), x(sh.to.min(t1)));
        if xb > xa {
            let _ = writeln!(
                s,
                r#"<rect x="{xa:.1}" y="{TOP}" width="{:.1}" height="{ph}" fill="{}" opacity="0.35"><title>{}</title></rect>"#,
                (xb - xa).max(1.0),
                escape(sh.colour),
                escape(sh.label)
            );
        }
    }
    // Grid and ticks; an axis of whole numbers (iterations) gets whole-number ticks.
    let whole = p.x.iter().all(|v| v.fract() == 0.0);
    let ts = tick_step(t1 - t0, 10.0);
    let ts = if whole { ts.max(1.0) } else { ts };
    let mut t = (t0 / ts).ceil() * ts;
    while t <= t1 + 1e-9 {
        let xt = x(t);
        let _ = writeln!(
            s,
            r##"<line x1="{xt:.1}" y1="{TOP}" x2="{xt:.1}" y2="{:.1}" stroke="#e0e0e0"/><text x="{xt:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
            TOP + ph,
            TOP + ph + 16.0,
            trim(t)
        );
        t += ts;
    }
    let vs = tick_step(y1 - y0, 6.0);
    let mut v = (y0 / vs).ceil() * vs;
    while v <= y1 + 1e-9 {
        let yv = y(v);
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{yv:.1}" x2="{:.1}" y2="{yv:.1}" stroke="#e0e0e0"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            LEFT + pw,
            LEFT - 6.0,
            yv + 4.0,
            trim(v)
        );
        v += vs;
    }
    let _ = writeln!(
        s,
        r##"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        LEFT + pw / 2.0,
        H - 8.0,
        escape(p.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text transform="translate(16 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        TOP + ph / 2.0,
        escape(p.y_label)
    );
    let columns = pw as usize;
    // The first series (the measurement) is drawn last, on top and solid; the others under
    // it, dashed, so a model that lies on the data does not hide it.
    for (i, (_, series)) in p.series.iter().enumerate().rev() {
        let colour = PALETTE[i % PALETTE.len()];
        let pts = reduce(p.x, series, columns);
        let mut path = String::with_capacity(pts.len() * 14);
        for (t, v) in pts.into_iter().filter(|(_, v)| v.is_finite()) {
            let _ = write!(path, "{:.1},{:.1} ", x(t), y(v));
        }
        let style = if i == 0 {
            r#"stroke-width="1.6""#
        } else {
            r#"stroke-width="1.2" stroke-dasharray="6 3""#
        };
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{colour}" {style} points="{}"/>"#,
            path.trim_end()
        );
    }
    // The legend in the top margin, right-aligned, clear of every line.
    let width = |label: &str| 34.0 + 7.0 * label.chars().count() as f64;
    let mut lx = W - RIGHT - p.series.iter().map(|(l, _)| width(l) + 12.0).sum::<f64>();
    let ly = TOP - 8.0;
    for (i, (label, _)) in p.series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let dash = if i == 0 {
            ""
        } else {
            r#" stroke-dasharray="6 3""#
        };
        let _ = writeln!(
            s,
            r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="2"{dash}/><text x="{:.1}" y="{ly:.1}">{}</text>"#,
            ly - 4.0,
            lx + 24.0,
            ly - 4.0,
            lx + 30.0,
            escape(label)
        );
        lx += width(label) + 12.0;
    }
    s.push_str("</svg>\n");
    s
}

/// A tick label without trailing zeros.
fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_series_is_reduced_and_keeps_its_peak() {
        let t: Vec<f64> = (0..100_000).map(|k| k as f64 * 0.001).collect();
        let mut y = vec![0.0; 100_000];
        y[54_321] = 7.0;
        let pts = reduce(&t, &y, 800);
        assert!(pts.len() <= 1600);
        assert!(pts.iter().any(|&(_, v)| v == 7.0));
    }

    #[test]
    fn the_svg_has_both_series_the_window_and_escaped_text() {
        let t = [0.0, 1.0, 2.0];
        let svg = render(&Overlay {
            title: "TISS <model> & data",
            y_label: "TISS (rpm)",
            time_s: &t,
            measured: &[1000.0, 1500.0, 2000.0],
            model: &[1000.0, 1400.0, 2100.0],
            marked: &[(0.5, 1.5)],
        });
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("worst window 0.50-1.50 s"));
        assert!(svg.contains("TISS &lt;model&gt; &amp; data"));
        assert_eq!(tick_step(45.0, 10.0), 5.0);
        assert_eq!(trim(2.50), "2.5");
    }

    #[test]
    fn iterations_get_whole_ticks_and_the_measurement_is_drawn_on_top_with_the_legend_above() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let svg = render_lines(&Lines {
            title: "t",
            x_label: "iteration",
            y_label: "v",
            x: &x,
            series: &[
                ("measured", &[1.0, 2.0, 3.0, 4.0]),
                ("model", &[1.0, 2.0, 3.0, 4.0]),
            ],
            marked: &[],
            shades: &[],
        });
        // The x tick labels: 0 1 2 3, no 0.2 steps.
        assert!(!svg.contains(">0.2<") && !svg.contains(">2.8<"), "{svg}");
        assert!(svg.contains(">3</text>"));
        // The measured line (the first colour) comes after the model's, so it is on top.
        let measured = svg.find(&format!(
            "stroke=\"{}\" stroke-width=\"1.6\" points",
            PALETTE[0]
        ));
        let model = svg.find(&format!("stroke=\"{}\" stroke-width=\"1.2\"", PALETTE[1]));
        assert!(model.is_some() && measured > model, "{svg}");
        // Legend text sits above the plot area.
        let legend_y: f64 = svg
            .split("<text x=\"")
            .find(|t| t.contains(">measured</text>"))
            .and_then(|t| t.split("y=\"").nth(1))
            .and_then(|t| t.split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap();
        assert!(legend_y < TOP, "legend at y {legend_y}");
    }
}
