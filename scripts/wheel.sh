#!/usr/bin/env bash
# Builds the Python package `pilc` (solver/python) as an abi3 wheel (CPython >= 3.9) with the FMU
# inside, and prints the wheel's path:
#   bash scripts/wheel.sh            # -> <target>/wheels/pilc-<v>-cp39-abi3-linux_x86_64.whl
#   WHEEL_ZIG=1 bash scripts/wheel.sh  # manylinux2014 (glibc >= 2.17), linked with zig
# maturin comes from .venv (scripts/venv.sh); the release profile in the workspace's target
# folder, so that a second build compiles only what changed. The FMU is `cargo xtask fmu`'s (made
# first when missing), copied into the package.
# WHEEL_ZIG=1 does not build yet: under zig's target triple (x86_64-unknown-linux-gnu.2.17) the
# bindgen of fmi-sys finds no stddef.h.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
TARGET_DIR="${TARGET_DIR:-${CARGO_TARGET_DIR:-$ROOT/target}}"

fmu="$TARGET_DIR/fmu/BallScrewStage.fmu"
if [[ ! -f "$fmu" ]]; then
    cargo xtask fmu >&2
fi
cp "$fmu" solver/python/python/pilc/BallScrewStage.fmu
bash scripts/venv.sh
out="$TARGET_DIR/wheels"
rm -f "$out"/pilc-*.whl
args=(--compatibility linux)
if [[ "${WHEEL_ZIG:-}" == 1 ]]; then
    tools="$(bash scripts/zigbuild.sh)"
    PATH="$(dirname "$(sed -n 2p <<<"$tools")"):$PATH"
    args=(--zig --target x86_64-unknown-linux-gnu --compatibility manylinux2014)
fi
.venv/bin/maturin build --quiet --release "${args[@]}" \
    --manifest-path solver/python/Cargo.toml --out "$out" >&2
ls "$out"/pilc-*.whl
