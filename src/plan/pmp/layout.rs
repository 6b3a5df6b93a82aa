//! A manoeuvre's arc structure: an optional initial hold, then legs (each
//! a turn to an alteration from the course and a hold on it), then up to
//! [`MAX_RIDES`] boundary arcs, and the decision vector `z` laid out by it.

/// The arc structure of a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Whether the manoeuvre may wait on the present heading first (only
    /// when own ship is steady).
    pub initial_hold: bool,
    pub legs: usize,
    /// Boundary arcs among the legs, their durations the last unknowns.
    pub rides: Rides,
}

/// A boundary arc: after the first `legs_before` legs (0: at once, after
/// the initial hold if any) own ship rides target `target`'s moving domain
/// at normalised distance `rho` (what is asked of it), the rudder the one
/// that keeps the constraint's third derivative at zero (`manoeuvre::ride_rudder`);
/// the legs after it start from where the ride ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ride {
    pub legs_before: usize,
    pub target: usize,
    pub rho: f64,
}

/// Most boundary arcs in one manoeuvre.
pub const MAX_RIDES: usize = 2;

/// The boundary arcs of a layout in the order flown (`legs_before`
/// increasing, a leg at least between two).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rides {
    list: [Option<Ride>; MAX_RIDES],
}

impl Rides {
    pub const NONE: Rides = Rides { list: [None; MAX_RIDES] };
    pub fn one(ride: Ride) -> Rides {
        let mut r = Rides::NONE;
        r.list[0] = Some(ride);
        r
    }
    pub fn len(&self) -> usize {
        self.list.iter().flatten().count()
    }
    pub fn is_empty(&self) -> bool {
        self.list[0].is_none()
    }
    pub fn iter(&self) -> impl Iterator<Item = &Ride> {
        self.list.iter().flatten()
    }
    pub fn get(&self, i: usize) -> Option<&Ride> {
        self.list.get(i).and_then(|r| r.as_ref())
    }
    pub fn last(&self) -> Option<&Ride> {
        self.iter().last()
    }
    /// These with each ride's target moved to `to(target)`; None where a
    /// target has no place.
    pub fn retargeted(&self, to: impl Fn(usize) -> Option<usize>) -> Option<Rides> {
        let mut r = *self;
        for ride in r.list.iter_mut().flatten() {
            ride.target = to(ride.target)?;
        }
        Some(r)
    }
    /// These with `ride` after them; None when full, or without a leg
    /// between the last and `ride` (the pick-up part way needs one).
    pub fn then(&self, ride: Ride) -> Option<Rides> {
        if self.last().is_some_and(|l| ride.legs_before <= l.legs_before) {
            return None;
        }
        let n = self.len();
        let mut r = *self;
        *r.list.get_mut(n)? = Some(ride);
        Some(r)
    }
}

impl Layout {
    /// Legs only.
    pub const fn legs(initial_hold: bool, legs: usize) -> Layout {
        Layout { initial_hold, legs, rides: Rides::NONE }
    }
    pub fn len(&self) -> usize {
        self.initial_hold as usize + 2 * self.legs + self.rides.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn initial_hold_index(&self) -> Option<usize> {
        self.initial_hold.then_some(0)
    }
    pub fn alteration_index(&self, leg: usize) -> usize {
        self.initial_hold as usize + 2 * leg
    }
    pub fn hold_index(&self, leg: usize) -> usize {
        self.alteration_index(leg) + 1
    }
    /// Leg `leg`'s (alteration, hold) in `z`.
    pub fn leg<S: Copy>(&self, z: &[S], leg: usize) -> (S, S) {
        (z[self.alteration_index(leg)], z[self.hold_index(leg)])
    }
    /// Boundary arc `i`'s duration in `z` (the arcs' come last, in order).
    pub fn ride_index(&self, i: usize) -> usize {
        self.initial_hold as usize + 2 * self.legs + i
    }
    /// Whether unknown `i` is a duration (a hold or a ride's).
    pub fn is_hold(&self, i: usize) -> bool {
        (self.initial_hold && i == 0)
            || i >= self.ride_index(0)
            || (i >= self.initial_hold as usize && (i - self.initial_hold as usize) % 2 == 1)
    }
}

/// A decision vector of `layout` in a situation's mirror image
/// ([`crate::plan::Problem::mirrored`]) as the same manoeuvre reflected back: every
/// alteration the other way, every hold and ride as long.
pub fn reflected(layout: &Layout, z: &[f64]) -> Vec<f64> {
    z.iter().enumerate().map(|(i, &v)| if layout.is_hold(i) { v } else { -v }).collect()
}
