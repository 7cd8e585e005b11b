#!/usr/bin/env bash
# Builds the Python package `pilc` (solver/python) as a manylinux2014 abi3 wheel (CPython >= 3.9,
# glibc >= 2.17) with the FMU inside, and prints the wheel's path:
#   bash scripts/wheel.sh            # -> <target>/wheels/pilc-<v>-cp39-abi3-manylinux_2_17_x86_64...whl
# maturin (from .venv, scripts/venv.sh) links with zig (scripts/zigbuild.sh), as the FMU's library
# is built; the release profile and the target triple of `cargo xtask fmu`, in the workspace's
# target folder, so that what the FMU build compiled is not compiled again. The FMU is
# `cargo xtask fmu`'s (made first when missing), copied into the package.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
TARGET_DIR="${TARGET_DIR:-${CARGO_TARGET_DIR:-$ROOT/target}}"

tools="$(bash scripts/zigbuild.sh)"
zig_dir="$(dirname "$(sed -n 2p <<<"$tools")")"
fmu="$TARGET_DIR/fmu/BallScrewStage.fmu"
if [[ ! -f "$fmu" ]]; then
    cargo xtask fmu >&2
fi
cp "$fmu" solver/python/python/pilc/BallScrewStage.fmu
bash scripts/venv.sh
out="$TARGET_DIR/wheels"
rm -f "$out"/pilc-*.whl
PATH="$zig_dir:$PATH" .venv/bin/maturin build --quiet --release --zig \
    --target x86_64-unknown-linux-gnu --compatibility manylinux2014 \
    --manifest-path solver/python/Cargo.toml --out "$out" >&2
ls "$out"/pilc-*.whl
