//! A gpsd client: connects to gpsd (127.0.0.1:2947 by default), asks it
//! with `?WATCH={"enable":true,"nmea":true}` to relay the raw NMEA of every
//! device it reads, and passes those lines on. gpsd's own JSON reports
//! (`{"class":"VERSION",...}`, `WATCH`, `DEVICES`) are dropped here, line
//! by line, so they never reach the framer as rejects. The connection and
//! its reconnecting are the TCP input's ([`tcp`](super::tcp), `Peer::Gpsd`).

/// The command that makes gpsd relay raw NMEA (gpsd's `gpsd_json(5)`).
pub const WATCH_NMEA: &[u8] = b"?WATCH={\"enable\":true,\"nmea\":true}\n";

/// The longest line kept while waiting for its end, bytes: gpsd's longest
/// JSON report (SKY with many satellites) is a few kilobytes; an NMEA line
/// is at most 82 characters.
const MAX_LINE: usize = 16_384;

/// Splits bytes into lines and drops gpsd's JSON ones; what is left (NMEA,
/// or anything else, which the framer then counts) goes on whole lines.
#[derive(Debug, Default)]
pub struct JsonFilter {
    partial: Vec<u8>,
    /// gpsd reports dropped.
    pub dropped: u64,
}

impl JsonFilter {
    /// The complete non-JSON lines in `bytes` (with their terminators).
    pub fn push(&mut self, bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::with_capacity(bytes.len());
        for &b in bytes {
            self.partial.push(b);
            if b == b'\n' {
                let line = std::mem::take(&mut self.partial);
                if line.iter().find(|c| !c.is_ascii_whitespace()) == Some(&b'{') {
                    self.dropped += 1;
                } else {
                    out.extend_from_slice(&line);
                }
            } else if self.partial.len() > MAX_LINE {
                // No end in sight: hand it on for the framer to refuse.
                out.append(&mut self.partial);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_reports_are_dropped_line_by_line() {
        let mut f = JsonFilter::default();
        let a = f.push(b"{\"class\":\"VERSION\",\"release\":\"3.22\"}\r\n$GPHDT,1.0,T*34\r\n{\"class\":\"WA");
        assert_eq!(a, b"$GPHDT,1.0,T*34\r\n");
        let b = f.push(b"TCH\"}\n$GPHDT,2.0,");
        assert!(b.is_empty());
        assert_eq!(f.push(b"T*37\r\n"), b"$GPHDT,2.0,T*37\r\n");
        assert_eq!(f.dropped, 2);
    }
}
