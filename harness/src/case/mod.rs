//! The case language: TOML files describing one closed-loop test each, loaded into
//! validated [`model::Case`]s by [`load_paths`] / [`load_str`].
//!
//! Every error names `file:line:col` (1-based) and what was expected, e.g.
//! `cases/foo.toml:12:9: unknown key `windw_s` in [[check]] "flare 3-4"; expected one of:
//! name, kind, from, to, occurrence, max_rpm; did you mean ...`. All semantic errors of all
//! files are reported together (at least the first type error of each table).
//!
//! # Files
//!
//! [`load_paths`] takes files and directories. Directories are walked recursively in sorted
//! order, taking `*.toml` and skipping directories named `vehicles` and `can` (vehicle files,
//! CAN databases and signal maps live there). Case names must be unique across everything loaded.
//!
//! # `[case]` (required)
//!
//! ```toml
//! [case]
//! name = "upshift-1-6-light"             # required; letters, digits and _ . + -
//! description = "1->6 at 25 % throttle"  # optional, default ""
//! vehicle = "vehicles/seed-6at.toml"     # required, relative to this file's directory; must exist
//! duration_s = 40.0                      # required, 0 < duration_s <= 3600
//! step_ms = 1.0                          # optional plant step, 0.1..=10 ms
//! tags = ["seed", "upshift"]             # optional
//! ```
//!
//! # `[initial]` (optional; every key optional, defaults shown)
//!
//! ```toml
//! [initial]
//! speed_kph = 0.0      # 0..=300
//! gear = 1             # 1..=6
//! prndl = "D"          # "P" "R" "N" "D" "L"
//! tft_c = 80.0         # -40..=150
//! grade_pct = 0.0      # -30..=30, positive uphill
//! throttle_pct = 0.0   # 0..=100
//! ```
//!
//! # `[[timeline]]` (zero or more)
//!
//! Each entry has exactly one trigger and exactly one action. Triggers:
//!
//! ```toml
//! [[timeline]]
//! at_s = 1.0                       # at a time, 0 <= at_s < duration_s
//! set = "throttle_pct"
//! value = 25.0
//!
//! [[timeline]]
//! when = "gear == 3 && vehicle_speed_kph > 50"   # the first time the condition holds
//! delay_s = 0.5                    # optional, >= 0, only with `when`
//! set = "throttle_pct"
//! value = 0.0
//! ```
//!
//! Actions:
//!
//! ```toml
//! set = "brake_pedal_n"            # step an input to `value`
//! value = 400
//!
//! ramp = "throttle_pct"            # ramp an input linearly to `to` over `over_s` (> 0)
//! to = 0.0
//! over_s = 1.0
//!
//! profile = "engine_rpm"           # piecewise-linear profile: [time after trigger, value]
//! points = [[0, 700], [1.5, 1800], [3, 2200]]   # times increasing; last value holds
//!
//! lever = "N"                      # move the shift lever: "P" "R" "N" "D" "L"
//!
//! engine = "torque"                # engine back to torque source (the only value)
//!
//! uds = "clear_dtcs"               # the bench's tester over UDS: "clear_dtcs" (14 FFFFFF),
//!                                  # "read_dtcs" (19 02 now, besides the map's poll)
//! ```
//!
//! Inputs for `set` / `ramp`, in user units: `throttle_pct` 0..=100, `brake_pedal_n`
//! 0..=2000, `brake_switch` 0 or 1 (`set` only), `grade_pct` -30..=30, `tft_c` -40..=150,
//! `engine_rpm` 0..=8000 (makes the engine a speed source).
//!
//! # Conditions (`when`)
//!
//! ```toml
//! when = "gear == 3"                          # comparison: == != < <= > >= (not chained)
//! when = "gear >= 2 && throttle_pct > 10"     # and
//! when = "prndl == N || prndl == P"           # or; lever constants P R N D L
//! when = "!(gear == 1)"                       # not
//! when = "tiss_rpm - toss_rpm * 2 > -1.5e2"   # + - * /, unary minus, decimals, exponents
//! when = "(gear == 3) == true"                # true / false; two conditions may be compared
//! ```
//!
//! Identifiers are signal names from [`crate::signals`], in their user units. Numbers and
//! conditions do not mix (`gear && 3` is an error); the whole expression must be a
//! condition. See [`expr`].
//!
//! # `[[fault]]` (zero or more)
//!
//! An electrical fault on the break-out box ([`fault_injection`]): `pin` (`tiss`, `toss`,
//! `tft`, `brake_switch`, `sol_ud` .. `sol_tcc`), `kind` (`open`, `short_to_ground`,
//! `short_to_battery`, `pin_to_pin` with `to`), `from_s`, `until_s?`, and optionally a
//! periodic contact (`period_s`, `on_s`) or a chattering one (`duty`, `seed`, `slot_s?`).
//!
//! ```toml
//! [[fault]]
//! pin = "toss"
//! kind = "open"
//! from_s = 2.0
//! duty = 0.6                   # made in 60 % of 5 ms slots, drawn from the seed
//! seed = 7
//! ```
//!
//! # `[[check]]` (zero or more)
//!
//! Every check has a `name` (unique within the case) and a `kind`. Gears are 1..=6, `"N"` or
//! `"R"`; `from` must differ from `to`; `occurrence` (default 1) picks the n-th such shift.
//! Windows `window_s = [start, end]` need `0 <= start < end <= duration_s`.
//!
//! ```toml
//! [[check]]
//! name = "1-2 commanded"
//! kind = "shift_occurs"        # from, to, occurrence?, window_s
//! from = 1
//! to = 2
//! window_s = [0.0, 10.0]
//!
//! [[check]]
//! name = "1-2 time"
//! kind = "shift_time"          # from, to, occurrence?, max_s (> 0)
//! from = 1
//! to = 2
//! max_s = 0.8
//!
//! [[check]]
//! name = "2-3 phases"
//! kind = "phases"              # from, to, occurrence?, order?, fill_s? torque_s? inertia_s? end_s?
//! from = 2
//! to = 3
//! order = ["fill", "torque", "inertia", "end"]   # default: all four in this order
//! inertia_s = [0.1, 0.6]       # duration [min, max], 0 <= min <= max; phase must be in order
//!
//! [[check]]
//! name = "2-3 agreement"
//! kind = "phase_agreement"     # from, to, occurrence?, tolerance_ms (> 0)
//! from = 2
//! to = 3
//! tolerance_ms = 20
//!
//! [[check]]
//! name = "ratio"
//! kind = "speed_ratio"         # tolerance_pct (0 < t <= 50), window_s?, min_toss_rpm? (200)
//! tolerance_pct = 2
//!
//! [[check]]
//! name = "flare 3-4"
//! kind = "flare"               # from? to? (both or neither), occurrence?, max_rpm (>= 0)
//! from = 3
//! to = 4
//! max_rpm = 150
//!
//! [[check]]
//! name = "no tie-up"
//! kind = "tie_up"              # from? to? (both or neither), occurrence?, max_nm (>= 0)
//! max_nm = 80
//!
//! [[check]]
//! name = "jerk"
//! kind = "peak_jerk"           # max_mps3 (> 0), window_s?
//! max_mps3 = 10
//!
//! [[check]]
//! name = "accel"
//! kind = "peak_accel"          # max_mps2 (> 0), window_s?
//! max_mps2 = 4
//!
//! [[check]]
//! name = "ends in 6th"
//! kind = "final_gear"          # gear
//! gear = 6
//!
//! [[check]]
//! name = "no overspeed"
//! kind = "signal"              # signal, min? max? (at least one), mode, window_s?
//! signal = "engine_rpm"
//! max = 6500
//! mode = "always"              # "always" | "eventually" | "never"
//!
//! [[check]]
//! name = "P0715 within 1 s"
//! kind = "dtc"                 # code (a DTC, "unlisted" or "any"), set? (default true), window_s?
//! code = "P0715"
//! window_s = [3.0, 4.0]
//! ```
//!
//! A key that does not belong to the check's kind is an error.
//!
//! # `[matrix]` (optional)
//!
//! ```toml
//! [matrix]
//! tft_c = [-20, 20, 90]        # each variable: a non-empty list of distinct numbers
//! throttle_pct = [15, 40, 80]
//!
//! [initial]
//! tft_c = "$tft_c"             # any number in [case], [initial], [[timeline]], [[check]]
//! ```
//!
//! The cartesian product (declaration order, first variable varying slowest; at most 1000
//! points) gives one case per point, named `upshift[tft_c=-20,throttle_pct=15]`. Using an
//! undeclared variable, or declaring one that is never used, is an error. Ranges and
//! windows are checked at every point; such errors name the point.
//!
//! # Modules
//!
//! `document` reads the TOML into the `raw` structs (via `section`, with `value` for
//! numbers-or-variables); `header`, `validate`, `initial`, `timeline` (with `inputs`) and
//! `check` turn them into [`model`] types at each `matrix` point through `resolve`; `load`
//! does one file and `walk` many; `error` locates and collects errors; `suggest` offers
//! "did you mean".

mod check;
mod document;
mod error;
pub mod expr;
mod faults;
pub mod file_name;
mod header;
mod initial;
mod inputs;
mod load;
mod matrix;
pub mod model;
mod raw;
mod resolve;
mod section;
pub(crate) mod suggest;
mod timeline;
mod tolerances;
mod validate;
mod value;
mod walk;

pub use walk::Walked;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

pub use error::CaseError;

/// Loads every case under `paths` (files, or directories walked recursively for `*.toml`
/// outside `vehicles` directories). Either all cases, or every error found.
pub fn load_paths(paths: &[PathBuf]) -> Result<Vec<model::Case>, Vec<CaseError>> {
    walk::load_paths(paths)
}

/// [`load_paths`] with the tractor's cases too (a file whose `[case]` names a
/// `powertrain`, [`crate::tractor::case_load`]); names and trace files are unique across
/// both.
pub fn load_all_paths(paths: &[PathBuf]) -> Result<walk::Walked, Vec<CaseError>> {
    walk::load_all(paths)
}

/// Loads the cases of one file's text. `file` names the file in errors and locations, and
/// the vehicle path is resolved relative to its directory (and must exist).
pub fn load_str(src: &str, file: &Path) -> Result<Vec<model::Case>, Vec<CaseError>> {
    let loaded = load::load_source(src, file);
    if loaded.errors.is_empty() {
        Ok(loaded.cases)
    } else {
        Err(loaded.errors)
    }
}
