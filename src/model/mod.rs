//! The one model of the process: own ship's Nomoto dynamics, the single
//! integrator, straight-line targets, exact closest approaches and ship
//! domains. Every planner, the daemon, the simulator and the tests use these
//! and nothing else, so a plan means the same thing everywhere.
//! No I/O, no clock, no NMEA.

pub mod approach;
pub mod domain;
pub mod integrate;
pub mod nomoto;
pub mod sensitivity;
pub mod target;

pub use approach::{Closest, closest_on_ray, closest_on_segment};
pub use domain::{Domain, Oriented, Shape};
pub use integrate::{RudderArc, Sample, StateOf, fly, rk4, rk4_step};
pub use nomoto::{ShipParams, ShipState};
pub use target::Target;
