#!/usr/bin/env bash
# Installs the tools that build the FMU's linux64 library for glibc >= 2.17 (the manylinux2014
# baseline) into <target>/tools/, unless they are already there, and prints one line per tool:
#   bash scripts/zigbuild.sh     # -> <target>/tools/bin/cargo-zigbuild
#                                #    <target>/tools/ziglang/ziglang/zig
#   cargo-zigbuild  from PyPI, its `cargo-zigbuild` wheel (the same program as on crates.io,
#                   prebuilt: a pip install takes seconds where `cargo install` compiled it for
#                   about two minutes)
#   zig             from PyPI, the `ziglang` wheel (zig is a C toolchain with the glibc symbol
#                   lists of every version, which is what lets the linker target glibc 2.17 on
#                   a newer machine)
# Both come from one `pip install --target <target>/tools/ziglang`; bin/cargo-zigbuild links there.
# `cargo xtask fmu` and `cargo xtask fixtures` find them there (or CARGO_ZIGBUILD / ZIG, or on
# PATH). <target> is cargo's target directory (CARGO_TARGET_DIR or ./target); ZIGBUILD_ROOT
# overrides the install root.
set -euo pipefail

ZIGBUILD_VERSION="0.24.1"
ZIG_VERSION="0.15.2"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

if [[ -z "${ZIGBUILD_ROOT:-}" ]]; then
    target="$(cargo metadata --no-deps --format-version 1 \
        | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
    ZIGBUILD_ROOT="${target:-${CARGO_TARGET_DIR:-$ROOT/target}}/tools"
fi
ZIGBUILD="$ZIGBUILD_ROOT/bin/cargo-zigbuild"
ZIG_DIR="$ZIGBUILD_ROOT/ziglang"
ZIG="$ZIG_DIR/ziglang/zig"

# stdout carries only the paths: installers' progress goes to stderr.
have() { # have TOOL VERSION_OUTPUT_PATTERN
    [[ -x "$1" && "$("$1" "${@:3}" 2>/dev/null || true)" == $2 ]]
}
if ! have "$ZIGBUILD" "*\ $ZIGBUILD_VERSION" --version || ! have "$ZIG" "$ZIG_VERSION" version; then
    python=""
    for py in python3 /usr/bin/python3; do
        if command -v "$py" >/dev/null 2>&1 && "$py" -m pip --version >/dev/null 2>&1; then
            python="$py"
            break
        fi
    done
    if [[ -z "$python" ]]; then
        echo "zigbuild.sh: no python3 with pip to install cargo-zigbuild and zig from PyPI (apt-get install python3-pip)" >&2
        exit 1
    fi
    rm -rf "$ZIG_DIR" "$ZIGBUILD"
    PIP_DISABLE_PIP_VERSION_CHECK=1 "$python" -m pip install --quiet --no-warn-script-location \
        --root-user-action=ignore --target "$ZIG_DIR" \
        "cargo-zigbuild==$ZIGBUILD_VERSION" "ziglang==$ZIG_VERSION" >&2
    mkdir -p "$(dirname "$ZIGBUILD")"
    ln -s "$ZIG_DIR/bin/cargo-zigbuild" "$ZIGBUILD"
fi
for tool in "$ZIGBUILD" "$ZIG"; do
    if [[ ! -x "$tool" ]]; then
        echo "zigbuild.sh: the install did not produce $tool" >&2
        exit 1
    fi
done
echo "$ZIGBUILD"
echo "$ZIG"
