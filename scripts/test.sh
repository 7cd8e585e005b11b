#!/usr/bin/env bash
# The project's test command:  bash scripts/test.sh
#   0. system packages (scripts/deps.sh), cargo-zigbuild and zig (scripts/zigbuild.sh); the
#      Python venv (scripts/venv.sh) is set up in the background meanwhile
#   1. package the FMU, FMI 2.0 and FMI 3.0, its library built for glibc 2.17
#      (cargo xtask fmu), the test-only fixture FMUs (cargo xtask fixtures) and the C test
#      FMUs (tests/c-axis-fmu/build.sh, with the FMI headers of fmpy in .venv)
#   2. write the FMI Cross-Check kit (cargo xtask cross-check)
#   3. cargo test --workspace (Rust unit tests, the cross-tool tests in tests/tests/, the fuzz
#      harness of the C ABI with its fixed seed and case budget); its build also makes the
#      `trajectory` example (the plant on its own, for the fmpy comparison), the pilc binary
#      and fmi-sim (tests/fmi-sim) that the Python tests run; then the module graph
#      (cargo xtask modules: no circle between sibling modules of any crate), and
#      `cargo clippy --all-targets -D warnings` and `cargo doc --no-deps` without a warning
#   4. the Python cross-tool tests (fmpy 2.0/3.0, fmi-sim, libcosim) in tests/python/, in .venv
#      (scripts/venv.sh); before them the wheel of the Python package pilc (scripts/wheel.sh) is
#      built and installed there, and tests/python/test_pilc_*.py test it
#   5. valgrind memcheck of VALGRIND_CYCLES FMU life cycles (default 2000; the full check is
#      `bash scripts/valgrind.sh 10000`)
#   6. the sweep through a real Slurm (scripts/slurm-test.sh): a one-node cluster, the shards of
#      examples/sweep.slurm and their merge job, equal to one process byte for byte
#   Stages 3 to 6 all run; the script exits non-zero if any failed.
# Honours CARGO_TARGET_DIR. BALLSCREW_FMU, BALLSCREW_FMU3, BALLSCREW_FAULTY_FMU, FEED_AXIS_FMU,
# FEED_AXIS_NO_RESET_FMU, BALLSCREW_TRAJECTORY, BALLSCREW_CROSS_CHECK and BALLSCREW_FMI_SIM
# override the artefacts tested.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# Each banner also says how long the stage before it took (where the time goes).
stage_start=$SECONDS
banner() {
    printf '\n==== [%ds; previous stage %ds] %s ====\n' "$SECONDS" "$((SECONDS - stage_start))" "$*"
    stage_start=$SECONDS
}

# Where cargo puts its output (CARGO_TARGET_DIR, a config's build.target-dir, or ./target).
TARGET_DIR="$(cargo metadata --no-deps --format-version 1 \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
if [[ -z "$TARGET_DIR" ]]; then
    TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
fi

banner "0/6 system packages (scripts/deps.sh), cargo-zigbuild and zig (scripts/zigbuild.sh)"
bash scripts/deps.sh
# The Python venv downloads while cargo compiles; the C fixtures (stage 1) need its fmpy headers.
venv_log="$(mktemp)"
trap 'rm -f "$venv_log"' EXIT
bash scripts/venv.sh >"$venv_log" 2>&1 &
venv_pid=$!
bash scripts/zigbuild.sh

banner "1/6 package the FMU and the fixtures: cargo xtask fmu, cargo xtask fixtures"
cargo xtask fmu
export BALLSCREW_FMU="${BALLSCREW_FMU:-$TARGET_DIR/fmu/BallScrewStage.fmu}"
if [[ ! -f "$BALLSCREW_FMU" ]]; then
    echo "test.sh: cargo xtask fmu did not produce $BALLSCREW_FMU" >&2
    exit 1
fi
export BALLSCREW_FMU3="${BALLSCREW_FMU3:-$TARGET_DIR/fmu/fmi3/BallScrewStage.fmu}"
echo "FMU: $BALLSCREW_FMU (FMI 3.0: $BALLSCREW_FMU3)"
cargo xtask fixtures
export BALLSCREW_FAULTY_FMU="${BALLSCREW_FAULTY_FMU:-$TARGET_DIR/fmu/fixtures/FaultyStage.fmu}"
echo "fixture: $BALLSCREW_FAULTY_FMU"
if ! wait "$venv_pid"; then
    cat "$venv_log" >&2
    echo "test.sh: scripts/venv.sh failed" >&2
    exit 1
fi
c_fmus="$(bash tests/c-axis-fmu/build.sh)"
export FEED_AXIS_FMU="${FEED_AXIS_FMU:-$(sed -n 1p <<<"$c_fmus")}"
export FEED_AXIS_NO_RESET_FMU="${FEED_AXIS_NO_RESET_FMU:-$(sed -n 2p <<<"$c_fmus")}"
echo "C fixtures: $FEED_AXIS_FMU $FEED_AXIS_NO_RESET_FMU"

banner "2/6 cross-check kit"
kit="$(cargo xtask cross-check | tail -n 1)"
export BALLSCREW_CROSS_CHECK="${BALLSCREW_CROSS_CHECK:-$kit}"
echo "cross-check kit: $BALLSCREW_CROSS_CHECK"

# Stages 3 to 6 all run even if one fails; the script fails at the end if any did.
failed=()

banner "3/6 cargo test --workspace; the module graph, clippy and rustdoc without a warning"
cargo test --workspace --no-fail-fast || failed+=("cargo test --workspace")
cargo xtask modules || failed+=("cargo xtask modules")
cargo clippy --quiet --workspace --all-targets -- -D warnings || failed+=("cargo clippy")
RUSTDOCFLAGS="-D warnings" cargo doc --quiet --no-deps --workspace || failed+=("cargo doc")
export BALLSCREW_TRAJECTORY="${BALLSCREW_TRAJECTORY:-$TARGET_DIR/debug/examples/trajectory}"
export BALLSCREW_FMI_SIM="${BALLSCREW_FMI_SIM:-$TARGET_DIR/debug/fmi-sim}"
echo "trajectory: $BALLSCREW_TRAJECTORY; fmi-sim: $BALLSCREW_FMI_SIM"

banner "4/6 Python cross-tool tests (fmpy 2.0/3.0, fmi-sim, libcosim) and the package pilc"
bash scripts/venv.sh
# The package's tests run against the wheel a user installs (scripts/wheel.sh).
wheel_start=$SECONDS
if wheel="$(bash scripts/wheel.sh | tail -n 1)"; then
    echo "wheel: $wheel (built in $((SECONDS - wheel_start)) s)"
    .venv/bin/python -m pip install --quiet --force-reinstall --no-deps "$wheel" \
        || failed+=("pip install $wheel")
else
    failed+=("scripts/wheel.sh")
fi
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider || failed+=("pytest tests/python")

banner "5/6 valgrind memcheck: ${VALGRIND_CYCLES:-2000} FMU life cycles"
bash scripts/valgrind.sh "${VALGRIND_CYCLES:-2000}" || failed+=("valgrind")

banner "6/6 Slurm: examples/sweep.slurm on a one-node cluster (scripts/slurm-test.sh)"
bash scripts/slurm-test.sh || failed+=("slurm-test.sh")

if ((${#failed[@]} > 0)); then
    banner "FAILED: $(printf '%s; ' "${failed[@]}")"
    exit 1
fi
banner "all tests passed"
