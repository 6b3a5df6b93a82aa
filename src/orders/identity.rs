//! The target as the texts name it (ALR, ALF, TXT, the log): its TTM
//! number, and its MMSI and name where AIS gives them, in the form of
//! [`TargetView::label`]: `TGT 3 / MMSI 230123456 "NORDIC STAR"` for a radar
//! target fused with AIS, `MMSI 230123456 "NORDIC STAR"` for an AIS-only
//! one, `TGT 3` for a radar-only one.
//!
//! The quote marks are no reserved character of IEC 61162-1 (those are CR,
//! LF, `$ * , ! \ ^ ~` and DEL), so they go on the wire as they are; a
//! quote mark within a name is left out so the name stays one quoted
//! string. A text has a length limit (ALR's room on an 82-character line,
//! ALF's 32-character description, TXT's 61): where the whole identity
//! does not fit, the name is shortened; where too little of it would be
//! left, the MMSI goes first (a ship is called by its name on VHF, and the
//! MMSI stays beside the TGT number on the radar and AIS displays), then
//! the name.

use crate::state::TargetView;

/// Fewest characters of a shortened name: fewer rarely tell ships apart,
/// so the MMSI is left out first to make room for more of it.
const MIN_NAME_CHARS: usize = 6;

/// How a target is named, in parts that can be left out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// `TGT 3 / MMSI 230123456`, `MMSI 230123456` or `TGT 3`.
    number: String,
    /// The shortest form that still tells the target apart: the radar
    /// number where there is one, else the MMSI.
    short: String,
    /// The AIS name, ASCII, trimmed, without quote marks.
    name: Option<String>,
}

impl Identity {
    pub fn of(t: &TargetView) -> Identity {
        let radar = t.radar.map(|k| format!("TGT {}", k.id()));
        let mmsi = t.ais.as_ref().map(|a| format!("MMSI {:09}", a.mmsi));
        let number = match (&radar, &mmsi) {
            (Some(r), Some(m)) => format!("{r} / {m}"),
            (Some(x), None) | (None, Some(x)) => x.clone(),
            (None, None) => format!("TGT {}", t.id),
        };
        let short = radar.or(mmsi).unwrap_or_else(|| format!("TGT {}", t.id));
        let name = t
            .name
            .as_deref()
            .filter(|_| t.ais.is_some())
            .map(|n| n.chars().filter(|c| c.is_ascii() && *c != '"').collect::<String>().trim().to_string())
            .filter(|n| !n.is_empty());
        Identity { number, short, name }
    }

    /// The shortest form that tells the target apart: `TGT 3`, or the
    /// MMSI of an AIS-only target.
    pub fn shortest(&self) -> &str {
        &self.short
    }

    /// The whole identity ([`TargetView::label`]'s form).
    pub fn full(&self) -> String {
        match &self.name {
            Some(n) => format!("{} \"{n}\"", self.number),
            None => self.number.clone(),
        }
    }

    /// The identity in at most `room` characters, the first that fits of:
    /// whole; the name shortened; without the MMSI, the name whole or
    /// shortened; without the name; the short number alone. None if not even
    /// that fits.
    pub fn within(&self, room: usize) -> Option<String> {
        let full = self.full();
        if full.len() <= room {
            return Some(full);
        }
        if let Some(n) = &self.name {
            for number in [&self.number, &self.short] {
                // number + ` "` + name + `"`
                let name_room = room.saturating_sub(number.len() + 3);
                if name_room >= MIN_NAME_CHARS.min(n.len()) {
                    let cut: String = n.chars().take(name_room).collect();
                    return Some(format!("{number} \"{}\"", cut.trim_end()));
                }
            }
        }
        [&self.number, &self.short].into_iter().find(|s| s.len() <= room).cloned()
    }

    /// `{identity} {rest}` in at most `limit` characters, the identity as
    /// whole as the room leaves it (cut at `limit` only if not even the
    /// short number fits).
    pub fn with(&self, rest: &str, limit: usize) -> String {
        let room = limit.saturating_sub(rest.len() + 1);
        let text = match self.within(room) {
            Some(id) => format!("{id} {rest}"),
            None => format!("{} {rest}", self.short),
        };
        text.chars().take(limit).collect()
    }

    /// A description of at most `limit` characters for a target's alert
    /// where another sentence carries `rest` in full (ALF beside ALR): the
    /// identity with `rest` where both numbers fit beside it, else the
    /// identity alone, as whole as fits.
    pub fn brief(&self, rest: &str, limit: usize) -> String {
        if self.number.len() + 1 + rest.len() <= limit {
            self.with(rest, limit)
        } else {
            self.within(limit).unwrap_or_else(|| self.short.chars().take(limit).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::nmea::{FramerOptions, Sentence, Talker, Txt, decode_line, encode};
    use crate::state::{AisClass, AisIdentity, SourceId, TargetKey, Tracking};

    fn view(radar: Option<u16>, ais: Option<(u32, &str)>) -> TargetView {
        let key = TargetKey { source: SourceId(0), number: radar.unwrap_or(1) };
        TargetView {
            key,
            id: radar.map_or_else(|| ais.map_or(0, |a| a.0), u32::from),
            name: ais.map(|a| a.1.to_string()),
            tracking: Tracking::Tracked,
            rel: Vec2 { east: 0.0, north: 1852.0 },
            vel: Some(Vec2 { east: 0.0, north: -5.0 }),
            age: 0.0,
            tracked: 0.0,
            from_ais: ais.is_some() && radar.is_none(),
            cpa: None,
            radar: radar.map(|_| key),
            ais: ais.map(|(mmsi, name)| AisIdentity {
                mmsi,
                name: Some(name.to_string()),
                call_sign: None,
                ship_type: None,
                dimensions: None,
                heading: None,
                class: AisClass::A,
            }),
        }
    }

    #[test]
    fn names_a_fused_target_as_the_state_labels_it() {
        let t = view(Some(3), Some((230_123_456, "NORDIC STAR")));
        let id = Identity::of(&t);
        assert_eq!(id.full(), "TGT 3 / MMSI 230123456 \"NORDIC STAR\"");
        assert_eq!(id.full(), t.label());
        let ais_only = view(None, Some((230_123_456, "NORDIC STAR")));
        assert_eq!(Identity::of(&ais_only).full(), ais_only.label());
        assert_eq!(Identity::of(&ais_only).full(), "MMSI 230123456 \"NORDIC STAR\"");
    }

    #[test]
    fn a_radar_only_target_is_its_number_even_with_a_ttm_name() {
        let mut t = view(Some(7), None);
        t.name = Some("BUOY".into());
        let id = Identity::of(&t);
        assert_eq!((id.full(), id.with("CPA 0.44NM", 52)), ("TGT 7".into(), "TGT 7 CPA 0.44NM".into()));
        assert_eq!(id.brief("CPA 0.44NM TCPA 7.4MIN", 32), "TGT 7 CPA 0.44NM TCPA 7.4MIN");
    }

    #[test]
    fn shortens_the_name_then_leaves_it_and_the_mmsi_out() {
        let id = Identity::of(&view(Some(3), Some((230_123_456, "NORDIC STAR"))));
        let rest = "CPA 0.44NM TCPA 7.4MIN";
        // 36 + 1 + 22 = 59 > 55: the name is cut to what fits.
        assert_eq!(id.with(rest, 55), "TGT 3 / MMSI 230123456 \"NORDIC\" CPA 0.44NM TCPA 7.4MIN");
        // Too little of the name would be left: the MMSI goes first.
        assert_eq!(id.with(rest, 51), "TGT 3 \"NORDIC STAR\" CPA 0.44NM TCPA 7.4MIN");
        assert_eq!(id.with(rest, 37), "TGT 3 \"NORDIC\" CPA 0.44NM TCPA 7.4MIN");
        assert_eq!(id.with(rest, 33), "TGT 3 CPA 0.44NM TCPA 7.4MIN");
        assert_eq!(id.with(rest, 20), "TGT 3 CPA 0.44NM TCP");
        for limit in 0..80 {
            assert!(id.with(rest, limit).len() <= limit, "{limit}");
            assert!(id.brief(rest, limit).len() <= limit, "{limit}");
        }
        // ALF's 32 characters: the identity alone, ALR beside it has the numbers.
        assert_eq!(id.brief(rest, 32), "TGT 3 / MMSI 230123456 \"NORDIC\"");
        assert_eq!(id.brief("INSIDE", 32), "TGT 3 \"NORDIC STAR\" INSIDE");
    }

    #[test]
    fn a_quote_mark_or_a_reserved_character_in_a_name_does_not_reach_the_wire() {
        // AIS's six-bit text has `"`, `,`, `!`, `$`, `*`, `\` and `^`.
        let id = Identity::of(&view(Some(3), Some((230_123_456, "A\"B,C!D$E*F\\G^H "))));
        let text = id.with("CPA 0.44NM", 61);
        assert_eq!(text.matches('"').count(), 2, "{text}");
        let line = encode(&Sentence::Txt(Txt::new(1, 1, 1, text)), &Talker::new("II").unwrap()).unwrap();
        let field = line[1..line.len() - 5].splitn(5, ',').nth(4).unwrap();
        assert!(!field.chars().any(|c| "$*,!\\^~".contains(c)), "{line}");
        assert!(decode_line(&line, &FramerOptions::default(), &Default::default()).is_ok(), "{line}");
        assert!(line.contains("\"AB;C D E F G H\""), "{line}");
    }
}
