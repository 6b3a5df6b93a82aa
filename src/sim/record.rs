//! Lines as the simulator sends and records them, and whole recorded logs
//! made on simulated time: a scenario played open loop (no steering) from a
//! fixed epoch, so the same command writes the same bytes on every run.
//! Pure: no file is written here.

use super::simulation::{MAX_STEP_S, SimOptions, Simulation};
use crate::nmea::{self, EncodeError};
use crate::scenario::Scenario;

/// The simulator's tick, seconds of simulated time: one model step, and the
/// period of the fastest sensor.
pub const TICK_S: f64 = MAX_STEP_S;

/// The Unix time of the simulation's present, milliseconds (rounded: the
/// model's time is a sum of 0.1 s steps).
pub fn unix_ms(sim: &Simulation) -> i64 {
    (sim.options().start_unix * 1000.0).round() as i64 + (sim.time() * 1000.0).round() as i64
}

/// The sensor lines due now, encoded (CRLF-terminated), each with a TAG
/// block of the simulated time when `tagged`.
pub fn lines_due(sim: &mut Simulation, tagged: bool) -> Result<Vec<String>, EncodeError> {
    let ms = unix_ms(sim);
    sim.sensor_sentences(sim.time())
        .iter()
        .map(
            |(talker, s)| {
                if tagged { super::wire::tagged_line(ms, talker, s) } else { nmea::encode(s, talker) }
            },
        )
        .collect()
}

/// A recorded log: `duration` seconds of `scenario` from t = 0, no rudder
/// ordered, every line with its TAG-block time. Sensors at `options.rates`.
pub fn record(scenario: &Scenario, options: SimOptions, duration: f64) -> Result<String, EncodeError> {
    let mut sim = Simulation::new(scenario, options);
    let ticks = if duration.is_finite() && duration > 0.0 { (duration / TICK_S).round() as u64 } else { 0 };
    let mut out = String::new();
    for k in 0..=ticks {
        if k > 0 {
            sim.step(TICK_S);
        }
        for line in lines_due(&mut sim, true)? {
            out.push_str(&line);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::{DecodeOptions, Framer, FramerOptions, Sentence, decode};
    use crate::sim::SensorRates;

    #[test]
    fn a_minute_of_j2_frames_and_decodes_in_time_order() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let s = Scenario::load(std::path::Path::new(path)).unwrap();
        let opts = SimOptions { rates: SensorRates::default().with_heading_hz(2.0), ..SimOptions::default() };
        let log = record(&s, opts.clone(), 60.0).unwrap();
        assert_eq!(log, record(&s, opts, 60.0).unwrap(), "not deterministic");
        let mut framer = Framer::new(FramerOptions::default());
        let frames = framer.push(log.as_bytes());
        let mut last = 0;
        let mut counts = std::collections::BTreeMap::new();
        for f in &frames {
            let f = f.as_ref().unwrap();
            let ms = f.tag().and_then(|t| t.time()).unwrap().unix_ms();
            assert!(ms >= last);
            last = ms;
            let s: Sentence = decode(f, &DecodeOptions::default()).unwrap();
            *counts.entry(s.id()).or_insert(0) += 1;
        }
        // 0 .. 60 s inclusive: 61 fixes and logs, 121 headings and rates at
        // 2 Hz, 21 sweeps of 2 targets.
        let expect: std::collections::BTreeMap<_, _> =
            [("GGA", 61), ("HDT", 121), ("ROT", 121), ("VHW", 61), ("TTM", 42)].into_iter().collect();
        assert_eq!(counts, expect);
        assert_eq!(last, 1_710_496_860_000);
        assert!(log.starts_with("\\c:1710496800000*"));
    }
}
