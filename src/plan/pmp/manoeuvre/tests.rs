//! Tests of the manoeuvre's flight: reflection, long turns, pick-up part
//! way, boundary arcs and their sensitivities.

use super::*;
use crate::model::Target;
use crate::plan::pmp::touch::path_loss;

fn problem(targets: Vec<Target>) -> Problem {
    Problem::north_at_10(targets, 1000.0)
}

/// A manoeuvre reflected ([`reflected`]) and flown in the mirror image
/// of its situation is its own flight reflected: every point across the
/// track the other way, the heading and rate too.
#[test]
fn a_reflected_manoeuvre_flies_the_mirror_image() {
    let course = 0.4;
    let start = crate::model::ShipState { pos: Vec2::ZERO, psi: course, r: 0.0 };
    let p = Problem { course, start, ..problem(Vec::new()) };
    let m = p.mirrored();
    let layout = Layout::legs(true, 2);
    let z = [1.5, 0.5, 3.0, -0.3, 2.0];
    let mz = reflected(&layout, &z);
    assert_eq!(mz, vec![1.5, -0.5, 3.0, 0.3, 2.0]);
    let (_, a) = flight(&p, p.speed, &layout, &z[..]);
    let (_, b) = flight(&m, m.speed, &layout, &mz[..]);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let (pa, pb) = (Vec2::new(x.x.east, x.x.north), Vec2::new(y.x.east, y.x.north));
        assert!((p.reflect(pa) - pb).norm() < 1e-6, "at {} s", x.t);
        assert!((p.reflect_heading(x.x.psi) - y.x.psi.rem_euclid(std::f64::consts::TAU)).abs() < 1e-9);
        assert!((x.x.r + y.x.r).abs() < 1e-12);
    }
    assert!(a.iter().any(|x| p.cross_track(Vec2::new(x.x.east, x.x.north)).abs() > 100.0));
}

/// The planner's flight of a long turn (most of 180 deg) agrees with a
/// fine integration of the same rudder schedule.
#[test]
fn long_turns_are_flown_true() {
    let p = problem(Vec::new());
    let layout = Layout::legs(false, 2);
    // Out 100 deg to port, then 160 deg across to 60 deg starboard.
    let z = [-100f64.to_radians(), 3.0, 60f64.to_radians(), 3.0];
    let sched = arcs(&p, &layout, &z);
    let pts = fly(&p, p.speed, &sched);
    let fine = crate::model::integrate::fly(&p.ship, p.start, p.speed, &rudder_arcs(&sched), 0.01);
    let (Some(a), Some(b)) = (pts.last(), fine.last()) else { panic!("empty flight") };
    let miss = Vec2::new(a.x.east - b.state.pos.east, a.x.north - b.state.pos.north).norm();
    assert!(miss < 0.5, "planner's flight {miss} m from the fine one");
    assert!((a.x.psi - b.state.psi).abs() < 1e-3);
}

/// A manoeuvre picked up part way (in its initial hold, in a turn, on a
/// leg) and flown on from the state there ends where the whole one ends;
/// past its legs there is nothing to pick up.
#[test]
fn a_manoeuvre_picked_up_part_way_ends_where_it_ends() {
    // On the course (a wait before the first turn) and on a heading 20 deg
    // off it (a leg the ship is on: picked up, the hold is a leg).
    for off in [0.0, -20f64.to_radians()] {
        picked_up_part_way(off);
    }
}

/// A manoeuvre with a boundary arc picked up part way (on the leg before
/// the arc, on the arc, on the leg after it) and flown on from the state
/// there, as a warm start picks it up, ends where it ends: the legs
/// passed are dropped, the arc keeps what is left of it.
#[test]
fn a_manoeuvre_with_a_boundary_arc_picked_up_part_way_ends_where_it_ends() {
    let p = problem(vec![Target::new(1, Vec2::new(1000.0, 3000.0), 2.0, std::f64::consts::PI)]);
    let layout = Layout {
        initial_hold: false,
        legs: 2,
        rides: Rides::one(Ride { legs_before: 1, target: 0, rho: 1.0 }),
    };
    let z = [0.05, 2.0, -0.3, 1.0, 1.2];
    let (sched, _) = flight_in(&p, p.speed, &layout, &z, crate::plan::ROW_STEP_S);
    let ride_from: f64 = sched.iter().take_while(|a| !a.ride).map(|a| a.duration).sum();
    let ride_to = ride_from + 120.0;
    for elapsed in [100.0, ride_from + 60.0, ride_to + 50.0] {
        let l = resumed_ends_where_it_ends(&p, &layout, &z, elapsed);
        assert_eq!(!l.rides.is_empty(), elapsed < ride_to, "{elapsed} s: {l:?}");
    }
}

/// `layout` and `z` picked up `elapsed` seconds in (at the nearest
/// row) and flown on from there, the targets moved on: ends where the
/// whole ends (5 m, 1 s). Returns the layout picked up.
fn resumed_ends_where_it_ends(p: &Problem, layout: &Layout, z: &[f64], elapsed: f64) -> Layout {
    let (sched, pts) = flight_in(p, p.speed, layout, z, crate::plan::ROW_STEP_S);
    let Some(end) = pts.last() else { panic!("empty flight") };
    let Some(at) = pts.iter().min_by(|a, b| (a.t - elapsed).abs().total_cmp(&(b.t - elapsed).abs())) else {
        panic!("no point")
    };
    let Some((l, z2)) = shifted(layout, z, &sched, at.t, 0.0) else { panic!("{elapsed} s not picked up") };
    assert_eq!(z2.len(), l.len(), "{elapsed} s");
    // The situation then: own ship where it is, the targets moved on.
    let targets = p.targets.iter().map(|tg| Target { pos: tg.at(at.t), ..*tg }).collect();
    let from = Problem { start: at.x.into(), targets, ..p.clone() };
    let (_, rest) = flight_in(&from, p.speed, &l, &z2, crate::plan::ROW_STEP_S);
    let Some(b) = rest.last() else { panic!("empty flight") };
    let miss = (Vec2::new(b.x.east, b.x.north) - Vec2::new(end.x.east, end.x.north)).norm();
    assert!(miss < 5.0, "{elapsed} s in: ends {miss} m off");
    assert!((b.t + at.t - end.t).abs() < 1.0, "{elapsed} s in: ends at {} s, not {}", b.t + at.t, end.t);
    l
}

fn picked_up_part_way(off: f64) {
    let mut p = problem(Vec::new());
    p.start.psi = p.course + off;
    let layout = Layout::legs(true, 2);
    let z = [0.3, 40f64.to_radians(), 2.0, -20f64.to_radians(), 1.5];
    let sched = arcs(&p, &layout, &z);
    let whole = crate::model::integrate::fly(&p.ship, p.start, p.speed, &rudder_arcs(&sched), 0.01);
    let Some(end) = whole.last() else { panic!("empty flight") };
    let turn = sched[1].duration + sched[2].duration;
    for elapsed in [10.0, 30.0 + 0.5 * turn, 30.0 + turn + 100.0] {
        let Some((l, z2)) = shifted(&layout, &z, &sched, elapsed, off) else {
            panic!("{elapsed} s not picked up")
        };
        let (legs, hold) = match (elapsed < 30.0, off == 0.0) {
            (true, true) => (2, true),
            (true, false) => (3, false),
            _ => (2, false),
        };
        assert_eq!((l.legs, l.initial_hold), (legs, hold), "{elapsed} s in, {off} off");
        assert_eq!(z2.len(), l.len());
        let at = whole.iter().min_by(|a, b| (a.t - elapsed).abs().total_cmp(&(b.t - elapsed).abs()));
        let Some(at) = at else { panic!("no sample") };
        let from = Problem { start: at.state, ..p.clone() };
        let rest = crate::model::integrate::fly(
            &p.ship,
            at.state,
            p.speed,
            &rudder_arcs(&arcs(&from, &l, &z2)),
            0.01,
        );
        let Some(b) = rest.last() else { panic!("empty flight") };
        let miss = (b.state.pos - end.state.pos).norm();
        assert!(miss < 1.0, "{elapsed} s in: ends {miss} m off");
        assert!((b.t + at.t - end.t).abs() < 0.05, "{elapsed} s in: ends at {} s, not {}", b.t + at.t, end.t);
    }
    assert!(shifted(&layout, &z, &sched, 0.0, 0.0).is_none());
    assert!(shifted(&layout, &z, &sched, 30.0 + 2.0 * turn + 400.0, 0.0).is_none());
}

/// A boundary arc rides the domain: from a straight leg tangent to a
/// stationary target's circle, the law takes own ship onto it and
/// round it at the distance asked, the heading turning as the arc does;
/// and the schedule it records flies the same path open loop.
#[test]
fn a_boundary_arc_rides_the_domain_and_flies_as_recorded() {
    // The course passes 1000 m west of the target, tangent at t = 300 s.
    let p = problem(vec![Target::new(1, Vec2::new(1000.0, 3000.0), 0.0, 0.0)]);
    let ride = Ride { legs_before: 1, target: 0, rho: 1.0 };
    let layout = Layout { initial_hold: false, legs: 1, rides: Rides::one(ride) };
    // On the course for 300 s, round the target for 250 s, then back.
    let z = [0.0, 3.0, 2.5];
    let (sched, pts) = flight(&p, p.speed, &layout, &z);
    let tg = p.targets[0];
    let distance = |q: &Point<f64>| (Vec2::new(q.x.east, q.x.north) - tg.at(q.t)).norm();
    // Entering from a straight tangent (the curvature jumps), the law
    // overshoots by metres and settles within two minutes.
    for q in pts.iter().filter(|q| q.t > 300.0 && q.t <= 550.0) {
        let d = distance(q);
        let within = if q.t < 480.0 { 15.0 } else { 1.0 };
        assert!((d - 1000.0).abs() < within, "{:.0} s: {d:.1} m from the target", q.t);
    }
    // Own ship turned with the circle: 10 m/s on a 1000 m radius is
    // 0.01 rad/s, to starboard (the target is on that side).
    let at = |t: f64| pts.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()));
    let (Some(a), Some(b)) = (at(480.0), at(550.0)) else { panic!("no points") };
    let rate = (b.x.psi - a.x.psi) / (b.t - a.t);
    assert!((rate - 0.01).abs() < 5e-4, "turned {rate} rad/s");
    // Back on the course, at rest, and the recorded rudder flies there.
    let Some(end) = pts.last() else { panic!("empty flight") };
    assert!(
        wrap_pi(end.x.psi).abs() < 1e-3 && end.x.r == 0.0,
        "ends on {} rad at {} rad/s",
        end.x.psi,
        end.x.r
    );
    assert_eq!(sched.iter().filter(|a| a.ride).count(), (250.0 / RIDE_PIECE_S) as usize + 1);
    let fine = crate::model::integrate::fly(&p.ship, p.start, p.speed, &rudder_arcs(&sched), 0.05);
    let Some(f) = fine.last() else { panic!("empty flight") };
    let miss = (Vec2::new(end.x.east, end.x.north) - f.state.pos).norm();
    assert!(miss < 1.0, "recorded schedule ends {miss} m off the flight");
    // The rows' flight: pieces cut on the rows' times, the same path.
    let (rows, _) = flight_in(&p, p.speed, &layout, &z, crate::plan::ROW_STEP_S);
    let pieces: Vec<f64> = rows.iter().filter(|a| a.ride).map(|a| a.duration).collect();
    assert!((pieces.iter().sum::<f64>() - 250.0).abs() < 1e-9 && pieces.len() >= 500);
    let rows_flown = crate::model::integrate::fly(&p.ship, p.start, p.speed, &rudder_arcs(&rows), 0.05);
    let Some(g) = rows_flown.last() else { panic!("empty flight") };
    let apart = (g.state.pos - f.state.pos).norm();
    assert!(apart < 2.0, "the rows' schedule ends {apart} m from the search's");
}

/// Over `Dual` the ride carries its sensitivities: every derivative of
/// the end of a manoeuvre with a boundary arc (the legs after it
/// scheduled from where it ends) agrees with central differences.
#[test]
fn a_boundary_arc_s_sensitivities_are_its_derivatives() {
    let (p, layout, z) = a_ridden_target();
    derivatives_are_differences(&p, &layout, &z);
}

/// A target coming down to starboard, met near a tangent at 250 s and
/// ridden for two minutes; then a leg 17 deg to port, and back. (Not a
/// zero alteration: a turn of nothing has an infinite derivative.)
fn a_ridden_target() -> (Problem, Layout, [f64; 6]) {
    let p = problem(vec![Target::new(1, Vec2::new(1000.0, 3000.0), 2.0, std::f64::consts::PI)]);
    let layout = Layout {
        initial_hold: true,
        legs: 2,
        rides: Rides::one(Ride { legs_before: 1, target: 0, rho: 1.0 }),
    };
    (p, layout, [0.5, 0.05, 2.0, -0.3, 1.0, 1.23])
}

/// The head of a boundary arc's flight (the legs before it, the arc but
/// its last piece) flown over a `Dual` of the head's unknowns and widened
/// is the flight over every unknown, bit for bit: values, derivatives and
/// the schedule, in the search's pieces and in the rows'.
#[test]
fn a_head_flown_over_fewer_derivatives_is_the_same_flight() {
    use crate::model::sensitivity::Dual;
    let (p, layout, z) = a_ridden_target();
    let zd: Vec<Dual<6>> = z.iter().enumerate().map(|(i, &v)| Dual::param(v, i)).collect();
    let head: Vec<Dual<3>> = z[..3].iter().enumerate().map(|(i, &v)| Dual::param(v, i)).collect();
    // (A derivative no unknown moves is zero either way; its sign is the
    // only thing that may differ, and nothing downstream reads it.)
    let bits = |d: &Dual<6>| (d.v.to_bits(), d.d.map(|x| if x == 0.0 { 0 } else { x.to_bits() }));
    for piece_s in [RIDE_PIECE_S, crate::plan::ROW_STEP_S] {
        let (sched, pts) = flight_in(&p, p.speed, &layout, &zd, piece_s);
        let (hs, hp) = flight_with_head(&p, p.speed, &layout, (&head, Dual::widened), &zd, piece_s);
        assert!(pts.len() > 50 && pts.len() == hp.len() && sched.len() == hs.len());
        for (a, b) in pts.iter().zip(&hp) {
            for (x, y) in
                [(a.t, b.t), (a.x.east, b.x.east), (a.x.north, b.x.north), (a.x.psi, b.x.psi), (a.x.r, b.x.r)]
            {
                assert_eq!(bits(&x), bits(&y), "at {} s", a.t.v);
            }
        }
        for (a, b) in sched.iter().zip(&hs) {
            assert_eq!((a.rudder.to_bits(), bits(&a.duration)), (b.rudder.to_bits(), bits(&b.duration)));
        }
    }
}

/// Own ship's final east and the path loss flown from `z` over `Dual`:
/// each derivative matches central differences (1e-3 relative).
fn derivatives_are_differences(p: &Problem, layout: &Layout, z: &[f64]) {
    use crate::model::sensitivity::Dual;
    let zd: Vec<Dual<8>> = z.iter().enumerate().map(|(i, &v)| Dual::param(v, i)).collect();
    let (_, pts) = flight(p, p.speed, layout, &zd);
    let Some(end) = pts.last() else { panic!("empty flight") };
    let loss = path_loss(p, &pts);
    let east_of = |z: &[f64]| flight(p, p.speed, layout, z).1.last().map_or(f64::NAN, |q| q.x.east);
    let loss_of = |z: &[f64]| path_loss(p, &flight(p, p.speed, layout, z).1);
    for i in 0..z.len() {
        let h = 1e-6;
        let (mut up, mut down) = (z.to_vec(), z.to_vec());
        up[i] += h;
        down[i] -= h;
        let de = (east_of(&up) - east_of(&down)) / (2.0 * h);
        let dl = (loss_of(&up) - loss_of(&down)) / (2.0 * h);
        assert!(
            (end.x.east.d[i] - de).abs() < 1e-3 * (1.0 + de.abs()),
            "d east/dz{i}: {} vs {de}",
            end.x.east.d[i]
        );
        assert!((loss.d[i] - dl).abs() < 1e-3 * (1.0 + dl.abs()), "d loss/dz{i}: {} vs {dl}", loss.d[i]);
    }
}

/// Two boundary arcs: target 0 (coming down to starboard) ridden after
/// the first leg, then, after a leg to port, a stationary target 1
/// placed so that own ship meets its circle at a tangent, ridden too.
fn two_rides() -> (Problem, Layout, Vec<f64>) {
    let first = Target::new(1, Vec2::new(1000.0, 3000.0), 2.0, std::f64::consts::PI);
    let a = Ride { legs_before: 1, target: 0, rho: 1.0 };
    let z = vec![0.05, 2.0, -0.3, 0.6, 0.2, 1.0, 1.23, 0.83];
    // Where the leg after the first arc ends, flown with that arc alone.
    let p = problem(vec![first]);
    let one = Layout { initial_hold: false, legs: 3, rides: Rides::one(a) };
    let mut z1 = z.clone();
    z1.pop();
    let (sched, pts) = flight(&p, p.speed, &one, &z1);
    let Some(times) = timeline(&one, &sched).map(|t| t.legs) else { panic!("no leg times") };
    let Some(at) = pts.iter().find(|q| (q.t - times[1][2]).abs() < 1e-6) else { panic!("no point then") };
    let (s, c) = at.x.psi.sin_cos();
    let radius = p.domain.nominal_radius();
    let second = Target::new(2, Vec2::new(at.x.east + c * radius, at.x.north - s * radius), 0.0, 0.0);
    let b = Ride { legs_before: 2, target: 1, rho: 1.0 };
    let rides = Rides::one(a).then(b).unwrap_or(Rides::NONE);
    (problem(vec![first, second]), Layout { initial_hold: false, legs: 3, rides }, z)
}

/// With two arcs: each ridden, the leg times add up to the schedule, and the manoeuvre picked up
/// before, on and between the arcs and after both ends where the whole
/// ends.
#[test]
fn a_manoeuvre_with_two_boundary_arcs_is_flown_and_picked_up_part_way() {
    let (p, layout, z) = two_rides();
    let first = layout.rides.get(0).copied();
    assert!(first.is_some_and(|r| Rides::one(r).then(r).is_none()), "two arcs with no leg between");
    let (sched, pts) = flight_in(&p, p.speed, &layout, &z, crate::plan::ROW_STEP_S);
    let Some(tl) = timeline(&layout, &sched) else { panic!("no leg times") };
    let (times, ride_end) = (tl.legs.clone(), tl.ride_end());
    let total: f64 = sched.iter().map(|a| a.duration).sum();
    // The second arc runs from the end of leg 1's hold for 80 s.
    assert!((ride_end - times[1][2] - 83.0).abs() < 1e-9, "{ride_end} vs {times:?}");
    assert!(times[2][2] <= total + 1e-9 && total - times[2][2] < 200.0, "{total} vs {times:?}");
    let (first_arc, second_arc) = ((times[0][2], times[1][0]), (times[1][2], ride_end));
    assert!((first_arc.1 - first_arc.0 - 123.0).abs() < 1e-9, "{first_arc:?}");
    // Each arc pulls own ship onto its target's circle: the second,
    // entered at a tangent, within 10 m; the first, entered 50 m or
    // more off, closer at its end than at its start.
    let radius = p.domain.nominal_radius();
    let off = |j: usize, t: f64| {
        let q = pts.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()));
        q.map_or(f64::NAN, |q| {
            ((Vec2::new(q.x.east, q.x.north) - p.targets[j].at(q.t)).norm() - radius).abs()
        })
    };
    let worst_on_second = pts
        .iter()
        .filter(|q| q.t >= second_arc.0 && q.t <= second_arc.1)
        .map(|q| off(1, q.t))
        .fold(0.0, f64::max);
    assert!(worst_on_second < 10.0, "second arc {worst_on_second} m off its circle");
    let (at_start, at_end) = (off(0, first_arc.0), off(0, first_arc.1));
    assert!(at_end < 0.8 * at_start, "first arc {at_start} m off at its start, {at_end} m at its end");
    for elapsed in [100.0, first_arc.0 + 60.0, first_arc.1 + 30.0, second_arc.0 + 40.0, second_arc.1 + 50.0] {
        let l = resumed_ends_where_it_ends(&p, &layout, &z, elapsed);
        let left = [first_arc.1, second_arc.1].iter().filter(|&&to| elapsed < to).count();
        assert_eq!(l.rides.len(), left, "{elapsed} s: {l:?}");
    }
}

/// Every derivative through two arcs matches central differences.
#[test]
fn two_boundary_arcs_sensitivities_are_their_derivatives() {
    let (p, layout, z) = two_rides();
    derivatives_are_differences(&p, &layout, &z);
}
