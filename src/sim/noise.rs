//! Seeded sensor noise: a small deterministic generator (SplitMix64) and
//! Gaussian draws from it, so a noisy run is the same run every time and on
//! every machine. Knows nothing of sentences or of the ship.

/// How much noise each sensor adds, one standard deviation each, in SI
/// (metres, radians, rad/s, m/s) except `range_fraction`, a fraction of the
/// reported distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// The generator's seed: the same seed gives the same noise.
    pub seed: u64,
    /// GPS position error, metres (each of east and north).
    pub position: f64,
    /// Gyro heading error, radians.
    pub heading: f64,
    /// Rate-of-turn sensor error, rad/s.
    pub rate: f64,
    /// Log speed error, m/s.
    pub speed: f64,
    /// ARPA range error as a fraction of the range.
    pub range_fraction: f64,
    /// ARPA bearing error, radians.
    pub bearing: f64,
}

impl SensorNoise {
    /// Figures of ordinary bridge sensors: a GPS within a few metres, a gyro
    /// within 0.1 deg, a rate sensor within 1 deg/min, a log within 0.05 kn,
    /// an ARPA within 1 % of range and 0.5 deg of bearing.
    pub fn typical(seed: u64) -> Self {
        SensorNoise {
            seed,
            position: 2.0,
            heading: 0.1f64.to_radians(),
            rate: (1.0f64 / 60.0).to_radians(),
            speed: 0.05 * crate::units::MPS_PER_KNOT,
            range_fraction: 0.01,
            bearing: 0.5f64.to_radians(),
        }
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014): one multiply-xorshift per draw,
/// every seed a full-period stream. Enough for sensor noise; not for crypto.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1): never 0, so its logarithm is finite.
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal draw (Box-Muller; the second value is discarded so
    /// every draw costs the same two uniforms and streams stay aligned).
    pub fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        assert_ne!(Rng::new(7).next_u64(), Rng::new(8).next_u64());
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let mut r = Rng::new(42);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| r.gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
        assert!(xs.iter().all(|x| x.is_finite()));
    }
}
