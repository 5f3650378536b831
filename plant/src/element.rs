//! The friction elements the gear-train solver knows: five shift elements of the 6-speed
//! (UD, OD, 2-6, 3-5-R, LR), the converter lock-up clutch (TCC), the one-way clutch F1 and the
//! park pawl. The first six are hydraulically applied through a solenoid each.

/// A friction element (or one-way clutch / pawl) of the driveline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Element {
    /// Underdrive clutch (C1234).
    Ud = 0,
    /// Overdrive clutch (C456).
    Od = 1,
    /// 2-6 brake.
    B26 = 2,
    /// 3-5-R clutch.
    C35r = 3,
    /// Low/reverse brake.
    Lr = 4,
    /// Torque converter lock-up clutch.
    Tcc = 5,
    /// One-way clutch in parallel with LR: holds in drive, overruns on coast.
    F1 = 6,
    /// Park pawl on the output shaft.
    Park = 7,
}

/// Number of elements.
pub const ELEMENT_COUNT: usize = 8;
/// Number of solenoid-driven elements (the first six).
pub const SOLENOID_COUNT: usize = 6;

impl Element {
    /// All elements, in index order.
    pub const ALL: [Element; ELEMENT_COUNT] = [
        Element::Ud,
        Element::Od,
        Element::B26,
        Element::C35r,
        Element::Lr,
        Element::Tcc,
        Element::F1,
        Element::Park,
    ];

    /// The solenoid-driven elements, in solenoid index order.
    pub const HYDRAULIC: [Element; SOLENOID_COUNT] = [
        Element::Ud,
        Element::Od,
        Element::B26,
        Element::C35r,
        Element::Lr,
        Element::Tcc,
    ];

    /// Index into per-element arrays.
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name used in signal names and vehicle files (`ud`, `b26`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Element::Ud => "ud",
            Element::Od => "od",
            Element::B26 => "b26",
            Element::C35r => "c35r",
            Element::Lr => "lr",
            Element::Tcc => "tcc",
            Element::F1 => "f1",
            Element::Park => "park",
        }
    }
}
