"""Reads NMEA 0183 lines on stdin and parses each with pynmea2 (check=True:
the checksum must be there and match). Prints one JSON summary: per sentence
kind the lines parsed and refused (with the first errors), and for APB and
ALR the fields as pynmea2 reads them.

A line counts as parsed only when pynmea2 takes it, it has at least the
fields pynmea2's type declares (pontus's APB, RMB and XTE carry the NMEA 2.3
mode indicator after them, which pynmea2's types leave out), and every
declared field converts to its declared type (pynmea2 converts on access).

pynmea2 (1.19.0, its newest release) has no ALR type. ALR is declared below
through pynmea2's own extension point (a TalkerSentence subclass registers
itself), with the fields of IEC 61162-1's ALR, so its framing, checksum and
typed fields go through pynmea2's parser too; "declared_here" in the output
names it."""
import json
import sys

import pynmea2
from pynmea2 import nmea_utils


class ALR(pynmea2.TalkerSentence):
    """Set alarm state (IEC 61162-1): $--ALR,hhmmss.ss,xxx,A,A,c--c"""

    fields = (
        ("Time of alarm condition change", "timestamp", nmea_utils.timestamp),
        ("Local alarm number", "alarm_num", int),
        ("Alarm condition (A threshold exceeded, V not)", "condition"),
        ("Acknowledge state (A acknowledged, V not)", "ack_state"),
        ("Alarm text", "text"),
    )


kinds = {}
apb = []
alr = []
for line in sys.stdin:
    line = line.strip()
    if not line.startswith("$"):
        continue
    kind = line[3:6]
    k = kinds.setdefault(kind, {"parsed": 0, "refused": 0, "errors": []})
    try:
        msg = pynmea2.parse(line, check=True)
        declared = type(msg).fields
        if len(msg.data) < len(declared):
            raise ValueError(f"{len(msg.data)} fields, pynmea2 declares {len(declared)}")
        values = {f[1]: getattr(msg, f[1]) for f in declared}
    except (pynmea2.ParseError, ValueError, TypeError, ArithmeticError) as e:
        k["refused"] += 1
        if len(k["errors"]) < 3:
            k["errors"].append(f"{type(e).__name__}: {e}: {line}")
        continue
    k["parsed"] += 1
    if kind == "APB":
        apb.append(
            {
                "status": msg.status_gen,
                "heading": msg.heading_to_dest,
                "reference": msg.heading_to_dest_type,
                "xte": msg.cross_track_err_mag,
                "waypoint": msg.dest_waypoint_id,
            }
        )
    elif kind == "ALR":
        alr.append(
            {
                "time": values["timestamp"].isoformat() if values["timestamp"] else None,
                "alarm": values["alarm_num"],
                "condition": values["condition"],
                "ack": values["ack_state"],
                "text": values["text"],
            }
        )
print(json.dumps({"kinds": kinds, "apb": apb, "alr": alr, "declared_here": ["ALR"]}))
