#!/usr/bin/env bash
# The main job: package the FMU, then run Case 1 and Case 2 of docs/protocol.md through it,
# print the per-trial tables and write the reports to out/case1 and out/case2.
# Extra arguments go to `pilc run` (for example --trials 15 or --methods prop-pilc).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/deps.sh main
bash scripts/zigbuild.sh >/dev/null
cargo xtask fmu
TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
TARGET_DIR="${TARGET_DIR:-${CARGO_TARGET_DIR:-$ROOT/target}}"
cargo build --release --quiet -p pilc-cli
"$TARGET_DIR/release/pilc" run --case 1,2 --fmu "$TARGET_DIR/fmu/BallScrewStage.fmu" --out out --overwrite "$@"
