#!/usr/bin/env bash
# The sweep through a real Slurm:  bash scripts/slurm-test.sh
# Starts a one-node cluster (scripts/slurm-local.sh start) unless one answers already, submits
# examples/sweep.slurm as an array of SHARDS jobs (default 3) on a small Case 1 grid, then its
# merge job with --dependency=afterok:, waits for the merge, and compares the merged folder with
# a single-process `pilc sweep` of the same spec: results.csv, index.html and every figure,
# byte for byte. Stops the daemons it started (also on failure or Ctrl-C); exits non-zero on any
# difference, a failed job, or a merge that has not finished within SLURM_TEST_TIMEOUT seconds
# (default 300). Needs root (apt and the daemons), the packaged FMU (cargo xtask fmu) and honours
# CARGO_TARGET_DIR.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
SHARDS="${SHARDS:-3}"
TIMEOUT="${SLURM_TEST_TIMEOUT:-300}"

TARGET_DIR="$(cargo metadata --no-deps --format-version 1 |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
TARGET_DIR="${TARGET_DIR:-${CARGO_TARGET_DIR:-$ROOT/target}}"
cargo build -q -p pilc-cli
export PILC="$TARGET_DIR/debug/pilc"
if [[ ! -f "$TARGET_DIR/fmu/BallScrewStage.fmu" ]]; then
    echo "slurm-test.sh: no $TARGET_DIR/fmu/BallScrewStage.fmu: run cargo xtask fmu first" >&2
    exit 1
fi

work="$(mktemp -d /tmp/pilc-slurm-test.XXXXXX)"
started=0
cleanup() {
    if ((started)); then
        # The daemons' pids, to wait until they are gone (slurmctld takes a moment to exit).
        local state="${SLURM_LOCAL:-/tmp/pilc-slurm}" pids
        pids="$(cat "$state"/slurmd.pid "$state"/slurmctld.pid "$state"/munged.pid 2>/dev/null || true)"
        bash "$ROOT/scripts/slurm-local.sh" stop
        for _ in $(seq 1 40); do
            local alive=0
            for p in $pids; do
                kill -0 "$p" 2>/dev/null && alive=1
            done
            ((alive)) || break
            sleep 0.25
        done
    fi
    rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if sinfo -h -o '%T' 2>/dev/null | grep -qE 'idle|mix|alloc'; then
    echo "slurm-test.sh: using the cluster that answers already"
else
    started=1
    bash "$ROOT/scripts/slurm-local.sh" start
fi

# 6 runs: the shards get 2, 2 and 2 of them (3 shards), or fewer.
cat >"$work/spec.toml" <<'SPEC'
case = 1
[vary]
T_c = [2.0, 3.2, 4.8]
x_region = [6e-6, 14e-6]
SPEC

# As a user submits it (examples/sweep.slurm's header), from the folder the paths start in.
cd "$work"
array=$(sbatch --parsable --array="0-$((SHARDS - 1))" --output="$work/slurm-%A_%a.out" \
    "$ROOT/examples/sweep.slurm" spec.toml swept)
array="${array%%;*}"
merge=$(sbatch --parsable --dependency="afterok:$array" --output="$work/slurm-merge-%j.out" \
    "$ROOT/examples/sweep.slurm" --merge swept)
merge="${merge%%;*}"
echo "submitted array job $array ($SHARDS shards) and merge job $merge"

logs() {
    for f in "$work"/slurm-*.out; do
        [[ -f "$f" ]] && { echo "---- $f"; cat "$f"; }
    done
}

state=""
for ((waited = 0; waited < TIMEOUT; waited++)); do
    info="$(scontrol show job -o "$merge" 2>/dev/null || true)"
    state="$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$info")"
    case "$state" in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;;
    esac
    if grep -q 'Reason=DependencyNeverSatisfied' <<<"$info"; then
        state="DEPENDENCY_NEVER_SATISFIED"
        scancel "$merge" || true
        break
    fi
    sleep 1
done
if [[ "$state" != "COMPLETED" ]]; then
    logs
    echo "slurm-test.sh: merge job $merge ended as '${state:-still running after ${TIMEOUT} s}'" >&2
    exit 1
fi
echo "merge job $merge completed after about ${waited} s"

"$PILC" sweep spec.toml --out single --quiet >/dev/null

failed=0
same() {
    if cmp -s "single/$1" "swept/$1"; then
        echo "same: $1"
    else
        echo "DIFFERENT: $1" >&2
        failed=1
    fi
}
same results.csv
same index.html
for f in single/figures/*; do
    same "figures/$(basename "$f")"
done
# Nothing more in the merged figures than in the single process's.
if [[ "$(ls swept/figures)" != "$(ls single/figures)" ]]; then
    echo "DIFFERENT: the figures of the merged folder: $(ls swept/figures | tr '\n' ' ')" >&2
    failed=1
fi
shards=$(find swept/shards -mindepth 1 -maxdepth 1 -type d | wc -l)
if ((shards != SHARDS)); then
    echo "slurm-test.sh: $shards shard folders, expected $SHARDS" >&2
    failed=1
fi
if ((failed)); then
    logs
    exit 1
fi
rows=$(($(wc -l <swept/results.csv) - 1))
echo "slurm-test.sh: $SHARDS Slurm shards merged equal one process ($rows rows, page and figures)"
