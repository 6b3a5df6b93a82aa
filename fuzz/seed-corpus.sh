#!/usr/bin/env bash
# Seed corpora for the fuzz targets, from the repository's own NMEA logs,
# configurations and scenarios. Writes fuzz/corpus/<target>/ (not
# committed: it is rebuilt from the sources each time).
set -euo pipefail
cd "$(dirname "$0")"
root=..
for t in framer sentences ais config scenario; do
    mkdir -p "corpus/$t"
done

# framer: runs of whole log lines with their TAG blocks, 20 lines a file,
# from every log (the first 2000 lines of each: the kinds repeat).
for log in "$root"/fixtures/logs/*.nmea; do
    name=$(basename "$log" .nmea)
    head -n 2000 "$log" | split -l 20 - "corpus/framer/$name-"
done

# sentences: one sentence body each (between `$` and `*`), one file per
# distinct sentence kind and field shape.
for log in "$root"/fixtures/logs/*.nmea; do
    sed -e 's/^\\[^\\]*\\//' -e 's/^[$!]//' -e 's/\*[0-9A-Fa-f][0-9A-Fa-f]\r\?$//' "$log"
done | awk -F, '{ key = $1 "," NF; if (!(key in seen)) { seen[key] = 1; print } }' | {
    n=0
    while IFS= read -r body; do
        printf '%s' "$body" >"corpus/sentences/log-$n"
        n=$((n + 1))
    done
}
# The samples of every sentence the decoder knows, outputs too.
grep -ho '"\$[A-Z][A-Z0-9]*,[^"*]*\*' "$root"/src/nmea/*.rs | sed -e 's/^"\$//' -e 's/\*$//' | sort -u | {
    n=0
    while IFS= read -r body; do
        printf '%s' "$body" >"corpus/sentences/src-$n"
        n=$((n + 1))
    done
}

# ais: runs of VDM bodies, 8 lines a file so multi-fragment messages stay
# together: a simulated recording of the paper's j = 34 targets as AIS
# (types 1 and 5) where the binary is built, the samples in the sources,
# and the external corpus's AIS logs when its variable names it.
ais_lines() {
    local bin=$root/target/debug/pontus
    if [ -x "$bin" ]; then
        local rec
        rec=$(mktemp)
        "$bin" sim --fast --targets both --duration 200 --record "$rec" "$root"/fixtures/scenarios/lisowski2024-j34.toml >/dev/null 2>&1 || true
        cat "$rec"
        rm -f "$rec"
    fi
    grep -rhoE '![A-Z]{2}VD[MO],[^"*]*\*' "$root"/src "$root"/tests "$root"/fixtures || true
    if [ -n "${PONTUS_FIXTURES_EXTERNAL:-}" ] && [ -d "$PONTUS_FIXTURES_EXTERNAL" ]; then
        grep -rhoaE '![A-Z]{2}VD[MO],[^*]*\*' "$PONTUS_FIXTURES_EXTERNAL" | head -n 4000 || true
    fi
}
ais_lines | grep -oE '[A-Z]{2}VD[MO],[^*]*' | split -l 8 - corpus/ais/vdm-

# config: the shipped configuration and every example.
cp "$root"/config/pontus.toml corpus/config/pontus.toml
for f in "$root"/config/examples/*.toml; do
    [ -e "$f" ] && cp "$f" "corpus/config/example-$(basename "$f")"
done

# scenario: every scenario file.
cp "$root"/fixtures/scenarios/*.toml corpus/scenario/
echo "seed corpora: $(for t in framer sentences ais config scenario; do printf '%s %s  ' "$t" "$(ls "corpus/$t" | wc -l)"; done)"
