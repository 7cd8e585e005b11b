#!/usr/bin/env bash
# Leak and memory-error check of the packaged FMU under valgrind memcheck:
#   bash scripts/valgrind.sh [N]        (N life cycles, default 10000)
# 1. packages the FMU (cargo xtask fmu) unless BALLSCREW_FMU names one, builds the driver
#    `tests/examples/cycles.rs`;
# 2. self-test (skip with VALGRIND_SELF_TEST=0): with fmi2FreeFMUstate, then fmi2FreeInstance
#    deliberately skipped, then a freed FMU state passed to fmi2SetFMUstate, valgrind must exit
#    non-zero and report the leak or the invalid read;
# 3. N cycles under memcheck: fails on any definite or indirect leak or invalid access
#    ("possibly lost" and "still reachable" do not count: the Rust runtime of the driver leaves
#    48 bytes possibly lost (the main thread's handle) and 544 bytes reachable).
# Needs valgrind (Debian package `valgrind`). Honours CARGO_TARGET_DIR.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
N="${1:-10000}"

if ! command -v valgrind >/dev/null; then
    echo "valgrind.sh: valgrind not found (apt-get install valgrind)" >&2
    exit 1
fi

TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
TARGET_DIR="${TARGET_DIR:-${CARGO_TARGET_DIR:-$ROOT/target}}"

if [[ -z "${BALLSCREW_FMU:-}" ]]; then
    bash scripts/zigbuild.sh >/dev/null
    cargo xtask fmu
    export BALLSCREW_FMU="$TARGET_DIR/fmu/BallScrewStage.fmu"
fi
cargo build -q -p cross-tests --example cycles
DRIVER="$TARGET_DIR/debug/examples/cycles"

VALGRIND=(valgrind --tool=memcheck --leak-check=full
    --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect
    --error-exitcode=1)
LOG="$(mktemp)"
trap 'rm -f "$LOG"' EXIT

if [[ "${VALGRIND_SELF_TEST:-1}" != 0 ]]; then
    # flag, and what memcheck must report for it
    for check in "--leak-state:definitely lost: [1-9]" "--leak-instance:definitely lost: [1-9]" \
        "--use-after-free:Invalid read"; do
        flag="${check%%:*}" want="${check#*:}"
        if "${VALGRIND[@]}" "$DRIVER" 3 "$flag" >"$LOG" 2>&1; then
            cat "$LOG"
            echo "valgrind.sh: self-test FAILED: valgrind exited 0 with $flag" >&2
            exit 1
        fi
        if ! grep -q "$want" "$LOG"; then
            cat "$LOG"
            echo "valgrind.sh: self-test FAILED: no \"$want\" reported with $flag" >&2
            exit 1
        fi
        echo "self-test: cycles $flag fails the check, as it must ($(grep -m1 -o "$want[^(]*" "$LOG"))"
    done
fi

echo "memcheck: $N cycles"
start=$SECONDS
status=0
"${VALGRIND[@]}" "$DRIVER" "$N" >"$LOG" 2>&1 || status=$?
grep -E "^cycles:|ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable" "$LOG" || true
echo "memcheck: exit $status after $((SECONDS - start)) s"
if ((status != 0)); then
    cat "$LOG"
    echo "valgrind.sh: FAILED (leak or invalid access, see above)" >&2
    exit 1
fi
