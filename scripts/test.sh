#!/usr/bin/env bash
# The project's test command:  bash scripts/test.sh
#   1. package the FMU (cargo xtask fmu)
#   2. build the `trajectory` example (the plant on its own, for the fmpy comparison)
#   3. cargo test --workspace (Rust unit tests and the cross-tool tests in tests/tests/)
#      (stages 3 and 4 both run; the script exits non-zero if either fails)
#   4. the Python cross-tool tests (fmpy) in tests/python/, in .venv (scripts/venv.sh)
# Honours CARGO_TARGET_DIR. BALLSCREW_FMU / BALLSCREW_TRAJECTORY override the artefacts tested.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

banner() {
    printf '\n==== %s ====\n' "$*"
}

# Where cargo puts its output (CARGO_TARGET_DIR, a config's build.target-dir, or ./target).
TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
if [[ -z "$TARGET_DIR" ]]; then
    TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
fi

banner "0/4 system packages (scripts/deps.sh)"
bash scripts/deps.sh

banner "1/4 package the FMU: cargo xtask fmu"
cargo xtask fmu
export BALLSCREW_FMU="${BALLSCREW_FMU:-$TARGET_DIR/fmu/BallScrewStage.fmu}"
if [[ ! -f "$BALLSCREW_FMU" ]]; then
    echo "test.sh: cargo xtask fmu did not produce $BALLSCREW_FMU" >&2
    exit 1
fi
echo "FMU: $BALLSCREW_FMU"

banner "2/4 build the trajectory example"
cargo build -p ballscrew-model --example trajectory
export BALLSCREW_TRAJECTORY="${BALLSCREW_TRAJECTORY:-$TARGET_DIR/debug/examples/trajectory}"
echo "trajectory: $BALLSCREW_TRAJECTORY"

# Stages 3 and 4 both run even if one fails; the script fails at the end if either did.
failed=()

banner "3/4 cargo test --workspace"
cargo test --workspace --no-fail-fast || failed+=("cargo test --workspace")

banner "4/4 Python cross-tool tests (fmpy)"
bash scripts/venv.sh
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider || failed+=("pytest tests/python")

if ((${#failed[@]} > 0)); then
    banner "FAILED: $(printf '%s; ' "${failed[@]}")"
    exit 1
fi
banner "all tests passed"
