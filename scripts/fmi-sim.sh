#!/usr/bin/env bash
# Builds fmi-sim (rust-fmi's command-line FMI master, the second master of the cross-check tests)
# from the workspace crate tests/fmi-sim, which runs the `fmi-sim` library of crates.io as its own
# binary does, and prints the path of the binary:
#   bash scripts/fmi-sim.sh          # -> <target>/debug/fmi-sim
# scripts/test.sh takes the same binary from its `cargo test --workspace` build instead.
# BALLSCREW_FMI_SIM, if set, names a binary to use instead (for example a `cargo install fmi-sim`).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

if [[ -n "${BALLSCREW_FMI_SIM:-}" ]]; then
    echo "$BALLSCREW_FMI_SIM"
    exit 0
fi
target="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
BIN="${target:-${CARGO_TARGET_DIR:-$ROOT/target}}/debug/fmi-sim"
# stdout carries only the path: cargo's progress goes to stderr.
cargo build --quiet -p fmi-sim-runner >&2
if [[ ! -x "$BIN" ]]; then
    echo "fmi-sim.sh: cargo build -p fmi-sim-runner did not produce $BIN" >&2
    exit 1
fi
echo "$BIN"
