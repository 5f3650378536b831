//! `shiftbench report`: a results store as one HTML file, loaded in a real headless Chromium
//! (the Debian package; `.ci/run` installs it where it can): its script runs offline (the
//! filter counts the cases) and it renders (a screenshot with content). Without Chromium the
//! test says it skipped and why.

use super::*;

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

fn store(dir: &Path, tag: &str, tcm: &str) -> PathBuf {
    let out = dir.join(tag);
    let run = bin()
        .arg("run")
        .arg(case("seed/upshift-1-6-light.toml"))
        .arg(case("faults/tiss-brief-dropouts.toml"))
        .args(["--tcm", tcm, "--results"])
        .arg(&out)
        .output()
        .unwrap();
    // A faulty TCM fails checks (exit 1); its store is written all the same.
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{}",
        text(&run.stderr)
    );
    out
}

#[test]
fn the_report_opens_offline_in_chromium_with_its_filter_and_plots() {
    let dir = scratch("report");
    let (base, cand) = (
        store(&dir, "base", "reference"),
        store(&dir, "cand", "reference:short-torque-phase"),
    );
    let html = dir.join("report.html");
    let out = bin()
        .arg("report")
        .arg(&cand)
        .arg("--compare")
        .arg(&base)
        .arg("-o")
        .arg(&html)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let page = std::fs::read_to_string(&html).unwrap();
    // Nothing fetched: no external script, style or image.
    assert!(!page.contains("src=\"http") && !page.contains("href=\"http"));
    // Every case has its plots, the shifts and the fault window are shaded, the comparison
    // lists the regression with its metric.
    assert!(page.matches("<svg").count() >= 2 * 9, "plots per case");
    assert!(page.contains("<title>shift 1-&gt;2</title>"));
    assert!(
        page.contains("<title>fault: "),
        "the fault window is shaded"
    );
    assert!(page.contains("regression: shift 1-&gt;2 #1: torque_phase_s"));
    let Some(browser) = chromium() else {
        eprintln!("skipped: the browser part (no chromium; apt-get install chromium)");
        return;
    };
    let url = format!("file://{}", html.display());
    let dom = Command::new(browser)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--dump-dom"])
        .arg(&url)
        .output()
        .unwrap();
    let dom_text = text(&dom.stdout);
    assert!(
        dom_text.contains("2 of 2 cases shown"),
        "the page's script did not run: {}",
        &dom_text[..dom_text.len().min(2000)]
    );
    let png = dir.join("report.png");
    let shot = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--window-size=1280,2000",
        ])
        .arg(format!("--screenshot={}", png.display()))
        .arg(&url)
        .output()
        .unwrap();
    let bytes = std::fs::read(&png)
        .unwrap_or_else(|e| panic!("no screenshot ({e}): {}", text(&shot.stderr)));
    assert_eq!(&bytes[1..4], b"PNG");
    // A blank page compresses to a few kilobytes; tables and plots do not.
    assert!(
        bytes.len() > 40_000,
        "screenshot of {} bytes: blank?",
        bytes.len()
    );
}

#[test]
fn a_report_of_something_that_is_not_a_store_is_refused() {
    let dir = scratch("report-bad");
    let out = bin()
        .arg("report")
        .arg(&dir)
        .arg("-o")
        .arg(dir.join("r.html"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("not a results store"));
    assert!(!dir.join("r.html").exists());
}
