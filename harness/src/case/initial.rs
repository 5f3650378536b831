//! `[initial]`: the starting state of plant and driver, with defaults, ranges and unit
//! conversion (km/h to m/s, % to fractions).

use crate::case::inputs;
use crate::case::model::{InitialState, Prndl};
use crate::case::raw::RawInitial;
use crate::case::resolve::Ctx;
use crate::case::section::Section;

/// The initial state at this point; `None` after reporting an invalid value. Every key is
/// optional.
pub(crate) fn read(
    section: Option<&Section<RawInitial>>,
    ctx: &mut Ctx<'_, '_>,
) -> Option<InitialState> {
    let default = RawInitial::default();
    let raw = section.map_or(&default, |s| &s.raw);
    let speed_kph = raw
        .speed_kph
        .as_ref()
        .map_or(Some(0.0), |n| ctx.range("speed_kph", n, 0.0, 300.0));
    let gear = raw
        .gear
        .as_ref()
        .map_or(Some(1), |n| ctx.integer("gear", n, 1, 6));
    let tft_c = raw
        .tft_c
        .as_ref()
        .map_or(Some(80.0), |n| ctx.range("tft_c", n, -40.0, 150.0));
    let grade_pct = raw
        .grade_pct
        .as_ref()
        .map_or(Some(0.0), |n| ctx.range("grade_pct", n, -30.0, 30.0));
    let throttle_pct = raw
        .throttle_pct
        .as_ref()
        .map_or(Some(0.0), |n| ctx.range("throttle_pct", n, 0.0, 100.0));
    let prndl = match &raw.prndl {
        None => Some(Prndl::Drive),
        Some(p) => {
            let lever = inputs::lever(p.get_ref());
            if lever.is_none() {
                ctx.err(
                    &p.span(),
                    format!(
                        "`prndl` = \"{}\" is not a lever position; expected one of: P, R, N, D, L",
                        p.get_ref()
                    ),
                );
            }
            lever
        }
    };
    Some(InitialState {
        speed_mps: speed_kph? / 3.6,
        gear: u8::try_from(gear?).ok()?,
        prndl: prndl?,
        tft_c: tft_c?,
        grade_frac: grade_pct? / 100.0,
        throttle_frac: throttle_pct? / 100.0,
    })
}
