//! Which of own ship's sensors the state believes, and the rate of turn
//! derived from headings for a boat without a rate-of-turn sensor.
//!
//! **Heading:** every heading sentence is kept apart by kind (HDT, THS,
//! HDG, HDM), turned true on arrival (HDG: magnetic + deviation +
//! variation; HDM: + variation), and the snapshot takes the first kind in
//! the configured order that is fresh. The variation is own ship's state
//! too: the first fresh one in `variation_sources` (by default the HDG's
//! own field, else RMC's magnetic variation, else the configured value),
//! each sentence's value fresh for `[freshness] variation_s`; without any,
//! a magnetic heading is not used and the magnetic outputs are left out.
//!
//! **Speed:** through the water (VHW) first, else over the ground (RMC,
//! VTG), in the configured order. The snapshot says which it used, and so
//! do the advisories.
//!
//! **Rate of turn:** ROT while fresh; else (unless turned off) derived from
//! the heading in use by [`DerivedRate`]: a first-order low-pass of the
//! unwrapped heading's finite differences, time constant `tau`
//! (`rate_time_constant_s`, default [`DERIVED_RATE_TIME_CONSTANT_S`]).
//! For samples `dt` apart, `a = 1 - exp(-dt/tau)` and
//! `r += a * (wrap(psi - psi_prev) / dt - r)`. Its lag behind the true rate
//! is close to `tau` at any sample rate (`dt (1 - a) / a` from the filter,
//! `dt / 2` from the difference: 2.00 s at 10 Hz, 2.04 s at 1 Hz for
//! 2 s); white heading noise of `s` radians per sample comes out as
//! `(a / dt) s sqrt(2 / (2 - a))` rad/s: 0.49 `s` per second at 10 Hz,
//! 0.44 `s` at 1 Hz. A heading sent with one decimal (0.029 deg rms of
//! rounding) gives about 0.014 deg/s (0.9 deg/min) at 10 Hz and 0.013 deg/s
//! at 1 Hz. Tests below measure all four.

use crate::units::wrap_pi;

/// The derived rate's time constant by default, seconds: an eighth of the
/// default ship's Nomoto time constant (17 s), so the lag is small against
/// the ship's own response, and long enough to bring the rounding of a
/// heading sent with one decimal below 0.02 deg/s at 1 to 10 Hz.
pub const DERIVED_RATE_TIME_CONSTANT_S: f64 = 2.0;

/// How long a variation read from RMC or HDG serves, seconds, by default
/// (`[freshness] variation_s`): variation changes by tenths of a degree over tens of miles,
/// and an hour bounds how long a source that has stopped sending it is
/// trusted.
pub const VARIATION_MAX_AGE_S: f64 = 3600.0;

/// Samples closer than this are not differenced, seconds (two headings in
/// one datagram share a receive time).
const MIN_SAMPLE_DT_S: f64 = 1e-3;

/// A heading sentence kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HeadingSource {
    Hdt,
    Ths,
    Hdg,
    Hdm,
}

impl HeadingSource {
    pub const ALL: [HeadingSource; 4] =
        [HeadingSource::Hdt, HeadingSource::Ths, HeadingSource::Hdg, HeadingSource::Hdm];
    pub fn as_str(self) -> &'static str {
        match self {
            HeadingSource::Hdt => "HDT",
            HeadingSource::Ths => "THS",
            HeadingSource::Hdg => "HDG",
            HeadingSource::Hdm => "HDM",
        }
    }
    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// Where own ship's speed comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SpeedSource {
    /// Speed through the water, from the log.
    Vhw,
    /// Speed over ground, from RMC.
    Rmc,
    /// Speed over ground, from VTG.
    Vtg,
}

impl SpeedSource {
    pub const ALL: [SpeedSource; 3] = [SpeedSource::Vhw, SpeedSource::Rmc, SpeedSource::Vtg];
    pub fn as_str(self) -> &'static str {
        match self {
            SpeedSource::Vhw => "VHW",
            SpeedSource::Rmc => "RMC",
            SpeedSource::Vtg => "VTG",
        }
    }
    /// Over the ground (GNSS) rather than through the water (log).
    pub fn is_over_ground(self) -> bool {
        self != SpeedSource::Vhw
    }
    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// Where the magnetic variation comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariationSource {
    /// HDG's variation field.
    Hdg,
    /// RMC's magnetic variation field.
    Rmc,
    /// The configured fixed value (`[sensors] variation_deg`, else
    /// `[autopilot] variation_deg`).
    Config,
}

impl VariationSource {
    pub const ALL: [VariationSource; 3] =
        [VariationSource::Hdg, VariationSource::Rmc, VariationSource::Config];
    pub fn as_str(self) -> &'static str {
        match self {
            VariationSource::Hdg => "HDG",
            VariationSource::Rmc => "RMC",
            VariationSource::Config => "config",
        }
    }
}

/// Where the rate of turn in use comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RateSource {
    /// A rate-of-turn sensor (ROT).
    Rot,
    /// Derived from the heading in use (see [`DerivedRate`]).
    Derived(HeadingSource),
}

/// The `[sensors]` table: which sensors are believed, in which order.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    /// Heading kinds in order of preference; kinds not listed are not used.
    pub heading_sources: Vec<HeadingSource>,
    /// Speed kinds in order of preference; kinds not listed are not used.
    pub speed_sources: Vec<SpeedSource>,
    /// Magnetic variation when no sentence gives one, radians, east positive.
    pub variation: Option<f64>,
    /// Where the variation is taken from, in order of preference; sources
    /// not listed are not used.
    pub variation_sources: Vec<VariationSource>,
    /// Derive the rate of turn from headings while no ROT is fresh.
    pub derive_rate: bool,
    /// The derived rate's time constant, seconds.
    pub rate_time_constant_s: f64,
}

impl Default for Sensors {
    fn default() -> Self {
        Sensors {
            heading_sources: HeadingSource::ALL.to_vec(),
            speed_sources: SpeedSource::ALL.to_vec(),
            variation: None,
            variation_sources: VariationSource::ALL.to_vec(),
            derive_rate: true,
            rate_time_constant_s: DERIVED_RATE_TIME_CONSTANT_S,
        }
    }
}

/// The rate of turn derived from one stream of headings: a first-order
/// low-pass of the unwrapped heading's differences (module docs). Pure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DerivedRate {
    /// The last heading taken, radians, and its time.
    last: Option<(f64, f64)>,
    /// The filtered rate, rad/s, and the time of the sample that set it.
    rate: Option<(f64, f64)>,
    /// The input the headings come from: another one restarts the filter.
    source: Option<super::SourceId>,
}

impl DerivedRate {
    /// Takes a heading (radians) received at `now`. A gap longer than
    /// `max_gap` seconds, time going backwards, or another input restarts
    /// the filter; the first difference after a restart is taken as it is.
    pub fn push(&mut self, heading: f64, now: f64, src: super::SourceId, tau: f64, max_gap: f64) {
        if !(heading.is_finite() && now.is_finite()) {
            return;
        }
        if self.source != Some(src) {
            *self = DerivedRate { source: Some(src), ..DerivedRate::default() };
        }
        if let Some((psi0, t0)) = self.last {
            let dt = now - t0;
            if (0.0..MIN_SAMPLE_DT_S).contains(&dt) {
                return;
            }
            if dt < 0.0 || dt > max_gap {
                self.rate = None;
            } else {
                let d = wrap_pi(heading - psi0) / dt;
                let r = match self.rate {
                    None => d,
                    Some((r, _)) => r + (1.0 - (-dt / tau.max(1e-3)).exp()) * (d - r),
                };
                self.rate = Some((r, now));
            }
        }
        self.last = Some((heading, now));
    }

    /// The derived rate, rad/s, and the time of its last sample.
    pub fn rate(&self) -> Option<(f64, f64)> {
        self.rate
    }

    /// Forgets everything (the heading stream was declared invalid).
    pub fn reset(&mut self) {
        *self = DerivedRate::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::SourceId;

    /// The filter fed `psi(t)` at `hz`, up to `until`: (t, derived, true rate).
    fn run(hz: f64, until: f64, psi: impl Fn(f64) -> f64, noise: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
        let mut f = DerivedRate::default();
        let n = (until * hz).round() as usize;
        (0..=n)
            .filter_map(|k| {
                let t = k as f64 / hz;
                f.push(crate::units::wrap_course(psi(t) + noise(k)), t, SourceId(0), 2.0, 10.0);
                f.rate().map(|(r, _)| (t, r))
            })
            .collect()
    }

    /// Lag: a rate growing steadily (0.01 deg/s per second) is read late by
    /// about tau at 10 Hz and at 1 Hz, as the module docs say.
    #[test]
    fn lag_is_the_time_constant_at_10_and_1_hz() {
        let a = 0.01f64.to_radians();
        for (hz, lag) in [(10.0f64, 2.00), (1.0, 2.04)] {
            let out = run(hz, 120.0, |t| 0.5 * a * t * t, |_| 0.0);
            let (t, r) = *out.last().unwrap();
            let measured = t - r / a;
            assert!((measured - lag).abs() < 0.02, "{hz} Hz: lag {measured:.3} s");
        }
    }

    /// Noise: white heading noise of 0.1 deg rms comes out as the module
    /// docs' figure, within 10 % over a long run; and rounding to one
    /// decimal as about 0.014 deg/s at 10 Hz.
    #[test]
    fn noise_at_10_and_1_hz() {
        // A fixed-seed Gaussian: the simulator's own generator.
        let mut rng = crate::sim::noise::Rng::new(7);
        let sigma = 0.1f64.to_radians();
        let draws: Vec<f64> = (0..200_001).map(|_| rng.gaussian() * sigma).collect();
        for hz in [10.0f64, 1.0] {
            let dt = 1.0 / hz;
            let a = 1.0 - (-dt / 2.0f64).exp();
            let expect = a / dt * sigma * (2.0 / (2.0 - a)).sqrt();
            let out = run(hz, 200_000.0 / hz, |t| 0.3 + 0.0 * t, |k| draws[k]);
            let tail = &out[100..];
            let rms = (tail.iter().map(|(_, r)| r * r).sum::<f64>() / tail.len() as f64).sqrt();
            assert!((rms / expect - 1.0).abs() < 0.1, "{hz} Hz: {rms:.2e} against {expect:.2e}");
        }
        // A steady turn of 0.37 deg/s sent with one decimal.
        let r = 0.37f64.to_radians();
        let out = run(10.0, 600.0, |t| r * t, |_| 0.0);
        let rounded = {
            let mut f = DerivedRate::default();
            let mut v = Vec::new();
            for k in 0..=6000 {
                let t = k as f64 / 10.0;
                let deg = ((r * t).to_degrees().rem_euclid(360.0) * 10.0).round() / 10.0;
                f.push(deg.to_radians(), t, SourceId(0), 2.0, 10.0);
                v.push(f.rate().map_or(0.0, |x| x.0));
            }
            v
        };
        let rms = (rounded[100..].iter().map(|x| (x - r).powi(2)).sum::<f64>()
            / (rounded.len() - 100) as f64)
            .sqrt()
            .to_degrees();
        assert!(rms < 0.02, "rounding noise {rms:.4} deg/s");
        assert!((out.last().unwrap().1 - r).abs() < 1e-9);
    }

    #[test]
    fn wraps_restarts_and_ignores_bad_samples() {
        let mut f = DerivedRate::default();
        f.push(359.9f64.to_radians(), 0.0, SourceId(0), 2.0, 5.0);
        f.push(0.1f64.to_radians(), 1.0, SourceId(0), 2.0, 5.0);
        assert!((f.rate().unwrap().0 - 0.2f64.to_radians()).abs() < 1e-12, "across north");
        f.push(f64::NAN, 2.0, SourceId(0), 2.0, 5.0);
        f.push(0.1f64.to_radians(), 1.0 + 1e-4, SourceId(0), 2.0, 5.0);
        assert_eq!(f.rate().unwrap().1, 1.0);
        // A gap past the limit, and another input, restart it.
        f.push(0.5, 10.0, SourceId(0), 2.0, 5.0);
        assert_eq!(f.rate(), None);
        f.push(0.6, 11.0, SourceId(0), 2.0, 5.0);
        assert!((f.rate().unwrap().0 - 0.1).abs() < 1e-12);
        f.push(0.6, 11.5, SourceId(1), 2.0, 5.0);
        assert_eq!(f.rate(), None);
    }
}
