//! The tractor's play-back (`harness::tractor::replay`) against references: a synthetic
//! recording of a steady 1st gear whose speeds come from the closed form (engine speed over
//! the designed ratio at the tire radius), not from the plant; a bundled case's own trace
//! (the model replays what it recorded); a trace whose wiring fault the model does not know
//! (the play-back shows it where it acts); and recordings it must refuse.

use std::path::{Path, PathBuf};

use harness::run::suite::load_full_suite;
use harness::tractor::fit::fit;
use harness::tractor::recording::TractorRecording;
use harness::tractor::replay::{replay, replay_with, TractorReplay, COMPARED};
use harness::tractor::run_against_reference;
use harness::tractor::signals::{TRACTOR_SIGNALS, TRACTOR_SIGNAL_COUNT};
use plant::dct::TractorParams;
use tcm::tractor::TractorVariant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn powertrain() -> plant::powertrain::Powertrain {
    harness::vehicle_file::load_powertrain(
        &root().join("cases/vehicles/dct-tractor-powertrain.toml"),
    )
    .unwrap()
}

/// A case's trace as written by `run`, read back as a recording.
fn recorded(case_name: &str) -> TractorRecording {
    let s = load_full_suite(&[root().join("cases/tractor")]).unwrap();
    let case = s.tractor.iter().find(|c| c.name == case_name).unwrap();
    let run = run_against_reference(
        case,
        &s.powertrains[&case.powertrain],
        TractorVariant::Reference,
        "reference",
    );
    assert!(run.result.error.is_none());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trace.csv");
    run.trace.write_csv(&path).unwrap();
    TractorRecording::read(&path).unwrap_or_else(|e| panic!("{e:?}"))
}

fn played(rec: &TractorRecording) -> TractorReplay {
    replay(rec, &powertrain(), 1e-3).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_steady_first_gear_matches_the_closed_form() {
    // 1st in M, the engine held at 1500 rpm: FWD applied at 2 s onto 1st pre-selected on
    // the odd shaft. From 10 s the tractor runs at the closed form's speed: 1500 rpm over
    // 2.872 (1st) x 3.1 (M) x 21.2 (final drive), at 0.87 m.
    let ratio = 2.872 * 3.1 * 21.2;
    let closed_kph = 1500.0 * std::f64::consts::PI / 30.0 / ratio * 0.87 * 3.6;
    let cols = [
        "time_s",
        "fwd_ma",
        "rev_ma",
        "odd_ma",
        "even_ma",
        "sync13_a_ma",
        "sync13_b_ma",
        "sync24_a_ma",
        "sync24_b_ma",
        "sync57_a_ma",
        "sync57_b_ma",
        "sync68_a_ma",
        "sync68_b_ma",
        "range_cmd",
        "engine_target_rpm",
        "engine_rpm",
        "vehicle_speed_kph",
    ];
    let mut text = cols.join(",") + "\n";
    for k in 0..=2000 {
        let t = k as f64 * 0.01;
        let fwd = if t >= 2.0 { 1400.0 } else { 0.0 };
        let kph = if t >= 10.0 { closed_kph } else { 0.0 };
        text.push_str(&format!(
            "{t:.2},{fwd},0,1400,0,900,0,0,0,0,0,0,0,2,1500,1500,{kph}\n"
        ));
    }
    let rec = TractorRecording::parse("steady-first.csv", &text).unwrap();
    let r = played(&rec);
    let speed = r.signal("vehicle_speed_kph").unwrap();
    let engine = r.signal("engine_rpm").unwrap();
    for (k, t) in r.time_s.iter().enumerate().filter(|(_, t)| **t >= 10.0) {
        let e = (speed.model[k] - closed_kph) / closed_kph;
        assert!(
            e.abs() < 0.01,
            "at {t} s: {} km/h against {closed_kph}",
            speed.model[k]
        );
        assert!(
            (engine.model[k] - 1500.0).abs() < 30.0,
            "at {t} s: {}",
            engine.model[k]
        );
    }
    // The regimes: standing before the launch, in gear after (no tcu_phase: no shifting).
    assert!(!r.knows_shifts);
    assert!(speed.by_regime[0].is_some() && speed.by_regime[1].is_some());
    assert!(speed.by_regime[2].is_none());
}

#[test]
fn a_cases_own_trace_replays_with_the_model_on_it() {
    let rec = recorded("tractor-seed-drive-1-8-1");
    let r = played(&rec);
    assert_eq!(r.signals.len(), 15, "every compared signal is in a trace");
    for s in &r.signals {
        // The recording's currents hold one step behind the run's, its values rounded to
        // the trace's three decimals: the model stays on the recording all the same.
        assert!(s.all.fit_pct > 97.0, "{}: {:?}", s.name, s.all);
    }
    assert!(r.signal("vehicle_speed_kph").unwrap().all.rmse < 0.05);
    assert!(r.signal("engine_rpm").unwrap().all.rmse < 5.0);
    assert!(r.signal("sleeve24_mm").unwrap().all.max_abs < 0.5);
    assert!(r.knows_shifts);
    let report = r.render();
    assert!(report.contains("tractor play-back of"), "{report}");
}

#[test]
fn a_wiring_fault_the_model_does_not_know_shows_where_it_acts() {
    // sync-valve-open: the 2-4 sleeve's 4th-side valve is cut at the box from 11 s, so the
    // TCU's command for 4th never reaches it. The recording holds the command, the model
    // obeys it: the 2-4 sleeve is where the play-back misses, toward 4th, and only after
    // the cut.
    let rec = recorded("tractor-sync-valve-open");
    let r = played(&rec);
    let sleeve = r.signal("sleeve24_mm").unwrap();
    assert!(sleeve.all.max_abs > 5.0, "{:?}", sleeve.all);
    let first_bad = r
        .time_s
        .iter()
        .zip(sleeve.model.iter().zip(&sleeve.measured))
        .find(|(_, (m, y))| (*m - *y).abs() > 1.0)
        .map(|(t, _)| *t)
        .unwrap();
    assert!(first_bad > 11.0, "the miss begins at {first_bad} s");
    let k = r.time_s.iter().position(|t| *t >= first_bad).unwrap();
    assert!(
        sleeve.model[k] > sleeve.measured[k],
        "the model's sleeve goes toward 4th, the recorded one does not"
    );
    let clean = played(&recorded("tractor-seed-drive-1-8-1"));
    assert!(clean.signal("sleeve24_mm").unwrap().all.max_abs < 0.5);
}

#[test]
fn recordings_it_cannot_play_are_refused_with_where_and_why() {
    let header: Vec<&str> = TRACTOR_SIGNALS[..TRACTOR_SIGNAL_COUNT]
        .iter()
        .map(|s| s.name)
        .filter(|n| *n != "range_cmd")
        .collect();
    let e = TractorRecording::parse("r.csv", &(header.join(",") + "\n")).unwrap_err();
    assert!(
        e[0].starts_with("r.csv:1:1: the header lacks range_cmd"),
        "{e:?}"
    );
    let text = "time_s,fwd_ma,rev_ma,odd_ma,even_ma,sync13_a_ma,sync13_b_ma,sync24_a_ma,\
                sync24_b_ma,sync57_a_ma,sync57_b_ma,sync68_a_ma,sync68_b_ma,range_cmd,\
                engine_target_rpm,vehicle_speed_kph\n\
                0.0,0,0,0,0,0,0,0,0,0,0,0,0,2,900,0\n\
                0.01,0,0,0,0,0,0,0,0,0,0,0,0,2,nine,0\n\
                0.005,0,0,0,0,0,0,0,0,0,0,0,0,2,900,0\n";
    let e = TractorRecording::parse("r.csv", text).unwrap_err();
    assert!(
        e.iter()
            .any(|l| l
                == "r.csv:3:15: column `engine_target_rpm`: expected a finite number, got `nine`"),
        "{e:?}"
    );
    assert!(
        e.iter()
            .any(|l| l.starts_with("r.csv:4:1: column `time_s`: expected a time after")),
        "{e:?}"
    );
    let moving = text
        .replace("nine", "900")
        .replace("0.005,", "0.02,")
        .replacen(",2,900,0\n", ",2,900,12.5\n", 1);
    let rec = TractorRecording::parse("r.csv", &moving).unwrap();
    let e = replay(&rec, &powertrain(), 1e-3).unwrap_err();
    assert!(
        e.starts_with("r.csv:2: the recording starts moving (12.50 km/h"),
        "{e}"
    );
    // A plant step out of its range is refused, not tried.
    let still = TractorRecording::parse("r.csv", &moving.replace(",12.5\n", ",0\n")).unwrap();
    for step in [0.0, -1e-3, f64::NAN, 1e-9, 1.0] {
        let e = replay(&still, &powertrain(), step).unwrap_err();
        assert!(
            e.starts_with("the plant's step must be 0.01 to 100 ms"),
            "{e}"
        );
    }
    assert!(replay(&still, &powertrain(), 1e-3).is_ok());
}

/// `rec` with its measured columns replaced by the play-back's through `params`: what a
/// tractor built so would have recorded under the same commands.
fn as_recorded_by(rec: TractorRecording, params: &TractorParams) -> TractorRecording {
    let r = replay_with(&rec, &powertrain(), params, 1e-3).unwrap();
    let mut out = rec;
    for id in COMPARED {
        let name = TRACTOR_SIGNALS[id].name;
        if let Some(s) = r.signal(name) {
            out = out.with_column(id, s.model.clone());
        }
    }
    out
}

#[test]
fn the_fit_names_a_heavier_tractor_and_nothing_on_a_clean_recording() {
    // Consistency, not truth: the recordings come from this plant. What it shows is that the
    // fit finds the parameter that differs, by about how much, and names nothing when
    // nothing differs.
    let nominal = TractorParams::tractor();
    let rec = recorded("tractor-draft-on-grade");
    let clean = fit(&rec, &powertrain(), &nominal, 1e-3).unwrap();
    assert_eq!(clean.named, None, "{}", clean.render());
    assert!(clean.render().contains("the model retraces the recording"));
    let mut heavy = nominal.clone();
    heavy.body.mass_kg *= 1.3;
    let f = fit(&as_recorded_by(rec, &heavy), &powertrain(), &nominal, 1e-3).unwrap();
    println!("{}", f.render());
    assert_eq!(f.named, Some("mass"), "{}", f.render());
    let mass = &f.fitted[0];
    assert!((mass.factor - 1.3).abs() < 0.03, "{}", f.render());
    assert!(
        mass.gain > 0.95 && mass.held_out_gain > 0.95,
        "{}",
        f.render()
    );
    // The rolling resistance removes much of the error over the whole drive (a heavier
    // tractor pulls more on the grade), but the factor that fits three blocks makes the
    // fourth worse: the cross-validation sees it fits a part of the drive, not the cause.
    let rolling = f
        .fitted
        .iter()
        .find(|c| c.name == "rolling_resistance")
        .unwrap();
    assert!(
        rolling.gain > 0.5 && rolling.held_out_gain < 0.0,
        "{}",
        f.render()
    );
}

#[test]
fn the_fit_names_slower_clutch_valves_and_no_parameter_for_a_wiring_fault() {
    let nominal = TractorParams::tractor();
    let mut slow = nominal.clone();
    slow.clutch_pcv.rise_90_s *= 1.6;
    let rec = as_recorded_by(recorded("tractor-draft-on-grade"), &slow);
    let f = fit(&rec, &powertrain(), &nominal, 1e-3).unwrap();
    println!("{}", f.render());
    assert_eq!(f.named, Some("clutch_valve_response"), "{}", f.render());
    assert!((f.fitted[0].factor - 1.6).abs() < 0.05, "{}", f.render());
    // The cut valve of sync-valve-open is not a parameter of the plant: nothing is named.
    let wired = fit(
        &recorded("tractor-sync-valve-open"),
        &powertrain(),
        &nominal,
        1e-3,
    )
    .unwrap();
    println!("{}", wired.render());
    assert_eq!(wired.named, None, "{}", wired.render());
    assert!(wired
        .render()
        .contains("no single parameter explains the miss"));
}

#[test]
fn a_csv_of_a_loggers_names_reads_through_a_channel_map() {
    let map = TractorRecording::load_channel_map(
        &root().join("tests/fixtures/mdf/tractor-channels.toml"),
    )
    .unwrap();
    let text = "time_s,HCU_I_FWD,HCU_I_REV,HCU_I_ODD,HCU_I_EVEN,HCU_I_S13A,HCU_I_S13B,HCU_I_S24A,\
                HCU_I_S24B,HCU_I_S57A,HCU_I_S57B,HCU_I_S68A,HCU_I_S68B,TCU_RANGE,ENG_N_TGT,VEH_V\n\
                0.0,0,0,0,0,0,0,0,0,0,0,0,0,2,900,0\n\
                0.01,0,0,0,0,0,0,0,0,0,0,0,0,2,950,0\n";
    let rec = TractorRecording::parse_mapped("r.csv", text, &map).unwrap();
    let target = TRACTOR_SIGNALS
        .iter()
        .position(|s| s.name == "engine_target_rpm")
        .unwrap();
    assert_eq!(rec.column(target).unwrap(), [900.0, 950.0]);
    // Without the map the logger's names are not the trace's.
    let e = TractorRecording::parse("r.csv", text).unwrap_err();
    assert!(
        e[0].starts_with("r.csv:1:1: the header lacks fwd_ma"),
        "{e:?}"
    );
}
