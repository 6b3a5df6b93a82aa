#!/usr/bin/env bash
# Installs the programs the interoperability tests (tests/interop.rs) run
# against pontus's output, into target/interop:
#   target/interop/venv      python venv with pynmea2 (PyPI)
#   target/interop/npm       @signalk/nmea0183-signalk (npm)
#   target/interop/signalk   signalk-server (npm)   (only with --server)
# Versions are pinned: pynmea2 here, the npm packages with every transitive
# dependency by the lockfiles in tests/tools/nmea0183-signalk/ and
# tests/tools/signalk-server/ (`npm ci`). What is installed and matches the
# pins is kept, so a CI cache of target/interop makes a rerun a no-op; the
# npm and pip download caches live there too.
# Usage: tests/tools/setup.sh [--server]
set -euo pipefail
cd "$(dirname "$0")/../.."
tools="$(pwd)/tests/tools"
root="$(pwd)/target/interop"
mkdir -p "$root"

PYNMEA2_VERSION=1.19.0

for prog in python3 node npm; do
    command -v "$prog" >/dev/null || {
        echo "setup.sh: $prog not found (the interop tests need python3, node and npm)" >&2
        exit 1
    }
done

if ! "$root/venv/bin/python" -c "import pynmea2, sys; sys.exit(pynmea2.version != '$PYNMEA2_VERSION')" 2>/dev/null; then
    rm -rf "$root/venv"
    python3 -m venv "$root/venv"
    "$root/venv/bin/pip" install --quiet --cache-dir "$root/pip-cache" "pynmea2==$PYNMEA2_VERSION"
fi

# npm_ci SOURCE DEST: the package.json and lockfile of tests/tools/SOURCE
# installed into target/interop/DEST, unless DEST already holds that lock.
npm_ci() {
    local src="$tools/$1" dest="$root/$2"
    if [ -d "$dest/node_modules" ] && cmp -s "$src/package-lock.json" "$dest/package-lock.json"; then
        return
    fi
    rm -rf "$dest"
    mkdir -p "$dest"
    cp "$src/package.json" "$src/package-lock.json" "$dest/"
    (cd "$dest" && npm ci --omit=dev --no-audit --no-fund --silent --cache "$root/npm-cache" >/dev/null)
}

npm_ci nmea0183-signalk npm
if [ "${1:-}" = "--server" ]; then
    npm_ci signalk-server signalk
fi
echo "$root"
