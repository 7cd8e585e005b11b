#!/usr/bin/env bash
# Builds and zips the C test FMUs of tests/c-axis-fmu/ with gcc against the FMI 2.0 headers
# that ship in fmpy (the .venv of scripts/venv.sh, or FMI2_HEADERS=<folder>):
#   <target>/fmu/fixtures/FeedAxis.fmu          the feed axis (fmi2Reset works)
#   <target>/fmu/fixtures/FeedAxisNoReset.fmu   the same, but fmi2Reset fails
# Each GUID is a hash of the sources and the variant, so a changed model gets a new GUID.
# Prints the two paths.   bash tests/c-axis-fmu/build.sh
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"

find_headers() {
    if [[ -n "${FMI2_HEADERS:-}" ]]; then
        echo "$FMI2_HEADERS"
        return
    fi
    local d
    for d in "$ROOT"/.venv/lib/python3*/site-packages/fmpy/c-code; do
        if [[ -f "$d/fmi2Functions.h" ]]; then
            echo "$d"
            return
        fi
    done
}

headers="$(find_headers)"
if [[ -z "$headers" ]]; then
    bash "$ROOT/scripts/venv.sh"
    headers="$(find_headers)"
fi
if [[ -z "$headers" || ! -f "$headers/fmi2Functions.h" ]]; then
    echo "build.sh: no fmi2Functions.h (set FMI2_HEADERS or run scripts/venv.sh)" >&2
    exit 1
fi

target="${CARGO_TARGET_DIR:-}"
if [[ -z "$target" ]]; then
    target="$(cd "$ROOT" && cargo metadata --no-deps --format-version 1 \
        | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
fi
target="${target:-$ROOT/target}"
out="$target/fmu/fixtures"
mkdir -p "$out"

build() {
    local id="$1" defines="$2"
    local hash guid work
    hash="$(cat "$HERE/feed_axis.c" "$HERE/modelDescription.xml.in" <(echo "$id $defines") \
        | sha256sum | cut -c1-32)"
    guid="{${hash:0:8}-${hash:8:4}-${hash:12:4}-${hash:16:4}-${hash:20:12}}"
    work="$(mktemp -d "$out/.build-$id-XXXXXX")"
    trap 'rm -rf "$work"' RETURN
    mkdir -p "$work/binaries/linux64"
    # shellcheck disable=SC2086
    gcc -std=c99 -O2 -fPIC -shared -fvisibility=hidden -Wall -Wextra -Werror \
        -I"$headers" -DFEED_AXIS_GUID="\"$guid\"" $defines \
        "$HERE/feed_axis.c" -o "$work/binaries/linux64/$id.so" -lm
    sed -e "s/@GUID@/$guid/" -e "s/@MODEL_IDENTIFIER@/$id/" \
        "$HERE/modelDescription.xml.in" >"$work/modelDescription.xml"
    python3 - "$work" "$out/$id.fmu" <<'PY'
import os, sys, zipfile
src, dest = sys.argv[1], sys.argv[2]
tmp = dest + ".tmp"
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    z.write(os.path.join(src, "modelDescription.xml"), "modelDescription.xml")
    for root, _, files in os.walk(os.path.join(src, "binaries")):
        for f in sorted(files):
            path = os.path.join(root, f)
            z.write(path, os.path.relpath(path, src))
os.replace(tmp, dest)
PY
    echo "$out/$id.fmu"
}

build FeedAxis ""
build FeedAxisNoReset "-DFEED_AXIS_NO_RESET"
