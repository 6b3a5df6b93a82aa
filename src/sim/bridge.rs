//! What the bridge hears from the daemon during a closed-loop run: every
//! rudder order with the simulated time it came, the alarms it raised and
//! cleared (ALR), its advisory (TXT) and its planned heading (HSC). Tests
//! read their verdicts from here (no rudder order from stale data, an alarm
//! when the sensors fell silent); the live view shows it. Pure.

use crate::nmea::{AlarmCondition, Sentence};
use crate::units::Degrees;
use std::collections::BTreeMap;

/// An alarm as last heard.
#[derive(Debug, Clone, PartialEq)]
pub struct Alarm {
    pub active: bool,
    pub text: String,
    /// When it last changed, seconds of simulated time.
    pub since: f64,
}

/// One change of an alarm, as it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct AlarmChange {
    pub t: f64,
    pub number: u16,
    pub active: bool,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bridge {
    /// Every alarm heard, by number.
    pub alarms: BTreeMap<u16, Alarm>,
    /// Every change of state, in order.
    pub alarm_log: Vec<AlarmChange>,
    /// Every rudder order (HTC/ROR) heard: (simulated time, rudder in
    /// radians, positive to starboard; None for an order without an angle).
    pub orders: Vec<(f64, Option<f64>)>,
    /// The last advisory text.
    pub advisory: Option<String>,
    /// The last planned heading (HSC), radians.
    pub planned_heading: Option<f64>,
    /// Sentences heard of each kind.
    pub heard: BTreeMap<&'static str, u64>,
}

impl Bridge {
    /// Takes one sentence from the daemon heard at `t` seconds of simulated time.
    pub fn hear(&mut self, t: f64, sentence: &Sentence) {
        *self.heard.entry(sentence.id()).or_insert(0) += 1;
        match sentence {
            Sentence::Alr(a) => {
                let active = a.condition == AlarmCondition::Exceeded;
                let changed = self.alarms.get(&a.alarm).is_none_or(|x| x.active != active);
                if changed {
                    self.alarm_log.push(AlarmChange { t, number: a.alarm, active, text: a.text.clone() });
                    self.alarms.insert(a.alarm, Alarm { active, text: a.text.clone(), since: t });
                } else if let Some(x) = self.alarms.get_mut(&a.alarm) {
                    x.text.clone_from(&a.text);
                }
            }
            Sentence::Txt(x) => self.advisory = Some(x.text.clone()),
            Sentence::Hsc(h) => {
                if let Some(d) = h.heading_true {
                    self.planned_heading = Some(Degrees(d.0).radians());
                }
            }
            // A withdrawn order (stand-alone mode, statuses V) is no order.
            Sentence::Htc(h) if h.is_order() => {
                self.orders.push((t, h.control.rudder().map(|d| d.radians())))
            }
            Sentence::Ror(r) if r.is_order() => self.orders.push((t, r.starboard.map(|d| d.radians()))),
            _ => {}
        }
    }

    /// The alarms active now, by number.
    pub fn active_alarms(&self) -> impl Iterator<Item = (u16, &Alarm)> {
        self.alarms.iter().filter(|(_, a)| a.active).map(|(n, a)| (*n, a))
    }

    /// The rudder orders heard in [from, to) seconds.
    pub fn orders_between(&self, from: f64, to: f64) -> impl Iterator<Item = &(f64, Option<f64>)> {
        self.orders.iter().filter(move |(t, _)| *t >= from && *t < to)
    }

    /// The alarms raised (changed to active) in [from, to) seconds.
    pub fn raised_between(&self, from: f64, to: f64) -> impl Iterator<Item = &AlarmChange> {
        self.alarm_log.iter().filter(move |c| c.active && c.t >= from && c.t < to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::{Alr, Hsc, Htc, Txt};

    #[test]
    fn hears_orders_alarms_and_advice() {
        let mut b = Bridge::default();
        let alr = |cond, text: &str| {
            Sentence::Alr(Alr {
                time: None,
                alarm: 101,
                condition: cond,
                acknowledged: false,
                text: text.into(),
            })
        };
        b.hear(1.0, &alr(AlarmCondition::Exceeded, "CPA TGT 1"));
        b.hear(2.0, &alr(AlarmCondition::Exceeded, "CPA TGT 1 0.4NM"));
        b.hear(3.0, &Sentence::Htc(Htc::rudder_order(Degrees(-7.0), Degrees(35.0))));
        b.hear(4.0, &Sentence::Txt(Txt::new(1, 1, 1, "ALTER 035 STBD")));
        b.hear(5.0, &Sentence::Hsc(Hsc { heading_true: Some(Degrees(35.0)), heading_magnetic: None }));
        b.hear(6.0, &alr(AlarmCondition::NotExceeded, "CPA TGT 1"));
        assert_eq!(b.alarm_log.len(), 2);
        assert_eq!(b.raised_between(0.0, 10.0).count(), 1);
        assert_eq!(b.active_alarms().count(), 0);
        assert_eq!(b.orders_between(0.0, 3.5).count(), 1);
        assert!((b.orders[0].1.unwrap() + Degrees(7.0).radians()).abs() < 1e-12);
        assert_eq!(b.advisory.as_deref(), Some("ALTER 035 STBD"));
        assert!((b.planned_heading.unwrap() - Degrees(35.0).radians()).abs() < 1e-12);
        assert_eq!(b.heard.get("ALR"), Some(&3));
    }
}
