//! What the TCU knows of the gearbox: which shaft and clutch carry each main gear, and which
//! sleeve and side select it (the seed's table 5).

/// The two input shafts of the main box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shaft {
    Odd,
    Even,
}

impl Shaft {
    /// The clutch valve that drives the shaft (index into the clutch currents: FWD, REV,
    /// odd, even).
    pub fn clutch(self) -> usize {
        match self {
            Shaft::Odd => 2,
            Shaft::Even => 3,
        }
    }
}

/// The shaft a main gear (1..=8) runs on.
pub fn shaft_of(gear: u8) -> Shaft {
    if gear % 2 == 1 {
        Shaft::Odd
    } else {
        Shaft::Even
    }
}

/// The sleeve (0: 1-3, 1: 2-4, 2: 5-7, 3: 6-8) and side (0: A at -10 mm, 1: B at +10 mm)
/// that select a main gear.
pub fn sleeve_of(gear: u8) -> (usize, usize) {
    match gear {
        1 => (0, 0),
        3 => (0, 1),
        2 => (1, 0),
        4 => (1, 1),
        5 => (2, 0),
        7 => (2, 1),
        6 => (3, 0),
        _ => (3, 1),
    }
}

/// The other sleeve on a gear's shaft (it must be in neutral for that gear to drive).
pub fn sibling_sleeve(gear: u8) -> usize {
    match sleeve_of(gear).0 {
        0 => 2,
        2 => 0,
        1 => 3,
        _ => 1,
    }
}
