//! The FAA mode indicator (NMEA 2.3 and later) that RMC, GLL and VTG carry
//! as their last field, and APB, RMB and XTE after them: how the position
//! or velocity (and so the cross-track error) was obtained. `N`
//! says the data are not valid whatever the status field says; a receiver
//! that sends `A` in the status and `N` here has no fix.

/// One FAA mode letter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaaMode {
    /// `A` autonomous (GNSS alone).
    Autonomous,
    /// `D` differential.
    Differential,
    /// `E` estimated (dead reckoning).
    Estimated,
    /// `F` RTK float.
    RtkFloat,
    /// `M` manual input.
    Manual,
    /// `N` data not valid.
    NotValid,
    /// `P` precise.
    Precise,
    /// `R` RTK fixed (integer).
    RtkFixed,
    /// `S` simulator.
    Simulator,
}

impl FaaMode {
    pub fn from_letter(c: u8) -> Option<FaaMode> {
        Some(match c {
            b'A' => FaaMode::Autonomous,
            b'D' => FaaMode::Differential,
            b'E' => FaaMode::Estimated,
            b'F' => FaaMode::RtkFloat,
            b'M' => FaaMode::Manual,
            b'N' => FaaMode::NotValid,
            b'P' => FaaMode::Precise,
            b'R' => FaaMode::RtkFixed,
            b'S' => FaaMode::Simulator,
            _ => return None,
        })
    }
    pub fn letter(self) -> u8 {
        match self {
            FaaMode::Autonomous => b'A',
            FaaMode::Differential => b'D',
            FaaMode::Estimated => b'E',
            FaaMode::RtkFloat => b'F',
            FaaMode::Manual => b'M',
            FaaMode::NotValid => b'N',
            FaaMode::Precise => b'P',
            FaaMode::RtkFixed => b'R',
            FaaMode::Simulator => b'S',
        }
    }
    /// The letters the decoder accepts, for its error message.
    pub const EXPECTED: &'static str = "a mode A, D, E, F, M, N, P, R or S";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_letter_round_trips() {
        for c in b"ADEFMNPRS" {
            assert_eq!(FaaMode::from_letter(*c).map(FaaMode::letter), Some(*c));
        }
        assert_eq!(FaaMode::from_letter(b'V'), None);
    }
}
