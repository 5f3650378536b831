//! One side of a synchronizer: as the sleeve reaches the blocker ring the cone presses and
//! carries a friction torque `mu F R / sin(alpha)` that brings the gear to the shaft's speed;
//! while the speeds differ the blocker ring holds the sleeve there (the cone's torque keeps
//! the ring turned into its blocking position); once they are equal the ring indexes, the
//! sleeve passes and its teeth engage the gear's dog teeth: a rigid lock. A sleeve forced
//! against a gear that cannot be synchronized (the other side still driven) stays blocked: a
//! blocked shift, never a silent engagement.

use serde::Deserialize;

/// Cone and teeth geometry (chosen for the tractor; the seed models the behaviour, not the
/// sizes).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SyncParams {
    /// Cone friction coefficient (wet brass or carbon on steel: about 0.1).
    pub cone_mu: f64,
    /// Mean cone radius, m.
    pub cone_radius_m: f64,
    /// Cone half angle, deg (6-7 is usual).
    pub cone_half_angle_deg: f64,
    /// Sleeve travel from neutral at which the cone presses and the blocker ring stops the
    /// sleeve while speeds differ, mm.
    pub blocker_mm: f64,
    /// Travel beyond which the dog teeth are engaged, mm.
    pub engaged_mm: f64,
    /// Slip within which the blocker ring indexes (speeds equal), rad/s.
    pub index_band_rad_s: f64,
}

impl SyncParams {
    pub const TRACTOR: SyncParams = SyncParams {
        cone_mu: 0.1,
        cone_radius_m: 0.055,
        cone_half_angle_deg: 6.5,
        blocker_mm: 4.0,
        engaged_mm: 7.0,
        index_band_rad_s: 0.5,
    };

    /// The cone's friction torque under an axial force, N m (zero without force).
    pub fn cone_torque_nm(&self, axial_force_n: f64) -> f64 {
        let alpha = self.cone_half_angle_deg.to_radians();
        self.cone_mu * axial_force_n.max(0.0) * self.cone_radius_m / alpha.sin()
    }
}

/// What the side does to the speeds this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SyncState {
    /// The sleeve is short of the cone: no torque.
    Open,
    /// The cone carries at most this torque (slipping) and the blocker ring holds the sleeve.
    Synchronizing { capacity_nm: f64 },
    /// The ring has indexed and the sleeve is passing: speeds equal, not yet locked by teeth.
    Indexing,
    /// Dog teeth engaged: the gear is locked to the shaft.
    Engaged,
}

/// One side's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synchronizer {
    params: SyncParams,
    state: SyncState,
}

impl Synchronizer {
    pub fn new(params: SyncParams) -> Self {
        Synchronizer {
            params,
            state: SyncState::Open,
        }
    }

    pub fn state(&self) -> SyncState {
        self.state
    }

    /// The state for the sleeve at `travel_m` toward this side (negative: away from it),
    /// pressed toward it by `force_n`, with the gear slipping `slip_rad_s` against the shaft.
    pub fn update(&mut self, travel_m: f64, force_n: f64, slip_rad_s: f64) -> SyncState {
        let p = &self.params;
        let (blocker_m, engaged_m) = (p.blocker_mm * 1e-3, p.engaged_mm * 1e-3);
        let at_blocker = travel_m >= blocker_m - 1e-9;
        self.state = if travel_m >= engaged_m {
            SyncState::Engaged
        } else if !at_blocker {
            SyncState::Open
        } else if self.state == SyncState::Engaged || self.state == SyncState::Indexing {
            // Coming out, or passing the ring with the speeds already equal.
            SyncState::Indexing
        } else if slip_rad_s.abs() <= p.index_band_rad_s {
            SyncState::Indexing
        } else {
            SyncState::Synchronizing {
                capacity_nm: p.cone_torque_nm(force_n),
            }
        };
        self.state
    }

    /// How far toward this side the sleeve may travel now, m: the blocker ring's position
    /// until the ring has indexed (it stops the sleeve there whatever the speeds; the next
    /// update decides whether it indexes), the end stop once it has.
    pub fn travel_limit_m(&self, end_stop_m: f64) -> f64 {
        match self.state {
            SyncState::Open | SyncState::Synchronizing { .. } => self.params.blocker_mm * 1e-3,
            SyncState::Indexing | SyncState::Engaged => end_stop_m,
        }
    }
}
