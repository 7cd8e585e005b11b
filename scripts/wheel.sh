#!/usr/bin/env bash
# Builds the Python package `pilc` (solver/python) as an abi3 wheel (CPython >= 3.9) with the FMU
# inside, and prints the wheel's path:
#   bash scripts/wheel.sh                # -> <target>/wheels/pilc-<v>-cp39-abi3-manylinux2014_x86_64
#                                        #    .manylinux_2_17_x86_64.whl (glibc >= 2.17, zig-linked)
#   WHEEL_NATIVE=1 bash scripts/wheel.sh # -> ...-cp39-abi3-linux_x86_64.whl (this machine's glibc)
# maturin comes from .venv (scripts/venv.sh), cargo-zigbuild's zig from scripts/zigbuild.sh. The
# FMU is `cargo xtask fmu`'s (made first when missing), copied into the package.
# The zig build has its own target folder, <target>/wheel: maturin links through its own
# cargo-zigbuild wrappers, and sharing <target>/x86_64-unknown-linux-gnu with `cargo xtask fmu`
# would make each rebuild everything the other built.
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
# -p: an unchanged FMU keeps its time, so the build script (build.rs) need not run again.
cp -p "$fmu" solver/python/python/pilc/BallScrewStage.fmu
bash scripts/venv.sh
out="$TARGET_DIR/wheels"
rm -f "$out"/pilc-*.whl
if [[ "${WHEEL_NATIVE:-}" == 1 ]]; then
    args=(--compatibility linux)
else
    tools="$(bash scripts/zigbuild.sh)"
    PATH="$(dirname "$(sed -n 2p <<<"$tools")"):$PATH"
    export CARGO_TARGET_DIR="$TARGET_DIR/wheel"
    args=(--zig --target x86_64-unknown-linux-gnu --compatibility manylinux2014)
fi
# From the package's folder: zig (0.15) reports its lib folder relative to the working folder
# when it lies below it, and the include paths cargo-zigbuild hands to fmi-sys's bindgen would
# then be relative, resolved from fmi-sys's own folder (no stddef.h found).
cd solver/python
"$ROOT/.venv/bin/maturin" build --quiet --release "${args[@]}" --out "$out" >&2
ls "$out"/pilc-*.whl
