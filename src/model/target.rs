//! A target: another ship on a straight course at constant speed from its
//! position at the plan's t = 0, as an ARPA reports it.

use crate::geo::Vec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The target's number (the scenario's `id`, the radar's target number).
    pub id: u32,
    /// Position at t = 0 in the local plane, metres.
    pub pos: Vec2,
    /// Velocity over ground, m/s.
    pub vel: Vec2,
    /// Course over ground, radians: orients a non-circular domain (kept
    /// apart from `vel` so a stopped target still has one).
    pub course: f64,
}

impl Target {
    pub fn new(id: u32, pos: Vec2, speed: f64, course: f64) -> Self {
        Target { id, pos, vel: Vec2::velocity(speed, course), course }
    }
    pub fn at(&self, t: f64) -> Vec2 {
        self.pos + self.vel * t
    }
}
