//! What the tractor's powertrain description says its gears are, as the checks read it:
//! the engine-to-axle ratio of every combination of shuttle clutch, main gear and range
//! (the null space of those elements engaged, [`plant::powertrain::Locked`]), and which
//! synchronizers sit on each shift clutch's shaft. Derived from the description alone, not
//! from the plant's dynamics or the reference TCU's tables.

use plant::dct::{CLUTCHES, RANGES, SLEEVES};
use plant::powertrain::Powertrain;

/// The designed ratios and shaft membership.
#[derive(Debug, Clone, PartialEq)]
pub struct TractorDesign {
    /// `ratio[shuttle][gear - 1][range]`: engine over axle speed, shuttle 0 FWD, 1 REV.
    ratio: [[[Option<f64>; 4]; 8]; 2],
    /// For each main gear, the shift clutch (2 odd, 3 even) whose shaft carries it, and
    /// its sleeve and side.
    gear_clutch: [usize; 8],
    gear_sleeve: [(usize, usize); 8],
}

impl TractorDesign {
    /// The design of `pt`, whose elements must be named as the tractor plant's are (`fwd`,
    /// `rev`, `odd`, `even`, `sync1`..`sync8`, the four ranges).
    pub fn of(pt: &Powertrain) -> Result<TractorDesign, String> {
        let mut ratio = [[[None; 4]; 8]; 2];
        let mut gear_clutch = [0; 8];
        let mut gear_sleeve = [(0, 0); 8];
        for g in 1..=8usize {
            let sync = format!("sync{g}");
            let (s, side) = SLEEVES
                .iter()
                .enumerate()
                .find_map(|(s, (a, b))| {
                    if *a == sync {
                        Some((s, 0))
                    } else if *b == sync {
                        Some((s, 1))
                    } else {
                        None
                    }
                })
                .ok_or_else(|| format!("no sleeve carries `{sync}`"))?;
            gear_sleeve[g - 1] = (s, side);
            let mut found = None;
            for clutch in [2, 3] {
                let engaged = [CLUTCHES[0], CLUTCHES[clutch], sync.as_str(), RANGES[2]];
                let locked = pt.locked(&engaged).map_err(|e| e.to_string())?;
                if locked.ratio("engine", "axle").is_some() {
                    found = Some(clutch);
                }
            }
            gear_clutch[g - 1] = found.ok_or_else(|| {
                format!("gear {g}: neither shift clutch drives the axle through `{sync}`")
            })?;
            for (sh, shuttle) in CLUTCHES[..2].iter().enumerate() {
                for (r, range) in RANGES.iter().enumerate() {
                    let engaged = [*shuttle, CLUTCHES[gear_clutch[g - 1]], &sync, range];
                    let locked = pt.locked(&engaged).map_err(|e| e.to_string())?;
                    ratio[sh][g - 1][r] = locked.ratio("engine", "axle");
                }
            }
        }
        Ok(TractorDesign {
            ratio,
            gear_clutch,
            gear_sleeve,
        })
    }

    /// Engine over axle speed with `reverse` or forward, main `gear` (1..=8) and `range`.
    pub fn ratio(&self, reverse: bool, gear: u8, range: usize) -> Option<f64> {
        let g = (gear as usize).checked_sub(1)?;
        *self.ratio[reverse as usize].get(g)?.get(range)?
    }

    /// The shift clutch (2 odd, 3 even) that drives `gear`.
    pub fn clutch_of(&self, gear: u8) -> usize {
        self.gear_clutch[gear as usize - 1]
    }

    /// The gears on the shaft of shift clutch `clutch`, with their sleeve and side.
    pub fn gears_on(&self, clutch: usize) -> impl Iterator<Item = (u8, usize, usize)> + '_ {
        (1..=8u8)
            .filter(move |&g| self.gear_clutch[g as usize - 1] == clutch)
            .map(move |g| {
                let (s, side) = self.gear_sleeve[g as usize - 1];
                (g, s, side)
            })
    }
}
