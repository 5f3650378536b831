//! The TCM's knowledge of the gearbox: which solenoids apply each gear, which single-swap
//! shifts exist (off-going and on-coming element), the ratios, and each element's static
//! torque per unit turbine torque (from the calibration engineer's lever analysis, see
//! ARCHITECTURE.md). 1st in D is UD + the one-way clutch; in L it is UD + LR.

use crate::io::Solenoid;

/// Ratios 1st..6th and reverse magnitude (A6MF).
pub const RATIOS: [f64; 6] = [4.212, 2.637, 1.800, 1.386, 1.000, 0.772];
pub const REVERSE_RATIO: f64 = 3.385;

/// Ratio of a forward gear.
pub fn ratio(gear: i8) -> f64 {
    match gear {
        1..=6 => RATIOS[gear as usize - 1],
        -1 => -REVERSE_RATIO,
        _ => 0.0,
    }
}

/// Solenoid-applied elements of a gear; `low` selects LR in 1st (engine braking).
pub fn applied(gear: i8, low: bool) -> &'static [Solenoid] {
    use Solenoid::*;
    match gear {
        1 if low => &[Ud, Lr],
        1 => &[Ud],
        2 => &[Ud, B26],
        3 => &[Ud, C35r],
        4 => &[Ud, Od],
        5 => &[Od, C35r],
        6 => &[Od, B26],
        -1 => &[C35r, Lr],
        _ => &[Lr],
    }
}

/// A clutch-to-clutch shift: the element released and the element applied. `None` is the
/// one-way clutch (it releases or engages by itself).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Swap {
    pub off: Option<Solenoid>,
    pub on: Option<Solenoid>,
}

/// The single swap between two forward gears, if one exists; `low` (the L range) makes 1st
/// UD + LR, so LR is the element applied or released instead of the one-way clutch.
pub fn swap(from: i8, to: i8, low: bool) -> Option<Swap> {
    if !(1..=6).contains(&from) || !(1..=6).contains(&to) || from == to {
        return None;
    }
    let a = applied(from, low);
    let b = applied(to, low);
    let off: Vec<Solenoid> = a.iter().copied().filter(|s| !b.contains(s)).collect();
    let on: Vec<Solenoid> = b.iter().copied().filter(|s| !a.contains(s)).collect();
    if off.len() > 1 || on.len() > 1 {
        return None;
    }
    Some(Swap {
        off: off.first().copied(),
        on: on.first().copied(),
    })
}

/// Static torque of an element of `gear` per N m of turbine torque (magnitude).
pub fn torque_factor(gear: i8, s: Solenoid) -> f64 {
    use Solenoid::*;
    match (gear, s) {
        (1, Ud) | (2, Ud) => 3.037,
        (1, Lr) | (2, B26) | (3, C35r) | (4, Ud) | (4, Od) => 1.0,
        (3, Ud) => 2.073,
        (5, Od) => 1.932,
        (5, C35r) => 0.932,
        (6, Od) => 1.491,
        (6, B26) => 0.491,
        (-1, C35r) => 3.150,
        (-1, Lr) => 2.150,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_swaps_follow_the_apply_chart() {
        use Solenoid::*;
        assert_eq!(
            swap(1, 2, false),
            Some(Swap {
                off: None,
                on: Some(B26)
            })
        );
        assert_eq!(
            swap(3, 4, false),
            Some(Swap {
                off: Some(C35r),
                on: Some(Od)
            })
        );
        assert_eq!(
            swap(4, 5, false),
            Some(Swap {
                off: Some(Ud),
                on: Some(C35r)
            })
        );
        assert_eq!(
            swap(6, 4, false),
            Some(Swap {
                off: Some(B26),
                on: Some(Ud)
            })
        );
        assert_eq!(
            swap(3, 1, false),
            Some(Swap {
                off: Some(C35r),
                on: None
            })
        );
        assert_eq!(swap(6, 3, false), None);
        assert_eq!(swap(2, 5, false), None);
        // In L the low/reverse brake is the on-coming element of a shift into 1st.
        assert_eq!(
            swap(3, 1, true),
            Some(Swap {
                off: Some(C35r),
                on: Some(Lr)
            })
        );
    }
}
