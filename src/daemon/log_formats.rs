//! The log formats `pontus replay` reads besides raw NMEA and TAG blocks:
//! each line's own receive time and source, and the NMEA 0183 inside.
//!
//! - **Signal K** (signalk-server's data logging, `skserver-raw_*.log`, and
//!   its multiplexed playback files): `millis;discriminator;data`, the Unix
//!   time in milliseconds, a short code for the stream the line came from,
//!   and the line as received. Lines whose data is not NMEA 0183 (NMEA 2000
//!   as Actisense or canboat text, Signal K JSON) are skipped, counted.
//! - **OpenCPN's VDR plugin in its CSV form** (vdr_pi `src/record_play_mgr.cpp`,
//!   `FormatNmea0183AsCsv` and `StartRecording`): a header
//!   `timestamp,type,id,message`, then one row per line received:
//!   `2024-03-15T10:00:00.123Z,NMEA0183,,"$GPRMC,...*3C"`, the UTC time to
//!   the millisecond, `NMEA0183` (or `AIS` for a `!` line), an empty id,
//!   and the sentence quoted (`""` for a quote); NMEA 2000 rows
//!   (`...,NMEA2000,<pgn>,<hex payload>`) are skipped, counted. As the
//!   plugin's own reader (`ParseCSVHeader`) does, the columns are found by
//!   name: a header field holding `timestamp` and one holding `message`.
//!   The rows name no source: all are the one input `vdr`. The plugin's
//!   default form is raw NMEA, which needs nothing here.
//!
//! Pure: no file is read here (the caller passes the lines).

/// One line of a log as its format gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Unwrapped {
    /// The receive time the format stamped on it, Unix seconds.
    pub t: Option<f64>,
    /// The source the format names.
    pub source: Option<String>,
    /// The NMEA 0183 line (with any TAG block), or the line as it was for
    /// a raw log.
    pub bytes: Vec<u8>,
}

/// What a log is, by its lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogFormat {
    /// NMEA 0183 lines, with or without TAG blocks.
    Raw,
    /// Signal K's `millis;discriminator;data`.
    SignalK,
    /// OpenCPN VDR CSV: `timestamp,type,id,message`.
    VdrCsv,
}

// As written by https://github.com/rgleason/vdr_pi/blob/master/src/record_play_mgr.cpp (commit 3f90b02).
/// Where a VDR CSV header puts the time and the sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct VdrColumns {
    timestamp: usize,
    message: usize,
    count: usize,
}

/// A VDR CSV header: a line that is not a sentence, with a field holding
/// `timestamp` and one holding `message` (case aside), as vdr_pi reads it.
fn vdr_header(line: &[u8]) -> Option<VdrColumns> {
    if is_0183(line) {
        return None;
    }
    let text = std::str::from_utf8(line).ok()?.trim_end_matches(['\r', '\n']).to_ascii_lowercase();
    let fields = csv_fields(&text);
    let find = |name: &str| fields.iter().position(|f| f.trim().contains(name));
    Some(VdrColumns { timestamp: find("timestamp")?, message: find("message")?, count: fields.len() })
}

/// Whether a line's data is NMEA 0183: a sentence (`$`, `!`) or a TAG block.
fn is_0183(data: &[u8]) -> bool {
    matches!(data.first(), Some(b'$' | b'!' | b'\\'))
}

/// A Signal K line: `millis;discriminator;data` with `millis` a Unix time
/// in milliseconds (13 digits from 2001 to 2286; 10 to 16 accepted).
fn signalk(line: &[u8]) -> Option<(f64, &[u8], &[u8])> {
    let semi = line.iter().position(|&b| b == b';')?;
    let (ms, rest) = (&line[..semi], &line[semi + 1..]);
    if !(10..=16).contains(&ms.len()) || !ms.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let semi = rest.iter().position(|&b| b == b';')?;
    let ms: f64 = std::str::from_utf8(ms).ok()?.parse().ok()?;
    Some((ms / 1000.0, &rest[..semi], &rest[semi + 1..]))
}

/// A source name from a log's own field: kept when it is a fit input name
/// (1-15 of letters, digits, `-_.`), else `fallback`.
fn source_name(field: &[u8], fallback: &str) -> String {
    match std::str::from_utf8(field) {
        Ok(s)
            if !s.is_empty()
                && s.len() <= 15
                && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_' || b == b'.') =>
        {
            s.to_string()
        }
        _ => fallback.to_string(),
    }
}

/// An ISO 8601 UTC time (`2024-03-15T10:00:00.123Z`, a space for the `T`,
/// `+00:00` for the `Z`, or no zone) as Unix seconds.
pub fn iso8601_utc(s: &str) -> Option<f64> {
    let s = s.trim();
    let s = s.strip_suffix('Z').or_else(|| s.strip_suffix("+00:00")).unwrap_or(s);
    let (date, time) = s.split_once(['T', ' '])?;
    let mut d = date.splitn(3, '-').map(|x| x.parse::<i64>().ok());
    let (y, m, day) = (d.next()??, d.next()??, d.next()??);
    let mut t = time.splitn(3, ':');
    let (h, mi) = (t.next()?.parse::<i64>().ok()?, t.next()?.parse::<i64>().ok()?);
    let sec: f64 = t.next()?.parse().ok()?;
    if !(1..=12).contains(&m) || !(1..=31).contains(&day) || h > 23 || mi > 59 || !(0.0..61.0).contains(&sec)
    {
        return None;
    }
    Some((super::replay::days_from_civil(y, m, day) * 86_400 + h * 3600 + mi * 60) as f64 + sec)
}

/// The fields of one CSV row (RFC 4180 quoting).
fn csv_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            (c, _) => field.push(c),
        }
    }
    out.push(field);
    out
}

/// The format of a log, from its first lines that are not empty: a VDR
/// CSV header, or a line in Signal K's form; else raw.
pub fn detect(lines: &[Vec<u8>]) -> LogFormat {
    let Some(first) = lines.iter().find(|l| !l.iter().all(u8::is_ascii_whitespace)) else {
        return LogFormat::Raw;
    };
    if vdr_header(first).is_some() {
        return LogFormat::VdrCsv;
    }
    if lines.iter().take(10).any(|l| signalk(l).is_some()) {
        return LogFormat::SignalK;
    }
    LogFormat::Raw
}

/// Every line of a log in `format` as its time, source and NMEA, and the
/// count of lines skipped (not NMEA 0183, or not in the format's form).
pub fn unwrap(format: LogFormat, lines: Vec<Vec<u8>>) -> (Vec<Unwrapped>, usize) {
    let mut skipped = 0;
    let mut out = Vec::with_capacity(lines.len());
    let mut columns: Option<VdrColumns> = None;
    for line in lines {
        match format {
            LogFormat::Raw => out.push(Unwrapped { t: None, source: None, bytes: line }),
            LogFormat::SignalK => match signalk(&line) {
                Some((t, disc, data)) if is_0183(data) => out.push(Unwrapped {
                    t: Some(t),
                    source: Some(source_name(disc, "signalk")),
                    bytes: data.to_vec(),
                }),
                _ => skipped += 1,
            },
            LogFormat::VdrCsv if line.iter().all(u8::is_ascii_whitespace) => {}
            LogFormat::VdrCsv => {
                let Some(c) = columns else {
                    columns = vdr_header(&line);
                    skipped += usize::from(columns.is_none());
                    continue;
                };
                let text = String::from_utf8_lossy(&line);
                let f = csv_fields(text.trim_end_matches(['\r', '\n']));
                match (f.get(c.timestamp).and_then(|t| iso8601_utc(t)), f.get(c.message)) {
                    (Some(t), Some(msg)) if f.len() == c.count && is_0183(msg.as_bytes()) => {
                        out.push(Unwrapped {
                            t: Some(t),
                            source: Some("vdr".into()),
                            bytes: msg.clone().into_bytes(),
                        })
                    }
                    _ => skipped += 1,
                }
            }
        }
    }
    (out, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(text: &str) -> Vec<Vec<u8>> {
        text.lines().map(|l| l.as_bytes().to_vec()).collect()
    }

    #[test]
    fn signalk_lines_keep_their_time_and_stream() {
        let log = lines(
            "1710496800000;N;$GPRMC,100000,A,5533.0000,N,01057.0000,E,6.0,10.0,150324,,,A*44\n\
             1710496800100;A;2024-03-15T10:00:00.100Z,2,127250,204,255,8,ff,54,74,ff,7f,ff,7f,fd\n\
             1710496800250;N;\\s:gps,c:1710496800*5C\\$GPHDT,1.0,T*34\n\
             1710496800300;I;{\"updates\":[]}\n",
        );
        assert_eq!(detect(&log), LogFormat::SignalK);
        let (u, skipped) = unwrap(LogFormat::SignalK, log);
        assert_eq!(skipped, 2);
        assert_eq!(u.len(), 2);
        assert_eq!((u[0].t, u[0].source.as_deref()), (Some(1_710_496_800.0), Some("N")));
        assert!(u[0].bytes.starts_with(b"$GPRMC"));
        assert_eq!(u[1].t, Some(1_710_496_800.25));
        assert!(u[1].bytes.starts_with(b"\\s:gps"));
    }

    /// Rows as vdr_pi's `FormatNmea0183AsCsv` and its NMEA 2000 recorder
    /// write them, and a header in another order (the plugin's reader finds
    /// the columns by name).
    #[test]
    fn vdr_csv_rows_keep_their_time() {
        let log = lines(
            "timestamp,type,id,message\n\
             2024-03-15T10:00:00.000Z,NMEA0183,,\"$GPRMC,100000,A,5533.0000,N,01057.0000,E,6.0,10.0,150324,,,A*44\"\n\
             2024-03-15T10:00:00.500Z,NMEA0183,,\"$HCHDG,101.1,,,7.1,W*3C\"\n\
             2024-03-15T10:00:00.600Z,NMEA2000,127250,FF5474FF7FFF7FFD\n\
             2024-03-15T10:00:00.700Z,AIS,,\"!AIVDM,1,1,,A,13u?etPv2;0n:dDPwUM1U1Cb069D,0*24\"\n\
             not a row\n",
        );
        assert_eq!(detect(&log), LogFormat::VdrCsv);
        let (u, skipped) = unwrap(LogFormat::VdrCsv, log);
        assert_eq!((u.len(), skipped), (3, 2));
        assert_eq!(u[1].t, Some(1_710_496_800.5));
        assert_eq!(u[1].source.as_deref(), Some("vdr"));
        assert_eq!(u[1].bytes, b"$HCHDG,101.1,,,7.1,W*3C");
        assert_eq!((u[2].t, &u[2].bytes[..6]), (Some(1_710_496_800.7), &b"!AIVDM"[..]));
        let moved = lines("Message,Timestamp\n\"$HCHDG,101.1,,,7.1,W*3C\",2024-03-15T10:00:01.250Z\r\n");
        assert_eq!(detect(&moved), LogFormat::VdrCsv);
        let (u, skipped) = unwrap(LogFormat::VdrCsv, moved);
        assert_eq!((u.len(), skipped, u[0].t), (1, 0, Some(1_710_496_801.25)));
        assert_eq!(detect(&lines("$GPHDT,1.0,T*34,timestamp,message\n")), LogFormat::Raw);
        assert_eq!(csv_fields("a,\"b,\"\"c\"\"\",d"), ["a", "b,\"c\"", "d"]);
    }

    #[test]
    fn raw_logs_and_times() {
        assert_eq!(detect(&lines("$GPHDT,1.0,T*34\n\\c:1710496800*5D\\$GPHDT,1.0,T*34\n")), LogFormat::Raw);
        assert_eq!(iso8601_utc("1970-01-01T00:00:01Z"), Some(1.0));
        assert_eq!(iso8601_utc("2024-03-15 10:00:00.25+00:00"), Some(1_710_496_800.25));
        assert_eq!(iso8601_utc("2024-13-15T10:00:00Z"), None);
        assert_eq!(source_name(b"a b", "vdr"), "vdr");
    }
}
