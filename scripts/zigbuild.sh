#!/usr/bin/env bash
# Installs the tools that build the FMU's linux64 library for glibc >= 2.17 (the manylinux2014
# baseline) into <target>/tools/, unless they are already there, and prints one line per tool:
#   bash scripts/zigbuild.sh     # -> <target>/tools/bin/cargo-zigbuild
#                                #    <target>/tools/ziglang/ziglang/zig
#   cargo-zigbuild  from crates.io (cargo install; about two minutes the first time)
#   zig             from PyPI, the `ziglang` wheel (pip install --target; zig is a C toolchain
#                   with the glibc symbol lists of every version, which is what lets the linker
#                   target glibc 2.17 on a newer machine)
# `cargo xtask fmu` and `cargo xtask fixtures` find them there (or CARGO_ZIGBUILD / ZIG, or on
# PATH). <target> is cargo's target directory (CARGO_TARGET_DIR or ./target); ZIGBUILD_ROOT
# overrides the install root.
set -euo pipefail

ZIGBUILD_VERSION="0.25.0"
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
if ! [[ -x "$ZIGBUILD" && "$("$ZIGBUILD" --version 2>/dev/null || true)" == *" $ZIGBUILD_VERSION"* ]]; then
    mkdir -p "$ZIGBUILD_ROOT"
    # Build outside the workspace's target dir (cargo install honours CARGO_TARGET_DIR otherwise).
    env -u CARGO_TARGET_DIR cargo install cargo-zigbuild --version "=$ZIGBUILD_VERSION" --locked \
        --root "$ZIGBUILD_ROOT" --force >&2
fi
if ! [[ -x "$ZIG" && "$("$ZIG" version 2>/dev/null || true)" == "$ZIG_VERSION" ]]; then
    python=""
    for py in python3 /usr/bin/python3; do
        if command -v "$py" >/dev/null 2>&1 && "$py" -m pip --version >/dev/null 2>&1; then
            python="$py"
            break
        fi
    done
    if [[ -z "$python" ]]; then
        echo "zigbuild.sh: no python3 with pip to install zig from PyPI (apt-get install python3-pip)" >&2
        exit 1
    fi
    rm -rf "$ZIG_DIR"
    PIP_DISABLE_PIP_VERSION_CHECK=1 "$python" -m pip install --quiet --target "$ZIG_DIR" \
        "ziglang==$ZIG_VERSION" >&2
fi
for tool in "$ZIGBUILD" "$ZIG"; do
    if [[ ! -x "$tool" ]]; then
        echo "zigbuild.sh: the install did not produce $tool" >&2
        exit 1
    fi
done
echo "$ZIGBUILD"
echo "$ZIG"
